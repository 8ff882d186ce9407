// Numerical guards: a NaN in a link factor or a radiosity is reported with the element and the
// link that produced it.
#include <gtest/gtest.h>

#include <limits>

#include "hierarchy/numerical_guard.h"
#include "hierarchy/push_pull.h"

namespace hrad {
namespace {

// Patch 1 split twice: child 2, then its child 1 (level 2, path 2.1).
Elements hand_built(uint32_t& deep) {
  Elements el;
  el.add_root(0, make_quad(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)));
  const Vec3 v[4] = {Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(1, 1, 1), Vec3(0, 1, 1)};
  const uint32_t root = el.add_root(1, make_polygon(v, 4));
  const uint32_t first = el.split(root);
  deep = el.split(first + 2) + 1;
  return el;
}

TEST(NumericalGuard, NaNFormFactorNamesTheLinkAndItsElements) {
  uint32_t deep = 0;
  const Elements el = hand_built(deep);
  EXPECT_NO_THROW(check_link_factor(el, deep, 0, 0.25));
  try {
    check_link_factor(el, deep, 0, std::numeric_limits<double>::quiet_NaN());
    FAIL() << "a NaN form factor passed the guard";
  } catch (const NumericalError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("nan"), std::string::npos) << m;
    EXPECT_NE(m.find("receiver element " + std::to_string(deep) + " (patch 1, level 2, path 2.1)"),
              std::string::npos) << m;
    EXPECT_NE(m.find("source element 0 (patch 0, level 0, path root)"), std::string::npos) << m;
  }
  EXPECT_THROW(check_link_factor(el, 0, deep, std::numeric_limits<double>::infinity()),
               NumericalError);
  EXPECT_THROW(check_link_factor(el, 0, deep, -1e-3), NumericalError);
}

// A NaN gathered irradiance reaching push-pull is caught at the leaf it lands on.
TEST(NumericalGuard, PushPullReportsTheLeafWhoseRadiosityIsNaN) {
  uint32_t deep = 0;
  Elements el = hand_built(deep);
  PatchRanges ranges;
  const std::vector<uint32_t> old_to_new = renumber_by_patch(el, 2, ranges);
  const uint32_t leaf = old_to_new[deep];
  std::vector<RGB> H(el.size(), RGB::Zero()), H_total(el.size()), B(el.size(), RGB::Zero());
  const RGB E = RGB::Constant(1), rho = RGB::Constant(0.5);
  EXPECT_NO_THROW(push_pull(el, ranges, 1, E, rho, H, H_total, B));
  H[leaf] = RGB(0, std::numeric_limits<double>::quiet_NaN(), 0);
  try {
    push_pull(el, ranges, 1, E, rho, H, H_total, B);
    FAIL() << "a NaN radiosity passed the guard";
  } catch (const NumericalError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("(patch 1, level 2, path 2.1)"), std::string::npos) << m;
    EXPECT_NE(m.find("push-pull"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace hrad
