// Budgets in refinement: the memory estimate a budget is checked by, and the pass step that
// makes the oracle's splits in candidate order while every budget holds.
#include "hierarchy/budget.h"

#include <algorithm>
#include <string>
#include <utility>

#include "hierarchy/hierarchy.h"
#include "hierarchy/refine_pass.h"

namespace hrad {

const size_t kRefineBytesPerElement = sizeof(Polygon) + 3 * sizeof(uint32_t) + sizeof(uint8_t) +
                                      sizeof(uint64_t)         // Elements
                                      + 2 * sizeof(RGB)        // B and its renumbered copy
                                      + sizeof(float)          // B_peak_
                                      + 2 * sizeof(RGB)        // the solvers' H and H_total
                                      + 2 * sizeof(uint32_t);  // receiver_begin, old_to_new
// A candidate costs its slot, the oracle's answer, form factor, geometric measure, evaluation
// count, its slot in the next pass, the reciprocity pass's partner, pair key, unoccluded factor
// and traced visible fraction, and its index in the visibility pass's order (trace_candidates,
// while the pass's arrays still stand; counted at 4 bytes, though a surface pair's (pair,
// candidate) record takes 16 there); a split costs its index and its child pairs' mask, and
// adds three links to the projection, so a link carries a third of that. It holds a link's old
// and new arrays both, so the budget charges it once a link, at the larger of a round's old and
// new counts (charging the sum counted the arrays twice: the 10^5-face hall stopped at
// max_memory with an estimate of 8 GiB and a measured peak of 3.2 GB; charging every candidate
// four child pairs stopped it again once candidates grew by a float).
constexpr size_t kRefineBytesPerCandidate = 2 * sizeof(uint32_t) + 3 * sizeof(float);
const size_t kRefineBytesPerLink = 2 * Links::kBytesPerLink + 2 * kRefineBytesPerCandidate +
                                   sizeof(Refinement) + 2 * sizeof(float) + sizeof(uint32_t) +
                                   sizeof(uint32_t) + sizeof(std::pair<uint64_t, uint32_t>) +
                                   sizeof(float) + sizeof(float) + sizeof(uint32_t) +
                                   (sizeof(uint32_t) + sizeof(uint8_t) + 2) / 3;

size_t refinement_memory_bytes(size_t elements, size_t links) {
  return elements * kRefineBytesPerElement + links * kRefineBytesPerLink;
}

size_t Hierarchy::estimated_bytes(size_t elements, size_t links) const {
  return refinement_memory_bytes(elements, std::max(links, links_.size())) + hidden_.bytes();
}

uint64_t Hierarchy::split_within_budget(const Candidates& candidates, size_t out_links,
                                        Pass& pass) {
  static_assert(sizeof(Candidate) == kRefineBytesPerCandidate, "the budget's candidate size");
  const RefineBudget& budget = params_.budget;
  std::string& stop = counters_.stopped_by;
  BulkVector<Refinement>& action = pass.action;
  const size_t n = candidates.size();
  uint64_t refined = 0;
  // Splits in candidate order, so element indices follow from the input alone. A budget is
  // checked before each refinement with the links projected from this pass: the finished
  // ones, one for each candidate, and each split's children in place of its candidate. A
  // surface pair the rays found wholly hidden (V = 0) is dropped if kept, so its slot is not
  // counted: at 10^6 faces counting it, and three more links for every split, took the
  // projection to 18 GiB where the process peaked at 10 GB. Once a budget is reached every
  // later candidate is kept, so the budget stops refinement at the same link in every run
  // (the time limit aside).
  size_t projected_links = out_links;
  for (size_t i = 0; i < n; ++i) projected_links += candidates[i].V > 0 ? 1 : 0;
  if (stop.empty() && budget.out_of_time()) stop = "time_limit";
  for (size_t i = 0; i < n; ++i) {
    if (action[i] == Refinement::keep) continue;
    const uint32_t e = action[i] == Refinement::split_receiver ? candidates[i].r : candidates[i].s;
    // Its children (a cluster's two, a surface's four, four at most for a cluster's link to
    // itself) in place of its own slot, if that was counted.
    const size_t num_kids = elements_.is_cluster(e) && candidates[i].r != candidates[i].s ? 2 : 4;
    const size_t added = num_kids - (candidates[i].V > 0 ? 1 : 0);
    if (stop.empty()) {
      const size_t new_elements = elements_.size() + (elements_.is_leaf(e) ? 4 : 0);
      const size_t links_after = projected_links + added;
      if (budget.max_links > 0 && links_after > budget.max_links) {
        stop = "max_links";
      } else if (budget.max_elements > 0 && new_elements > budget.max_elements) {
        stop = "max_elements";
      } else if (budget.max_memory > 0 &&
                 estimated_bytes(new_elements, links_after) > budget.max_memory) {
        stop = "max_memory";
      } else if ((i & 1023) == 1023 && budget.out_of_time()) {
        stop = "time_limit";
      }
    }
    if (!stop.empty()) {
      action[i] = Refinement::keep;
      continue;
    }
    projected_links += added;
    ++refined;
    if (!elements_.is_leaf(e)) continue;
    elements_.split(e);
    const RGB parent_B = B[e];  // push_back may move B
    const float parent_peak = B_peak_[e];
    for (int k = 0; k < 4; ++k) B.push_back(parent_B);
    B_peak_.insert(B_peak_.end(), 4, parent_peak);
    ++counters_.splits;
  }

  counters_.peak_estimated_bytes = std::max<uint64_t>(
      counters_.peak_estimated_bytes, estimated_bytes(elements_.size(), projected_links));
  pass.split.clear();
  for (size_t i = 0; i < n; ++i) {
    if (action[i] != Refinement::keep) pass.split.push_back(static_cast<uint32_t>(i));
  }
  return refined;
}

}  // namespace hrad
