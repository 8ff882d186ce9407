// The hierarchy's store: its construction, the end of every refinement round (the elements
// renumbered by patch, the links grouped by receiver), the leaves' shares derived from the
// links, and the whole build up to a first solve. The steps live one a file: prepare.cpp,
// refine.cpp and the pass steps it names.
#include "hierarchy/hierarchy.h"

#include <algorithm>
#include <memory>
#include <vector>

#include "util/check.h"
#include "util/timer.h"

namespace hrad {

Hierarchy::Hierarchy(const Scene& scene, const RefineParams& params)
    : scene_(scene), params_(params) {
  HRAD_CHECK(params_.oracle != nullptr);
  HRAD_CHECK_GT(params_.quadrature, 0);
  HRAD_CHECK_GE(params_.rays, 0);
  visibility_ = std::make_unique<Visibility>(scene);
  // Mean emitted radiosity: the scale that makes the radiosity oracles' eps dimensionless.
  RGB emitted = RGB::Zero();
  double area = 0;
  for (const Patch& p : scene.patches) {
    emitted += p.E * p.poly.area;
    area += p.poly.area;
  }
  const double scale = area > 0 ? emitted.maxCoeff() / area : 0;
  B_scale_ = scale > 0 ? scale : 1;
  area_scale_ = area > 0 ? area : 1;
}

Hierarchy::~Hierarchy() = default;
Hierarchy::Hierarchy(Hierarchy&&) noexcept = default;

void Hierarchy::pull_clusters() { hrad::pull_clusters(elements_, params_.clustering, B, B_lobe); }

uint64_t Hierarchy::build() {
  prepare();
  link();
  trace_visibility();
  const uint64_t refined = refine_initial();
  compute_shares();
  return refined;
}

void Hierarchy::finish_round() {
  Stopwatch refinement;
  const std::vector<uint32_t> old_to_new =
      renumber_by_patch(elements_, scene_.patches.size(), ranges_);
  std::vector<RGB> B_new(B.size());
  for (size_t e = 0; e < B.size(); ++e) B_new[old_to_new[e]] = B[e];
  B.swap(B_new);
  pull_clusters();
  links_.renumber(old_to_new);
  for (uint32_t& e : hidden_.receiver) e = old_to_new[e];
  for (uint32_t& e : hidden_.source) e = old_to_new[e];
  links_.group_by_receiver(elements_.size());
  counters_.seconds_refinement += refinement.seconds();
  shares_stale_ = params_.leaf_shares;
}

void Hierarchy::compute_shares() {
  HRAD_CHECK(step_ == Step::refined);
  if (!shares_stale_) return;
  shares_ = leaf_shares(elements_, links_, ranges_);
  counters_.seconds_shares += shares_.seconds;
  shares_stale_ = false;
}

int Hierarchy::max_depth() const {
  int d = 0;
  for (uint8_t l : elements_.level) d = std::max(d, static_cast<int>(l));
  return d;
}

size_t Hierarchy::leaves() const {
  size_t n = 0;
  for (uint32_t e = 0; e < elements_.size(); ++e) n += elements_.is_leaf(e);
  return n;
}

}  // namespace hrad
