// Push-pull (Hanrahan, Salzman and Aupperle 1991, section 5): irradiance gathered at an
// element applies to all of its descendants; leaves take E + rho (gathered here and above);
// every inner element takes the area-weighted average of its children.
//
// The gather stores H, the irradiance sum_s F_rs B_s at each element's own level; rho is one
// per patch, so pushing H and applying rho at the leaves is push-pull with the gathered
// radiosity rho H (docs/design.md, "Hierarchy"). Works on one patch's range (see
// renumber_by_patch), parents first.
#pragma once

#include <vector>

#include "hierarchy/element.h"
#include "scene/scene.h"

namespace hrad {

// Sums over a patch's leaves, for the stopping test and the power balance.
struct LeafSums {
  double area_B = 0;       // sum over leaves and channels of A |B|
  double area_change = 0;  // sum over leaves and channels of A |B_new - B_old|
  double max_B = 0;        // largest channel of a leaf's new B
};

// Pushes H down the patch's tree (H_total: H at the element and all its ancestors, plus H_in,
// what the clusters above the patch hand down), sets leaves to E + rho H_total and pulls
// area-weighted averages up into B.
// scale: null, or one factor per element by which a leaf's H_total is multiplied before it is
// used (the solvers' contraction guard, GatherState::leaf_scale).
LeafSums push_pull(const Elements& elements, const PatchRanges& ranges, uint32_t patch,
                   const RGB& E, const RGB& rho, const std::vector<RGB>& H,
                   std::vector<RGB>& H_total, std::vector<RGB>& B,
                   const RGB& H_in = RGB::Zero(), const float* scale = nullptr);

// X_total = X at the element plus X at all its ancestors (plus X_in), over the patch's tree.
void push(const Elements& elements, const PatchRanges& ranges, uint32_t patch,
          const std::vector<RGB>& X, std::vector<RGB>& X_total,
          const RGB& X_in = RGB::Zero());

// Pulls area-weighted averages of X up the patch's tree from its leaves.
void pull(const Elements& elements, const PatchRanges& ranges, uint32_t patch,
          std::vector<RGB>& X);

// The same push-pull for every patch, in parallel; sums added in patch order. H_in: what the
// clusters hand down to each patch (one entry a patch), or empty for nothing.
LeafSums push_pull_all(const Scene& scene, const Elements& elements, const PatchRanges& ranges,
                       const std::vector<RGB>& H, std::vector<RGB>& H_total,
                       std::vector<RGB>& B, const std::vector<RGB>& H_in = {},
                       const float* scale = nullptr);

}  // namespace hrad
