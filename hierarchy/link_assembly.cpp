// Link assembly in refinement: the last steps of a pass. A split candidate's facing child pairs
// are found, and then, in candidate order, every kept candidate becomes a link (or a hidden link
// kept for the next round, or nothing) and every split one its child pairs, the next pass's
// candidates.
#include <algorithm>
#include <array>
#include <vector>

#include "hierarchy/hierarchy.h"
#include "hierarchy/refine_pass.h"
#include "util/check.h"

namespace hrad {

namespace {

// The split node's children: a surface's four, a cluster's two.
int children_of(const Elements& el, uint32_t e, std::array<uint32_t, 4>& kids_out) {
  if (el.is_cluster(e)) {
    kids_out[0] = el.cluster[e].child[0];
    kids_out[1] = el.cluster[e].child[1];
    return 2;
  }
  for (uint32_t k = 0; k < 4; ++k) kids_out[k] = el.first_child[e] + k;
  return 4;
}

// The child pairs of a split candidate r <- s, split_r: its receiver split, else its source. A
// cluster's link to itself splits at both ends (its children's links to each other and to
// themselves; a patch's root has no link to itself). f(bit, r, s, self) for each child pair,
// in a fixed order, bit its index in that order (four at most).
template <class F>
void for_each_child_pair(const Elements& el, uint32_t cr, uint32_t cs, bool split_r, F&& f) {
  std::array<uint32_t, 4> kids{};
  if (cr == cs) {
    HRAD_CHECK(el.is_cluster(cr));
    const int nk = children_of(el, cr, kids);
    for (int a = 0; a < nk; ++a) {
      for (int b = 0; b < nk; ++b) {
        const uint32_t r = kids[a], s = kids[b];
        if (r == s && !el.is_cluster(r)) continue;
        f(a * nk + b, r, s, r == s);
      }
    }
  } else {
    const int nk = children_of(el, split_r ? cr : cs, kids);
    for (int k = 0; k < nk; ++k) {
      f(k, split_r ? kids[k] : cr, split_r ? cs : kids[k], false);
    }
  }
}

}  // namespace

void Hierarchy::face_child_pairs(const Candidates& candidates, Pass& pass) const {
  // Which child pairs face each other, a bit each: the pairs themselves are made in the
  // assembly (a byte a split here, where a buffer of four candidates, 80 bytes, was filled and
  // copied; with the 4-byte counts and factors of the pass, the 10^5-face hall's peak resident
  // size went from 4.01 to 3.02 x 10^9 bytes).
  const BulkVector<uint32_t>& split = pass.split;
  pass.child_mask.resize(split.size());
  parallel_over(split.size(), [&](size_t k_split) {
    const size_t i = split[k_split];
    const Candidate& c = candidates[i];
    uint8_t mask = 0;
    for_each_child_pair(elements_, c.r, c.s, pass.action[i] == Refinement::split_receiver,
                        [&](int bit, uint32_t r, uint32_t s, bool self) {
                          if (self || nodes_face_each_other(elements_, r, s)) {
                            mask = static_cast<uint8_t>(mask | (1u << bit));
                          }
                        });
    pass.child_mask[k_split] = mask;
  });
}

Hierarchy::Candidates Hierarchy::assemble(const Candidates& candidates, Links& out,
                                          const Pass& pass) {
  const size_t n = candidates.size();
  const BulkVector<Refinement>& action = pass.action;
  const BulkVector<float>& F = pass.F;
  const BulkVector<float>& G = pass.G;
  const BulkVector<float>& V_traced = pass.V_traced;
  const BulkVector<uint32_t>& evaluations = pass.evaluations;
  const BulkVector<uint32_t>& split = pass.split;
  const BulkVector<uint8_t>& child_mask = pass.child_mask;
  // The assembly, in candidate order: a kept candidate becomes a link, a hidden link for
  // the next round or nothing (counted); a split one its facing child pairs. Blocks of
  // candidates of a fixed size count what they add, a scan places them, and they write in
  // parallel; the same links in the same order at any thread count.
  enum Becomes : uint8_t {
    kChildren,
    kUnresolvedLink,
    kHidden,
    kDropped,
    kClusterLink,
    kReciprocalLink,
    kComputedLink,
    kKeptLink,
    kDeferredLink
  };
  const auto becomes = [&](size_t i) {
    const Candidate& c = candidates[i];
    if (action[i] != Refinement::keep) return kChildren;
    if (F[i] == kUnresolved) return kUnresolvedLink;
    if (F[i] == kHiddenKept) return kHidden;
    if (F[i] == kNothingCarried) return kDropped;
    if (F[i] == kDeferred) return kDeferredLink;
    if (c.F >= 0) return kKeptLink;
    if (elements_.is_cluster(c.r) || elements_.is_cluster(c.s)) return kClusterLink;
    return evaluations[i] == 0 ? kReciprocalLink : kComputedLink;
  };
  struct Block {
    size_t links = 0, hidden = 0, next = 0;  // counts; after the scan, the block's first slots
    uint64_t unresolved = 0, dropped = 0, cluster = 0, reciprocal = 0, computed = 0,
             evaluations = 0;
    void add_counters(const Block& k) {
      unresolved += k.unresolved, dropped += k.dropped, cluster += k.cluster;
      reciprocal += k.reciprocal, computed += k.computed, evaluations += k.evaluations;
    }
  };
  constexpr size_t kBlock = size_t{1} << 14;
  std::vector<Block> blocks((n + kBlock - 1) / kBlock);
  // The index in split (and child_mask) of block b's first split.
  const auto first_split = [&](size_t b) {
    return static_cast<size_t>(
        std::lower_bound(split.begin(), split.end(), static_cast<uint32_t>(b * kBlock)) -
        split.begin());
  };
  parallel_over(blocks.size(), [&](size_t b) {
    Block& k = blocks[b];
    size_t k_split = first_split(b);
    for (size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
      switch (becomes(i)) {
        case kChildren:
          k.next += static_cast<size_t>(__builtin_popcount(child_mask[k_split++]));
          break;
        case kUnresolvedLink:
          ++k.unresolved;
          break;
        case kHidden:
          ++k.hidden;
          break;
        case kDropped:
          ++k.dropped;
          break;
        case kClusterLink:
          ++k.cluster, ++k.links;
          break;
        case kReciprocalLink:
          ++k.reciprocal, ++k.links;
          break;
        case kComputedLink:
          ++k.computed, ++k.links;
          k.evaluations += evaluations[i];
          break;
        case kKeptLink:
        case kDeferredLink:
          ++k.links;
          break;
      }
    }
  });
  Block total;
  total.links = out.size();
  total.hidden = hidden_.size();
  for (Block& k : blocks) {
    total.add_counters(k);
    const Block counts = k;
    k.links = total.links, k.hidden = total.hidden, k.next = total.next;
    total.links += counts.links, total.hidden += counts.hidden, total.next += counts.next;
  }
  counters_.unresolved_cluster_links += total.unresolved;
  counters_.occluded_dropped += total.dropped;
  counters_.cluster_links += total.cluster;
  counters_.reciprocal_factors += total.reciprocal;
  counters_.form_factors += total.computed;
  counters_.ff_point_evaluations += total.evaluations;
  counters_.links_created += total.cluster + total.reciprocal + total.computed;
  out.resize(total.links);
  hidden_.resize(total.hidden);
  Candidates next(total.next);
  parallel_over(blocks.size(), [&](size_t b) {
    Block k = blocks[b];
    size_t k_split = first_split(b);
    for (size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
      const Candidate& c = candidates[i];
      switch (becomes(i)) {
        case kChildren: {
          const uint8_t mask = child_mask[k_split++];
          for_each_child_pair(elements_, c.r, c.s, action[i] == Refinement::split_receiver,
                              [&](int bit, uint32_t r, uint32_t s, bool) {
                                if (mask & (1u << bit)) {
                                  next[k.next++] = Candidate{r, s, 0.f, -1.f, -1.f};
                                }
                              });
          break;
        }
        case kHidden:
          hidden_.receiver[k.hidden] = c.r;
          hidden_.source[k.hidden] = c.s;
          hidden_.G[k.hidden++] = G[i];
          break;
        case kUnresolvedLink:
        case kDropped:
          break;
        case kClusterLink:
          out.set(k.links++, c.r, c.s, F[i], V_traced[i], G[i]);
          break;
        case kReciprocalLink:
        case kComputedLink:
        case kKeptLink:
          out.set(k.links++, c.r, c.s, F[i], c.V, G[i]);
          break;
        case kDeferredLink:
          out.set(k.links++, c.r, c.s, -1.f, c.V, -1.f);
          break;
      }
    }
  });
  return next;
}

}  // namespace hrad
