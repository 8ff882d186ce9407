// Tests of the contour rules' arctangent (kernels/angle.h) against libm's atan2.
//
// The bound: the residual's division and the table's hi + lo sum round once each, the Horner sum
// a few times at the residual's size, the octant's base once: a relative error under 2.1 eps
// (2^-52) over 4 million random pairs, so 4 eps is the tolerance (std::atan2 is within an ulp).
#include "kernels/angle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "kernels/random.h"

namespace hrad {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// |got - want| in units of eps |want|.
double ulps(double got, double want) {
  return std::fabs(got - want) / (kEps * std::max(std::fabs(want), 1e-300));
}

TEST(Angle, MatchesLibmOverEveryOctant) {
  Rng rng(20261224);
  double worst = 0;
  for (int i = 0; i < 1 << 20; ++i) {
    // Magnitudes over 12 decades, x of either sign: every octant of the upper half-plane.
    const double y = std::pow(10.0, 12 * rng.uniform() - 6) * rng.uniform();
    const double x = std::pow(10.0, 12 * rng.uniform() - 6) * (2 * rng.uniform() - 1);
    worst = std::max(worst, ulps(atan2_upper(y, x), std::atan2(y, x)));
  }
  EXPECT_LE(worst, 4.0);
  EXPECT_GT(worst, 0.0);  // the comparison compares something: the two are not the same code
}

TEST(Angle, ContinuousAcrossTheTableThresholds) {
  // Either side of each switch between table entries (and of the octant boundaries y = |x|),
  // where a wrong tangent or angle in the table would show as a jump.
  const double thresholds[] = {0.09849140335716425307, 0.30334668360734239167,
                               0.53451113595079158165, 0.82067879082866033738, 1.0};
  for (const double T : thresholds) {
    for (const double f : {1 - 1e-12, 1.0, 1 + 1e-12}) {
      for (const double x : {1.0, -1.0}) {
        const double y = T * f;
        EXPECT_LE(ulps(atan2_upper(y, x), std::atan2(y, x)), 4.0) << T << " " << f << " " << x;
        EXPECT_LE(ulps(atan2_upper(std::fabs(x), y * x), std::atan2(std::fabs(x), y * x)), 4.0)
            << T << " " << f << " " << x;
      }
    }
  }
}

TEST(Angle, AxesAndOrigin) {
  EXPECT_EQ(atan2_upper(0.0, 1.0), 0.0);
  EXPECT_EQ(atan2_upper(0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(atan2_upper(0.0, -2.0), std::atan2(0.0, -2.0));
  EXPECT_DOUBLE_EQ(atan2_upper(3.0, 0.0), std::atan2(3.0, 0.0));
  EXPECT_DOUBLE_EQ(atan2_upper(1.0, 1.0), std::atan2(1.0, 1.0));
  EXPECT_DOUBLE_EQ(atan2_upper(1.0, -1.0), std::atan2(1.0, -1.0));
}

TEST(Angle, AngleOverSineKeepsRelativeAccuracyForTinyAngles) {
  // An edge seen almost end-on: y / x down to 1e-300, where atan2(y, x) / y must stay 1 / x
  // to the ulp, not lose digits to a tiny y.
  for (const double t : {1e-300, 1e-100, 1e-20, 1e-8, 1e-3, 0.05, 0.099}) {
    for (const double x : {1e-3, 1.0, 7.5e4}) {
      const double y = t * x;
      EXPECT_LE(ulps(angle_over_sine(y, x), std::atan2(y, x) / y), 4.0) << t << " " << x;
    }
  }
  Rng rng(7);
  double worst = 0;
  for (int i = 0; i < 1 << 18; ++i) {
    const double y = 1e-3 + rng.uniform(), x = 4 * rng.uniform() - 2;
    worst = std::max(worst, ulps(angle_over_sine(y, x), std::atan2(y, x) / y));
  }
  EXPECT_LE(worst, 5.0);  // one more rounding: the division by y
}

}  // namespace
}  // namespace hrad
