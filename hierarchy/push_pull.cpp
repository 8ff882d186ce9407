#include "hierarchy/push_pull.h"

#include <tbb/parallel_for.h>

#include <algorithm>

#include "hierarchy/numerical_guard.h"

namespace hrad {

namespace {
// The rounding of a leaf's irradiance, relative to its parts (push_pull).
constexpr double kShareRounding = 1e-9;
}  // namespace

LeafSums push_pull(const Elements& el, const PatchRanges& ranges, uint32_t patch, const RGB& E,
                   const RGB& rho, const std::vector<RGB>& H, std::vector<RGB>& H_total,
                   std::vector<RGB>& B, const RGB& H_in, const float* scale) {
  LeafSums sums;
  double max_B = 0;
  const uint32_t begin = ranges.root(patch), end = ranges.end(patch);
  // Breadth-first order: a parent's H_total is final before its children read it.
  H_total[begin] = H[begin] + H_in;
  for (uint32_t e = begin; e < end; ++e) {
    if (e != begin) H_total[e] = H[e] + H_total[el.parent[e]];
    if (el.is_leaf(e)) {
      // A leaf's irradiance is >= 0 by construction, but its share of its ancestors' links
      // (hierarchy/leaf_shares.h) cancels part of what they give: a true 0 can come out as
      // -1e-18 (the geometry fuzzer found one), which is rounding, and is taken as 0. A
      // larger negative stays, for check_radiosity and the tests to see.
      if ((H_total[e] < 0).any()) {
        const RGB parts = H[e].abs() + (e != begin ? H_total[el.parent[e]].abs() : H_in.abs());
        for (int c = 0; c < 3; ++c) {
          if (H_total[e][c] < 0 && H_total[e][c] >= -kShareRounding * parts[c]) H_total[e][c] = 0;
        }
      }
      if (scale != nullptr) H_total[e] *= static_cast<double>(scale[e]);
      const RGB b = E + rho * H_total[e];
      check_radiosity(el, e, b, "push-pull: E + rho H at a leaf");
      max_B = std::max(max_B, b.maxCoeff());
      const double A = el.area(e);
      sums.area_change += A * (b - B[e]).abs().sum();
      sums.area_B += A * b.abs().sum();
      B[e] = b;
    }
  }
  pull(el, ranges, patch, B);
  sums.max_B = max_B;
  return sums;
}

void push(const Elements& el, const PatchRanges& ranges, uint32_t patch, const std::vector<RGB>& X,
          std::vector<RGB>& X_total, const RGB& X_in) {
  const uint32_t begin = ranges.root(patch), end = ranges.end(patch);
  X_total[begin] = X[begin] + X_in;
  for (uint32_t e = begin + 1; e < end; ++e) X_total[e] = X[e] + X_total[el.parent[e]];
}

void pull(const Elements& el, const PatchRanges& ranges, uint32_t patch, std::vector<RGB>& X) {
  const uint32_t begin = ranges.root(patch), end = ranges.end(patch);
  // Children follow their parents, so a backward sweep finishes every child first.
  for (uint32_t e = end; e-- > begin;) {
    if (el.is_leaf(e)) continue;
    const uint32_t c = el.first_child[e];
    RGB sum = RGB::Zero();
    double area = 0;
    for (uint32_t k = 0; k < 4; ++k) {
      sum += el.area(c + k) * X[c + k];
      area += el.area(c + k);
    }
    X[e] = sum / area;
  }
}

LeafSums push_pull_all(const Scene& scene, const Elements& el, const PatchRanges& ranges,
                       const std::vector<RGB>& H, std::vector<RGB>& H_total, std::vector<RGB>& B,
                       const std::vector<RGB>& H_in, const float* scale) {
  const size_t n = ranges.patches();
  std::vector<LeafSums> per_patch(n);
  tbb::parallel_for(size_t(0), n, [&](size_t p) {
    const Patch& patch = scene.patches[p];
    per_patch[p] = push_pull(el, ranges, static_cast<uint32_t>(p), patch.E, patch.rho, H, H_total,
                             B, H_in.empty() ? RGB(RGB::Zero()) : H_in[p], scale);
  });
  LeafSums total;
  for (const LeafSums& s : per_patch) {
    total.area_B += s.area_B;
    total.area_change += s.area_change;
    total.max_B = std::max(total.max_B, s.max_B);
  }
  return total;
}

}  // namespace hrad
