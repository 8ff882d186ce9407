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
// under 1e-6 of the emission at tol 1e-6). A clustered hierarchy stopped near its root has a
// few sampled cluster links carrying most of the light, and converges to the same tolerance
// with up to twice that imbalance (1.14e-6 at max_memory 1).
void expect_finished_on_a_valid_hierarchy(const Solution& s, const char* budget) {
  EXPECT_EQ(s.stats["refinement_stopped_by"], budget);
  EXPECT_EQ(s.stats["budget"]["stopped_by"], budget);
  EXPECT_FALSE(s.stats["warnings"].empty());
  const Power& p = s.power;
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR((p.absorbed[c] + p.escaped[c]) / p.emitted[c], 1, 2e-6) << budget << " " << c;
  }
  for (const RGB& b : s.face_B) EXPECT_TRUE(b.allFinite()) << budget;
}

TEST(Budgets, UnbudgetedCornellIsStoppedByTheOracle) {
  const Solution s = solve_hierarchical(cornell_scene(), HierarchicalOptions{});
  EXPECT_EQ(s.stats["budget"]["stopped_by"], "");
  // The budgets below are well under what the defaults build, so they must bind.
  EXPECT_GT(s.stats["links"].get<uint64_t>(), 3000u);
  EXPECT_GT(s.stats["elements"].get<uint64_t>(), 200u);
}

TEST(Budgets, MaxLinksBoundsTheLinks) {
  HierarchicalOptions o;
  o.max_links = 3000;
  const Solution s = solve_hierarchical(cornell_scene(), o);
  expect_finished_on_a_valid_hierarchy(s, "max_links");
  // The check counts at least one link a candidate and four for each split, an upper bound of
  // what a pass leaves (hidden children are dropped), so the bound holds exactly.
  EXPECT_LE(s.stats["links"].get<uint64_t>(), 3000u);
  EXPECT_GT(s.stats["links"].get<uint64_t>(), 1000u);  // it refined up to near the budget
}

TEST(Budgets, MaxElementsBoundsTheElements) {
  HierarchicalOptions o;
  o.max_elements = 200;
  const Solution s = solve_hierarchical(cornell_scene(), o);
  expect_finished_on_a_valid_hierarchy(s, "max_elements");
  EXPECT_LE(s.stats["elements"].get<uint64_t>(), 200u);
  EXPECT_GT(s.stats["elements"].get<uint64_t>(), 200u - 4u * 5u);  // splits add 4 at a time
}

TEST(Budgets, MaxMemoryBoundsTheEstimate) {
  HierarchicalOptions o;
  o.max_memory = 200000;
  const Solution s = solve_hierarchical(cornell_scene(), o);
  expect_finished_on_a_valid_hierarchy(s, "max_memory");
  EXPECT_LE(s.stats["budget"]["estimated_memory_bytes"].get<uint64_t>(), 200000u);
  EXPECT_EQ(s.stats["budget"]["estimated_memory_bytes"].get<uint64_t>(),
            refinement_memory_bytes(s.stats["elements"].get<size_t>(),
                                    s.stats["links"].get<size_t>()));
}

TEST(Budgets, DefaultMemoryBudgetIsSetAndCapped) {
  const uint64_t m = default_memory_budget();
  EXPECT_GT(m, 0u);
  EXPECT_LE(m, uint64_t(8) << 30);
  const Solution s = solve_hierarchical(cornell_scene(), HierarchicalOptions{});
  EXPECT_EQ(s.stats["budget"]["max_memory"].get<uint64_t>(), m);
}

// A limit no solve can meet (a nanosecond): refinement stops at its first check, the
// iteration after its first sweep, and the answer is still returned with the reason. Without
// clustering, so that the patches' initial links exist (with clusters the stop keeps only the
// root cluster's link to itself, which carries nothing: see the next test).
TEST(Budgets, TimeLimitStopsRefinementAndIteration) {
  HierarchicalOptions o;
  o.clustering = "none";
  o.time_limit = 1e-9;
  const Solution s = solve_hierarchical(cornell_scene(), o);
  EXPECT_EQ(s.stats["refinement_stopped_by"], "time_limit");
  EXPECT_EQ(s.stats["budget"]["stopped_by"], "time_limit");
  EXPECT_EQ(s.stats["stopped_by"], "time_limit");
  EXPECT_EQ(s.stats["iterations"].get<int>(), 1);
  for (const RGB& b : s.face_B) EXPECT_TRUE(b.allFinite());
}

// With clusters a budget that stops refinement at once leaves the root cluster's self-link,
// which no far-field factor holds for: it is counted, warned about, and its factor is sampled
// from point pairs (the Cornell Box's mean factor sum is about 0.7: the box is open in front),
// so that the light is spread over the scene instead of lost.
TEST(Budgets, ClusteredStopAtTheRootLinkIsReported) {
  HierarchicalOptions o;
  o.time_limit = 1e-9;
  const Solution s = solve_hierarchical(cornell_scene(), o);
  EXPECT_EQ(s.stats["refinement_stopped_by"], "time_limit");
  EXPECT_EQ(s.stats["unresolved_cluster_links"].get<int>(), 1);
  EXPECT_EQ(s.stats["links"].get<int>(), 1);
  const double F = s.stats["leaf_factor_sums"]["gather"]["area_mean"].get<double>();
  EXPECT_GT(F, 0.2);
  EXPECT_LE(F, 1.0);
  bool warned = false;
  for (const auto& w : s.stats["warnings"]) {
    warned = warned || w.get<std::string>().find("cluster links were kept") != std::string::npos;
  }
  EXPECT_TRUE(warned);
  for (size_t f = 0; f < s.face_B.size(); ++f) EXPECT_TRUE(s.face_B[f].allFinite());
}

}  // namespace
}  // namespace hrad
