// Form factors in refinement: a surface link's unoccluded factor (the receiver average of the
// exact point-to-polygon factor, kernels/form_factor.h), and the pass steps that give every
// kept candidate its factor: the two directions of a pair paired, one factor computed for both
// (a surface pair's integral, a cluster link's draw of point pairs, hierarchy/cluster.h), and
// the other direction's by reciprocity, A_r F_rs = A_s F_sr.
#include "hierarchy/link_factors.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <utility>

#include "hierarchy/hierarchy.h"
#include "hierarchy/numerical_guard.h"
#include "hierarchy/refine_pass.h"
#include "util/check.h"

namespace hrad {

bool near_pair(const Polygon& r, const Polygon& s) {
  const double d = (r.centroid - s.centroid).norm();
  return d < polygon_size(r) + polygon_size(s) && !(straddles(r, s) && straddles(s, r));
}

LinkFF link_form_factor(const Polygon& r, const Polygon& s, int quadrature,
                        const NearTolerance& near) {
  // The point factor is smooth over r, and the fixed rule good, only while s is far compared
  // with the sizes of the two; nearer (a shared edge above all, where the integrand is
  // singular) the fixed rule misses by percents, which a closed scene turns into lost energy.
  // Polygons passing through each other (a modelling error the scene checks warn about) make
  // the integrand singular along a line inside r, where the adaptive rule would spend its whole
  // budget; the fixed rule keeps such a pair cheap, and its error stays on that pair.
  if (!near_pair(r, s)) {
    // Over the smaller polygon, the other direction by reciprocity (A_r F_rs = A_s F_sr): each
    // point factor is at most 1, so both directions stay at most 1. Averaged over the larger,
    // a few nodes close to a small source (a key crossing a keyboard's body, a sliver cut
    // against a chair's leg) gave it a factor whose relative error, times the ratio of the
    // areas, made the small element's factor to the large one 12.85 (F_rs must be <= 1).
    const long n = static_cast<long>(quadrature) * quadrature;
    if (r.area <= s.area) return {average_point_ff(r, s, quadrature), n};
    return {average_point_ff(s, r, quadrature) * s.area / r.area, n};
  }
  // The double contour integral, not the area rule: at a shared edge or a small gap the area
  // rule needs cells at the gap's scale over a whole polygon (the faces of a thin plate 5 mm
  // apart: 5 x 10^5 point factors, against about 2,000 closed-form line integrals; on
  // RenderPark's classroom the near pairs took 98% of a solve's point factors). Trying the
  // area rule first within a budget of 256 point factors (unit squares a unit apart take 189)
  // made the classroom twice as slow: most near pairs need more.
  const AreaFF a = contour_form_factor(r, s, near.rel, near.abs, near.max_evaluations);
  return {a.F, a.evaluations};
}

void Hierarchy::pair_reciprocal(const Candidates& candidates, Pass& pass) const {
  const size_t n = candidates.size();
  // Reciprocity, A_r F_rs = A_s F_sr: where both directions of a pair are kept in this pass,
  // one integral serves both (near pairs cost thousands of evaluations each), and one draw of
  // a cluster link's point pairs (its factor and visibility are those of the unordered pair).
  BulkVector<uint32_t>& partner = pass.partner;
  partner.resize(n);
  parallel_over(n, [&](size_t i) { partner[i] = kNoElement; });
  if (clusters_only_) return;  // the clusters' pass computes no factor
  BulkVector<std::pair<uint64_t, uint32_t>> pairs;
  pairs.reserve(n);  // address space: only the pages written are resident
  for (size_t i = 0; i < n; ++i) {
    const Candidate& c = candidates[i];
    if (pass.action[i] != Refinement::keep || c.V <= 0 || c.F >= 0) continue;
    pairs.push_back({unordered_pair(c.r, c.s), static_cast<uint32_t>(i)});
  }
  // Each (pair, candidate) is unique, so the order is total at any thread count.
  tbb::parallel_sort(pairs.begin(), pairs.end());
  // A pair has at most two candidates (its two directions): each run of equal pairs is
  // matched at its first element, in parallel (the writes are to distinct candidates).
  parallel_over(pairs.size() > 0 ? pairs.size() - 1 : 0, [&](size_t k) {
    if (pairs[k].first != pairs[k + 1].first) return;
    if (k > 0 && pairs[k - 1].first == pairs[k].first) return;
    partner[pairs[k].second] = pairs[k + 1].second;
    partner[pairs[k + 1].second] = pairs[k].second;
  });
}

void Hierarchy::compute_factors(const Candidates& candidates, Pass& pass) {
  const size_t n = candidates.size();
  BulkVector<float>& F = pass.F;
  BulkVector<uint32_t>& evaluations = pass.evaluations;
  BulkVector<float>& F_open = pass.F_open;
  BulkVector<float>& V_traced = pass.V_traced;
  F.resize(n);
  evaluations.resize(n);
  F_open.resize(n);
  V_traced.resize(n);
  const int q = params_.quadrature;
  // Per thread, each on a cache line of its own (a shared atomic is contended a link).
  struct alignas(64) Nanoseconds {
    uint64_t n = 0;
  };
  tbb::enumerable_thread_specific<Nanoseconds> cluster_visibility_ns;
  // A cluster link's factor and visible fraction from one draw of point pairs between its ends
  // (cluster_link_samples), or a marker where it carries nothing.
  const auto cluster_factor = [&](size_t i, const Candidate& c) {
    const bool unresolved =
        cluster_link_must_split(elements_, c.r, c.s, params_.cluster_separation);
    // Drawn from the end of the smaller key, as a surface pair's rays (visible_fraction):
    // the factor of the other direction follows by reciprocity.
    const KeyOrdered e = key_ordered(elements_, params_.seed, c.r, c.s);
    const auto t0 = std::chrono::steady_clock::now();
    double f = 0, V = 1;
    bool hidden = false;
    if (unresolved) {
      // A budget kept a link the far field does not hold for: it carries nothing (the
      // light it stands for is lost, counted and warned about). Sampled factors were
      // tried: at 10^6 faces their noise over 13.7 million such links made rho times some
      // leaves' factor sums exceed 1 and the iteration diverged.
      f = 0;
    } else {
      const ClusterLinkSamples samples = cluster_link_samples(
          elements_, params_.clustering, e.a, e.b, kClusterSamples, visibility_.get(),
          std::min(params_.rays, params_.cluster_rays), e.key);
      V = samples.V;
      const double F_rs =
          e.forward ? samples.F : samples.F * elements_.area(e.a) / elements_.area(e.b);
      // The transport hands a cluster's power to its surfaces, and takes a cluster
      // source's radiosity, by the lobes facing the centroids' line (Gatherer): where no
      // surface of an end faces it, nobody could send or take what the pairs' own
      // directions find, and the link carries nothing, as it did before they were used.
      const bool faces = cluster_link_factor(elements_, params_.clustering, e.a, e.b) > 0;
      f = faces ? F_rs * V : 0;
      // Facing, but every ray blocked: hidden as a surface pair can be (a cluster splits).
      hidden = keep_hidden_ && faces && !(V > 0);
    }
    if (params_.rays > 0) {
      cluster_visibility_ns.local().n +=
          static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                    std::chrono::steady_clock::now() - t0)
                                    .count());
    }
    V_traced[i] = static_cast<float>(V);
    check_link_factor(elements_, c.r, c.s, f);
    // No surface of one end faces the other (an oriented cluster's lobes): nothing to carry.
    F[i] = unresolved ? kUnresolved
           : f > 0    ? static_cast<float>(f)
           : hidden   ? kHiddenKept
                      : kNothingCarried;
    F_open[i] = static_cast<float>(f);
    evaluations[i] = 1;
  };
  parallel_over(n, [&](size_t i) {
    const Candidate& c = candidates[i];
    F[i] = kNothingCarried;
    evaluations[i] = 0;
    F_open[i] = -1.f;
    V_traced[i] = -1.f;
    if (pass.action[i] != Refinement::keep) return;
    if (clusters_only_) {
      // Judged in the pass that follows, as it would have been here: with what it had when
      // it was made (no factor, and a cluster link no traced visibility).
      F[i] = kDeferred;
      return;
    }
    if (c.V <= 0) {
      // Fully hidden as far as its rays tell: it carries nothing (kept for the next round
      // in the first, where an end can still split: refine_again).
      if (keep_hidden_ && (splittable(c.r) || splittable(c.s))) F[i] = kHiddenKept;
      return;
    }
    if (pass.partner[i] != kNoElement && c.r > c.s) return;  // its partner computes it
    if (c.F >= 0) {
      F[i] = c.F;
    } else if (elements_.is_cluster(c.r) || elements_.is_cluster(c.s)) {
      cluster_factor(i, c);
    } else {
      const LinkFF ff = link_form_factor(elements_.poly[c.r], elements_.poly[c.s], q, params_.near);
      check_link_factor(elements_, c.r, c.s, ff.F * c.V);
      F[i] = static_cast<float>(ff.F * c.V);
      F_open[i] = static_cast<float>(ff.F);
      evaluations[i] = static_cast<uint32_t>(
          std::min<long>(ff.evaluations, std::numeric_limits<uint32_t>::max()));
    }
  });
  // Thread seconds, over the threads' count: what the pass spent waiting on rays.
  uint64_t cluster_ns = 0;
  for (const Nanoseconds& t : cluster_visibility_ns) cluster_ns += t.n;
  const double cluster_rays_seconds =
      1e-9 * static_cast<double>(cluster_ns) / std::max(1, tbb::this_task_arena::max_concurrency());
  counters_.seconds_visibility += cluster_rays_seconds;
  counters_.seconds_refinement -= cluster_rays_seconds;
}

void Hierarchy::take_reciprocal_factors(const Candidates& candidates, Pass& pass) const {
  const BulkVector<uint32_t>& partner = pass.partner;
  BulkVector<float>& F = pass.F;
  parallel_over(candidates.size(), [&](size_t i) {
    const Candidate& c = candidates[i];
    if (partner[i] == kNoElement || c.r < c.s) return;
    if (elements_.is_cluster(c.r) || elements_.is_cluster(c.s)) {
      const uint32_t p = partner[i];
      pass.V_traced[i] = pass.V_traced[p];
      pass.evaluations[i] = 1;
      if (F[p] < 0) {
        F[i] = F[p];  // the pair's marker: nothing to carry either way, hidden, unresolved
        return;
      }
      const double f =
          static_cast<double>(pass.F_open[p]) * elements_.area(c.s) / elements_.area(c.r);
      check_link_factor(elements_, c.r, c.s, f);
      F[i] = static_cast<float>(f);
      return;
    }
    const double f = static_cast<double>(pass.F_open[partner[i]]) * elements_.area(c.s) /
                     elements_.area(c.r) * c.V;
    check_link_factor(elements_, c.r, c.s, f);
    F[i] = static_cast<float>(f);
  });
}

}  // namespace hrad
