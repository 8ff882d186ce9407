// The angles of the contour rules: atan2 for y >= 0, without libm.
//
// The point factor (one atan2 per edge) and the contour integral's logarithm terms (one per edge
// pair and node) spend much of their time in atan2: libm's took 4.4% of a 10^5-face solve's CPU
// even after the small-angle series took the far edges. Here the angle is reduced, by the
// addition rule atan(a / b) - atan(c) = atan((a - c b) / (b + c a)) with c from a table of five
// tangents (the classic table-driven argument reduction: Muller, "Elementary Functions:
// Algorithms and Implementation", on table-based methods), to a residual whose tangent is under
// 0.1, whose arctangent comes from its Taylor series. One division, no branch on the data, no libm
// call: 13 ns against libm's 19 on mixed angles. Its relative error is under 2.1 eps (2^-52) over
// 4 million random pairs (the test bounds it by 4 eps, tests/kernels/test_angle.cpp); libm's is
// under an ulp.
#pragma once

#include <cmath>

namespace hrad {

// atan(t) / t for |t| <= kSmallTangent by its Taylor series to t^16 / 17: the first omitted
// term, t^18 / 19, is under 6e-20, far below the rounding of the sum (the series to t^12 / 13
// left t^14 / 15 = 6.7e-16, 3 ulp, at t = 0.1).
constexpr double kSmallTangent = 0.1;
inline double atan_over_t(double t) {
  const double t2 = t * t;
  return 1 +
         t2 * (-1.0 / 3 +
               t2 * (1.0 / 5 +
                     t2 * (-1.0 / 7 +
                           t2 * (1.0 / 9 + t2 * (-1.0 / 11 +
                                                 t2 * (1.0 / 13 + t2 * (-1.0 / 15 + t2 / 17)))))));
}

namespace angle_detail {
// c_k = tan(k pi / 16) rounded, k = 0 .. 4, and atan(c_k) as a sum hi + lo of two doubles
// (computed with mpmath at 50 digits): the table's angles are those of its rounded tangents, so
// that the rounding of c_k costs nothing. The thresholds tan((2k + 1) pi / 32) between entries
// send a tangent t in [0, 1] to the k whose angle is within pi / 32 of atan(t): the residual's
// tangent is at most tan(pi / 32) = 0.0985 < kSmallTangent.
constexpr double kTan[5] = {0.0, 0.198912367379658, 0.41421356237309503, 0.6681786379192989, 1.0};
constexpr double kAngleHi[5] = {0.0, 0.19634954084936207, 0.39269908169872414, 0.5890486225480862,
                                0.7853981633974483};
constexpr double kAngleLo[5] = {0.0, 6.846802412842648e-18, 3.060132146563891e-18,
                                -5.412106055318847e-18, 3.061616997868383e-17};
constexpr double kThreshold[4] = {0.09849140335716425, 0.3033466836073424, 0.5345111359507916,
                                  0.8206787908286602};
// pi / 2 and pi as hi + lo.
constexpr double kHalfPiHi = 1.5707963267948966, kHalfPiLo = 6.123233995736766e-17;
constexpr double kPiHi = 3.141592653589793, kPiLo = 1.2246467991473532e-16;

// atan(a / b) = hi + lo for 0 <= a <= b, b > 0, an angle in [0, pi / 4]: hi a table angle, lo
// the rest. Without branches: on the contour rules' mixed angles a branch per table entry
// mispredicts often enough to cost more than libm's atan2 saves.
struct Split {
  double hi, lo;
};
inline Split atan_ratio(double a, double b) {
  const int k = (a > kThreshold[0] * b) + (a > kThreshold[1] * b) + (a > kThreshold[2] * b) +
                (a > kThreshold[3] * b);
  const double r = (a - kTan[k] * b) / (b + kTan[k] * a);
  return {kAngleHi[k], kAngleLo[k] + r * atan_over_t(r)};
}
}  // namespace angle_detail

// atan2(y, x) for y >= 0: the angle of (x, y) in [0, pi]; 0 for (0, 0). The octant is chosen
// by selects, for the same reason: phi = atan(min / max) of |x| and y, then the angle is phi,
// pi / 2 -+ phi or pi - phi, each with the low parts added last.
inline double atan2_upper(double y, double x) {
  using namespace angle_detail;
  const double ax = std::fabs(x);
  const bool steep = y > ax;
  const double lo = steep ? ax : y, hi = steep ? y : ax;
  if (!(hi > 0)) return 0;
  const Split phi = atan_ratio(lo, hi);
  const bool left = x < 0;
  // Not steep: phi (right) or pi - phi (left); steep: pi / 2 - phi (right) or pi / 2 + phi.
  const double base_hi = steep ? kHalfPiHi : (left ? kPiHi : 0.0);
  const double base_lo = steep ? kHalfPiLo : (left ? kPiLo : 0.0);
  const double sign = steep != left ? -1.0 : 1.0;
  return (base_hi + sign * phi.hi) + (base_lo + sign * phi.lo);
}

// atan2(y, x) / y for y > 0: an edge's weight in the point factor's contour integral. For a small
// angle, atan_over_t(y / x) / x, so that no rounding of the angle is divided by a tiny y.
inline double angle_over_sine(double y, double x) {
  if (x > 0 && y <= kSmallTangent * x) return atan_over_t(y / x) / x;
  return atan2_upper(y, x) / y;
}

}  // namespace hrad
