// Sampling directions and points for the Monte Carlo estimators (the reference path tracer,
// the energy-balance check).
#pragma once

#include <cmath>

#include "scene/geometry.h"

namespace hrad {

// An orthonormal basis around a unit normal (Duff et al. 2017, "Building an orthonormal basis,
// revisited").
inline void orthonormal_basis(const Vec3& n, Vec3& b1, Vec3& b2) {
  const double sign = std::copysign(1.0, n.z());
  const double a = -1.0 / (sign + n.z());
  const double b = n.x() * n.y() * a;
  b1 = Vec3(1 + sign * n.x() * n.x() * a, sign * b, -sign * n.x());
  b2 = Vec3(b, sign + n.y() * n.y() * a, -n.y());
}

// A cosine-distributed direction about n from two uniforms (Malley's method): pdf cos / pi.
inline Vec3 cosine_direction(const Vec3& n, double u1, double u2) {
  const double r = std::sqrt(u1), phi = 2 * kPi * u2;
  Vec3 b1, b2;
  orthonormal_basis(n, b1, b2);
  const double cos_n = std::sqrt(std::max(0.0, 1 - u1));
  return (r * std::cos(phi) * b1 + r * std::sin(phi) * b2 + cos_n * n).normalized();
}

// A point uniform in area on a triangle or convex quad from two uniforms in [0, 1): the first
// picks the triangle of the quad's fan by area and is reused within it.
inline Vec3 uniform_point(const Polygon& p, double u, double v) {
  Vec3 a = p.v[0], b = p.v[1], c = p.v[2];
  if (p.n == 4) {
    const double a1 = 0.5 * (p.v[1] - p.v[0]).cross(p.v[2] - p.v[0]).norm();
    const double a2 = 0.5 * (p.v[2] - p.v[0]).cross(p.v[3] - p.v[0]).norm();
    const double f = a1 / std::max(a1 + a2, 1e-300);
    if (u < f) {
      u = u / f;
    } else {
      u = (u - f) / std::max(1 - f, 1e-300);
      b = p.v[2];
      c = p.v[3];
    }
    u = std::min(u, 1.0);
  }
  const double s = std::sqrt(u);
  return (1 - s) * a + s * (1 - v) * b + s * v * c;
}

}  // namespace hrad
