// Closed-form area-to-area form factors from Howell's catalog ("A Catalog of Radiation Heat
// Transfer Configuration Factors", configurations C-11 and C-14, as written in
// ../shared/reference/form_factors.json): the analytic values the kernels' tests and the
// near-pair study measure against.
#pragma once

#include <cmath>

#include "scene/geometry.h"

namespace hrad {

// C-11: parallel directly opposed rectangles a x b at distance c.
inline double c11_parallel(double a, double b, double c) {
  const double X = a / c, Y = b / c;
  const double X2 = X * X, Y2 = Y * Y;
  return 2 / (kPi * X * Y) *
         (0.5 * std::log((1 + X2) * (1 + Y2) / (1 + X2 + Y2)) +
          X * std::sqrt(1 + Y2) * std::atan(X / std::sqrt(1 + Y2)) +
          Y * std::sqrt(1 + X2) * std::atan(Y / std::sqrt(1 + X2)) - X * std::atan(X) -
          Y * std::atan(Y));
}

// C-14: perpendicular rectangles with a common edge of length l, from the one of width w to
// the one of height h. Zero for h = 0 (the limit of the formula).
inline double c14_perpendicular(double w, double h, double l) {
  if (h == 0) return 0;
  const double H = h / l, W = w / l;
  const double H2 = H * H, W2 = W * W, S = std::sqrt(H2 + W2);
  const double log_term = std::log((1 + W2) * (1 + H2) / (1 + W2 + H2)) +
                          W2 * std::log(W2 * (1 + W2 + H2) / ((1 + W2) * (W2 + H2))) +
                          H2 * std::log(H2 * (1 + H2 + W2) / ((1 + H2) * (H2 + W2)));
  return 1 / (kPi * W) *
         (W * std::atan(1 / W) + H * std::atan(1 / H) - S * std::atan(1 / S) + 0.25 * log_term);
}

}  // namespace hrad
