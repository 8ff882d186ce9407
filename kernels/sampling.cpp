#include "kernels/sampling.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "kernels/random.h"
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

PolygonSampler::PolygonSampler(const Polygon& p) : poly_(p) {
  if (p.n == 3) return;
  HRAD_CHECK_EQ(p.n, 4);
  // |dP/ds x dP/dt| of the bilinear map at the corners (s, t) = (0,0), (1,0), (0,1), (1,1);
  // on a planar polygon it is bilinear between them.
  const Vec3& n = p.normal;
  const double j00 = n.dot((p.v[1] - p.v[0]).cross(p.v[3] - p.v[0]));
  const double j10 = n.dot((p.v[1] - p.v[0]).cross(p.v[2] - p.v[1]));
  const double j01 = n.dot((p.v[2] - p.v[3]).cross(p.v[3] - p.v[0]));
  const double j11 = n.dot((p.v[2] - p.v[3]).cross(p.v[2] - p.v[1]));
  // Convex quads have all four positive; clamp the rounding of a degenerate corner.
  a00_ = std::max(0.0, j00), a10_ = std::max(0.0, j10);
  a01_ = std::max(0.0, j01), a11_ = std::max(0.0, j11);
}

Vec3 PolygonSampler::operator()(double u1, double u2) const {
  const Polygon& p = poly_;
  if (p.n == 3) {
    const double r = std::sqrt(u1);
    return (1 - r) * p.v[0] + r * (1 - u2) * p.v[1] + r * u2 * p.v[2];
  }
  // Marginal in s: the integral over t, linear in s. Then t given s: linear in t.
  const double s = invert_linear_density(a00_ + a01_, a10_ + a11_, u1);
  const double t = invert_linear_density((1 - s) * a00_ + s * a10_, (1 - s) * a01_ + s * a11_, u2);
  return p.point(s, t);
}

Vec3 sample_polygon(const Polygon& p, double u1, double u2) { return PolygonSampler(p)(u1, u2); }

SurfaceRay stratified_cosine_ray(const PolygonSampler& sample, const Vec3& n, int k, int m,
                                 Rng& rng) {
  const double t = ((k / m) + rng.uniform()) / m;
  const double s = ((k % m) + rng.uniform()) / m;
  const double u2 = rng.uniform();
  const double u1 = rng.uniform();
  return {sample(s, t), cosine_direction(n, u1, u2)};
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

std::vector<uint8_t> lit_patches(const Scene& scene, const Visibility& visibility, int rays,
                                 uint64_t seed) {
  HRAD_CHECK_GT(rays, 0);
  const size_t n = scene.patches.size();
  bool any_emitter = false;
  for (const Patch& p : scene.patches) any_emitter = any_emitter || p.E.maxCoeff() > 0;
  if (!any_emitter) return std::vector<uint8_t>(n, 1);
  const std::vector<int> other_side = other_sides(scene);
  // The fronts each patch's rays meet, as patch indices or -1 - face for a face's other side.
  const double offset = ray_offset(scene);
  const int m = std::max(1, static_cast<int>(std::lround(std::sqrt(static_cast<double>(rays)))));
  std::vector<std::vector<int64_t>> met(n);
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, n, 16), [&](const tbb::blocked_range<size_t>& range) {
        for (size_t p = range.begin(); p != range.end(); ++p) {
          const Polygon& poly = scene.patches[p].poly;
          Rng rng(hash_combine(seed, p));
          std::vector<int64_t>& out = met[p];
          const PolygonSampler sample(poly);
          for (int k = 0; k < m * m; ++k) {
            const auto [x, d] = stratified_cosine_ray(sample, poly.normal, k, m, rng);
            const auto hit =
                first_hit_leaving(visibility, x, poly.normal, d, static_cast<int>(p), offset);
            if (!hit || hit->patch < 0) continue;
            const Patch& q = scene.patches[static_cast<size_t>(hit->patch)];
            if (q.poly.normal.dot(d) < 0) {
              out.push_back(hit->patch);
            } else if (q.face >= 0 && other_side[static_cast<size_t>(q.face)] >= 0) {
              out.push_back(-1 - other_side[static_cast<size_t>(q.face)]);
            }
          }
          std::sort(out.begin(), out.end());
          out.erase(std::unique(out.begin(), out.end()), out.end());
        }
      });
  // Union-find over the patches, serially in patch order (the same forest at any thread count).
  std::vector<uint32_t> up(n);
  for (size_t p = 0; p < n; ++p) up[p] = static_cast<uint32_t>(p);
  const auto find = [&](uint32_t a) {
    while (up[a] != a) a = up[a] = up[up[a]];
    return a;
  };
  const auto join = [&](uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) up[std::max(a, b)] = std::min(a, b);
  };
  for (size_t p = 0; p < n; ++p) {
    for (const int64_t q : met[p]) {
      if (q >= 0) {
        join(static_cast<uint32_t>(p), static_cast<uint32_t>(q));
        continue;
      }
      const Face& face = scene.faces[static_cast<size_t>(-1 - q)];
      for (int k = 0; k < face.num_patches; ++k)
        join(static_cast<uint32_t>(p), static_cast<uint32_t>(face.first_patch + k));
    }
  }
  std::vector<uint8_t> lit_root(n, 0), lit(n, 0);
  for (size_t p = 0; p < n; ++p) {
    if (scene.patches[p].E.maxCoeff() > 0) lit_root[find(static_cast<uint32_t>(p))] = 1;
  }
  for (size_t p = 0; p < n; ++p) lit[p] = lit_root[find(static_cast<uint32_t>(p))];
  return lit;
}

}  // namespace hrad
