// Internal to refinement, not part of the hierarchy's interface: what the steps of one
// refinement pass (Hierarchy::refine, refine.cpp) hand each other, and the helpers they share.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "hierarchy/hierarchy.h"
#include "util/bulk_array.h"

namespace hrad {

// Enough work per task to amortise scheduling, small enough to balance two cores.
constexpr size_t kRefineGrain = 64;

template <class Body>
void parallel_over(size_t n, const Body& body) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kRefineGrain),
                    [&](const tbb::blocked_range<size_t>& range) {
                      for (size_t i = range.begin(); i != range.end(); ++i) body(i);
                    });
}

// The markers in a candidate's factor slot (Hierarchy::Pass::F) for a kept candidate that
// becomes no link: nothing to carry (its rays all blocked, or no surface of one end facing the
// other: dropped); a cluster link the far field does not hold for, kept by a budget (counted,
// carries nothing); wholly hidden to its rays where an end can still split, which goes to
// Hierarchy::hidden_ for the next round (the first round's, refine_again).
constexpr float kNothingCarried = -1.f;
constexpr float kUnresolved = -2.f;
constexpr float kHiddenKept = -3.f;
// A link kept by the clusters' pass without its factor (Hierarchy::clusters_only_).
constexpr float kDeferred = -4.f;

// The two ends of r <- s in the order a pair's draws take them, the end of the smaller element
// key first, and the draws' key, so that both directions of a pair draw the same rays and
// points; forward: r first.
struct KeyOrdered {
  uint32_t a, b;
  bool forward;
  uint64_t key;
};
inline KeyOrdered key_ordered(const Elements& el, uint64_t seed, uint32_t r, uint32_t s) {
  const bool forward = el.key(r) <= el.key(s);
  const uint32_t a = forward ? r : s, b = forward ? s : r;
  return {a, b, forward, pair_key(seed, el.key(a), el.key(b))};
}

// The same for r <- s and s <- r: a pair's key in the sorts that find both directions.
inline uint64_t unordered_pair(uint32_t r, uint32_t s) {
  return (static_cast<uint64_t>(std::min(r, s)) << 32) | std::max(r, s);
}

// Near compared with their sizes, where the point kernel varies across the pair (the contour
// rule's pairs); the pair passing through each other keeps the cheap rules (link_factors.cpp).
bool near_pair(const Polygon& r, const Polygon& s);

// Per candidate of one pass, each array written by the step that first needs it and read by
// the steps after it. The first six are kept from pass to pass (resized); partner, F_open and
// V_traced are the pass's own (Hierarchy::refine releases them at its end).
struct Hierarchy::Pass {
  BulkVector<Refinement> action;     // the oracle's answer; keep where a budget stopped it
  BulkVector<float> G;               // the oracle's geometric part (Links::G; -1: none)
  BulkVector<uint32_t> split;        // the candidates refined, in candidate order
  BulkVector<uint8_t> child_mask;    // per split: which of its child pairs face each other
  BulkVector<float> F;               // a kept candidate's factor, or a marker above
  BulkVector<uint32_t> evaluations;  // point factors its factor took (0: by reciprocity)
  BulkVector<uint32_t> partner;      // the pair's other direction kept here (kNoElement: none)
  // The factor computed here (of a pair, the candidate with r < s): a surface pair's
  // unoccluded, a cluster link's occluded; and the visible fraction of a cluster link kept.
  BulkVector<float> F_open;
  BulkVector<float> V_traced;
};

}  // namespace hrad
