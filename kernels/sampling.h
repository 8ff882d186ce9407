// Sampling directions and points, and rays leaving surfaces, for the Monte Carlo estimators
// (the evaluation points, the reference path tracer, the energy-balance check).
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "kernels/random.h"
#include "kernels/visibility.h"
#include "scene/geometry.h"
#include "scene/scene.h"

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
// With the basis (b1, b2, n) given, for a loop that draws many about one normal.
inline Vec3 cosine_direction(const Vec3& n, const Vec3& b1, const Vec3& b2, double u1,
                             double u2) {
  const double r = std::sqrt(u1), phi = 2 * kPi * u2;
  const double cos_n = std::sqrt(std::max(0.0, 1 - u1));
  return (r * std::cos(phi) * b1 + r * std::sin(phi) * b2 + cos_n * n).normalized();
}
inline Vec3 cosine_direction(const Vec3& n, double u1, double u2) {
  Vec3 b1, b2;
  orthonormal_basis(n, b1, b2);
  return cosine_direction(n, b1, b2, u1, u2);
}

// The area-preserving map of the unit square onto a polygon: uniform (u1, u2) gives a point
// uniform in area, and a cell of the square of area a maps to a region of area a * poly.area,
// so strata of the square are strata of the polygon. A triangle takes the square-root warp
// (Shirley 1990); a planar convex quad inverts the bilinear map's area density, which is
// bilinear in (s, t) with positive corner values, one conditional at a time.
Vec3 sample_polygon(const Polygon& poly, double u1, double u2);

// The same map for many points on one polygon: a quad's corner densities computed once.
class PolygonSampler {
 public:
  explicit PolygonSampler(const Polygon& poly);
  Vec3 operator()(double u1, double u2) const;

 private:
  const Polygon& poly_;
  double a00_ = 0, a10_ = 0, a01_ = 0, a11_ = 0;  // a quad's corner densities
};

// A ray leaving a polygon: x uniform in stratum k of the m x m strata of the square mapped by
// `sample` onto the polygon, d cosine-distributed about its normal n, from four draws of rng.
// They are drawn in a fixed order, the row's coordinate before the column's and the second
// of the direction's uniforms before the first: the order these draws had as function
// arguments under GCC (right to left), kept so that the answers stay as they were, and now
// the same under every compiler.
struct SurfaceRay {
  Vec3 x, d;
};
SurfaceRay stratified_cosine_ray(const PolygonSampler& sample, const Vec3& n, int k, int m,
                                 Rng& rng);

// How far a ray starts off the surface it leaves: Embree intersects in single precision, so a
// hit point lies about one float ulp of the scene's extent off its plane; kRayOffsetUlps of
// the largest coordinate of the scene's patches clear it.
constexpr double kRayOffsetUlps = 64 * 0x1.0p-23;
double ray_offset(const Scene& scene);

// The first surface a ray from x on patch `patch` (normal n) meets in direction dir, started
// `offset` off the surface; a hit on the patch itself (a float-precision graze: a planar patch
// cannot see itself) is passed.
std::optional<RayHit> first_hit_leaving(const Visibility& visibility, const Vec3& x,
                                        const Vec3& n, const Vec3& dir, int patch,
                                        double offset);

// Which patches light can reach: a patch is lit when a chain of patches, each seeing the
// front of the next, joins it to an emitter (Patch::E > 0); the others keep B = 0 in every
// method, so a solver may leave them out. "Sees" is sampled: `rays` cosine-distributed rays
// from stratified points on each patch's front, and the front a ray meets (a two-sided face's
// back met from behind is its other side, whose patches are all joined; a one-sided face met
// from behind joins nothing) joins the two, in either direction (reciprocity). So a patch
// counts as dark only if no ray of its own nor any ray of a lit patch reaches it: the inside
// of a closed two-sided solid (RenderPark's two-sided classroom: 47% of its area), a
// cavity no ray gets into. Seeded by (seed, patch), the same with any number of threads. A
// scene without emitters has every patch lit (nothing to tell them apart by).
std::vector<uint8_t> lit_patches(const Scene& scene, const Visibility& visibility, int rays,
                                 uint64_t seed);

}  // namespace hrad
