#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>

#include "../hierarchy/cluster_scenes.h"
#include "solvers/final_gather.h"
#include "solvers/hierarchical.h"

namespace hrad {
namespace {

using test::patch_of;
using test::scene_of;
using test::square;

// The factor from a differential area to a parallel rectangle a x b at height c, one corner of
// the rectangle straight above it (Howell's catalog, configuration B-3): with A = a / c and
// B = b / c, F = (A / sqrt(1 + A^2) atan(B / sqrt(1 + A^2)) + B / sqrt(1 + B^2) atan(A /
// sqrt(1 + B^2))) / (2 pi).
double corner_rectangle_ff(double a, double b, double c) {
  const double A = a / c, B = b / c;
  const double sA = std::sqrt(1 + A * A), sB = std::sqrt(1 + B * B);
  return (A / sA * std::atan(B / sA) + B / sB * std::atan(A / sB)) / (2 * kPi);
}

// The same from the point (x, y, 0) facing +z to the rectangle [x0, x1] x [y0, y1] at height c,
// by inclusion and exclusion of the four rectangles with a corner above the point (signed).
double point_rectangle_ff(double x, double y, double x0, double x1, double y0, double y1,
                          double c) {
  const auto G = [&](double u, double v) {
    const double sign = (u > x ? 1 : -1) * (v > y ? 1 : -1);
    return sign * corner_rectangle_ff(std::abs(u - x), std::abs(v - y), c);
  };
  return G(x1, y1) - G(x0, y1) - G(x1, y0) + G(x0, y0);
}

// A receiver of side 3 (rho 0.5) under a black emitter of side 1 at height 0.5 (E = 1), and,
// with `occluder`, a black square of side 0.6 halfway between, over the receiver's centre.
Scene lamp_over_floor(bool occluder) {
  std::vector<Patch> patches = {patch_of(square(0, 0, 0, 3, true), 0.5),
                                patch_of(square(0, 0, 0.5, 1, false), 0, 1)};
  if (occluder) patches.push_back(patch_of(square(0, 0, 0.25, 0.6, true), 0));
  return scene_of(std::move(patches));
}

SurfacePoints floor_points(const std::vector<Vec3>& xs) {
  SurfacePoints p;
  for (const Vec3& x : xs) {
    p.patch.push_back(0);
    p.position.push_back(x);
  }
  return p;
}

// Without occluders every source a point's leaf chain links to is seen whole, and the sources
// tile the emitter (each part of it is linked to exactly one element of the chain), so the
// gathered B is rho times Lambert's exact point factor to the whole emitter, to rounding: the
// emitter's B is its E exactly (rho 0). The leaves' constants are area averages, off by far
// more at these points, which is what the gather is for.
TEST(FinalGather, IsTheExactPointFactorOverAnUnoccludedEmitter) {
  const Scene scene = lamp_over_floor(false);
  const std::vector<Vec3> xs = {Vec3(0, 0, 0),       Vec3(0.3, -0.2, 0), Vec3(0.45, 0.45, 0),
                                Vec3(-0.49, 0.1, 0), Vec3(1.2, -1.3, 0), Vec3(-1.49, 1.49, 0)};
  for (const char* clustering : {"oriented", "none"}) {
    HierarchicalOptions o;
    o.clustering = parse_clustering(clustering);
    HierarchicalSolver solver(scene, o);
    solver.run();
    const SurfacePoints points = floor_points(xs);
    const PointRadiosity at = solver.radiosity_at(points);
    ASSERT_EQ(at.B.size(), xs.size());
    EXPECT_EQ(at.stats.points, xs.size());
    EXPECT_GT(at.stats.surface_links, 0u);
    double worst_leaf = 0;
    for (size_t k = 0; k < xs.size(); ++k) {
      const double expected =
          0.5 * point_rectangle_ff(xs[k].x(), xs[k].y(), -0.5, 0.5, -0.5, 0.5, 0.5);
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(at.B[k][c], expected, 1e-12 * expected + 1e-15) << clustering << " " << k;
      }
      const uint32_t leaf = leaf_holding(solver.hierarchy(), 0, xs[k]);
      worst_leaf =
          std::max(worst_leaf, std::abs(solver.hierarchy().B[leaf][0] - expected) / expected);
    }
    EXPECT_GT(worst_leaf, 1e-3) << clustering << ": the leaves already hold the point values";
  }
}

// A shadow the leaves average away: with leaves as large as 0.3 of the receiver's side, the
// point under the occluder's centre, which sees none of the emitter (every segment to it
// crosses the occluder's plane within 0.25 of the centre, inside its half side 0.3), gathers
// exactly nothing, while its leaf holds the average over lit and shadowed parts; a point at
// x = 1.4, whose segments cross that plane at x >= 0.45, sees all of it and gathers the exact
// point factor.
TEST(FinalGather, ResolvesAShadowSmallerThanItsLeaf) {
  const Scene scene = lamp_over_floor(true);
  HierarchicalOptions o;
  o.min_area_abs = 0.3 * 0.3 * 9;
  HierarchicalSolver solver(scene, o);
  solver.run();
  const SurfacePoints points = floor_points({Vec3(0, 0, 0), Vec3(1.4, 0, 0)});
  const PointRadiosity at = solver.radiosity_at(points);
  EXPECT_EQ(at.B[0][0], 0.0);
  const uint32_t leaf = leaf_holding(solver.hierarchy(), 0, Vec3(0, 0, 0));
  EXPECT_GT(solver.hierarchy().B[leaf][0], 0.01);
  const double lit = 0.5 * point_rectangle_ff(1.4, 0, -0.5, 0.5, -0.5, 0.5, 0.5);
  EXPECT_NEAR(at.B[1][0], lit, 1e-12 * lit);
  EXPECT_GT(at.stats.rays, 0u);
}

// The closed unit cube, every face emitting: B* = E / (1 - rho) everywhere. A point's factors
// to the sources its leaf chain links to sum to 1 (exact point factors of sources that tile the
// cube, nothing between), so the gathered B - B* is rho times a factor-weighted mean of the
// sources' errors: never more than rho times the largest leaf error, at any point.
TEST(FinalGather, FurnaceErrorIsAtMostRhoTimesTheLeaves) {
  const Scene scene = load_scene("furnace:0.5");
  HierarchicalOptions o;
  HierarchicalSolver solver(scene, o);
  solver.run();
  const Hierarchy& h = solver.hierarchy();
  const double exact = scene.patches[0].E[0] / (1 - 0.5);
  double leaf_error = 0;
  for (uint32_t e = 0; e < h.elements().size(); ++e) {
    if (h.elements().is_leaf(e)) leaf_error = std::max(leaf_error, std::abs(h.B[e][0] - exact));
  }
  SurfacePoints points;
  Rng rng(7);
  for (uint32_t p = 0; p < scene.patches.size(); ++p) {
    for (int k = 0; k < 16; ++k) {
      const double u = rng.uniform(), v = rng.uniform();
      points.patch.push_back(static_cast<int32_t>(p));
      // Corners and edges too: the last points of each face at its rim.
      points.position.push_back(k < 12 ? scene.patches[p].poly.point(u, v)
                                       : scene.patches[p].poly.point(k % 2, v));
    }
  }
  const PointRadiosity at = solver.radiosity_at(points);
  double gathered_error = 0;
  for (const RGB& B : at.B) gathered_error = std::max(gathered_error, std::abs(B[0] - exact));
  EXPECT_GT(leaf_error, 0);
  EXPECT_LE(gathered_error, 0.5 * leaf_error * (1 + 1e-6) + 1e-12 * exact)
      << "leaves " << leaf_error << ", gathered " << gathered_error;
}

// Seeded by the point's index and the source, parallel over points: the same bits with one
// thread and two, in a room with boxes (shadows, cluster links).
TEST(FinalGather, SameAnswerWithOneAndTwoThreads) {
  const Scene scene = test::closed_room(6);
  SurfacePoints points;
  Rng rng(3);
  for (uint32_t p = 0; p < scene.patches.size(); ++p) {
    for (int k = 0; k < 4; ++k) {
      points.patch.push_back(static_cast<int32_t>(p));
      const double u = rng.uniform(), v = rng.uniform();  // in this order on every compiler
      points.position.push_back(scene.patches[p].poly.point(u, v));
    }
  }
  std::vector<RGB> B[2];
  FinalGatherStats stats[2];
  for (int t = 0; t < 2; ++t) {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, t + 1);
    HierarchicalSolver solver(scene, HierarchicalOptions{});
    solver.run();
    const PointRadiosity at = solver.radiosity_at(points);
    B[t] = at.B;
    stats[t] = at.stats;
  }
  ASSERT_EQ(B[0].size(), B[1].size());
  for (size_t k = 0; k < B[0].size(); ++k) EXPECT_TRUE((B[0][k] == B[1][k]).all()) << k;
  EXPECT_EQ(stats[0].rays, stats[1].rays);
  EXPECT_GT(stats[0].cluster_links, 0u);
}

// --gather-rays 0: each point takes its leaf's constant, and solve_hierarchical leaves
// Solution::point_B empty (the error is then the leaves'); otherwise point_B holds the gather
// and its cost is in the stats and the rays.
TEST(FinalGather, GatherRaysZeroIsTheLeavesConstant) {
  const Scene scene = lamp_over_floor(true);
  const SurfacePoints points = floor_points({Vec3(0, 0, 0), Vec3(1.4, 0, 0), Vec3(-0.7, 0.2, 0)});
  HierarchicalOptions o;
  o.gather_rays = 0;
  const Solution off = solve_hierarchical(scene, o, {}, &points);
  EXPECT_TRUE(off.point_B.empty());
  EXPECT_FALSE(off.hierarchical_stats().final_gather.has_value());
  HierarchicalSolver solver(scene, o);
  solver.run();
  const PointRadiosity leaves = solver.radiosity_at(points);
  for (size_t k = 0; k < points.size(); ++k) {
    const uint32_t leaf = leaf_holding(solver.hierarchy(), 0, points.position[k]);
    EXPECT_TRUE((leaves.B[k] == solver.hierarchy().B[leaf]).all()) << k;
  }
  o.gather_rays = kGatherRays;
  const Solution on = solve_hierarchical(scene, o, {}, &points);
  ASSERT_EQ(on.point_B.size(), points.size());
  EXPECT_TRUE(on.point_at == points);
  ASSERT_TRUE(on.hierarchical_stats().final_gather.has_value());
  EXPECT_EQ(on.hierarchical_stats().rays,
            off.hierarchical_stats().rays + on.hierarchical_stats().final_gather->rays);
  EXPECT_GT(on.core_stats().seconds.at("final_gather"), 0);
}

}  // namespace
}  // namespace hrad
