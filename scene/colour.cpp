#include "scene/colour.h"

#include <Eigen/LU>
#include <cmath>
#include <algorithm>
#include <functional>
#include <stdexcept>

namespace hrad {
namespace {

// Wyman, Sloan, Shirley 2013, equation (2): a Gaussian with different widths on its two sides.
double lobe(double x, double mu, double below, double above) {
  const double t = (x - mu) / (x < mu ? below : above);
  return std::exp(-0.5 * t * t);
}

Eigen::Vector3d to_xyz(const Chromaticity& c, double Y) {
  return {c.x / c.y * Y, Y, (1 - c.x - c.y) / c.y * Y};
}

Chromaticity to_xy(const Eigen::Vector3d& xyz) {
  const double s = xyz.sum();
  return {xyz.x() / s, xyz.y() / s};
}

// XYZ to RGB for the primaries and white of colour.h: the columns of P are the primaries' XYZ at
// unit Y, scaled so that R = G = B = 1 is the white at Y = 1.
Eigen::Matrix3d xyz_to_rgb() {
  const Chromaticity r{0.640, 0.330}, g{0.290, 0.600}, b{0.150, 0.060}, w{1.0 / 3, 1.0 / 3};
  Eigen::Matrix3d P;
  P.col(0) = to_xyz(r, 1);
  P.col(1) = to_xyz(g, 1);
  P.col(2) = to_xyz(b, 1);
  const Eigen::Vector3d s = P.inverse() * to_xyz(w, 1);
  return (P * s.asDiagonal()).inverse();
}

Eigen::Vector3d integrate(double lo, double hi, const std::function<double(double)>& S) {
  // Trapezoid rule at 1 nm over the visible range, where the functions are non-zero to 1e-4.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (double l = 360; l <= 830; l += 1) {
    if (l < lo || l > hi) continue;
    sum += S(l) * colour_matching(l);
  }
  return sum;
}

}  // namespace

Eigen::Vector3d colour_matching(double l) {
  const double x = 1.056 * lobe(l, 599.8, 37.9, 31.0) + 0.362 * lobe(l, 442.0, 16.0, 26.7) -
                   0.065 * lobe(l, 501.1, 20.4, 26.2);
  const double y = 0.821 * lobe(l, 568.8, 46.9, 40.5) + 0.286 * lobe(l, 530.9, 16.3, 31.1);
  const double z = 1.217 * lobe(l, 437.0, 11.8, 36.0) + 0.681 * lobe(l, 459.0, 26.0, 13.8);
  return {x, y, z};
}

Chromaticity spectrum_chromaticity(double lo, double hi, const std::vector<double>& v) {
  if (v.size() < 2 || !(hi > lo)) throw std::invalid_argument("needs two samples and l_max > l_min");
  const double step = (hi - lo) / static_cast<double>(v.size() - 1);
  const Eigen::Vector3d xyz = integrate(lo, hi, [&](double l) {
    const double u = (l - lo) / step;
    const std::size_t i = std::min(static_cast<std::size_t>(u), v.size() - 2);
    const double f = u - static_cast<double>(i);
    return (1 - f) * v[i] + f * v[i + 1];
  });
  // Negative samples may give a negative luminance (a basis spectrum, to be mixed): kept, with
  // xy = XYZ / (X + Y + Z) as ever; only a zero Y or X + Y + Z leaves no chromaticity.
  if (!(std::abs(xyz.y()) > 0) || !(std::abs(xyz.sum()) > 0)) {
    throw std::invalid_argument("no visible luminance");
  }
  return to_xy(xyz);
}

Chromaticity blackbody_chromaticity(double kelvin) {
  constexpr double c2 = 1.438776877e-2;  // second radiation constant h c / k, m K
  return to_xy(integrate(0, 1e9, [&](double l) {
    const double m = l * 1e-9;
    return 1.0 / (std::pow(m / 1e-6, 5) * std::expm1(c2 / (m * kelvin)));
  }));
}

Chromaticity mix_chromaticities(const std::vector<double>& w, const std::vector<Chromaticity>& c) {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < w.size(); ++i) xyz += to_xyz(c[i], w[i]);
  if (!(std::abs(xyz.y()) > 0) || !(std::abs(xyz.sum()) > 0) || !xyz.allFinite()) {
    throw std::invalid_argument("the mix has no luminance");
  }
  return to_xy(xyz);
}

RGB chromaticity_to_rgb(const Chromaticity& c, double Y) {
  static const Eigen::Matrix3d M = xyz_to_rgb();
  return (M * to_xyz(c, Y)).array();
}

}  // namespace hrad
