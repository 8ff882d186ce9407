// The Monte Carlo reference on the furnace, where the answer is known exactly: a closed unit
// cube, every face emitting E = 1 with reflectance 0.5, so B = E / (1 - rho) = 2 everywhere.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <unistd.h>
#include <fstream>
#include <filesystem>
#include <string>

#include "reference/evaluation_points.h"
#include "reference/monte_carlo.h"
#include "kernels/visibility.h"
#include "scene/scene.h"

namespace hrad {
namespace {

struct FurnaceRun {
  Scene scene = load_scene("furnace");
  EvaluationPoints points;
  MonteCarloResult mc;
  explicit FurnaceRun(int threads) {
    EvaluationPointOptions po;
    po.total = 0;
    po.min_per_patch = 16;  // 96 points
    points = make_evaluation_points(scene, po);
    const Visibility vis(scene);
    MonteCarloOptions o;
    o.samples = 256;
    o.seed = 3;
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    mc = monte_carlo_radiosity(scene, vis, points, o);
  }
};

// A z-test per point and channel at family-wise significance 1e-3 with Bonferroni's
// correction: 96 points x 3 channels = 288 tests, each at 1e-3 / 288 = 3.5e-6 two-sided, so
// |z| < 4.64. The estimator is bounded (the balance heuristic caps every emission sample by
// pi L_e, and roulette divides by at most 1/0.95 per bounce beyond the first few while the
// throughput carries rho = 0.5 each), so at 256 samples the mean is close to normal and the
// sample standard error is a sound scale.
TEST(MonteCarlo, FurnaceMatchesAnalyticWithinZTest) {
  const FurnaceRun run(2);
  const double expected = 2.0, z_max = 4.64;
  double sum = 0, sum_var = 0;
  for (size_t i = 0; i < run.points.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double se = run.mc.standard_error[i][c];
      ASSERT_GT(se, 0.0) << "point " << i;
      // The noise must be small enough for the test to see an error. B = 1 + H / 2, and each
      // vertex of a path adds at most 2 E (NEE and the bounce's emission, each capped at E by
      // the balance heuristic) times a throughput of at most 1, over a geometric number of
      // vertices: the per-sample spread of B stays below 1 (measured at most 0.67, near the
      // cube's edges), so 256 samples give se < 1/16.
      ASSERT_LT(se, 0.0625) << "point " << i;
      EXPECT_LT(std::abs(run.mc.B[i][c] - expected) / se, z_max)
          << "point " << i << " B " << run.mc.B[i][c] << " se " << se;
    }
    sum += run.mc.B[i][0];
    sum_var += run.mc.standard_error[i][0] * run.mc.standard_error[i][0];
  }
  // The mean over the points has a standard error near 0.003, so it sees a bias of about
  // 0.015 (0.7%), which the per-point tests alone (|z| < 4.64 at se ~ 0.03) would miss. Same z
  // bound (one more test in the family).
  const double n = double(run.points.size());
  EXPECT_LT(std::abs(sum / n - expected) / (std::sqrt(sum_var) / n), z_max);
  EXPECT_EQ(run.mc.escaped, 0u);  // a closed cube: no ray may leak out
  EXPECT_GT(run.mc.rays, run.mc.samples);
  EXPECT_EQ(run.mc.samples, 96u * 256u);
}

TEST(MonteCarlo, SameAnswerWithAnyNumberOfThreads) {
  const FurnaceRun one(1), two(2);
  ASSERT_EQ(one.mc.B.size(), two.mc.B.size());
  for (size_t i = 0; i < one.mc.B.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(one.mc.B[i][c], two.mc.B[i][c]) << "point " << i;  // bit for bit
      EXPECT_EQ(one.mc.standard_error[i][c], two.mc.standard_error[i][c]);
    }
  }
  EXPECT_EQ(one.mc.rays, two.mc.rays);
}

// A two-sided surface is two coincident patches back to back, and a ray reports either: the
// tracer once ended a path whenever it reported the one facing away, which lost a share of the
// light at every bounce. The furnace written as an OBJ and imported two-sided (every face's
// front facing in, its back out at the same place) still has B = E / (1 - rho) = 2 on every
// front; before the fix its mean came out at 1.65. The same z-test as above on the mean over
// the front points (|z| < 4.64), and a per-point bound at 6 standard errors.
TEST(MonteCarlo, TwoSidedFurnaceFrontsMatchAnalytic) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("hrad_mc_two_sided_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "f.mtl") << "newmtl m\nKd 0.5 0.5 0.5\nKe " << 1 / M_PI << ' ' << 1 / M_PI
                               << ' ' << 1 / M_PI << "\n";
  // The unit cube, each face counter-clockwise seen from inside.
  std::ofstream(dir / "f.obj") << "mtllib f.mtl\nusemtl m\n"
                                  "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                  "v 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                                  "f 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 4 3 7 8\nf 1 4 8 5\nf 2 6 7 3\n";
  ImportOptions io;
  io.two_sided = true;
  const Scene scene = load_scene((dir / "f.obj").string(), io);
  std::filesystem::remove_all(dir);
  ASSERT_EQ(scene.faces.size(), 12u);
  EvaluationPointOptions po;
  po.total = 0;
  po.min_per_patch = 8;
  const EvaluationPoints points = make_evaluation_points(scene, po);
  const Visibility vis(scene);
  MonteCarloOptions o;
  o.samples = 128;
  o.seed = 5;
  const MonteCarloResult mc = monte_carlo_radiosity(scene, vis, points, o);
  double sum = 0, var = 0;
  int n = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const Patch& p = scene.patches[static_cast<size_t>(points.patch[i])];
    if (scene.faces[static_cast<size_t>(p.face)].side != 0) continue;
    const double se = mc.standard_error[i][0];
    ASSERT_GT(se, 0.0);
    EXPECT_LT(std::abs(mc.B[i][0] - 2.0) / se, 6.0) << "point " << i << " B " << mc.B[i][0];
    sum += mc.B[i][0];
    var += se * se;
    ++n;
  }
  ASSERT_EQ(n, 48);
  EXPECT_LT(std::abs(sum / n - 2.0) / (std::sqrt(var) / n), 4.64) << "mean " << sum / n;
}

}  // namespace
}  // namespace hrad
