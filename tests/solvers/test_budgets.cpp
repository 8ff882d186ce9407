// Budgets of the hierarchical method (--max-links, --max-elements, --max-memory, --time-limit):
// reaching one stops refinement, the solve still finishes on the hierarchy built so far, and
// the stats say which budget stopped it.
#include <gtest/gtest.h>

#include <cmath>

#include "hierarchy/hierarchy.h"
#include "scene/scene.h"
#include "solvers/hierarchical.h"

namespace hrad {
namespace {

const Scene& cornell_scene() {
  static const Scene scene = load_scene("cornell");
  return scene;
}

// A hierarchy cut short by a budget still has every pair's links tiling it (the candidates
// left asking for a split are kept whole), so power balances to the iteration's tolerance
// exactly as in an unbudgeted solve (see Hierarchical.CornellDefaultsBalancePowerAndConverge:
// under 1e-6 of the emission at tol 1e-6).
void expect_finished_on_a_valid_hierarchy(const Solution& s, const char* budget) {
  const HierarchicalStats& st = s.hierarchical_stats();
  EXPECT_EQ(st.refinement_stopped_by, budget);
  EXPECT_EQ(st.budget.stopped_by, budget);
  EXPECT_FALSE(st.warnings.empty());
  const Power& p = s.power;
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR((p.absorbed[c] + p.escaped[c]) / p.emitted[c], 1, 1e-6) << budget << " " << c;
  }
  for (const RGB& b : s.face_B) EXPECT_TRUE(b.allFinite()) << budget;
}

TEST(Budgets, UnbudgetedCornellIsStoppedByTheOracle) {
  const Solution s = solve_hierarchical(cornell_scene(), HierarchicalOptions{});
  const HierarchicalStats& st = s.hierarchical_stats();
  EXPECT_EQ(st.budget.stopped_by, "");
  // The budgets below are well under what the defaults build, so they must bind.
  EXPECT_GT(st.links, 3000u);
  EXPECT_GT(st.elements, 200u);
}

TEST(Budgets, MaxLinksBoundsTheLinks) {
  HierarchicalOptions o;
  o.max_links = 3000;
  const Solution s = solve_hierarchical(cornell_scene(), o);
  expect_finished_on_a_valid_hierarchy(s, "max_links");
  // The check counts one link for each candidate the rays did not find wholly hidden (those are
  // dropped) and a split's children but one: an upper bound of what a pass leaves, so the bound
  // holds exactly.
  EXPECT_LE(s.hierarchical_stats().links, 3000u);
  EXPECT_GT(s.hierarchical_stats().links, 1000u);  // it refined up to near the budget
}

TEST(Budgets, MaxElementsBoundsTheElements) {
  HierarchicalOptions o;
  o.max_elements = 200;
  const Solution s = solve_hierarchical(cornell_scene(), o);
  expect_finished_on_a_valid_hierarchy(s, "max_elements");
  EXPECT_LE(s.core_stats().elements, 200u);
  EXPECT_GT(s.core_stats().elements, 200u - 4u * 5u);  // splits add 4 at a time
}

TEST(Budgets, MaxMemoryBoundsTheEstimate) {
  HierarchicalOptions o;
  o.max_memory = 200000;
  const Solution s = solve_hierarchical(cornell_scene(), o);
  expect_finished_on_a_valid_hierarchy(s, "max_memory");
  const HierarchicalStats& st = s.hierarchical_stats();
  EXPECT_LE(st.budget.estimated_memory_bytes, 200000u);
  EXPECT_EQ(st.budget.estimated_memory_bytes, refinement_memory_bytes(st.elements, st.links));
}

TEST(Budgets, DefaultMemoryBudgetIsSetAndCapped) {
  const uint64_t m = default_memory_budget();
  EXPECT_GT(m, 0u);
  EXPECT_LE(m, uint64_t(8) << 30);
  const Solution s = solve_hierarchical(cornell_scene(), HierarchicalOptions{});
  EXPECT_EQ(s.hierarchical_stats().budget.max_memory, m);
}

// A limit no solve can meet (a nanosecond): refinement stops at its first check, the
// iteration after its first sweep, and the answer is still returned with the reason. Without
// clustering, so that the patches' initial links exist (with clusters the stop keeps only the
// root cluster's link to itself, which carries nothing: see the next test).
TEST(Budgets, TimeLimitStopsRefinementAndIteration) {
  HierarchicalOptions o;
  o.clustering = Clustering::none;
  o.time_limit = 1e-9;
  const Solution s = solve_hierarchical(cornell_scene(), o);
  const HierarchicalStats& st = s.hierarchical_stats();
  EXPECT_EQ(st.refinement_stopped_by, "time_limit");
  EXPECT_EQ(st.budget.stopped_by, "time_limit");
  EXPECT_EQ(st.stopped_by, "time_limit");
  EXPECT_EQ(st.iterations, 1);
  for (const RGB& b : s.face_B) EXPECT_TRUE(b.allFinite());
}

// With clusters a budget that stops refinement at once leaves the root cluster's self-link,
// which no far-field factor holds for: it is counted, warned about, and carries nothing.
TEST(Budgets, ClusteredStopAtTheRootLinkIsReported) {
  HierarchicalOptions o;
  o.time_limit = 1e-9;
  const Solution s = solve_hierarchical(cornell_scene(), o);
  const HierarchicalStats& st = s.hierarchical_stats();
  EXPECT_EQ(st.refinement_stopped_by, "time_limit");
  EXPECT_EQ(st.unresolved_cluster_links, 1u);
  EXPECT_EQ(st.links, 0u);
  bool warned = false;
  for (const std::string& w : st.warnings) {
    warned = warned || w.find("cluster links were kept") != std::string::npos;
  }
  EXPECT_TRUE(warned);
  for (size_t f = 0; f < s.face_B.size(); ++f) EXPECT_TRUE(s.face_B[f].allFinite());
}

// The cluster links whose ends are not apart are split before any surface: a budget then
// stops the surfaces' refinement, never the clusters', and every link carries what it stands
// for. The f oracle splits in one round, and at this budget it used to spend the links on the
// surfaces of the first levels: 612 cluster links were left unresolved and the open box let
// 51% of its emission escape where the geometry lets 30% (the unbudgeted solve's figure).
TEST(Budgets, ALinkBudgetStopsSurfacesNotClusters) {
  HierarchicalOptions o;
  o.oracle = "f";
  const Solution whole = solve_hierarchical(cornell_scene(), o);
  o.max_links = 20000;
  const Solution cut = solve_hierarchical(cornell_scene(), o);
  const HierarchicalStats& st = cut.hierarchical_stats();
  ASSERT_EQ(st.budget.stopped_by, "max_links");
  EXPECT_EQ(st.unresolved_cluster_links, 0u);
  EXPECT_EQ(whole.hierarchical_stats().unresolved_cluster_links, 0u);
  // What escapes the open side: a coarser hierarchy moves it by its own error, a few tenths of
  // a percent of the emission (0.1% measured); lost cluster links moved it by 21%.
  const double escaped_whole = whole.power.escaped.sum() / whole.power.emitted.sum();
  const double escaped_cut = cut.power.escaped.sum() / cut.power.emitted.sum();
  EXPECT_NEAR(escaped_cut, escaped_whole, 0.02);
}

// A budget too small for the cluster links at the default separation (3 radii sums) builds
// the hierarchy again closer (2, 1.33, 1) until they fit, and says so; one too small even at
// 1 is an answer the energy check refuses (exit 3), never a silent loss.
TEST(Budgets, ABudgetTooSmallForTheClustersBuildsAgainCloser) {
  HierarchicalOptions o;
  const Solution whole = solve_hierarchical(cornell_scene(), o);
  o.max_links = 600;  // 168 cluster links unresolved at 3, 151 at 2, 38 at 1.33, none at 1
  const Solution cut = solve_hierarchical(cornell_scene(), o);
  const HierarchicalStats& st = cut.hierarchical_stats();
  EXPECT_EQ(st.unresolved_cluster_links, 0u);
  const nlohmann::json& h = cut.extra["hierarchical"];
  EXPECT_EQ(h["cluster_separation"].get<double>(), 1.0);
  ASSERT_EQ(h["cluster_separation_tries"].size(), 3u);
  EXPECT_EQ(h["cluster_separation_tries"][0]["separation"].get<double>(), 3.0);
  EXPECT_GT(h["cluster_separation_tries"][0]["unresolved_cluster_links"].get<uint64_t>(), 0u);
  bool warned = false;
  for (const std::string& w : st.warnings) warned = warned || w.find("built again") != std::string::npos;
  EXPECT_TRUE(warned);
  // The open side's share: the far field at 1 radii sum and 600 links move it by their own
  // error (0.9% of the emission measured); a budget that leaves 25 cluster links unresolved
  // (500 links) moved it by 10%.
  const double escaped_whole = whole.power.escaped.sum() / whole.power.emitted.sum();
  const double escaped_cut = cut.power.escaped.sum() / cut.power.emitted.sum();
  EXPECT_NEAR(escaped_cut, escaped_whole, 0.03);
}

}  // namespace
}  // namespace hrad
