// Clustering through the whole method: closed scenes keep their energy, the clustered answer
// stays with the unclustered one, every solver agrees on a clustered hierarchy, and the answer
// does not depend on the thread count.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <string>

#include "solvers/hierarchical.h"
#include "tests/hierarchy/cluster_scenes.h"

namespace hrad {
namespace {

// Area-weighted L1 over the faces of B summed over channels, relative to b.
double l1(const Solution& a, const Solution& b, const Scene& scene) {
  double num = 0, den = 0;
  for (size_t f = 0; f < scene.faces.size(); ++f) {
    const double A = scene.faces[f].area;
    num += A * (a.face_B[f] - b.face_B[f]).abs().sum();
    den += A * b.face_B[f].abs().sum();
  }
  return num / den;
}

double escaped_fraction(const Solution& s) {
  return s.power.escaped.sum() / s.power.emitted.sum();
}

HierarchicalOptions options(const std::string& clustering, const std::string& solver = "gather-gs") {
  HierarchicalOptions o;
  o.clustering = clustering;
  o.solver = solver;
  o.tol = 1e-8;
  return o;
}

// The closed room: 96 wall tiles and 18 floating boxes. Escaped power is what the method loses
// (positive) or creates (negative); the bound on creation is 0.5% of the emission.
// Unclustered it is within 1% (the far pairs' fixed-rule factors and 16 rays a pair). Oriented
// clusters stay within 2% of it in energy and in the answer (L1 over faces); isotropic ones
// lose more (4.3% of the emission, L1 2.5% when this was written): a box's faces are treated
// as if facing every way, so what the box receives from above reaches its sides and what its
// top would reflect up is spread over all directions, into the floor. The bounds keep that
// loss measured, and below 6%.
TEST(Clustering, ClosedRoomKeepsItsEnergyAndTheUnclusteredAnswer) {
  const Scene scene = test::closed_room(18);
  const Solution none = solve_hierarchical(scene, options("none"));
  EXPECT_LT(std::abs(escaped_fraction(none)), 0.01);
  for (const char* mode : {"isotropic", "oriented"}) {
    const bool oriented = std::string(mode) == "oriented";
    const Solution s = solve_hierarchical(scene, options(mode));
    EXPECT_GT(s.hierarchical_stats().clusters, 0u) << mode;
    EXPECT_GT(s.hierarchical_stats().cluster_links, 0u) << mode;
    EXPECT_GE(escaped_fraction(s), -0.005) << mode << ": energy created";
    EXPECT_LT(escaped_fraction(s), oriented ? 0.02 : 0.06) << mode << ": energy lost";
    EXPECT_LT(l1(s, none, scene), oriented ? 0.02 : 0.04) << mode;
    EXPECT_TRUE(s.core_stats().converged) << mode;
    EXPECT_LT(s.hierarchical_stats().power_imbalance, 1e-5) << mode;
  }
}

// Gather (Jacobi and Gauss-Seidel) and shoot solve one linear system on one hierarchy; to
// their tolerance they must give the same B (max-refinements 0 keeps the hierarchy fixed).
TEST(Clustering, EverySolverGivesTheSameAnswerOnAClusteredHierarchy) {
  const Scene scene = test::closed_room(9);
  for (const char* mode : {"isotropic", "oriented"}) {
    HierarchicalOptions o = options(mode);
    o.max_refinements = 0;
    const Solution gs = solve_hierarchical(scene, o);
    o.solver = "gather-jacobi";
    const Solution jacobi = solve_hierarchical(scene, o);
    o.solver = "shoot";
    const Solution shot = solve_hierarchical(scene, o);
    EXPECT_LT(l1(jacobi, gs, scene), 1e-5) << mode;
    EXPECT_LT(l1(shot, gs, scene), 1e-5) << mode;
    EXPECT_EQ(jacobi.hierarchical_stats().links, gs.hierarchical_stats().links);
  }
}

TEST(Clustering, SameAnswerWithOneAndTwoThreads) {
  const Scene scene = test::closed_room(12);
  for (const char* mode : {"isotropic", "oriented"}) {
    Solution one, two;
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
      one = solve_hierarchical(scene, options(mode));
    }
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
      two = solve_hierarchical(scene, options(mode));
    }
    ASSERT_EQ(one.leaves.size(), two.leaves.size()) << mode;
    for (size_t i = 0; i < one.leaves.size(); ++i) {
      ASSERT_EQ((one.leaves.B[i] - two.leaves.B[i]).abs().maxCoeff(), 0.0) << mode << " leaf " << i;
    }
    EXPECT_EQ(one.hierarchical_stats().links, two.hierarchical_stats().links);
  }
}

// The budget holds from the first link on: with clusters there is no all-pairs phase before it.
TEST(Clustering, LinkBudgetHoldsFromTheRootLink) {
  const Scene scene = test::closed_room(18);
  HierarchicalOptions o = options("isotropic");
  o.max_links = 500;
  const Solution s = solve_hierarchical(scene, o);
  EXPECT_LE(s.hierarchical_stats().links, 500u);
  EXPECT_EQ(s.hierarchical_stats().refinement_stopped_by, "max_links");
}

// Cornell Box: clustered within 1% of unclustered at the defaults (the criterion).
TEST(Clustering, CornellClusteredWithinOnePercentOfUnclustered) {
  const Scene scene = load_scene("cornell");
  HierarchicalOptions o;
  o.clustering = "none";
  const Solution none = solve_hierarchical(scene, o);
  for (const char* mode : {"isotropic", "oriented"}) {
    o.clustering = mode;
    const Solution s = solve_hierarchical(scene, o);
    EXPECT_LT(l1(s, none, scene), 0.01) << mode;
  }
}

}  // namespace
}  // namespace hrad
