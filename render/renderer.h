// Rendering a radiosity solution: Embree primary rays from a pinhole camera, several jittered
// samples a pixel, each showing the reconstructed radiance L = B / pi of the front face it
// hits (an emitter's B already holds its E, so it shows E/pi plus what it reflects). Back
// faces and misses are black: surfaces are one-sided.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "kernels/visibility.h"
#include "render/camera.h"
#include "render/image.h"
#include "render/reconstruction.h"
#include "solvers/final_gather.h"
#include "util/progress.h"

namespace hrad {

struct RenderOptions {
  int spp = 16;  // samples a pixel
  Shading shading = Shading::smooth;
  bool layers = false;  // element id, level and patch id at pixel centres
  uint64_t seed = 1;
  ProgressCallback progress;  // the rows' percentage, if set
  // --view-gather pixels (render/view_gather.h): each sample shows the final gather at its hit
  // point instead of the reconstruction (shading is then not used); null: the reconstruction.
  const PointGather* gather = nullptr;
};

// The sample positions inside pixel (x, y), in pixels: N-rooks (one sample per row and per
// column of an spp x spp grid of the pixel), jittered, from a stream named by the seed and the
// pixel, so every thread count gives the same image.
std::vector<std::array<double, 2>> pixel_samples(uint64_t seed, int x, int y, int spp);

// What one camera ray sees: the front-facing patch and leaf it hits (-1 if none) and L.
struct Sample {
  int patch = -1, leaf = -1;
  Vec3 point = Vec3::Zero();
  RGB L = RGB::Zero();
};
Sample trace(const Visibility& visibility, const Reconstruction& reconstruction, const Ray& ray,
             Shading shading);

// With options.gather, what the samples' gather cost goes to *gathered (if given): its points,
// links, rays and the wall seconds of the gather passes.
Image render(const Visibility& visibility, const Reconstruction& reconstruction,
             const PinholeCamera& camera, const RenderOptions& options,
             FinalGatherStats* gathered = nullptr);

}  // namespace hrad
