// Visibility in refinement: a link's visible fraction by rays between its two elements, the
// pass that traces it for every candidate (each surface pair once for its two directions), and
// the step that traces the initial links.
#include "hierarchy/link_visibility.h"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "hierarchy/hierarchy.h"
#include "hierarchy/refine_pass.h"
#include "kernels/random.h"
#include "util/timer.h"

namespace hrad {

double hidden_visible_bound(int rays) { return 1 - std::pow(0.05, 1.0 / std::max(1, rays)); }

double link_visibility(const Visibility& visibility, const Polygon& r, const Polygon& s, int rays,
                       uint64_t key) {
  // Only point pairs in front of each other exchange light (the point factor is zero for the
  // rest), so only they may count: a block face standing on the floor sees the floor in front
  // of it; the floor behind its plane would add hidden pairs and halve its light.
  const FrontPieces pr = front_pieces(r, s), ps = front_pieces(s, r);
  if (near_pair(r, s)) {
    // Near: the disc-bounded weights of weighted_fraction flatten the kernel where it peaks,
    // at a shared edge or a small gap, and a blocker away from there takes too much of the
    // link (a lamp in its housing, on RenderPark's classroom: the housing's slant to its top
    // had V = 0.08 where 0.87 of the transfer gets through, and the housings lost 0.25% of the
    // emission at one side, 2.8% at two). So the visibility is measured by directions from
    // the smaller piece of each pair (Visibility::kernel_sampled_share), the pairs weighted
    // by their unoccluded transfer A_a F_ab. Every near pair, not only those the disc
    // weights find partly hidden: keeping their 1 where they see no blocker and re-tracing
    // the rest biased V up (RenderPark's cube, clustered, created 0.50% of the emission).
    double seen = 0, transfer = 0;
    bool sampled = true;
    for (int i = 0; i < pr.count && sampled; ++i) {
      for (int j = 0; j < ps.count && sampled; ++j) {
        const bool r_smaller = pr.p[i].area <= ps.p[j].area;
        const Polygon& a = r_smaller ? pr.p[i] : ps.p[j];
        const Polygon& b = r_smaller ? ps.p[j] : pr.p[i];
        const Visibility::KernelShare k =
            visibility.kernel_sampled_share(a, b, rays, hash_combine(key, 3 * i + j + 16));
        // Too few points' directions met b for the share to mean much (a near pair of small
        // factor): the disc-weighted rays below.
        sampled = 2 * k.met >= k.points;
        seen += a.area * k.factor * k.share;
        transfer += a.area * k.factor;
      }
    }
    if (sampled && transfer > 0) return seen / transfer;
  }
  double visible = 0, weight = 0;
  for (int i = 0; i < pr.count; ++i) {
    for (int j = 0; j < ps.count; ++j) {
      const double w = pr.p[i].area * ps.p[j].area;
      visible +=
          w * visibility.weighted_fraction(pr.p[i], ps.p[j], rays, hash_combine(key, 3 * i + j));
      weight += w;
    }
  }
  return weight > 0 ? visible / weight : 0;
}

float Hierarchy::visible_fraction(const Candidate& c) const {
  if (params_.rays == 0) return 1.f;
  // The oracle does not look at a cluster link's visibility (see estimate): it is traced only
  // for a link kept, when its factor is computed.
  if (elements_.is_cluster(c.r) || elements_.is_cluster(c.s)) return 1.f;
  // Visibility between two surfaces does not depend on which receives: traced one way for
  // both directions, so that the pair's two links carry one V (reciprocity A_r F_rs = A_s F_sr
  // holds for their occluded factors too) and trace_candidates can share it.
  const KeyOrdered e = key_ordered(elements_, params_.seed, c.r, c.s);
  return static_cast<float>(
      link_visibility(*visibility_, elements_.poly[e.a], elements_.poly[e.b], params_.rays, e.key));
}

void Hierarchy::trace_candidates(Candidates& candidates) const {
  // Splitting a pair's two links (both directions) in one pass makes the children's pairs in
  // both directions, and each would trace the same rays again. The surface pairs, sorted by
  // their unordered ends, trace once a group: RenderPark's one-sided classroom 64 M -> 43 M
  // rays, the 10^5-face scale hall 990 M -> 817 M. Sorted as (pair, candidate) records, 16
  // bytes a candidate while they last, which the sort reads in sequence (sorting indices by
  // their candidates' pairs read the candidates at random: 2.5% of the 3 x 10^4 hall's time).
  BulkVector<std::pair<uint64_t, uint32_t>> order;
  order.reserve(candidates.size());
  for (size_t i = 0; i < candidates.size(); ++i) {
    Candidate& c = candidates[i];
    if (params_.rays > 0 && !elements_.is_cluster(c.r) && !elements_.is_cluster(c.s)) {
      order.push_back({unordered_pair(c.r, c.s), static_cast<uint32_t>(i)});
    } else {
      c.V = visible_fraction(c);  // 1 without tracing
    }
  }
  tbb::parallel_sort(order.begin(), order.end());  // unique records: the same order always
  parallel_over(order.size(), [&](size_t k) {
    const uint64_t pair = order[k].first;
    if (k > 0 && order[k - 1].first == pair) return;  // its group's first traces it
    const float V = visible_fraction(candidates[order[k].second]);
    for (size_t j = k; j < order.size() && order[j].first == pair; ++j) {
      candidates[order[j].second].V = V;
    }
  });
}

void Hierarchy::trace_visibility() {
  HRAD_CHECK(step_ == Step::linked);
  Stopwatch visibility;
  trace_candidates(initial_);
  counters_.seconds_visibility += visibility.seconds();
  step_ = Step::traced;
}

}  // namespace hrad
