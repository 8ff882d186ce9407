// The oracle's decision in refinement: what a candidate link looks like to the oracle (cheap
// estimates of its factor, its visible fraction and the radiosity it may carry), and the answer
// for every candidate of a pass: keep it, split its receiver or split its source.
#include <algorithm>
#include <cmath>
#include <limits>

#include "hierarchy/hierarchy.h"
#include "hierarchy/refine_pass.h"
#include "util/check.h"

namespace hrad {

bool Hierarchy::splittable(uint32_t e) const {
  if (elements_.is_cluster(e)) return true;  // into its two children
  return elements_.level[e] < kMaxElementLevel && 0.25 * elements_.area(e) >= params_.min_area;
}

LinkEstimate Hierarchy::estimate(const Candidate& c) const {
  LinkEstimate l;
  const bool clustered = elements_.is_cluster(c.r) || elements_.is_cluster(c.s);
  if (clustered) {
    const ClusterEstimate ce =
        cluster_estimate(elements_, params_.clustering, c.r, c.s, params_.cluster_separation);
    l.rs = ce.rs;
    l.sr = ce.sr;
  } else {
    const Polygon& r = elements_.poly[c.r];
    const Polygon& s = elements_.poly[c.s];
    l.rs = estimate_ff(r, s);
    l.sr = estimate_ff(s, r);
  }
  l.V = c.V;
  l.partial = c.V > 0 && c.V < 1;
  if (c.V <= 0) {
    // Every ray blocked: the visible fraction is 0 only as far as n rays can tell. A true
    // fraction v leaves all n blocked with probability (1 - v)^n, so at 95% confidence it is
    // below 1 - 0.05^(1/n) (0.17 at n = 16; the "rule of three", 3 / n, for large n: Hanley
    // and Lippman-Hand 1983). The oracle sees that bound instead of 0: a pair whose bounded
    // transfer still exceeds eps is split and its parts traced anew, instead of dropped with
    // the few percent of light a penumbra lets through (dropping can only lose energy).
    l.V = hidden_visible_bound(params_.rays);
    l.partial = false;
    l.hidden = true;
  }
  if (clustered) {
    // A cluster link's visible fraction comes from a few rays between points anywhere in two
    // volumes: 16 rays all blocked leaves a true fraction of a fifth likely enough (0.8^16 =
    // 3%) that a link dropped on it would take a room's light with it. The oracle sees the
    // unoccluded transfer instead, so such a link is split until it carries less than eps.
    l.V = 1;
    l.partial = false;
    l.hidden = false;
  }
  l.rho_B = rho_B(c);
  l.receiver_area = elements_.area(c.r) / area_scale_;
  l.receiver_splittable = splittable(c.r);
  l.source_splittable = splittable(c.s);
  return l;
}

double Hierarchy::rho_B(const Candidate& c) const {
  // The receiver reflects rho of what it gets and absorbs the rest: weighed by rho alone, the
  // links into a black receiver were never refined, its radiosity being 0 whatever they carry,
  // and what they carried wrong went unseen but in the power balance (kMinReceiverWeight).
  const double rho =
      std::max(kMinReceiverWeight, elements_.is_cluster(c.r)
                                       ? elements_.cluster[c.r].rho_max
                                       : scene_.patches[elements_.patch[c.r]].rho.maxCoeff());
  // A link sends its source's mean radiosity times one visible fraction, which is right only
  // while the source's bright and dark parts are hidden alike. Where they are not (the
  // ceiling above a lamp hung 1 cm below it: the bright spot is the part the lamp hides from
  // the room), the link sends power its bright leaves do not have, and the mean, which a
  // small spot hardly moves, never asks for the split that would tell them apart. The error
  // is bounded by the hidden fraction times the source's peak (bounds by the extreme
  // radiosity, as in Lischinski, Smits and Greenberg 1994): at most 1 for a link partly
  // hidden, and for one whose rays all got through the fraction they could have missed
  // (hidden_visible_bound, 0.17 at 16 rays). Measured: the SPLASH room's departure went from
  // 1.02% to 0.82% of the emission, the Cornell Box's from 0.086% to 0.025%, for 3% and 1%
  // more links.
  double b = B[c.s].maxCoeff();
  if (!elements_.is_cluster(c.s)) {
    HRAD_CHECK_LT(static_cast<size_t>(c.s), B_peak_.size());  // refine sets it first
    const double peak = static_cast<double>(B_peak_[c.s]);
    // Without visibility (rays 0) every pair is unoccluded by assumption: nothing is hidden.
    const double hidden = params_.rays == 0 ? 0.0
                          : c.V < 1         ? 1.0
                                            : hidden_visible_bound(params_.rays);
    b = std::max(b, hidden * peak);
  }
  return rho * b / B_scale_;
}

void Hierarchy::find_peaks() {
  // Parents precede their children within a patch (renumber_by_patch), so one backward pass
  // takes every leaf's value up its quadtree; clusters, whose own links rho_B weighs by the
  // mean, are left at 0.
  const size_t n = elements_.size();
  B_peak_.assign(n, 0.f);
  for (size_t e = n; e-- > 0;) {
    if (elements_.is_leaf(static_cast<uint32_t>(e))) {
      B_peak_[e] = std::max(B_peak_[e], static_cast<float>(B[e].maxCoeff()));
    }
    const uint32_t p = elements_.parent[e];
    if (p != kNoElement && !elements_.is_cluster(p)) {
      HRAD_CHECK_LT(static_cast<size_t>(p), e);
      B_peak_[p] = std::max(B_peak_[p], B_peak_[e]);
    }
  }
}

OracleAnswer Hierarchy::decide(const Candidate& c, float& G) const {
  G = -1.f;
  if (c.r < split_receivers_.size() && split_receivers_[c.r] && c.r != c.s && splittable(c.r)) {
    // refine_into: a link feeding a leaf whose factor sum exceeds 1, from above it.
    OracleAnswer a;
    a.measure = std::numeric_limits<double>::infinity();
    a.action = Refinement::split_receiver;
    return a;
  }
  if (clusters_only_) {
    // The clusters' pass: nothing but the cluster links whose ends are not apart is split
    // here (below), whatever the oracle would ask of the rest.
    const bool cluster = elements_.is_cluster(c.r) || elements_.is_cluster(c.s);
    if (!cluster || !cluster_link_must_split(elements_, c.r, c.s, params_.cluster_separation)) {
      return OracleAnswer{};
    }
  }
  const bool scales = params_.oracle->scales_with_radiosity();
  if (!splittable(c.r) && !splittable(c.s)) {
    // Two surfaces at the minimum area: every oracle keeps the pair whatever it measures, so
    // its estimate (ten point factors) would decide nothing. Kept unestimated, with the
    // geometric part 0 that keeps it unestimated in later rounds too (a surface's
    // splittability never changes); on the 3 x 10^4-face scale hall, where every surface pair
    // is such a pair, 96 s of CPU became 84. One the rays found fully hidden carries nothing
    // and is dropped (half the pairs of a furnished hall); where an end can split, the oracle
    // judges a hidden pair by the bound on what its rays could have missed (estimate).
    if (scales) G = 0.f;
    return OracleAnswer{};
  }
  if (scales && c.G >= 0) {
    // A link an earlier round kept: its geometry's part of the measure is known (rounded up),
    // and where it keeps the link with room to spare for the rounding of the products, the
    // full estimate would too. Later rounds re-estimate a link's geometry only where the
    // radiosity it carries has grown (at 3 x 10^4 faces three quarters of a round's time).
    const double m = rho_B(c) * static_cast<double>(c.G);
    if (!(m * (1 + 1e-9) > params_.eps)) {
      G = c.G;
      OracleAnswer a;
      a.measure = m;
      return a;
    }
  }
  if (elements_.is_cluster(c.r) || elements_.is_cluster(c.s)) {
    if (cluster_link_must_split(elements_, c.r, c.s, params_.cluster_separation)) {
      // Overlapping spheres (or a cluster's link to itself): split the larger node, or the
      // other where the larger is a surface at the minimum area; a cluster always splits.
      // NearSplit::cluster splits the cluster end of a cluster and a surface.
      OracleAnswer a;
      a.measure = std::numeric_limits<double>::infinity();
      const bool mixed = elements_.is_cluster(c.r) != elements_.is_cluster(c.s);
      const bool source_larger = params_.near_split == NearSplit::cluster && mixed
                                     ? elements_.is_cluster(c.s)
                                     : node_radius(elements_, c.s) >= node_radius(elements_, c.r);
      const uint32_t first = source_larger ? c.s : c.r;
      const bool split_source = splittable(first) ? source_larger : !source_larger;
      a.action = split_source ? Refinement::split_source : Refinement::split_receiver;
      return a;
    }
  }
  const LinkEstimate l = estimate(c);
  const OracleAnswer a = ask_oracle(*params_.oracle, l, params_.eps);
  if (scales) {
    LinkEstimate unit = l;
    unit.rho_B = 1;
    const double g = params_.oracle->measure(unit);
    float gf = static_cast<float>(g);
    if (static_cast<double>(gf) < g)
      gf = std::nextafter(gf, std::numeric_limits<float>::infinity());
    G = std::isfinite(gf) ? gf : -1.f;
  }
  return a;
}

void Hierarchy::decide_all(const Candidates& candidates, Pass& pass) {
  const size_t n = candidates.size();
  pass.action.resize(n);
  pass.G.resize(n);
  parallel_over(n, [&](size_t i) { pass.action[i] = decide(candidates[i], pass.G[i]).action; });
  counters_.estimates += n;
}

}  // namespace hrad
