#include "kernels/sampling.h"

#include <algorithm>

#include "util/check.h"

namespace hrad {

namespace {

// Inverse CDF on [0, 1] of the density proportional to (1 - x) a + x b, a, b >= 0, a + b > 0:
// the root of (b - a) x^2 / 2 + a x = u (a + b) / 2 in the form that stays exact as b -> a.
double invert_linear_density(double a, double b, double u) {
  const double disc = a * a + u * (b * b - a * a);
  return u * (a + b) / (a + std::sqrt(std::max(0.0, disc)));
}

}  // namespace

Vec3 sample_polygon(const Polygon& p, double u1, double u2) {
  if (p.n == 3) {
    const double r = std::sqrt(u1);
    return (1 - r) * p.v[0] + r * (1 - u2) * p.v[1] + r * u2 * p.v[2];
  }
  HRAD_CHECK_EQ(p.n, 4);
  // |dP/ds x dP/dt| of the bilinear map at the corners (s, t) = (0,0), (1,0), (0,1), (1,1);
  // on a planar polygon it is bilinear between them.
  const Vec3& n = p.normal;
  const double j00 = n.dot((p.v[1] - p.v[0]).cross(p.v[3] - p.v[0]));
  const double j10 = n.dot((p.v[1] - p.v[0]).cross(p.v[2] - p.v[1]));
  const double j01 = n.dot((p.v[2] - p.v[3]).cross(p.v[3] - p.v[0]));
  const double j11 = n.dot((p.v[2] - p.v[3]).cross(p.v[2] - p.v[1]));
  // Convex quads have all four positive; clamp the rounding of a degenerate corner.
  const double a00 = std::max(0.0, j00), a10 = std::max(0.0, j10);
  const double a01 = std::max(0.0, j01), a11 = std::max(0.0, j11);
  // Marginal in s: the integral over t, linear in s. Then t given s: linear in t.
  const double s = invert_linear_density(a00 + a01, a10 + a11, u1);
  const double t = invert_linear_density((1 - s) * a00 + s * a10, (1 - s) * a01 + s * a11, u2);
  return p.point(s, t);
}

double ray_offset(const Scene& scene) {
  double extent = 0;
  for (const Patch& p : scene.patches) {
    for (int k = 0; k < p.poly.n; ++k) extent = std::max(extent, p.poly.v[k].cwiseAbs().maxCoeff());
  }
  return kRayOffsetUlps * std::max(extent, 1e-30);
}

std::optional<RayHit> first_hit_leaving(const Visibility& visibility, const Vec3& x,
                                        const Vec3& n, const Vec3& dir, int patch,
                                        double offset) {
  auto hit = visibility.intersect(x + offset * n, dir);
  if (hit && hit->patch == patch) hit = visibility.intersect(hit->point + offset * dir, dir);
  return hit;
}

}  // namespace hrad
