// The evaluation points every method and every reference is measured at (docs/design.md,
// "Experiments and references"): for each patch a deterministic stratified set, the count
// proportional to area with a minimum per patch. Each point stands for an equal share of its
// patch's area, so area-weighted errors are sums over the points.
#pragma once

#include <cstdint>
#include <vector>

#include "kernels/sampling.h"  // sample_polygon, the map the points are drawn by
#include "scene/scene.h"

namespace hrad {

// The seed of the evaluation points: fixed, so that references made with different --seed
// values (and every solution compared to them) share one set of points.
constexpr uint64_t kEvaluationPointSeed = 0x6576616cull;  // "eval"

// The defaults of `hrad reference`'s --points and --min-points.
constexpr int kEvaluationPoints = 4096;
constexpr int kMinPointsPerPatch = 16;

struct EvaluationPointOptions {
  int total = kEvaluationPoints;           // points over the whole scene, shared out by area
  int min_per_patch = kMinPointsPerPatch;  // a patch never gets fewer, however small
  uint64_t seed = kEvaluationPointSeed;
};

struct EvaluationPoints {
  std::vector<int32_t> patch;  // index into Scene::patches
  std::vector<Vec3> position;  // on the patch
  std::vector<double> weight;  // patch area / points on that patch
  size_t size() const { return patch.size(); }
};

// Points on a patch of area `area` in a scene of total area `total_area`:
// max(min_per_patch, round(total * area / total_area)).
int points_on_patch(double area, double total_area, const EvaluationPointOptions& options);

// Patches in scene order; on each, k points in k cells of equal area (rows of nearly equal
// counts, the row count chosen for cells of nearly square shape), jittered from a stream
// keyed by the seed and the patch index.
EvaluationPoints make_evaluation_points(const Scene& scene, const EvaluationPointOptions& options);

}  // namespace hrad
