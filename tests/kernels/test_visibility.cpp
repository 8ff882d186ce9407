// Tests of the visibility kernel: exact answers where geometry fixes them (convex enclosures,
// full blockers, hit distances), a statistical bound where it does not, and determinism.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "kernels/closed_forms.h"
#include "kernels/random.h"
#include "kernels/sampling.h"
#include "kernels/visibility.h"

namespace hrad {
namespace {

Scene scene_of(const std::vector<Polygon>& polys) {
  Scene scene;
  scene.name = "test";
  for (const Polygon& poly : polys) {
    Patch patch;
    patch.poly = poly;
    patch.face = static_cast<int>(scene.patches.size());
    scene.patches.push_back(patch);
  }
  return scene;
}

// The faces of the convex hull of `corners` (given as index lists), turned to face `inside`.
std::vector<Polygon> enclosure(const std::vector<Vec3>& corners,
                               const std::vector<std::vector<int>>& faces, const Vec3& inside,
                               bool triangulate) {
  std::vector<Polygon> out;
  for (const auto& face : faces) {
    std::vector<Vec3> v;
    for (int i : face) v.push_back(corners[static_cast<size_t>(i)]);
    Polygon p = make_polygon(v.data(), static_cast<int>(v.size()));
    if (p.normal.dot(inside - p.centroid) < 0) {
      std::reverse(v.begin(), v.end());
      p = make_polygon(v.data(), static_cast<int>(v.size()));
    }
    if (triangulate && p.n == 4) {
      out.push_back(make_triangle(p.v[0], p.v[1], p.v[2]));
      out.push_back(make_triangle(p.v[0], p.v[2], p.v[3]));
    } else {
      out.push_back(p);
    }
  }
  return out;
}

const std::vector<std::vector<int>> kCubeFaces = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                                  {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};

std::vector<Vec3> cube_corners(const Eigen::Matrix3d& R, double size, const Vec3& offset) {
  std::vector<Vec3> c;
  for (int i = 0; i < 8; ++i) c.push_back(offset + size * R * Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  return c;
}

std::vector<Polygon> leaves(const Polygon& p, int levels) {
  std::vector<Polygon> out{p};
  for (int l = 0; l < levels; ++l) {
    std::vector<Polygon> next;
    for (const Polygon& e : out)
      for (const Polygon& c : split4(e)) next.push_back(c);
    out.swap(next);
  }
  return out;
}

// True if some vertex of e lies on the plane of `other` (e touches the shared edge).
bool touches_plane(const Polygon& e, const Polygon& other) {
  const double tol = 1e-9 * polygon_size(other);
  for (int i = 0; i < e.n; ++i)
    if (std::abs((e.v[static_cast<size_t>(i)] - other.centroid).dot(other.normal)) < tol) return true;
  return false;
}

bool share_edge(const Polygon& a, const Polygon& b) {
  int common = 0;
  for (int i = 0; i < a.n; ++i)
    for (int j = 0; j < b.n; ++j)
      if ((a.v[static_cast<size_t>(i)] - b.v[static_cast<size_t>(j)]).norm() < 1e-12 * polygon_size(a)) ++common;
  return common >= 2;
}

// Inside a convex enclosure no segment between two faces can be blocked, so every estimate
// must be exactly 1: any false hit (an element itself, a neighbour across the shared edge at
// a grazing angle, a float rounding of a point just outside) shows up as a value below 1.
void expect_enclosure_visible(const std::vector<Polygon>& faces) {
  const Scene scene = scene_of(faces);
  const Visibility vis(scene);
  int pairs = 0, adjacent_pairs = 0;
  for (size_t i = 0; i < faces.size(); ++i) {
    for (size_t j = 0; j < faces.size(); ++j) {
      const Polygon &A = faces[i], &B = faces[j];
      // Coplanar pieces of one face never exchange light and are never linked.
      if (i == j || !has_part_in_front(A, B) || !has_part_in_front(B, A)) continue;
      ++pairs;
      EXPECT_EQ(vis.fraction(A, B, 64, pair_key(1, i, j)), 1.0) << "faces " << i << " " << j;
      // Sub-elements two levels down, every pair.
      const auto la = leaves(A, 2), lb = leaves(B, 2);
      for (size_t x = 0; x < la.size(); ++x)
        for (size_t y = 0; y < lb.size(); ++y)
          ASSERT_EQ(vis.fraction(la[x], lb[y], 16, pair_key(2, 100 * i + x, 100 * j + y)), 1.0)
              << "faces " << i << " " << j << " elements " << x << " " << y;
      if (!share_edge(A, B)) continue;
      // Small elements five levels down along the shared edge: the grazing cases.
      ++adjacent_pairs;
      std::vector<Polygon> ea, eb;
      for (const Polygon& e : leaves(A, 5))
        if (touches_plane(e, B)) ea.push_back(e);
      for (const Polygon& e : leaves(B, 5))
        if (touches_plane(e, A)) eb.push_back(e);
      ASSERT_GE(ea.size(), 32u);
      for (size_t x = 0; x < ea.size(); ++x)
        for (size_t y = 0; y < eb.size(); ++y)
          ASSERT_EQ(vis.fraction(ea[x], eb[y], 16, pair_key(3, 10000 * i + x, 10000 * j + y)), 1.0)
              << "faces " << i << " " << j << " edge elements " << x << " " << y;
    }
  }
  EXPECT_GT(pairs, 0);
  EXPECT_GT(adjacent_pairs, 0);
}

TEST(Visibility, UnitCubeIsExactlyVisible) {
  const auto corners = cube_corners(Eigen::Matrix3d::Identity(), 1.0, Vec3::Zero());
  expect_enclosure_visible(enclosure(corners, kCubeFaces, Vec3(0.5, 0.5, 0.5), false));
}

TEST(Visibility, RotatedTriangulatedCubeFarFromOriginIsExactlyVisible) {
  // Off-axis and offset, so no coordinate is exact in float and the float resolution (of the
  // offset of 100) is coarse next to the level-5 elements (3 / 32).
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 offset(100, -50, 20);
  const auto corners = cube_corners(R, 3.0, offset);
  expect_enclosure_visible(enclosure(corners, kCubeFaces, offset + R * Vec3(1.5, 1.5, 1.5), true));
}

TEST(Visibility, TetrahedronIsExactlyVisible) {
  // Acute dihedral angles (70.5 degrees): neighbours meet at a sharper edge than in a cube.
  const std::vector<Vec3> corners = {Vec3(1, 1, 1), Vec3(1, -1, -1), Vec3(-1, 1, -1), Vec3(-1, -1, 1)};
  expect_enclosure_visible(
      enclosure(corners, {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}}, Vec3::Zero(), false));
}

// Two unit squares facing each other at z = 0 and z = 1 and a square blocker of side w
// centred at z = 1/2.
struct ParallelSquares {
  Polygon bottom, top, blocker;
  Scene scene;
  explicit ParallelSquares(double w) {
    bottom = make_quad(Vec3(-0.5, -0.5, 0), Vec3(0.5, -0.5, 0), Vec3(0.5, 0.5, 0), Vec3(-0.5, 0.5, 0));
    top = make_quad(Vec3(-0.5, -0.5, 1), Vec3(-0.5, 0.5, 1), Vec3(0.5, 0.5, 1), Vec3(0.5, -0.5, 1));
    const double h = w / 2;
    blocker = make_quad(Vec3(-h, -h, 0.5), Vec3(h, -h, 0.5), Vec3(h, h, 0.5), Vec3(-h, h, 0.5));
    scene = scene_of({bottom, top, blocker});
  }
};

// The half-width eps of a confidence interval at significance level alpha for the mean of K
// independent estimates in [0, 1] of variance at most s2: Bernstein's inequality
// P(|mean - mu| >= eps) <= 2 exp(-K eps^2 / (2 s2 + 2 eps / 3)), solved for eps. The file makes
// three such checks at 1e-6 each: 3e-6 overall (Bonferroni).
double bernstein_bound(int K, double s2, double alpha = 1e-6) {
  const double L = std::log(2 / alpha);
  return (2 * L / 3 + std::sqrt(4 * L * L / 9 + 8 * K * L * s2)) / (2 * K);
}

TEST(Visibility, CentralBlockerMatchesAnalyticFraction) {
  // A segment from p (z = 0) to q (z = 1) crosses z = 1/2 at (p + q) / 2; per axis the sum of
  // two uniforms on [-1/2, 1/2] is triangular, so P(|p_x + q_x| < w) = 1 - (1 - w)^2, and the
  // two axes are independent: visible fraction V = 1 - (1 - (1 - w)^2)^2.
  const double w = 0.5;
  const double V = 1 - std::pow(1 - (1 - w) * (1 - w), 2);
  const ParallelSquares squares(w);
  const Visibility vis(squares.scene);
  const int K = 1024, N = 64;
  double sum = 0;
  for (int k = 0; k < K; ++k) sum += vis.fraction(squares.bottom, squares.top, N, pair_key(7, k, 1));
  // Each estimate is a Latin hypercube over the two squares' N strata (strata of the bottom
  // paired with a random permutation of the top's), unbiased with variance at most
  // sigma^2 / (N - 1), sigma^2 = V (1 - V) (Owen 1997); the K keys make them independent.
  EXPECT_NEAR(sum / K, V, bernstein_bound(K, V * (1 - V) / (N - 1)));
}

// The unit square at z = 0, a tiny square (side 1e-3) facing it at the centre of z = 1, and a
// blocker over x < 0.05 of the mid-plane (StratifiesBothEnds says what it blocks).
struct EdgeBlocker {
  static constexpr double h = 0.5e-3;
  Polygon full =
      make_quad(Vec3(-0.5, -0.5, 0), Vec3(0.5, -0.5, 0), Vec3(0.5, 0.5, 0), Vec3(-0.5, 0.5, 0));
  Polygon tiny = make_quad(Vec3(-h, -h, 1), Vec3(-h, h, 1), Vec3(h, h, 1), Vec3(h, -h, 1));
  Polygon blocker =
      make_quad(Vec3(-1, -1, 0.5), Vec3(0.05, -1, 0.5), Vec3(0.05, 1, 0.5), Vec3(-1, 1, 0.5));
};

TEST(Visibility, StratifiesBothEnds) {
  // A tiny square (side 1e-3) at the centre of one end and the full unit square at the other;
  // the blocker covers x < 0.05 of the mid-plane. A segment from (or to) a point r of the unit
  // square crosses it at about r / 2, so whether it is blocked depends on r_x alone:
  // blocked iff r_x < 0.1, V = 0.4 (the tiny square's size moves the crossing by 5e-4, which
  // changes V by 1e-3 at most, far inside the bound below). With r stratified on an 8 x 8 grid
  // only the column of strata straddling r_x = 0.1 is uncertain, so the variance of an
  // estimate is at most 8 / 4 / N^2, an eighth of the V (1 - V) / N of independent points;
  // that holds whether r is on a (strata in order) or on b (strata permuted).
  const EdgeBlocker scene;
  const Polygon &full = scene.full, &tiny = scene.tiny;
  const Visibility vis(scene_of({full, tiny, scene.blocker}));
  const double V = 0.4;
  const int K = 1024, N = 64;
  for (int direction = 0; direction < 2; ++direction) {
    double sum = 0, sum2 = 0;
    for (int k = 0; k < K; ++k) {
      const uint64_t key = pair_key(8, k, direction);
      const double f =
          direction == 0 ? vis.fraction(full, tiny, N, key) : vis.fraction(tiny, full, N, key);
      sum += f;
      sum2 += f * f;
    }
    const double mean = sum / K, variance = (sum2 - K * mean * mean) / (K - 1);
    EXPECT_NEAR(mean, V, bernstein_bound(K, V * (1 - V) / (N - 1))) << "direction " << direction;
    // The sample variance of K = 1024 estimates is within a few times sqrt(2 / K) = 4.4% of
    // the true one; half the independent variance leaves a factor of four above the
    // stratified bound and of two below independent sampling.
    EXPECT_LT(variance, 0.5 * V * (1 - V) / N) << "direction " << direction;
  }
}

TEST(Visibility, WeightedFractionWeighsPairsByTheKernel) {
  // StratifiesBothEnds' scene: the segment from the tiny square (z = 1, at the centre) to a
  // point r of the unit square (z = 0) is blocked iff r_x < 0.1, so the area-average fraction
  // is 0.4, and the kernel-weighted one int_{r_x >= 0.1} G / int G, with G = 1 / (pi d^4) the
  // point kernel at height 1, is the ratio of two point-to-parallel-rectangle factors (corner
  // rectangles a x b: (a atan(b / sqrt(1 + a^2)) / sqrt(1 + a^2) + (a <-> b)) / (2 pi)):
  // 0.38590. The near pairs are the blocked ones, so weighting must come out lower.
  const auto corner = [](double a, double b) {
    const double ra = std::sqrt(1 + a * a), rb = std::sqrt(1 + b * b);
    return (a / ra * std::atan(b / ra) + b / rb * std::atan(a / rb)) / (2 * kPi);
  };
  const double V_area = 0.4;
  const double V_kernel = 2 * (corner(0.5, 0.5) - corner(0.1, 0.5)) / (4 * corner(0.5, 0.5));
  const EdgeBlocker scene;
  const Polygon &full = scene.full, &tiny = scene.tiny;
  const Visibility vis(scene_of({full, tiny, scene.blocker}));
  const int K = 1024, N = 64;
  for (int direction = 0; direction < 2; ++direction) {
    double sum = 0, sum2 = 0;
    for (int k = 0; k < K; ++k) {
      const uint64_t key = pair_key(9, k, direction);
      const double f = direction == 0 ? vis.weighted_fraction(full, tiny, N, key)
                                      : vis.weighted_fraction(tiny, full, N, key);
      ASSERT_GE(f, 0.0);
      ASSERT_LE(f, 1.0);
      sum += f;
      sum2 += f * f;
    }
    const double mean = sum / K, sd = std::sqrt((sum2 - K * mean * mean) / (K - 1));
    // A ratio estimator: biased by O(1/N) (the weights vary by a factor 2.3 over the square,
    // well under 1e-3 at N = 64), plus the disc term A / N of the weights, which changes them
    // by 0.3 .. 0.5% and V by under 1e-3; the mean of K independent estimates is normal to
    // 5 standard errors (two-sided 6e-7).
    const double tolerance = 5 * sd / std::sqrt(K) + 2e-3;
    EXPECT_NEAR(mean, V_kernel, tolerance) << "direction " << direction;
    EXPECT_GT(std::abs(V_area - V_kernel), 2 * tolerance) << "the test cannot tell the two apart";
  }
}

// A floor and a wall, unit squares hinged along the y axis (floor z = 0, x in [0, 1]; wall
// x = 0, z in [0, 1]), and a screen standing on the floor at x = 1/2 (z in [0, 1], y beyond
// both squares), which hides the floor's far half from the whole wall and nothing of its
// near half. So the visible transfer is the near half's, by C-14: V = (1/2) F(1/2, 1, 1) /
// F(1, 1, 1) = 0.7306, where the area average is 1/2: the pairs near the hinge carry most
// of the transfer.
struct HingedPairWithScreen {
  Polygon floor = make_quad(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0));
  Polygon wall = make_quad(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 1, 1), Vec3(0, 0, 1));
  Polygon screen = make_quad(Vec3(0.5, -1, 0), Vec3(0.5, -1, 1), Vec3(0.5, 2, 1), Vec3(0.5, 2, 0));
  double V = 0.5 * c14_perpendicular(0.5, 1, 1) / c14_perpendicular(1, 1, 1);
  double F = c14_perpendicular(1, 1, 1);
};

TEST(Visibility, KernelSampledShareWeighsTheHingeAsTheKernelDoes) {
  const HingedPairWithScreen config;
  ASSERT_GT(config.floor.normal.z(), 0.5);
  ASSERT_GT(config.wall.normal.x(), 0.5);
  const Visibility vis(scene_of({config.floor, config.wall, config.screen}));
  const int K = 1024, N = 16;
  for (int direction = 0; direction < 2; ++direction) {
    const Polygon& a = direction == 0 ? config.floor : config.wall;
    const Polygon& b = direction == 0 ? config.wall : config.floor;
    double sum = 0, sum2 = 0, factor = 0, factor2 = 0, weighted = 0;
    for (int k = 0; k < K; ++k) {
      const uint64_t key = pair_key(10, k, direction);
      const Visibility::KernelShare ks = vis.kernel_sampled_share(a, b, N, key);
      ASSERT_GT(ks.met, 0);
      ASSERT_GE(ks.share, 0.0);
      ASSERT_LE(ks.share, 1.0);
      sum += ks.share;
      sum2 += ks.share * ks.share;
      factor += ks.factor;
      factor2 += ks.factor * ks.factor;
      weighted += vis.weighted_fraction(a, b, N, key);
    }
    const double mean = sum / K, sd = std::sqrt((sum2 - K * mean * mean) / (K - 1));
    const double fmean = factor / K, fsd = std::sqrt((factor2 - K * fmean * fmean) / (K - 1));
    // The mean of K independent estimates is normal to 5 standard errors (two-sided 6e-7). The
    // share is a ratio estimator, biased by O(1/N) with N = 16 points; 1e-2 allows for that
    // (measured: 0.7308 and 0.7310 from the two ends against 0.7308).
    EXPECT_NEAR(mean, config.V, 5 * sd / std::sqrt(K) + 1e-2) << "direction " << direction;
    // The mean point factor is unbiased (stratified points, the exact point factor).
    // Equal squares: F_ab = F_ba.
    EXPECT_NEAR(fmean, config.F, 5 * fsd / std::sqrt(K)) << "direction " << direction;
    // The bounded weights of weighted_fraction miss it (0.641 and 0.643 from the two ends).
    EXPECT_LT(weighted / K, config.V - 0.05) << "direction " << direction;
  }
}

TEST(Visibility, KernelSampledShareIsOneWhereNothingBlocks) {
  const HingedPairWithScreen config;
  const Visibility vis(scene_of({config.floor, config.wall}));
  for (int k = 0; k < 64; ++k) {
    const Visibility::KernelShare ks =
        vis.kernel_sampled_share(config.floor, config.wall, 16, pair_key(11, k, 0));
    ASSERT_GT(ks.met, 0);
    EXPECT_EQ(ks.share, 1.0);
  }
}

TEST(Visibility, FullBlockerGivesZero) {
  // The blocker (3 x 3) covers every segment between the squares: each segment crosses
  // z = 1/2 within [-1/2, 1/2]^2, far from the blocker's edges.
  const ParallelSquares squares(3.0);
  const Visibility vis(squares.scene);
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(vis.fraction(squares.bottom, squares.top, 64, pair_key(3, k, 0)), 0.0);
    EXPECT_EQ(vis.fraction(squares.top, squares.bottom, 64, pair_key(3, k, 1)), 0.0);
  }
}

// From the point at the origin facing +z to the unit square centred at (0, 0, 1) facing down:
// nothing between, exactly 1; a wide blocker at z = 1/2, exactly 0 (each segment crosses that
// plane within 1/4 of the axis); a blocker over x < 0 at z = 1/2 hides exactly the half of the
// square with x < 0, which by symmetry carries half of int G: the share is 1/2.
TEST(Visibility, PointWeightedFractionIsExactWhereGeometryFixesIt) {
  const Polygon source =
      make_quad(Vec3(-0.5, -0.5, 1), Vec3(-0.5, 0.5, 1), Vec3(0.5, 0.5, 1), Vec3(0.5, -0.5, 1));
  ASSERT_LT(source.normal.z(), -0.5);
  const Vec3 x = Vec3::Zero(), up(0, 0, 1);
  const Polygon wide =
      make_quad(Vec3(-2, -2, 0.5), Vec3(2, -2, 0.5), Vec3(2, 2, 0.5), Vec3(-2, 2, 0.5));
  const Polygon half =
      make_quad(Vec3(-2, -2, 0.5), Vec3(0, -2, 0.5), Vec3(0, 2, 0.5), Vec3(-2, 2, 0.5));
  const Visibility open(scene_of({source})), shut(scene_of({source, wide})),
      halved(scene_of({source, half}));
  const int K = 1024, N = 16;
  double sum = 0, sum2 = 0;
  for (int k = 0; k < K; ++k) {
    const uint64_t key = pair_key(12, k, 0);
    EXPECT_EQ(open.point_weighted_fraction(x, up, source, N, key), 1.0);
    EXPECT_EQ(shut.point_weighted_fraction(x, up, source, N, key), 0.0);
    const double v = halved.point_weighted_fraction(x, up, source, N, key);
    ASSERT_GE(v, 0.0);
    ASSERT_LE(v, 1.0);
    sum += v;
    sum2 += v * v;
  }
  // The mean of K independent estimates is normal to 5 standard errors (two-sided 6e-7); the
  // ratio estimator's bias is O(1/N), for which 1e-2 allows, as above.
  const double mean = sum / K, sd = std::sqrt((sum2 - K * mean * mean) / (K - 1));
  EXPECT_NEAR(mean, 0.5, 5 * sd / std::sqrt(K) + 1e-2);
  EXPECT_GT(sd, 0);  // jittered: not the same samples every key
  // A point that sees no part of the source (behind it): weightless, 1 by convention.
  EXPECT_EQ(open.point_weighted_fraction(Vec3(0, 0, 2), up, source, N, 1), 1.0);
}

TEST(Visibility, SameKeySameAnswerOtherKeyOtherSamples) {
  const ParallelSquares squares(0.5);
  const Visibility vis(squares.scene), other(squares.scene);
  int differing = 0;
  for (int k = 0; k < 32; ++k) {
    const uint64_t key = pair_key(11, k, 0);
    const double f = vis.fraction(squares.bottom, squares.top, 16, key);
    EXPECT_EQ(f, vis.fraction(squares.bottom, squares.top, 16, key));
    EXPECT_EQ(f, other.fraction(squares.bottom, squares.top, 16, key));
    EXPECT_EQ(vis.segments(squares.bottom, squares.top, 16, key),
              other.segments(squares.bottom, squares.top, 16, key));
    if (f != vis.fraction(squares.bottom, squares.top, 16, pair_key(12, k, 0))) ++differing;
  }
  // With 16 samples of a fraction near 0.44 two independent keys agree with probability about
  // 0.2 (the estimate takes a handful of likely values); all 32 agreeing means the key is
  // ignored.
  EXPECT_GT(differing, 8);
}

TEST(Visibility, ThreadsGiveTheSerialAnswer) {
  const ParallelSquares squares(0.5);
  const auto lb = leaves(squares.bottom, 2), lt = leaves(squares.top, 2);
  std::vector<std::pair<size_t, size_t>> pairs;
  for (size_t i = 0; i < lb.size(); ++i)
    for (size_t j = 0; j < lt.size(); ++j) pairs.emplace_back(i, j);
  auto key = [](const std::pair<size_t, size_t>& p) {
    return pair_key(5, element_key(0, p.first, 2), element_key(1, p.second, 2));
  };
  const Visibility vis(squares.scene);
  std::vector<double> serial(pairs.size()), parallel(pairs.size());
  for (size_t k = 0; k < pairs.size(); ++k)
    serial[k] = vis.fraction(lb[pairs[k].first], lt[pairs[k].second], 16, key(pairs[k]));
  const uint64_t before = vis.rays();
  // More threads than cores, so pairs really do land on different threads in any order.
  tbb::task_arena arena(4);
  arena.execute([&] {
    tbb::parallel_for(size_t(0), pairs.size(), [&](size_t k) {
      parallel[k] = vis.fraction(lb[pairs[k].first], lt[pairs[k].second], 16, key(pairs[k]));
    });
  });
  EXPECT_EQ(serial, parallel);
  EXPECT_EQ(vis.rays() - before, 16u * pairs.size());
  // Not all pairs are trivially 0 or 1, or the comparison would say little.
  int partial = 0;
  for (double f : serial) partial += (f > 0 && f < 1) ? 1 : 0;
  EXPECT_GT(partial, 10);
}

TEST(Visibility, CountsTheRaysAsked) {
  const ParallelSquares squares(0.5);
  const Visibility vis(squares.scene);
  EXPECT_EQ(vis.rays(), 0u);
  vis.fraction(squares.bottom, squares.top, 16, 1);
  EXPECT_EQ(vis.rays(), 16u);
  vis.fraction(squares.bottom, squares.top, 10, 2);  // rounds to 3 x 3
  EXPECT_EQ(vis.rays(), 25u);
  vis.fraction(squares.bottom, squares.top, 20, 3);  // rounds to 4 x 4
  EXPECT_EQ(vis.rays(), 41u);
  vis.fraction(squares.bottom, squares.top, 1, 4);
  EXPECT_EQ(vis.rays(), 42u);
  EXPECT_EQ(vis.segments(squares.bottom, squares.top, 20, 3).size(), 16u);
  EXPECT_EQ(vis.rays(), 42u);  // segments() traces nothing
  vis.segment_visible(Vec3(0, 0, 0), Vec3(0, 0, 1));
  EXPECT_EQ(vis.rays(), 43u);
  vis.intersect(Vec3(0, 0, 0.25), Vec3(0, 0, 1));
  EXPECT_EQ(vis.rays(), 44u);
}

TEST(Visibility, SegmentVisibleIgnoresItsEndsButNotABlocker) {
  const ParallelSquares squares(0.5);
  const Visibility vis(squares.scene);
  // Both ends lie on patches; only the blocker may stop the segment.
  EXPECT_FALSE(vis.segment_visible(Vec3(0, 0, 0), Vec3(0, 0, 1)));
  EXPECT_FALSE(vis.segment_visible(Vec3(0.2, -0.2, 0), Vec3(0.2, 0.2, 1)));
  EXPECT_TRUE(vis.segment_visible(Vec3(0.4, 0.4, 0), Vec3(0.4, 0.4, 1)));
  EXPECT_TRUE(vis.segment_visible(Vec3(-0.45, 0, 0), Vec3(-0.3, 0.1, 1)));
  // A segment ending short of the blocker.
  EXPECT_TRUE(vis.segment_visible(Vec3(0, 0, 0), Vec3(0, 0, 0.4)));
}

TEST(Visibility, SegmentsVisibleInPacketsAnswerAsOneAtATime) {
  // 41 segments (two full packets and a remainder) between the squares, some through the
  // blocker: the packet query must answer each as the single-segment query does, and count
  // the same rays.
  const ParallelSquares squares(0.5);
  const Visibility vis(squares.scene);
  Rng rng(7);
  const int n = 41;
  std::vector<Vec3> p(n), q(n), np(n, Vec3(0, 0, 1)), nq(n, Vec3(0, 0, -1));
  for (int i = 0; i < n; ++i) {
    p[i] = Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, 0);
    q[i] = Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, 1);
  }
  std::vector<uint8_t> visible(n, 2);
  vis.segments_visible(p.data(), q.data(), np.data(), nq.data(), n, visible.data());
  EXPECT_EQ(vis.rays(), static_cast<uint64_t>(n));
  int seen = 0;
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(visible[i] == 1, vis.segment_visible(p[i], q[i], np[i], nq[i])) << "segment " << i;
    EXPECT_TRUE(visible[i] == 0 || visible[i] == 1);
    seen += visible[i];
  }
  EXPECT_GT(seen, 0);
  EXPECT_LT(seen, n);
}

TEST(Visibility, IntersectFindsTheNearestPatchAndDistance) {
  const auto corners = cube_corners(Eigen::Matrix3d::Identity(), 1.0, Vec3::Zero());
  const auto faces = enclosure(corners, kCubeFaces, Vec3(0.5, 0.5, 0.5), false);
  const Visibility vis(scene_of(faces));
  auto face_at = [&](int axis, double value) {
    for (size_t i = 0; i < faces.size(); ++i)
      if (std::abs(faces[i].centroid[axis] - value) < 1e-12) return static_cast<int>(i);
    return -1;
  };
  // Embree works in float: distances and points are good to a few float ulps of 1.
  const double tol = 1e-6;
  // Non-unit direction: t is the ray parameter, hit = origin + t dir.
  auto hit = vis.intersect(Vec3(0.5, 0.5, 0.5), Vec3(0, 0, 2));
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->patch, face_at(2, 1.0));
  EXPECT_NEAR(hit->t, 0.25, tol);
  EXPECT_NEAR((hit->point - Vec3(0.5, 0.5, 1)).norm(), 0, tol);
  // Unit direction: t is the distance; the nearer of the two walls on the line.
  hit = vis.intersect(Vec3(0.25, 0.3, 0.6), Vec3(-1, 0, 0));
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->patch, face_at(0, 0.0));
  EXPECT_NEAR(hit->t, 0.25, tol);
  EXPECT_NEAR((hit->point - Vec3(0, 0.3, 0.6)).norm(), 0, tol);
  // From outside the faces are seen from their backs, and still hit.
  hit = vis.intersect(Vec3(0.3, 0.7, -2), Vec3(0, 0, 1));
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->patch, face_at(2, 0.0));
  EXPECT_NEAR(hit->t, 2, tol);
  // Pointing away, or stopping short of the wall: no hit.
  EXPECT_FALSE(vis.intersect(Vec3(0.3, 0.7, -2), Vec3(0, 0, -1)));
  EXPECT_FALSE(vis.intersect(Vec3(0.5, 0.5, 0.5), Vec3(0, 0, 1), 0.4));
  EXPECT_TRUE(vis.intersect(Vec3(0.5, 0.5, 0.5), Vec3(0, 0, 1), 0.6));
}

TEST(Visibility, EmptySceneBlocksNothing) {
  const Visibility vis(Scene{});
  const Polygon a = make_triangle(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0));
  const Polygon b = make_triangle(Vec3(0, 0, 1), Vec3(0, 1, 1), Vec3(1, 0, 1));
  EXPECT_EQ(vis.fraction(a, b, 16, 9), 1.0);
  EXPECT_FALSE(vis.intersect(Vec3(0, 0, 0), Vec3(0, 0, 1)));
}

// A room (a closed cube of side 10, one-sided, facing in, its ceiling emitting) around a
// two-sided cube of side 2 standing free in it: each of the small cube's faces is two faces,
// the front facing out and the back (side 1, the same input face) facing in. With `open` the
// small cube has no top.
struct BoxInRoom {
  Scene scene;
  std::vector<bool> inside;  // per patch: a back of the small cube
  explicit BoxInRoom(bool open) {
    scene.name = "box in room";
    const auto add = [&](const std::vector<Vec3>& v, const Vec3& toward, int input, int side,
                         bool emits, bool in) {
      std::vector<Vec3> w = v;
      Polygon p = make_polygon(w.data(), 4);
      if (p.normal.dot(toward - p.centroid) < 0) {
        std::reverse(w.begin(), w.end());
        p = make_polygon(w.data(), 4);
      }
      Patch patch;
      patch.poly = p;
      patch.face = static_cast<int>(scene.faces.size());
      patch.E = emits ? RGB::Ones() : RGB::Zero();
      Face face;
      face.first_patch = static_cast<int>(scene.patches.size());
      face.num_patches = 1;
      face.area = p.area;
      face.input_face = input;
      face.side = side;
      scene.faces.push_back(face);
      scene.patches.push_back(patch);
      inside.push_back(in);
    };
    const auto cube = [](double lo, double hi) {
      std::vector<Vec3> c;
      for (int i = 0; i < 8; ++i)
        c.push_back(Vec3((i & 1) ? hi : lo, (i & 2) ? hi : lo, (i & 4) ? hi : lo));
      return c;
    };
    const std::vector<std::array<int, 4>> faces = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                                   {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
    const std::vector<Vec3> room = cube(-5, 5), box = cube(-1, 1);
    int input = 0;
    for (size_t f = 0; f < faces.size(); ++f) {
      std::vector<Vec3> v;
      for (int i : faces[f]) v.push_back(room[static_cast<size_t>(i)]);
      add(v, Vec3::Zero(), input++, 0, /*emits=*/f == 1, false);  // f == 1: z = 5, the ceiling
    }
    for (size_t f = 0; f < faces.size(); ++f) {
      if (open && f == 1) continue;
      std::vector<Vec3> v;
      for (int i : faces[f]) v.push_back(box[static_cast<size_t>(i)]);
      const Vec3 out = 3 * (v[0] + v[1] + v[2] + v[3]) / 4;  // a point outside, off its middle
      add(v, out, input, 0, false, false);
      add(v, Vec3::Zero(), input, 1, false, true);
      ++input;
    }
  }
};

TEST(LitPatches, TheInsideOfAClosedTwoSidedSolidIsDark) {
  const BoxInRoom closed(false);
  const Visibility vis(closed.scene);
  const std::vector<uint8_t> lit = lit_patches(closed.scene, vis, 64, 1);
  ASSERT_EQ(lit.size(), closed.scene.patches.size());
  for (size_t p = 0; p < lit.size(); ++p)
    EXPECT_EQ(lit[p] != 0, !closed.inside[p]) << "patch " << p;
  // The same at any number of threads (more than the cores, so the patches land anywhere).
  tbb::task_arena arena(4);
  std::vector<uint8_t> lit4;
  arena.execute([&] { lit4 = lit_patches(closed.scene, vis, 64, 1); });
  EXPECT_EQ(lit4, lit);
}

TEST(LitPatches, AnOpenSolidIsLitInsideAndNoEmitterDarkensNothing) {
  const BoxInRoom open(true);
  const Visibility vis(open.scene);
  const std::vector<uint8_t> lit = lit_patches(open.scene, vis, 64, 1);
  for (size_t p = 0; p < lit.size(); ++p) EXPECT_TRUE(lit[p]) << "patch " << p;
  BoxInRoom dark(false);
  for (Patch& p : dark.scene.patches) p.E = RGB::Zero();
  const Visibility vis_dark(dark.scene);
  const std::vector<uint8_t> all = lit_patches(dark.scene, vis_dark, 64, 1);
  EXPECT_EQ(all, std::vector<uint8_t>(dark.scene.patches.size(), 1));
}

}  // namespace
}  // namespace hrad
