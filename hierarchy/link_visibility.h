// The visible fraction of a link (Hanrahan, Salzman and Aupperle 1991: rays between
// jittered points of the two elements), and the refinement pass that traces it for every
// candidate, once for the two directions of a surface pair (Hierarchy::trace_candidates,
// link_visibility.cpp).
#pragma once

#include <cstdint>

#include "kernels/visibility.h"
#include "scene/geometry.h"

namespace hrad {

// The 95% upper confidence bound on a pair's visible fraction when all of its rays were
// blocked: 1 - 0.05^(1 / rays).
double hidden_visible_bound(int rays);

// The visible fraction of a link between the parts of r and s in front of each other (each of
// r and s clipped by the other's plane): Visibility::kernel_sampled_share from the smaller
// part for a near pair (centroids closer than the sum of the sizes) of factor at least
// Visibility::kMinKernelFactor, else Visibility::weighted_fraction.
double link_visibility(const Visibility& visibility, const Polygon& r, const Polygon& s, int rays,
                       uint64_t key);

}  // namespace hrad
