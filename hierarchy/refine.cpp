// Refinement rounds (Hanrahan, Salzman and Aupperle 1991, section 5): the initial links and
// their refinement at B = E, the multigridding rounds that judge every link again by the
// solved radiosity, and the pass loop each round runs, breadth-first over candidate links:
//
//   decide_all            the oracle's answer for every candidate            (decide.cpp)
//   split_within_budget   the splits, in candidate order, while budgets hold (budget.cpp)
//   pair_reciprocal       both directions of a pair kept in the pass         (link_factors.cpp)
//   compute_factors       the kept candidates' form factors                  (link_factors.cpp)
//   take_reciprocal_factors   the other direction's, by reciprocity         (link_factors.cpp)
//   face_child_pairs      the split candidates' facing child pairs           (link_assembly.cpp)
//   assemble              links, hidden links and the next candidates        (link_assembly.cpp)
//   trace_candidates      the next candidates' visible fractions             (link_visibility.cpp)
#include <tbb/parallel_for.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

#include "hierarchy/hierarchy.h"
#include "hierarchy/refine_pass.h"
#include "util/check.h"
#include "util/timer.h"

namespace hrad {

void Hierarchy::link() {
  HRAD_CHECK(step_ == Step::exposure);
  HRAD_CHECK_EQ(links_.size(), 0u);
  Stopwatch linking;
  Candidates& candidates = initial_;
  if (elements_.num_clusters() > 0) {
    candidates.push_back({0, 0, 1.f, -1.f, -1.f});  // the root cluster's link to itself
  } else {
    const uint32_t n = static_cast<uint32_t>(scene_.patches.size());
    // All pairs come before any refinement can stop: refuse a candidate list the budget
    // cannot hold (16 bytes a facing pair, at most n (n - 1) of them) rather than be killed.
    const double pairs = static_cast<double>(n) * (n > 0 ? n - 1 : 0);
    const double bytes = pairs * sizeof(Candidate);
    if (params_.budget.max_memory > 0 && bytes > static_cast<double>(params_.budget.max_memory)) {
      throw std::runtime_error("without clustering the " + std::to_string(n) +
                               " patches need up to " +
                               std::to_string(static_cast<uint64_t>(pairs)) + " initial links (" +
                               std::to_string(static_cast<uint64_t>(bytes / (1 << 20))) +
                               " MiB), beyond the memory budget (max_memory " +
                               std::to_string(params_.budget.max_memory >> 20) +
                               " MiB); use --clustering oriented or isotropic");
    }
    for (uint32_t r = 0; r < n; ++r) {
      if (!lit_[r]) continue;
      for (uint32_t s = 0; s < n; ++s) {
        if (r == s || !lit_[s]) continue;
        if (nodes_face_each_other(elements_, r, s)) candidates.push_back({r, s, 0.f, -1.f, -1.f});
      }
    }
  }
  counters_.seconds_linking += linking.seconds();
  step_ = Step::linked;
}

uint64_t Hierarchy::refine_initial() {
  HRAD_CHECK(step_ == Step::traced);
  Links out;
  // Only an oracle that weighs the radiosity can judge a link differently once it is solved.
  keep_hidden_ = params_.oracle->uses_radiosity();
  uint64_t refined = 0;
  if (elements_.num_clusters() > 0) {
    // The cluster links whose ends are not apart first, down to links the far field holds for
    // or surface pairs, before any surface is refined: a budget then stops the surfaces'
    // refinement with every link carrying what it stands for. In one pass, the surface splits
    // of the early levels took the budget, and the cluster links still overlapping when it was
    // reached carried nothing (the Cornell Box at --oracle f --max-links 20000 lost 24% of its
    // emission). The oracle then judges every link, the surface pairs kept here among them,
    // as it would have in one pass: the same links come of it.
    clusters_only_ = true;
    refined = refine(initial_, out);
    clusters_only_ = false;
    links_ = std::move(out);
    finish_round();
    refined += rerefine(/*judge_hidden=*/false, /*may_stand=*/false);
  } else {
    refined = refine(initial_, out);
    links_ = std::move(out);
    finish_round();
  }
  keep_hidden_ = false;
  initial_ = Candidates();
  step_ = Step::refined;
  return refined;
}

uint64_t Hierarchy::refine_again(const std::vector<uint8_t>* marked) {
  HRAD_CHECK(step_ == Step::refined);
  if (marked != nullptr) {
    HRAD_CHECK_EQ(marked->size(), elements_.size());
    split_receivers_ = *marked;
  }
  const uint64_t refined = rerefine(/*judge_hidden=*/true);
  split_receivers_.clear();
  return refined;
}

uint64_t Hierarchy::refine_into(const std::vector<uint8_t>& marked) {
  HRAD_CHECK(step_ == Step::refined);
  HRAD_CHECK_EQ(marked.size(), elements_.size());
  if (std::find(marked.begin(), marked.end(), 1) == marked.end()) return 0;
  // Children made in the pass are not marked (decide reads only the elements that existed):
  // a marked element's children are judged by the oracle unless marked themselves.
  split_receivers_ = marked;
  const uint64_t refined = rerefine(/*judge_hidden=*/false);
  split_receivers_.clear();
  return refined;
}

uint64_t Hierarchy::rerefine(bool judge_hidden, bool may_stand) {
  // The first round judged every link by the emission alone (B = E), so it kept the links of
  // every source that does not emit, however coarse; those its 16 rays found wholly hidden
  // then carried nothing and were dropped for good, while their visible neighbours were
  // judged again by the solved radiosity and split. So a hidden relation's light was lost with
  // the first rays that missed: the fraction a link's rays see is unbiased, but keeping only
  // its zeros is not. On RenderPark's two-sided classroom, clustered, 2.8% of the emission was
  // lost so (the lamps in their housings see the floor through a narrow opening), and 0.76%
  // of the 10^4-face scale hall's. Judged again here, each stays hidden (dropped now) or is
  // split as the oracle asks, its parts traced anew (after the links, in their order).
  std::vector<uint8_t> hidden_splits(judge_hidden ? hidden_.size() : 0, 0);
  size_t num_hidden_split = 0;
  if (judge_hidden && hidden_.size() > 0) {
    find_peaks();  // decide weighs a source by its peak, as refine will
    parallel_over(hidden_.size(), [&](size_t i) {
      float g = -1.f;
      const Candidate c{hidden_.receiver[i], hidden_.source[i], 0.f, -1.f, hidden_.G[i]};
      hidden_splits[i] = decide(c, g).action != Refinement::keep ? 1 : 0;
    });
    for (uint8_t k : hidden_splits) num_hidden_split += k;
    counters_.hidden_revisited += hidden_.size();
    counters_.hidden_split += num_hidden_split;
    counters_.occluded_dropped += hidden_.size() - num_hidden_split;
  }
  const size_t num_links = links_.size();
  Candidates candidates(num_links + num_hidden_split);
  parallel_over(num_links, [&](size_t i) {
    candidates[i] = {links_.receiver[i], links_.source[i], links_.V[i], links_.F[i], links_.G[i]};
  });
  for (size_t i = 0, k = num_links; i < hidden_splits.size(); ++i) {
    if (hidden_splits[i]) {
      candidates[k++] = {hidden_.receiver[i], hidden_.source[i], 0.f, -1.f, hidden_.G[i]};
    }
  }
  if (judge_hidden) hidden_ = HiddenLinks();
  hidden_splits = std::vector<uint8_t>();
  // The candidates hold every link now: the old arrays go (a fifth of a round's peak).
  std::vector<uint32_t> receiver_begin = std::move(links_.receiver_begin);
  links_ = Links();
  Links out;
  out.reserve(candidates.size());  // a round keeps most links (growing by doubling costs more)
  bool unchanged = false;
  const uint64_t refined = refine(candidates, out, may_stand ? &unchanged : nullptr);
  if (unchanged) {
    // The oracle kept every link as it was: the links stand, in their order and grouping
    // (the hidden ones after them, which a budget kept from splitting, stay dropped).
    links_.reserve(num_links);
    for (size_t i = 0; i < num_links; ++i) {
      const Candidate& c = candidates[i];
      links_.add(c.r, c.s, c.F, c.V, c.G);
    }
    links_.receiver_begin = std::move(receiver_begin);
    return 0;
  }
  links_ = std::move(out);
  finish_round();
  return refined;
}

uint64_t Hierarchy::refine(Candidates& candidates, Links& out, bool* unchanged) {
  uint64_t refined = 0;
  Pass pass;
  find_peaks();
  while (!candidates.empty()) {
    Stopwatch refinement;
    decide_all(candidates, pass);                                  // keep, or split which end
    refined += split_within_budget(candidates, out.size(), pass);  // the splits, in order
    if (unchanged != nullptr && refined == 0) {
      // A round over existing links that splits none would copy them all, in order.
      *unchanged = true;
      return 0;
    }
    unchanged = nullptr;  // only the first pass can leave them so

    pair_reciprocal(candidates, pass);                  // a pair's two directions kept here
    compute_factors(candidates, pass);                  // one factor a pair
    take_reciprocal_factors(candidates, pass);          // the other direction's
    face_child_pairs(candidates, pass);                 // a split's facing child pairs
    Candidates next = assemble(candidates, out, pass);  // links, hidden links, child pairs
    counters_.seconds_refinement += refinement.seconds();

    Stopwatch visibility;
    trace_candidates(next);  // the child pairs' visible fractions
    counters_.seconds_visibility += visibility.seconds();
    candidates.swap(next);
    pass.partner = {};  // the pass's own arrays
    pass.F_open = {};
    pass.V_traced = {};
  }
  return refined;
}

}  // namespace hrad
