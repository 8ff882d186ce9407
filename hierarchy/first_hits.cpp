// Hierarchy::reintegrate_by_first_hits: a leaf's own links by the first surface its rays meet.
#include <tbb/parallel_for.h>

#include <cmath>

#include "hierarchy/hierarchy.h"
#include "kernels/random.h"
#include "kernels/sampling.h"

namespace hrad {

uint64_t Hierarchy::reintegrate_by_first_hits(const std::vector<uint32_t>& leaves, int rays,
                                              uint64_t seed) {
  const int m = std::max(1, static_cast<int>(std::lround(std::sqrt(static_cast<double>(rays)))));
  const double offset = ray_offset(scene_);
  // A two-sided surface is two coincident faces: a ray meets whichever, and the one it sees is
  // the side facing it.
  const std::vector<int> other_side = other_sides(scene_);
  std::vector<uint64_t> changed(leaves.size(), 0);
  tbb::parallel_for(size_t(0), leaves.size(), [&](size_t i) {
    const uint32_t r = leaves[i];
    const uint32_t begin = links_.receiver_begin[r], end = links_.receiver_begin[r + 1];
    if (begin == end || elements_.is_cluster(r)) return;
    const Polygon& poly = elements_.poly[r];
    const int patch = static_cast<int>(elements_.patch[r]);
    const PolygonSampler sample(poly);
    Rng rng(hash_combine(seed, elements_.key(r)));
    std::vector<uint32_t> hits(end - begin, 0);
    for (int k = 0; k < m * m; ++k) {
      const SurfaceRay ray = stratified_cosine_ray(sample, poly.normal, k, m, rng);
      const auto hit = first_hit_leaving(*visibility_, ray.x, poly.normal, ray.d, patch, offset);
      if (!hit || hit->patch < 0) continue;
      const Patch& met = scene_.patches[static_cast<size_t>(hit->patch)];
      // The face seen: the one hit, or from behind its other side (none: a one-sided back).
      int seen = met.face;
      if (!(ray.d.dot(met.poly.normal) < 0)) seen = other_side[static_cast<size_t>(met.face)];
      if (seen < 0) continue;
      // The surface source that holds the point: the element of the face seen that it lies
      // deepest inside (elements of one face tile it; a point on a shared edge goes to one).
      uint32_t best = end;
      double deepest = -kPlaneTolerance * met.poly.size;
      for (uint32_t j = begin; j < end; ++j) {
        const uint32_t s = links_.source[j];
        if (elements_.is_cluster(s) || scene_.patches[elements_.patch[s]].face != seen) continue;
        const Polygon& sp = elements_.poly[s];
        const double d = inside_distance(sp, hit->point, sp.normal);
        if (d >= deepest) {
          deepest = d;
          best = j;
        }
      }
      if (best != end) ++hits[best - begin];
    }
    for (uint32_t j = begin; j < end; ++j) {
      if (elements_.is_cluster(links_.source[j])) continue;
      const float F = static_cast<float>(hits[j - begin]) / static_cast<float>(m * m);
      if (F != links_.F[j]) ++changed[i];
      links_.F[j] = F;
    }
  });
  uint64_t total = 0;
  for (const uint64_t c : changed) total += c;
  return total;
}

}  // namespace hrad
