#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "kernels/conditioning.h"
#include "kernels/visibility.h"
#include "scene/scene.h"
#include "solvers/flat.h"
#include "solvers/hier_iterate.h"
#include "solvers/hierarchical.h"
#include "../hierarchy/cluster_scenes.h"

namespace hrad {
namespace {

const char* kOracles[] = {"f", "bf", "error"};
const char* kSolvers[] = {"gather-jacobi", "gather-gs", "shoot"};

// Closed unit cube, every face emitting E = 1: B = E / (1 - rho) everywhere. Refined down to
// the minimum area (tiny eps; 16 leaves a face), every link joins two leaves, so each leaf's
// factors sum to 1 up to the form-factor error (near pairs to 1e-5 relative, far ones from the
// Gauss rule of a smooth integrand), which rho / (1 - rho) = 9 amplifies to under 1e-4.
TEST(Hierarchical, FurnaceEveryOracleEverySolver) {
  for (const double rho : {0.5, 0.9}) {
    const Scene scene = load_scene("furnace:" + std::to_string(rho));
    for (const char* oracle : kOracles) {
      for (const char* solver : kSolvers) {
        HierarchicalOptions o;
        o.oracle = oracle;
        o.solver = parse_name<HierSolver>(solver, "solver");
        o.eps = 1e-9;
        o.min_area_abs = 0.05;
        o.tol = 1e-10;
        const Solution s = solve_hierarchical(scene, o);
        EXPECT_EQ(s.core_stats().leaves, 96u) << oracle << " " << solver;
        EXPECT_TRUE(s.core_stats().converged) << oracle << " " << solver;
        const double exact = 1 / (1 - rho);
        for (size_t f = 0; f < s.face_B.size(); ++f) {
          for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(s.face_B[f][c] / exact, 1, 1e-4)
                << "rho " << rho << " " << oracle << " " << solver << " face " << f;
          }
        }
      }
    }
  }
}

// At practical eps the furnace is exact only on average without the leaves' shares: a link at
// an inner element carries that element's average factor to all of its leaves, so a leaf's
// factor sum (over the links at it and its ancestors) is 1 only on average over each patch;
// uniform B is then no longer the fixed point, and rho = 0.9 turns the spread into a
// second-order error (the f oracle at its default eps: leaf sums 0.90 .. 1.11, B 3.5% high).
// The shares (on here, as by default) leave the rule they take the leaves' factors by. The test
// asserts what the method owes either way: the average factor sum is 1 to the factor
// tolerance (the links tile every pair and their factors are right: 1e-5 relative,
// kNearFormFactorTolerance, and measured 4e-8), and the error falls by at least ten times
// when eps falls sixteenfold, or both are at the floor the factors leave.
TEST(Hierarchical, FurnaceAtPracticalEpsIsExactOnAverageAndConvergesWithEps) {
  const Scene scene = load_scene("furnace:0.9");
  const double exact = 1 / (1 - 0.9);
  for (const char* oracle : kOracles) {
    double error[2] = {0, 0};
    for (int k = 0; k < 2; ++k) {
      HierarchicalOptions o;
      o.oracle = oracle;
      o.eps = (std::string(oracle) == "error" ? 0.01 : 0.015) / (k == 0 ? 1 : 16);
      o.min_area_abs = 0.0125;  // 64 leaves a face
      o.tol = 1e-10;
      const Solution s = solve_hierarchical(scene, o);
      const LeafFactorSums& sums = s.hierarchical_stats().leaf_factor_sums;
      EXPECT_NEAR(sums.gather.area_mean, 1, 1e-5) << oracle << " gather";
      EXPECT_NEAR(sums.shoot.area_mean, 1, 1e-5) << oracle << " shoot";
      for (const RGB& B : s.face_B) error[k] = std::max(error[k], (B / exact - 1).abs().maxCoeff());
    }
    // Or both at the floor the factors leave (they are right to 1e-5 relative; bf, refining by
    // the largest point factor over each receiver, is there already at its default eps:
    // 9.5e-9, then 4.1e-8).
    EXPECT_LT(error[1], std::max(0.1 * error[0], 1e-6))
        << oracle << ": " << error[0] << " then " << error[1];
    EXPECT_LT(error[1], 1e-4) << oracle;
  }
}

// Issue 11's furnace: a closed uneven box 2 x 1 x 0.5, every face emitting E = 1, at the
// defaults of each oracle (one changed setting: the oracle). B = E / (1 - rho) everywhere.
// Without the leaves' shares a link at an inner element hands its leaves the element's
// average factor, the leaves' factor sums spread about 1 (0.88 .. 1.19 with f) and B comes
// out up to 5.3% high at rho = 0.9 (f), 0.7% at rho = 0.5: the last check. With them each
// leaf's gathering sum is its own to the rule the shares take the leaves' factors by
// (leaf_shares.cpp): measured spread at most 4.7e-3 (error oracle, rho 0.5), face error at
// most 3.6e-5 (the same). The issue asks 0.5%; 2e-4 holds that measured error plus
// rho / (1 - rho) = 9 times the factor tolerance (1e-5 relative, kNearFormFactorTolerance),
// and a spread of 1e-2 is still 30 times below the average's. (The shooting sums keep part of
// their spread, up to 0.27 with the error oracle at rho 0.5: a link with both ends inner sends
// by its leaves only as far as that cannot make a leaf negative.)
TEST(Hierarchical, UnevenFurnaceAtTheDefaultsOfEveryOracle) {
  for (const double rho : {0.5, 0.9}) {
    std::vector<Patch> patches;
    test::add_box(patches, Vec3(0, 0, 0), Vec3(2, 1, 0.5), true, rho);
    for (Patch& p : patches) p.E = RGB::Ones();
    const Scene scene = test::scene_of(patches);
    const double exact = 1 / (1 - rho);
    for (const char* oracle : kOracles) {
      HierarchicalOptions o;
      o.oracle = oracle;
      const Solution s = solve_hierarchical(scene, o);
      double worst = 0;
      for (const RGB& B : s.face_B) worst = std::max(worst, (B / exact - 1).abs().maxCoeff());
      EXPECT_LT(worst, 2e-4) << "rho " << rho << " " << oracle;
      const LeafFactorSums& sums = s.hierarchical_stats().leaf_factor_sums;
      EXPECT_LT(sums.gather.max - sums.gather.min, 1e-2) << "rho " << rho << " " << oracle;
      if (rho == 0.9 && std::string(oracle) == "f") {
        // Without them, and without the factor-sum check, whose refinement would otherwise
        // take the spread away as the shares do, at the cost of links.
        o.leaf_shares = false;
        o.factor_check = false;
        const Solution without = solve_hierarchical(scene, o);
        double off = 0;
        for (const RGB& B : without.face_B) off = std::max(off, (B / exact - 1).abs().maxCoeff());
        EXPECT_GT(off, 0.02) << "without the shares";
      }
    }
  }
}

// The convergence monitor tells a run-away iteration from a slow one. Geometric growth by
// lambda a sweep has a constant relative change 1 - 1/lambda, which no residual test sees as
// growth: at lambda = 1.01 it is "diverged" (B grew 2.7 times over the 100-sweep window); a
// residual that stays put while B stays bounded is "stalled"; a contraction converges.
TEST(ConvergenceMonitor, TellsGeometricGrowthFromAStallAndFromConvergence) {
  const auto run = [](double lambda, double residual_ratio, double* last_residual) {
    ConvergenceMonitor m(1e-6, 100000);
    double size = 1, residual = 1 - 1 / 1.01;
    for (int k = 0; k < 100000; ++k) {
      size *= lambda;
      residual *= residual_ratio;
      const std::string stop = m.add(residual, size);
      if (!stop.empty()) {
        *last_residual = residual;
        return stop;
      }
    }
    return std::string("none");
  };
  double r = 0;
  EXPECT_EQ(run(1.01, 1.0, &r), "diverged");
  EXPECT_EQ(run(1.0, 1.0, &r), "stalled");
  EXPECT_EQ(run(1.0, 0.9, &r), "tol");
  EXPECT_LE(r, 1e-6);
  // Without a size (0), the old residual-only rule: a stall.
  ConvergenceMonitor blind(1e-6, 1000);
  std::string stop;
  for (int k = 0; k < 1000 && stop.empty(); ++k) stop = blind.add(0.01);
  EXPECT_EQ(stop, "stalled");
}

Solution cornell(const std::string& solver, const std::string& oracle, double eps, double tol) {
  static const Scene scene = load_scene("cornell");
  HierarchicalOptions o;
  o.solver = parse_name<HierSolver>(solver, "solver");
  o.oracle = oracle;
  o.eps = eps;
  o.tol = tol;
  return solve_hierarchical(scene, o);
}

// The f oracle does not look at radiosity, so every solver works on one hierarchy; converged
// to 1e-12 in relative change, they agree to far better than the 1e-5 asked.
TEST(Hierarchical, GatherAndShootAgreeOnTheSameHierarchy) {
  const Solution gs = cornell("gather-gs", "f", 0.05, 1e-12);
  for (const char* solver : {"gather-jacobi", "shoot"}) {
    const Solution other = cornell(solver, "f", 0.05, 1e-12);
    ASSERT_EQ(other.hierarchical_stats().links, gs.hierarchical_stats().links);
    ASSERT_EQ(other.core_stats().elements, gs.core_stats().elements);
    EXPECT_TRUE(other.core_stats().converged) << solver;
    for (size_t f = 0; f < gs.face_B.size(); ++f) {
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(other.face_B[f][c], gs.face_B[f][c], 1e-5 * gs.face_B[f][c])
            << solver << " face " << f;
      }
    }
  }
}

TEST(Hierarchical, SameAnswerWithOneAndTwoThreads) {
  Solution one, two;
  {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
    one = cornell("gather-gs", "bf", -1, 1e-6);
  }
  {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
    two = cornell("gather-gs", "bf", -1, 1e-6);
  }
  const HierarchicalStats &a = one.hierarchical_stats(), &b = two.hierarchical_stats();
  EXPECT_EQ(a.elements, b.elements);
  EXPECT_EQ(a.links, b.links);
  EXPECT_EQ(a.form_factors, b.form_factors);
  EXPECT_EQ(a.rays, b.rays);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.residual_history, b.residual_history);
  EXPECT_EQ(a.refinement_rounds, b.refinement_rounds);
  ASSERT_EQ(one.leaves.size(), two.leaves.size());
  for (size_t i = 0; i < one.leaves.size(); ++i) {
    ASSERT_TRUE((one.leaves.B[i] == two.leaves.B[i]).all()) << "leaf " << i;
  }
}

// At the defaults on the Cornell Box: power balance, a converged answer, compact links.
TEST(Hierarchical, CornellDefaultsBalancePowerAndConverge) {
  const Solution s = cornell("gather-gs", "bf", -1, 1e-6);
  const HierarchicalStats& st = s.hierarchical_stats();
  EXPECT_TRUE(st.converged);
  EXPECT_EQ(st.stopped_by, "tol");
  EXPECT_LE(st.bytes_per_link, 32u);
  const Power& p = s.power;
  for (int c = 0; c < 3; ++c) {
    // The imbalance is the power the links carry from the last sweep's change of B, at most
    // about tol of the power in circulation, which is the emission over 1 - rho: with the
    // box's mean reflectance about 0.6, 2.5 tol of the emission.
    EXPECT_NEAR((p.absorbed[c] + p.escaped[c]) / p.emitted[c], 1, 2.5e-6) << c;
    EXPECT_GT(p.escaped[c], 0.1 * p.emitted[c]);  // the box is open at the front
    EXPECT_GT(p.absorbed[c], 0.1 * p.emitted[c]);
  }
  for (const char* phase : {"linking", "refinement", "visibility", "solve", "push_pull"}) {
    EXPECT_EQ(st.seconds.count(phase), 1u) << phase;
  }
}

// refine_tol ends refinement after the solve of the first round that refines fewer than that
// fraction of its links: the hierarchy the full run has after that round, solved once more.
// Gauss-Seidel's runs of patches that gather together (gauss_seidel_runs) must leave the sweep
// the serial one: no patch of a run links to an element of an earlier patch of the same run,
// and a run of several patches holds at most kGaussSeidelRun elements. On scenes whose small
// patches form runs (else the test would hold with one patch a run).
TEST(Hierarchical, GaussSeidelRunsReadNothingTheirRunWrites) {
  static const Scene hall = [] {
    Scene s = load_scene(std::string(HRAD_SOURCE_DIR) + "/scenes/hall.obj");
    conform_scene(s);
    return s;
  }();
  static const Scene cornell = load_scene("cornell");
  for (const Scene* scene : {&cornell, &hall}) {
    HierarchicalSolver solver(*scene, HierarchicalOptions{});
    solver.run();
    const Hierarchy& h = solver.hierarchy();
    const PatchRanges& ranges = h.ranges();
    const Links& links = h.links();
    const std::vector<uint32_t> runs = gauss_seidel_runs(links, ranges);
    ASSERT_GE(runs.size(), 2u);
    EXPECT_EQ(runs.front(), 0u);
    EXPECT_EQ(runs.back(), ranges.patches());
    size_t joined = 0;  // patches gathering with an earlier one
    for (size_t k = 0; k + 1 < runs.size(); ++k) {
      const uint32_t p0 = runs[k], p1 = runs[k + 1];
      ASSERT_LT(p0, p1);
      if (p1 - p0 > 1) {
        EXPECT_LE(ranges.end(p1 - 1) - ranges.root(p0), kGaussSeidelRun);
      }
      joined += p1 - p0 - 1;
      for (uint32_t p = p0 + 1; p < p1; ++p) {
        for (uint32_t r = ranges.root(p); r < ranges.end(p); ++r) {
          for (uint32_t i = links.receiver_begin[r]; i < links.receiver_begin[r + 1]; ++i) {
            const uint32_t s = links.source[i];
            ASSERT_FALSE(s >= ranges.root(p0) && s < ranges.root(p))
                << "patch " << p << " reads element " << s << " of its run starting at " << p0;
          }
        }
      }
    }
    EXPECT_GT(joined, 0u) << "no run of several patches: the test would check nothing";
  }
}

TEST(Hierarchical, RefineTolEndsAfterTheSolveOfAQuietRound) {
  static const Scene scene = load_scene("cornell");
  HierarchicalOptions o;  // bf at its defaults
  o.refine_tol = 0;
  // The rounds alone: the factor-sum check adds passes of its own before the last solve, so a
  // round that is the last under refine_tol leaves more links than the same round followed by
  // others.
  o.factor_check = false;
  HierarchicalSolver full(scene, o);
  full.build();
  std::vector<double> fraction;     // what each refine() refined, over the links it started from
  std::vector<size_t> links_after;  // and the links it left
  for (;;) {
    full.iterate();
    if (full.done()) break;
    const size_t before = full.hierarchy().links().size();
    const uint64_t refined = full.refine();
    fraction.push_back(static_cast<double>(refined) / static_cast<double>(before));
    links_after.push_back(full.hierarchy().links().size());
    if (full.done()) break;
  }
  EXPECT_EQ(full.refinement_stopped_by(), "oracle_satisfied");
  // The second round refines less than the first, and something.
  ASSERT_GE(fraction.size(), 3u);
  ASSERT_GT(fraction[1], 0);
  ASSERT_LT(fraction[1], fraction[0]);

  o.refine_tol = 0.5 * (fraction[0] + fraction[1]);
  HierarchicalSolver cut(scene, o);
  cut.run();
  EXPECT_EQ(cut.refinement_stopped_by(), "refine_tol");
  EXPECT_EQ(cut.hierarchy().links().size(), links_after[1]);

  // Its last step was the solve, to tol, over the second round's links: as when
  // max_refinements stops the rounds there.
  o.refine_tol = 0;
  o.max_refinements = 2;
  HierarchicalSolver steps(scene, o);
  steps.run();
  EXPECT_EQ(steps.refinement_stopped_by(), "max_refinements");
  const Solution a = cut.solution(), b = steps.solution();
  ASSERT_EQ(a.leaves.size(), b.leaves.size());
  for (size_t i = 0; i < a.leaves.size(); ++i) {
    ASSERT_TRUE((a.leaves.B[i] == b.leaves.B[i]).all()) << "leaf " << i;
  }
}

// A solve a refinement round follows stops at a relative change of 1e-3 (its B only ranks
// links against eps); the last goes to tol, including the one after a round that refined
// nothing, which continues that round's B.
TEST(Hierarchical, RoundSolvesStopEarlyAndTheLastGoesToTol) {
  static const Scene scene = load_scene("cornell");
  HierarchicalOptions o;  // bf at its defaults, tol 1e-6
  o.refine_tol = 0;       // so that the rounds end when the oracle refines nothing
  HierarchicalSolver s(scene, o);
  s.build();
  std::vector<double> residuals;
  std::vector<uint64_t> refined;
  for (;;) {
    residuals.push_back(s.iterate().residual);
    if (s.done()) break;
    refined.push_back(s.refine());
    if (s.done()) break;
  }
  EXPECT_EQ(s.refinement_stopped_by(), "oracle_satisfied");
  ASSERT_GE(residuals.size(), 3u);
  // Every solve but the last: to 1e-3. The first, from B = E, stops there and not at tol:
  // Gauss-Seidel contracts the change about 2 times a sweep here, so the sweep that crosses
  // 1e-3 lands above 1e-4 (later rounds start near their answer and may land lower).
  EXPECT_GT(residuals[0], 1e-4);
  for (size_t k = 0; k + 1 < residuals.size(); ++k) EXPECT_LE(residuals[k], 1e-3) << k;
  EXPECT_LE(residuals.back(), o.tol);
  // The last round refined nothing: the last solve continued its B, on the same links.
  ASSERT_EQ(refined.size(), residuals.size() - 1);
  EXPECT_EQ(refined.back(), 0u);
  EXPECT_TRUE(s.solution().hierarchical_stats().converged);
}

// The steps of build(), called one by one as a script would, build what build() builds: the
// same leaves and the same radiosity after the same rounds, bit for bit.
TEST(Hierarchical, BuildStepsOneByOneGiveWhatBuildGives) {
  static const Scene scene = load_scene("cornell");
  const HierarchicalOptions o;  // bf at its defaults: no budget, so build() builds once
  HierarchicalSolver whole(scene, o);
  whole.run();
  HierarchicalSolver steps(scene, o);
  steps.prepare();
  EXPECT_EQ(steps.hierarchy().links().size(), 0u);
  EXPECT_GT(steps.hierarchy().elements().num_clusters(), 0u);  // oriented clusters by default
  steps.link();
  steps.trace_visibility();
  steps.refine_initial();
  EXPECT_FALSE(steps.build_again_closer());
  steps.compute_shares();
  steps.check_factor_sums(/*before_last_solve=*/false);
  for (;;) {
    steps.iterate();
    if (steps.done()) break;
    steps.refine();
    if (steps.done()) break;
  }
  EXPECT_EQ(steps.refinement_stopped_by(), whole.refinement_stopped_by());
  EXPECT_EQ(steps.refinement_rounds(), whole.refinement_rounds());
  const Solution a = whole.solution(), b = steps.solution();
  ASSERT_EQ(a.leaves.size(), b.leaves.size());
  for (size_t i = 0; i < a.leaves.size(); ++i) {
    ASSERT_TRUE((a.leaves.B[i] == b.leaves.B[i]).all()) << "leaf " << i;
  }
}

TEST(Hierarchical, IterationLimitIsReportedNotHidden) {
  const Scene scene = load_scene("furnace:0.9");
  HierarchicalOptions o;
  o.oracle = "f";
  o.max_iterations = 3;
  const Solution s = solve_hierarchical(scene, o);
  EXPECT_FALSE(s.core_stats().converged);
  EXPECT_EQ(s.hierarchical_stats().stopped_by, "max_iterations");
  EXPECT_FALSE(s.core_stats().warnings.empty());
}

TEST(Hierarchical, DumpLinksWritesOneSegmentPerLink) {
  const Scene scene = load_scene("furnace");
  HierarchicalOptions o;
  o.oracle = "f";
  o.dump_links = testing::TempDir() + "hrad_links.obj";
  const Solution s = solve_hierarchical(scene, o);
  std::ifstream in(o.dump_links);
  ASSERT_TRUE(in.good());
  size_t v = 0, l = 0;
  std::string line;
  while (std::getline(in, line)) {
    v += line.rfind("v ", 0) == 0;
    l += line.rfind("l ", 0) == 0;
  }
  EXPECT_EQ(l, s.hierarchical_stats().links);
  EXPECT_EQ(v, 2 * l);
  std::remove(o.dump_links.c_str());
}

double distance_to_segment(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double t = std::clamp((x - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (x - (a + t * d)).norm();
}

// Refinement adapts. The error oracle (at eps 0.02, minimum area 5e-5 of the scene) on the
// Cornell Box: floor leaves in the blocks' penumbrae (the light partly visible from the
// leaf's centroid) are smaller than fully lit ones and much smaller than those in the umbrae,
// and wall leaves in the upper half, nearer the light, smaller than in the lower half. Leaves
// within 30 mm (floor) or 60 mm (walls) of where two surfaces meet are left out: every oracle
// refines there for the near field alone. A uniform mesh gives ratios of 1; measured: 0.61,
// 1.78 and 0.64.
// (bf at its defaults refines every directly lit surface to the minimum area: umbra leaves
// are larger, 1.6 times the lit ones' area, but the penumbra band is not singled out.)
TEST(Hierarchical, RefinementFollowsShadowsAndTheLight) {
  static const Scene scene = load_scene("cornell");
  HierarchicalOptions o;
  o.oracle = "error";
  o.eps = 0.02;
  o.min_area = 5e-5;
  const Solution s = solve_hierarchical(scene, o);
  Visibility vis(scene);
  const Polygon& light = scene.patches[0].poly;
  // Edges where surfaces meet the floor: the blocks' bottom edges and the walls' bases.
  std::vector<std::pair<Vec3, Vec3>> contact;
  for (const Patch& p : scene.patches) {
    for (int i = 0; i < p.poly.n; ++i) {
      const Vec3& a = p.poly.v[i];
      const Vec3& b = p.poly.v[(i + 1) % p.poly.n];
      if (std::abs(a.y()) < 1 && std::abs(b.y()) < 1 && std::abs(p.poly.normal.y()) < 0.5)
        contact.push_back({a, b});
    }
  }
  double area[3] = {0, 0, 0};  // lit, penumbra, umbra
  int count[3] = {0, 0, 0};
  for (size_t i = 0; i < s.leaves.size(); ++i) {
    if (s.leaves.patch[i] != 1) continue;  // the floor
    const Vec3& x = s.leaves.poly[i].centroid;
    double near = 1e30;
    for (const auto& [a, b] : contact) near = std::min(near, distance_to_segment(x, a, b));
    if (near < 30) continue;
    int seen = 0;
    constexpr int kSide = 8;
    for (int u = 0; u < kSide; ++u) {
      for (int w = 0; w < kSide; ++w) {
        seen += vis.segment_visible(x, light.point((u + 0.5) / kSide, (w + 0.5) / kSide));
      }
    }
    const int k = seen == kSide * kSide ? 0 : seen == 0 ? 2 : 1;
    area[k] += s.leaves.poly[i].area;
    ++count[k];
  }
  for (int k = 0; k < 3; ++k) ASSERT_GT(count[k], 10) << k;
  const double lit = area[0] / count[0], penumbra = area[1] / count[1],
               umbra = area[2] / count[2];
  EXPECT_LT(penumbra, 0.75 * lit) << count[1] << " penumbra leaves, " << count[0] << " lit";
  // The umbra's pairs with the light are refined too, until the bound on what their 16 rays
  // could have missed carries less than eps (LinkEstimate::hidden), but not as far as the
  // penumbra's (measured 1.78 times the area).
  EXPECT_GT(umbra, 1.5 * penumbra) << count[2] << " umbra leaves";

  // Back, green and red walls (patches 6..9), away from their edges: upper half against lower.
  double upper_area = 0, lower_area = 0;
  int upper = 0, lower = 0;
  for (size_t i = 0; i < s.leaves.size(); ++i) {
    const int p = s.leaves.patch[i];
    if (p < 6 || p > 9) continue;
    const Vec3& x = s.leaves.poly[i].centroid;
    const Polygon& wall = scene.patches[p].poly;
    double d = 1e30;
    for (int k = 0; k < wall.n; ++k)
      d = std::min(d, distance_to_segment(x, wall.v[k], wall.v[(k + 1) % wall.n]));
    if (d < 60) continue;
    if (x.y() > 0.5 * 548.8) {
      upper_area += s.leaves.poly[i].area;
      ++upper;
    } else {
      lower_area += s.leaves.poly[i].area;
      ++lower;
    }
  }
  ASSERT_GT(upper, 10);
  ASSERT_GT(lower, 10);
  EXPECT_LT(upper_area / upper, 0.8 * (lower_area / lower)) << upper << " upper, " << lower;
}

}  // namespace
}  // namespace hrad

namespace hrad {
namespace {

// Issue 3's accuracy-for-cost claim at the defaults: per-face radiosity within 2% (area-weighted
// L1 over faces and channels) of the flat solution at 12 x 12 elements a patch, with at least
// ten times fewer form factors. Flat 12 and flat 24 differ by 0.23%, so flat 12 is a fair
// reference at this level. The same for the scene as `hrad solve` takes it by default,
// conditioned (kernels/conditioning.h: the floor cut along the blocks, the parts under them left
// out), against flat 12 of that scene.
TEST(HierarchicalCornell, DefaultsWithinTwoPercentOfFlat12AtATenthOfTheFormFactors) {
  for (const bool conform : {false, true}) {
    Scene scene = load_scene("cornell");
    if (conform) conform_scene(scene);
    FlatOptions fo;
    fo.subdiv = 12;
    const Solution flat = solve_flat(scene, fo);
    const Solution hier = solve_hierarchical(scene, HierarchicalOptions{});
    double diff = 0, norm = 0;
    for (size_t f = 0; f < scene.faces.size(); ++f) {
      const double A = scene.faces[f].area;
      diff += A * (hier.face_B[f] - flat.face_B[f]).abs().sum();
      norm += A * flat.face_B[f].abs().sum();
    }
    EXPECT_LT(diff / norm, 0.02) << "conform " << conform;
    const double ff_flat = static_cast<double>(flat.core_stats().form_factors);
    const double ff_hier = static_cast<double>(hier.core_stats().form_factors);
    EXPECT_GE(ff_flat / ff_hier, 10.0) << ff_flat << " vs " << ff_hier << ", conform " << conform;
    std::printf("cornell%s: L1 against flat 12 %.3f%%, %.1f times fewer form factors\n",
                conform ? " (conditioned)" : "", 100 * diff / norm, ff_flat / ff_hier);
  }
}

// Refinement converges to the flat answer face by face, not only in the area-weighted mean
// (where a small face's error hides). Without visibility nothing is random and the only
// difference is discretisation: flat 8 x 8 is within 0.6% of 12 x 12 on every face, and the
// hierarchy at eps 0.003 within 0.9% of flat 8, so 2% per face has room for both and fails
// for a real bias. It catches one: an oracle estimate that took a block face standing on the
// floor to see none of the floor (the floor's centroid lies behind it) kept that face linked
// to the whole floor at the root, 20% too bright, at every eps.
TEST(HierarchicalCornell, EveryFaceConvergesToTheFlatAnswerWithoutVisibility) {
  const Scene scene = load_scene("cornell");
  FlatOptions fo;
  fo.subdiv = 8;
  fo.visibility = false;
  const Solution flat = solve_flat(scene, fo);
  HierarchicalOptions ho;
  ho.visibility = false;
  ho.eps = 0.003;
  const Solution hier = solve_hierarchical(scene, ho);
  for (size_t f = 0; f < scene.faces.size(); ++f) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(hier.face_B[f][c] / flat.face_B[f][c], 1, 0.02) << "face " << f << " channel " << c;
    }
  }
}

}  // namespace
}  // namespace hrad
