// What real office exports bring and no clean generated scene does: faces cut against faces that
// cross them, pieces meeting at one vertex, a small face piercing a large one, two-sided exports
// with reversed twins, reflectance within 1e-6 of 1. The reproducers (tests/data/reproducers,
// reduced from a real office) and the furnished-room generator (experiments/furnished_scene.h)
// are solved with every solver, conditioned and not; each answer must converge, keep its leaves'
// factor sums at most 1 + kFactorSumTolerance and keep its energy.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "experiments/furnished_scene.h"
#include "kernels/conditioning.h"
#include "scene/obj_import.h"
#include "scene/scene.h"
#include "solvers/hier_iterate.h"
#include "solvers/hierarchical.h"
#include "solvers/options.h"
#include "solvers/trust.h"
#include "util/check.h"

namespace hrad {
namespace {

const char* kSolvers[] = {"gather-gs", "gather-jacobi", "shoot"};

Scene reproducer(const std::string& name, bool conform) {
  Scene scene = load_scene(std::string(HRAD_TEST_DATA) + "/reproducers/" + name + ".obj");
  if (conform) conform_scene(scene);
  return scene;
}

Solution solve_with(const Scene& scene, const std::string& solver) {
  SolveOptions o;
  set_option(o, "solver", solver);
  return solve(scene, o);
}

// Solves a reproducer with every solver, conditioned and not, and hands each answer to check
// with a description of the run.
template <class Check>
void solve_every_way(const std::string& name, const Check& check) {
  for (const bool conform : {true, false}) {
    const Scene scene = reproducer(name, conform);
    for (const char* solver : kSolvers) {
      const Solution s = solve_with(scene, solver);
      check(scene, s, s.hierarchical_stats(), conform,
            std::string(solver) + (conform ? "" : " --no-conform"));
    }
  }
}

// The chair of a real office: with conditioning, exact cuts through points a rounding apart left
// a quad of area 2.4e-17 whose factor to its neighbour was 1.5e7, and every solver diverged
// (without it, they converged). The slivers are left out now, and counted.
TEST(RealScenes, VertexDivergenceReproducerConvergesWithEverySolver) {
  solve_every_way("vertex_divergence", [](const Scene& scene, const Solution& s,
                                          const HierarchicalStats& h, bool conform,
                                          const std::string& what) {
    if (conform) {
      ASSERT_TRUE(scene.conform);
      EXPECT_GE(scene.conform->slivers_dropped, 1u);
      EXPECT_LT(scene.conform->sliver_area, 1e-12 * scene.total_area());
    }
    EXPECT_TRUE(h.converged) << what;
    EXPECT_TRUE(s.trusted()) << what;
    // Conditioned, three cut pieces beside the shared vertex (one of 3.9e-6 m^2) saw two
    // pieces of crossing chair parts, nearly coincident, each whole: 1.14 until their own
    // links were integrated again by first hits, which share the directions between the two.
    EXPECT_LE(h.leaf_factor_sums.gather.max, 1 + kFactorSumTolerance) << what;
    EXPECT_EQ(h.leaf_factor_sums.leaves_above, 0u) << what;
    if (conform) {
      EXPECT_GE(h.factor_sum_check.leaves_reintegrated, 1u) << what;
    }
    ASSERT_TRUE(h.energy_balance);
    // The lamps are slabs 0.5 mm thick whose faces are written with their reverses: made
    // one two-sided surface each, nothing reaches the back of a one-sided face (32% of the
    // emission was counted there while the twins stood as two fronts).
    EXPECT_LT(h.energy_balance->back_face_fraction, 1e-3) << what;
    EXPECT_LT(std::abs(h.energy_balance->departure), 0.01) << what;
  });
}

// A keyboard whose keys cross its body: a key's underside 0.8 mm above the body gathered 1.32
// (the light its ancestors' links bring on top of its neighbour's 0.9998) before the check sent
// those links back to refinement.
TEST(RealScenes, FactorSumReproducerKeepsItsSumsWithEverySolver) {
  solve_every_way("factor_sum", [](const Scene&, const Solution& s, const HierarchicalStats& h,
                                   bool, const std::string& what) {
    EXPECT_TRUE(h.converged) << what;
    EXPECT_TRUE(s.trusted()) << what;
    EXPECT_LE(h.leaf_factor_sums.gather.max, 1 + kFactorSumTolerance) << what;
    EXPECT_EQ(h.leaf_factor_sums.leaves_above, 0u) << what;
    EXPECT_GE(h.factor_sum_check.leaves_flagged, 1u) << what;
  });
}

// A face followed by its reverse (a two-sided export) is one surface seen from both sides, as
// --two-sided makes it: the second face is the back, with the first one's input face.
TEST(RealScenes, ReversedTwinIsTheBackOfItsFace) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
      "mtllib twins.mtl\nusemtl m\nf 1 2 3 4\nf 5 6 7\nf 4 3 2 1\nf 5 8 7 6\n";
  const Scene scene =
      import_obj(NamedText{"twins.obj", obj}, [](const std::string&, std::string*) {
        return std::optional<NamedText>(NamedText{"twins.mtl", "newmtl m\nKd 0.5 0.5 0.5\n"});
      });
  ASSERT_EQ(scene.faces.size(), 4u);
  EXPECT_EQ(scene.faces[0].side, 0);
  EXPECT_EQ(scene.faces[2].side, 1);
  EXPECT_EQ(scene.faces[2].input_face, scene.faces[0].input_face);
  // The triangle 5 6 7 is not the reverse of the quad 5 8 7 6: both stay fronts.
  EXPECT_EQ(scene.faces[1].side, 0);
  EXPECT_EQ(scene.faces[3].side, 0);
  EXPECT_NE(scene.faces[3].input_face, scene.faces[1].input_face);
  const std::vector<int> other = other_sides(scene);
  EXPECT_EQ(other[0], 2);
  EXPECT_EQ(other[2], 0);
  EXPECT_EQ(other[1], -1);
  bool reported = false;
  for (const std::string& w : scene.warnings) {
    reported = reported || w.find("1 face is the reverse of another face") != std::string::npos;
  }
  EXPECT_TRUE(reported);
}

// The trust rule on answers made to fail it: a departure past 5% (beyond three standard
// errors), a diverged or far-from-converged solver, a radiosity that is not a number.
TEST(RealScenes, UntrustedReasons) {
  Solution s;
  HierarchicalStats h;
  h.converged = true;
  h.energy_balance = EnergyBalanceStats{};
  h.energy_balance->departure = -0.049;
  h.energy_balance->departure_standard_error = 0.001;
  s.stats = h;
  EXPECT_TRUE(untrusted_reasons(s).empty());
  std::get<HierarchicalStats>(s.stats).energy_balance->departure = -0.06;
  ASSERT_EQ(untrusted_reasons(s).size(), 1u);
  EXPECT_NE(untrusted_reasons(s)[0].find("creates 6%"), std::string::npos);
  // Past 5%, but not by three standard errors of the check: not shown to be wrong.
  std::get<HierarchicalStats>(s.stats).energy_balance->departure_standard_error = 0.01;
  EXPECT_TRUE(untrusted_reasons(s).empty());
  HierarchicalStats diverged = h;
  diverged.converged = false;
  diverged.stopped_by = "diverged";
  s.stats = diverged;
  ASSERT_EQ(untrusted_reasons(s).size(), 1u);
  EXPECT_NE(untrusted_reasons(s)[0].find("diverged"), std::string::npos);
  HierarchicalStats short_of_tol = h;
  short_of_tol.converged = false;
  short_of_tol.stopped_by = "max_iterations";
  short_of_tol.error_estimate = 0.01;
  s.stats = short_of_tol;
  EXPECT_TRUE(untrusted_reasons(s).empty());
  std::get<HierarchicalStats>(s.stats).error_estimate = 0.2;
  EXPECT_EQ(untrusted_reasons(s).size(), 1u);
  s.stats = h;
  s.face_B = {RGB(1, std::nan(""), 0)};
  EXPECT_EQ(untrusted_reasons(s).size(), 1u);
}

// The residual bound of a contraction: a geometric history of rate q leaves r q / (1 - q).
TEST(RealScenes, ErrorEstimateOfAGeometricHistory) {
  std::vector<double> history;
  for (int k = 0; k < 30; ++k) history.push_back(std::pow(0.9, k));
  EXPECT_NEAR(error_estimate(history) / (history.back() * 9), 1, 1e-9);
  history.push_back(history.back() * 2);
  for (int k = 0; k < 10; ++k) history.push_back(history.back() * 1.1);
  EXPECT_TRUE(std::isinf(error_estimate(history)));
}

// A budget too small for the answer: the light the unresolved cluster links stand for is lost
// past 5% of the emission, and the answer is not trusted.
TEST(RealScenes, BudgetTooSmallIsUntrusted) {
  FurnishedSceneParams p;
  p.faces = 1000;
  p.max_reflectance = 0.8;
  const Scene scene = import_obj(
      NamedText{"furnished.obj", furnished_scene_obj(p, "furnished.mtl")},
      [&](const std::string&, std::string*) {
        return std::optional<NamedText>(NamedText{"furnished.mtl", furnished_scene_mtl(p)});
      });
  SolveOptions o;
  set_option(o, "--max-memory", int64_t{1} << 20);
  const Solution s = solve(scene, o);
  EXPECT_FALSE(s.trusted());
  bool lost = false;
  for (const std::string& r : s.untrusted_reasons) lost = lost || r.find("loses") != std::string::npos;
  EXPECT_TRUE(lost);
}

Scene furnished(long faces, uint64_t seed, bool conform) {
  FurnishedSceneParams p;
  p.faces = faces;
  p.seed = seed;
  Scene scene = import_obj(NamedText{"furnished.obj", furnished_scene_obj(p, "furnished.mtl")},
                           [&](const std::string&, std::string*) {
                             return std::optional<NamedText>(
                                 NamedText{"furnished.mtl", furnished_scene_mtl(p)});
                           });
  if (conform) conform_scene(scene);
  return scene;
}

// Furnished rooms of 100 faces from 20 seeds (two-sided, reflectance up to 0.999999), one
// solver, conditioned and not: converged, or stopped at the iteration budget with an error
// estimate under 5% (a closed room at rho 0.999999 converges slowly), never diverged; trusted;
// and energy within 2% of what the geometry lets escape (a closed room lets nothing escape: the
// departure is the method's own); every leaf's factor sum within the tolerance (where
// refinement cannot bring one down, a lamp slab's side 0.5 mm high at the minimum area or a
// piece beside a vertex that crossing parts share, its own links by first hits do). "Slow":
// the sanitizer run leaves them out (scripts/sanitize).
void solve_furnished_rooms(const char* solver) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    for (const bool conform : {true, false}) {
      const Scene scene = furnished(100, seed, conform);
      const Solution s = solve_with(scene, solver);
      const HierarchicalStats& h = s.hierarchical_stats();
      const std::string what =
          "seed " + std::to_string(seed) + " " + solver + (conform ? "" : " --no-conform");
      EXPECT_TRUE(h.converged || (h.stopped_by == "max_iterations" && h.error_estimate < 0.05))
          << what << ": " << h.stopped_by << ", error estimate " << h.error_estimate;
      EXPECT_TRUE(s.trusted()) << what;
      ASSERT_TRUE(h.energy_balance) << what;
      EXPECT_LT(std::abs(h.energy_balance->departure), 0.02) << what;
      EXPECT_LE(h.leaf_factor_sums.gather.max, 1 + kFactorSumTolerance) << what;
      EXPECT_EQ(h.leaf_factor_sums.leaves_above, 0u) << what;
    }
  }
}

TEST(RealScenesSlow, FurnishedRoomsGaussSeidel) { solve_furnished_rooms("gather-gs"); }
TEST(RealScenesSlow, FurnishedRoomsJacobi) { solve_furnished_rooms("gather-jacobi"); }
TEST(RealScenesSlow, FurnishedRoomsShoot) { solve_furnished_rooms("shoot"); }

}  // namespace
}  // namespace hrad
