#include <gtest/gtest.h>

#include <cmath>

#include "hierarchy/hierarchy.h"
#include "hierarchy/oracle.h"
#include "util/check.h"

namespace hrad {
namespace {

LinkEstimate estimate(double F_rs, double F_sr) {
  LinkEstimate l;
  l.rs.F = l.rs.F_min = l.rs.F_max = F_rs;
  l.sr.F = l.sr.F_min = l.sr.F_max = F_sr;
  l.V = 1;
  l.rho_B = 1;
  l.receiver_splittable = l.source_splittable = true;
  return l;
}

TEST(Oracles, RegistryKnowsEveryNameAndRefusesOthers) {
  const std::vector<std::string> names = {"f", "bf", "error", "power"};
  EXPECT_EQ(oracle_names(), names);
  for (const auto& n : names) EXPECT_EQ(make_oracle(n)->name(), n);
  EXPECT_THROW(make_oracle("nope"), InputError);
}

TEST(Oracles, SplitTheElementSubtendingTheLargerAngle) {
  const auto f = make_oracle("f");
  // F_rs > F_sr: s looks larger from r than r from s, so s is split.
  EXPECT_EQ(ask_oracle(*f, estimate(0.3, 0.1), 0.05).action, Refinement::split_source);
  EXPECT_EQ(ask_oracle(*f, estimate(0.1, 0.3), 0.05).action, Refinement::split_receiver);
  EXPECT_EQ(ask_oracle(*f, estimate(0.01, 0.02), 0.05).action, Refinement::keep);
  // At the minimum area the other one is split; with neither splittable, keep.
  LinkEstimate l = estimate(0.3, 0.1);
  l.source_splittable = false;
  EXPECT_EQ(ask_oracle(*f, l, 0.05).action, Refinement::split_receiver);
  l.receiver_splittable = false;
  const OracleAnswer a = ask_oracle(*f, l, 0.05);
  EXPECT_EQ(a.action, Refinement::keep);
  EXPECT_DOUBLE_EQ(a.measure, 0.3);
}

TEST(Oracles, MeasuresFollowTheirDefinitions) {
  const auto f = make_oracle("f"), bf = make_oracle("bf"), err = make_oracle("error");
  LinkEstimate l = estimate(0.2, 0.05);
  l.rho_B = 0.5;
  l.V = 0.25;
  l.partial = true;
  EXPECT_DOUBLE_EQ(f->measure(l), 0.2 * 0.25);
  EXPECT_DOUBLE_EQ(bf->measure(l), 0.5 * 0.2);  // partial visibility counts as seen
  l.partial = false;
  l.V = 0;
  EXPECT_DOUBLE_EQ(bf->measure(l), 0);  // no light through: nothing to refine
  // Both directions' estimates are the largest point factor over the receiver.
  LinkEstimate m = estimate(0.2, 0.05);
  m.rs.F_max = 0.6;
  m.sr.F_max = 0.1;
  EXPECT_DOUBLE_EQ(f->measure(m), 0.6);
  EXPECT_DOUBLE_EQ(bf->measure(m), 0.6);
  m.sr.F_max = 0.7;
  EXPECT_DOUBLE_EQ(bf->measure(m), 0.7);
  // Every ray blocked: V is the bound on what the rays could miss, and the oracles refine by it.
  const double bound = hidden_visible_bound(16);
  EXPECT_NEAR(std::pow(1 - bound, 16), 0.05, 1e-12);  // all 16 blocked at V = bound: 5%
  EXPECT_GT(hidden_visible_bound(64), 0.9 * 3.0 / 64);  // the rule of three, 3 / n, from below
  EXPECT_LT(hidden_visible_bound(64), 3.0 / 64);
  LinkEstimate h = estimate(0.2, 0.05);
  h.V = bound;
  h.hidden = true;
  EXPECT_DOUBLE_EQ(f->measure(h), 0.2 * bound);
  EXPECT_DOUBLE_EQ(bf->measure(h), 0.2 * bound);
  h.rs.F_min = 0.1;
  h.rs.F_max = 0.4;
  EXPECT_DOUBLE_EQ(err->measure(h), bound * 0.2 + bound * 0.3);  // dV F + dV dF, V itself 0
  // error: no spread and full visibility carry no error; the spread and a partial V do.
  LinkEstimate e = estimate(0.2, 0.05);
  EXPECT_DOUBLE_EQ(err->measure(e), 0);
  e.rs.F_min = 0.1;
  e.rs.F_max = 0.4;
  EXPECT_DOUBLE_EQ(err->measure(e), 0.3);
  e.V = 0.5;
  e.partial = true;
  EXPECT_DOUBLE_EQ(err->measure(e), 0.5 * 0.3 + 1 * 0.2 + 1 * 0.3);
  EXPECT_FALSE(f->uses_radiosity());
  EXPECT_TRUE(bf->uses_radiosity());
  EXPECT_TRUE(err->uses_radiosity());
}

TEST(Oracles, PowerIsTheErrorBoundTimesTheReceiversShareOfArea) {
  // power = error * A_r / (kPowerArea A): an element of kPowerArea of the scene is judged as the
  // error oracle judges it, one four times larger four times as strictly; and as the error
  // oracle, a pair of no spread, fully visible, carries no error at any size.
  const auto err = make_oracle("error"), power = make_oracle("power");
  LinkEstimate e = estimate(0.2, 0.05);
  e.rs.F_min = 0.1;
  e.rs.F_max = 0.4;
  e.V = 0.5;
  e.partial = true;
  e.rho_B = 3;
  for (const double share : {kPowerArea, 4 * kPowerArea, kPowerArea / 16, 0.5}) {
    e.receiver_area = share;
    EXPECT_NEAR(power->measure(e), err->measure(e) * share / kPowerArea,
                1e-15 * err->measure(e) * share / kPowerArea);
  }
  EXPECT_DOUBLE_EQ(power->measure(e), err->measure(e) * 0.5 / kPowerArea);
  LinkEstimate flat = estimate(0.2, 0.05);
  flat.receiver_area = 0.5;
  EXPECT_DOUBLE_EQ(power->measure(flat), 0);
  EXPECT_TRUE(power->uses_radiosity());
  EXPECT_TRUE(power->scales_with_radiosity());
}

}  // namespace
}  // namespace hrad
