#include "render/renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <mutex>
#include <numeric>

#include "kernels/random.h"
#include "render/view_gather.h"
#include "util/timer.h"
#include "util/check.h"

namespace hrad {

std::vector<std::array<double, 2>> pixel_samples(uint64_t seed, int x, int y, int spp) {
  HRAD_CHECK_GT(spp, 0);
  Rng rng(hash_combine(hash_combine(mix64(seed) ^ 0x70697865ull, static_cast<uint64_t>(x)),
                       static_cast<uint64_t>(y)));
  std::vector<int> column(spp);
  std::iota(column.begin(), column.end(), 0);
  for (int i = spp - 1; i > 0; --i) {
    const int j = static_cast<int>(rng.uniform() * (i + 1));
    std::swap(column[i], column[std::min(j, i)]);
  }
  std::vector<std::array<double, 2>> s(spp);
  for (int k = 0; k < spp; ++k) {
    s[k] = {x + (k + rng.uniform()) / spp, y + (column[k] + rng.uniform()) / spp};
  }
  return s;
}

Sample trace(const Visibility& visibility, const Reconstruction& reconstruction, const Ray& ray,
             Shading shading) {
  Sample s;
  const auto hit = visibility.intersect(ray.origin, ray.dir);
  if (!hit) return s;
  const Patch& patch = reconstruction.scene().patches[hit->patch];
  if (ray.dir.dot(patch.poly.normal) >= 0) return s;  // a back face: nothing leaves it
  const int leaf = reconstruction.find_leaf(hit->patch, hit->point);
  if (leaf < 0) return s;
  s.patch = hit->patch;
  s.leaf = leaf;
  s.point = hit->point;
  s.L = reconstruction.radiosity(leaf, hit->point, shading) / kPi;
  return s;
}

namespace {

// The camera samples of rows [y0, y1) gathered at their hit points (RenderOptions::gather):
// the hits traced first, then gathered in a pass of its own, which is what `seconds` times.
void gather_rows(const Visibility& visibility, const Reconstruction& reconstruction,
                 const PinholeCamera& camera, const RenderOptions& options, int y0, int y1,
                 std::vector<RGB>& pixel_L, FinalGatherStats& stats) {
  const int w = camera.width(), spp = options.spp;
  const size_t first = static_cast<size_t>(y0) * w, count = static_cast<size_t>(y1 - y0) * w;
  std::vector<Sample> hit(count * spp);
  tbb::parallel_for(size_t(0), count, [&](size_t i) {
    enable_ftz_daz();
    const int x = static_cast<int>((first + i) % w), y = static_cast<int>((first + i) / w);
    const auto samples = pixel_samples(options.seed, x, y, spp);
    for (int k = 0; k < spp; ++k) {
      hit[i * spp + k] = trace(visibility, reconstruction, camera.ray(samples[k][0], samples[k][1]),
                               Shading::flat);
    }
  });
  const Stopwatch time;
  const Hierarchy& h = options.gather->hierarchy();
  const uint64_t rays_before = h.visibility().rays();
  std::vector<GatherCounts> counts(count);
  tbb::parallel_for(size_t(0), count, [&](size_t i) {
    enable_ftz_daz();
    RGB sum = RGB::Zero();
    for (int k = 0; k < spp; ++k) {
      const Sample& s = hit[i * spp + k];
      if (s.patch < 0) continue;
      // Onto the patch's plane: a single-precision hit lies a little off it.
      const Polygon& poly = reconstruction.scene().patches[s.patch].poly;
      const Vec3 x = s.point - poly.normal * poly.normal.dot(s.point - poly.centroid);
      const uint64_t key = kPixelKeyBit | ((first + i) * spp + k);
      sum += options.gather->at(key, static_cast<uint32_t>(s.patch), x, counts[i]) / kPi;
    }
    pixel_L[first + i] = sum / spp;
  });
  for (size_t i = 0; i < count; ++i) {
    for (int k = 0; k < spp; ++k) stats.points += hit[i * spp + k].patch >= 0 ? 1 : 0;
    stats.surface_links += counts[i].surface;
    stats.cluster_links += counts[i].cluster;
    stats.sources_opened += counts[i].opened;
  }
  stats.rays += h.visibility().rays() - rays_before;
  stats.seconds += time.seconds();
}

}  // namespace

Image render(const Visibility& visibility, const Reconstruction& reconstruction,
             const PinholeCamera& camera, const RenderOptions& options,
             FinalGatherStats* gathered) {
  const int w = camera.width(), h = camera.height();
  Image image(w, h, options.layers);
  const LeafMesh& leaves = reconstruction.leaves();
  Progress progress("rendering " + std::to_string(w) + "x" + std::to_string(h) + ", " +
                        std::to_string(options.spp) + " spp" +
                        (options.gather ? ", gathered at every sample" : ""),
                    h, options.progress);
  // With the gather, the pixels' radiance first, in blocks of rows (the hits of a block held
  // at once, not the image's).
  std::vector<RGB> pixel_L;
  FinalGatherStats stats;
  if (options.gather) {
    pixel_L.assign(static_cast<size_t>(w) * h, RGB::Zero());
    const int block = std::max(1, (1 << 16) / std::max(1, w * options.spp));
    for (int y0 = 0; y0 < h; y0 += block) {
      const int y1 = std::min(h, y0 + block);
      gather_rows(visibility, reconstruction, camera, options, y0, y1, pixel_L, stats);
      for (int y = y0; y < y1; ++y) progress.advance();
    }
    if (gathered) *gathered = stats;
  }
  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
    enable_ftz_daz();
    for (int y = rows.begin(); y < rows.end(); ++y) {
      for (int x = 0; x < w; ++x) {
        RGB L = RGB::Zero();
        if (options.gather) {
          L = pixel_L[static_cast<size_t>(y) * w + x];
        } else {
          for (const auto& p : pixel_samples(options.seed, x, y, options.spp)) {
            L += trace(visibility, reconstruction, camera.ray(p[0], p[1]), options.shading).L;
          }
          L /= options.spp;
        }
        float* px = image.at(x, y);
        for (int k = 0; k < 3; ++k) px[k] = static_cast<float>(L[k]);
        if (options.layers) {
          const Sample c =
              trace(visibility, reconstruction, camera.ray(x + 0.5, y + 0.5), Shading::flat);
          if (c.leaf >= 0) {
            const size_t i = static_cast<size_t>(y) * w + x;
            image.element_id[i] = static_cast<uint32_t>(leaves.id[c.leaf]);
            image.element_level[i] = static_cast<uint32_t>(leaves.level[c.leaf]);
            image.patch_id[i] = static_cast<uint32_t>(c.patch);
          }
        }
      }
      if (!options.gather) progress.advance();
    }
  });
  return image;
}

}  // namespace hrad
