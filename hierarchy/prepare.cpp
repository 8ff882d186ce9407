// Preparing a scene's hierarchy, before any link: the patches no light can reach, the elements
// (the cluster tree over the lit patches and every patch's quadtree root) with B = E, and each
// patch's exposure in the oriented clusters above it. Each a step of its own, in this order
// (HierarchicalSolver::prepare).
#include "hierarchy/hierarchy.h"
#include "kernels/random.h"
#include "kernels/sampling.h"
#include "util/check.h"
#include "util/timer.h"

namespace hrad {

void Hierarchy::find_dark_patches() {
  HRAD_CHECK(step_ == Step::created);
  Stopwatch watch;
  lit_.assign(scene_.patches.size(), 1);
  // Without visibility (rays 0) every pair is unoccluded, so nothing is dark either.
  if (params_.dark_rays > 0 && params_.rays > 0) {
    lit_ = lit_patches(scene_, *visibility_, params_.dark_rays,
                       hash_combine(params_.seed, 0x6461726bull));
    for (size_t p = 0; p < scene_.patches.size(); ++p) {
      if (lit_[p]) continue;
      ++counters_.dark_patches;
      counters_.dark_area += scene_.patches[p].poly.area;
    }
  }
  counters_.seconds_clusters += watch.seconds();
  step_ = Step::dark_patches;
}

void Hierarchy::build_clusters() {
  HRAD_CHECK(step_ == Step::dark_patches);
  Stopwatch watch;
  build_nodes(scene_, params_.clustering, elements_, &lit_);
  const uint32_t num_clusters = static_cast<uint32_t>(elements_.num_clusters());
  B.assign(elements_.size(), RGB::Zero());
  for (uint32_t p = 0; p < scene_.patches.size(); ++p) B[num_clusters + p] = scene_.patches[p].E;
  pull_clusters();
  ranges_.begin.resize(scene_.patches.size() + 1);
  for (uint32_t p = 0; p <= scene_.patches.size(); ++p) ranges_.begin[p] = num_clusters + p;
  counters_.seconds_clusters += watch.seconds();
  step_ = Step::clusters;
}

void Hierarchy::measure_exposure() {
  HRAD_CHECK(step_ == Step::clusters);
  Stopwatch watch;
  if (params_.clustering == Clustering::oriented && params_.exposure_rays > 0 && params_.rays > 0) {
    compute_cluster_exposure(scene_, *visibility_, elements_, params_.exposure_rays,
                             hash_combine(params_.seed, 0x6578706full));
    // A cluster's lobe radiosities weigh its patches by their exposure (pull_clusters).
    pull_clusters();
  }
  counters_.seconds_clusters += watch.seconds();
  step_ = Step::exposure;
}

void Hierarchy::prepare() {
  find_dark_patches();
  build_clusters();
  measure_exposure();
}

}  // namespace hrad
