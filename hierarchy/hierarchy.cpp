#include "hierarchy/hierarchy.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "hierarchy/numerical_guard.h"
#include "kernels/form_factor.h"
#include "kernels/random.h"
#include "kernels/sampling.h"
#include "util/check.h"
#include "util/timer.h"

namespace hrad {

namespace {
// Point pairs a cluster link samples for its mean inverse square distance, and at most as many
// for its visible fraction (the first rays of the same pairs).
constexpr int kClusterSamples = 16;
// Enough work per task to amortise scheduling, small enough to balance two cores.
constexpr size_t kGrain = 64;

template <class Body>
void parallel_over(size_t n, const Body& body) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kGrain),
                    [&](const tbb::blocked_range<size_t>& range) {
                      for (size_t i = range.begin(); i != range.end(); ++i) body(i);
                    });
}
}  // namespace

namespace {
// refine's markers in a candidate's factor slot, for a kept candidate that becomes no link:
// nothing to carry (its rays all blocked, or no surface of one end facing the other: dropped);
// a cluster link the far field does not hold for, kept by a budget (counted, carries nothing);
// wholly hidden to its rays where an end can still split, which goes to Hierarchy::hidden_
// for the next round (the first round's, refine_again).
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
KeyOrdered key_ordered(const Elements& el, uint64_t seed, uint32_t r, uint32_t s) {
  const bool forward = el.key(r) <= el.key(s);
  const uint32_t a = forward ? r : s, b = forward ? s : r;
  return {a, b, forward, pair_key(seed, el.key(a), el.key(b))};
}

// The same for r <- s and s <- r: a pair's key in the sorts that find both directions.
uint64_t unordered_pair(uint32_t r, uint32_t s) {
  return (static_cast<uint64_t>(std::min(r, s)) << 32) | std::max(r, s);
}
}  // namespace

double hidden_visible_bound(int rays) { return 1 - std::pow(0.05, 1.0 / std::max(1, rays)); }

namespace {
// Near compared with their sizes, where the point kernel varies across the pair (the contour
// rule's pairs); the pair passing through each other keeps the cheap rules.
bool near_pair(const Polygon& r, const Polygon& s) {
  const double d = (r.centroid - s.centroid).norm();
  return d < polygon_size(r) + polygon_size(s) && !(straddles(r, s) && straddles(s, r));
}
}  // namespace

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

const size_t kRefineBytesPerElement = sizeof(Polygon) + 3 * sizeof(uint32_t) + sizeof(uint8_t) +
                                      sizeof(uint64_t)         // Elements
                                      + 2 * sizeof(RGB)        // B and its renumbered copy
                                      + sizeof(float)          // B_peak_
                                      + 2 * sizeof(RGB)        // the solvers' H and H_total
                                      + 2 * sizeof(uint32_t);  // receiver_begin, old_to_new
// A candidate costs its slot, the oracle's answer, form factor, geometric measure, evaluation
// count, its slot in the next pass, the reciprocity pass's partner, pair key, unoccluded factor
// and traced visible fraction, and its index in the visibility pass's order (trace_visibility,
// while the pass's arrays still stand; counted at 4 bytes, though since a387b07 a surface
// pair's (pair, candidate) record takes 16 there); a split costs its index and its child pairs'
// mask, and adds three links to the projection, so a link carries a third of that. It holds a
// link's old and new arrays both, so the budget charges it once a link, at the larger of a round's
// old and new counts (charging the sum, as it did, counted the arrays twice: the 10^5-face hall
// stopped at max_memory with an estimate of 8 GiB and a measured peak of 3.2 GB; charging every
// candidate four child pairs stopped it again once candidates grew by a float).
constexpr size_t kRefineBytesPerCandidate = 2 * sizeof(uint32_t) + 3 * sizeof(float);
const size_t kRefineBytesPerLink = 2 * Links::kBytesPerLink + 2 * kRefineBytesPerCandidate +
                                   sizeof(Refinement) + 2 * sizeof(float) + sizeof(uint32_t) +
                                   sizeof(uint32_t) + sizeof(std::pair<uint64_t, uint32_t>) +
                                   sizeof(float) + sizeof(float) + sizeof(uint32_t) +
                                   (sizeof(uint32_t) + sizeof(uint8_t) + 2) / 3;

size_t refinement_memory_bytes(size_t elements, size_t links) {
  return elements * kRefineBytesPerElement + links * kRefineBytesPerLink;
}

Hierarchy::Hierarchy(const Scene& scene, const RefineParams& params)
    : scene_(scene), params_(params) {
  HRAD_CHECK(params_.oracle != nullptr);
  HRAD_CHECK_GT(params_.quadrature, 0);
  HRAD_CHECK_GE(params_.rays, 0);
  visibility_ = std::make_unique<Visibility>(scene);
  Stopwatch build;
  lit_.assign(scene.patches.size(), 1);
  // Without visibility (rays 0) every pair is unoccluded, so nothing is dark either.
  if (params_.dark_rays > 0 && params_.rays > 0) {
    lit_ = lit_patches(scene, *visibility_, params_.dark_rays,
                       hash_combine(params_.seed, 0x6461726bull));
    for (size_t p = 0; p < scene.patches.size(); ++p) {
      if (lit_[p]) continue;
      ++counters_.dark_patches;
      counters_.dark_area += scene.patches[p].poly.area;
    }
  }
  build_nodes(scene, params_.clustering, elements_, &lit_);
  if (params_.clustering == Clustering::oriented && params_.exposure_rays > 0 && params_.rays > 0) {
    compute_cluster_exposure(scene, *visibility_, elements_, params_.exposure_rays,
                             hash_combine(params_.seed, 0x6578706full));
  }
  const uint32_t num_clusters = static_cast<uint32_t>(elements_.num_clusters());
  B.assign(elements_.size(), RGB::Zero());
  for (uint32_t p = 0; p < scene.patches.size(); ++p) B[num_clusters + p] = scene.patches[p].E;
  pull_clusters();
  counters_.seconds_clusters = build.seconds();
  // Mean emitted radiosity: the scale that makes the radiosity oracles' eps dimensionless.
  RGB emitted = RGB::Zero();
  double area = 0;
  for (const Patch& p : scene.patches) {
    emitted += p.E * p.poly.area;
    area += p.poly.area;
  }
  const double scale = area > 0 ? emitted.maxCoeff() / area : 0;
  B_scale_ = scale > 0 ? scale : 1;
  ranges_.begin.resize(scene.patches.size() + 1);
  for (uint32_t p = 0; p <= scene.patches.size(); ++p) ranges_.begin[p] = num_clusters + p;
}

void Hierarchy::pull_clusters() { hrad::pull_clusters(elements_, params_.clustering, B, B_lobe); }

Hierarchy::~Hierarchy() = default;
Hierarchy::Hierarchy(Hierarchy&&) noexcept = default;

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
      OracleAnswer a;
      a.measure = std::numeric_limits<double>::infinity();
      const bool source_larger = node_radius(elements_, c.s) >= node_radius(elements_, c.r);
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

float Hierarchy::visible_fraction(const Candidate& c) const {
  if (params_.rays == 0) return 1.f;
  // The oracle does not look at a cluster link's visibility (see estimate): it is traced only
  // for a link kept, when its factor is computed.
  if (elements_.is_cluster(c.r) || elements_.is_cluster(c.s)) return 1.f;
  // Visibility between two surfaces does not depend on which receives: traced one way for
  // both directions, so that the pair's two links carry one V (reciprocity A_r F_rs = A_s F_sr
  // holds for their occluded factors too) and trace_visibility can share it.
  const KeyOrdered e = key_ordered(elements_, params_.seed, c.r, c.s);
  return static_cast<float>(
      link_visibility(*visibility_, elements_.poly[e.a], elements_.poly[e.b], params_.rays, e.key));
}

void Hierarchy::trace_visibility(Candidates& candidates) const {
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

uint64_t Hierarchy::link_and_refine() {
  HRAD_CHECK_EQ(links_.size(), 0u);
  Stopwatch linking;
  Candidates candidates;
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
  Stopwatch visibility;
  trace_visibility(candidates);
  counters_.seconds_visibility += visibility.seconds();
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
    refined = refine(candidates, out);
    clusters_only_ = false;
    links_ = std::move(out);
    finish_round(/*shares=*/false);
    refined += rerefine(/*judge_hidden=*/false, /*may_stand=*/false);
  } else {
    refined = refine(candidates, out);
    links_ = std::move(out);
    finish_round();
  }
  keep_hidden_ = false;
  return refined;
}

uint64_t Hierarchy::refine_again(const std::vector<uint8_t>* marked) {
  if (marked != nullptr) {
    HRAD_CHECK_EQ(marked->size(), elements_.size());
    split_receivers_ = *marked;
  }
  const uint64_t refined = rerefine(/*judge_hidden=*/true);
  split_receivers_.clear();
  return refined;
}

uint64_t Hierarchy::refine_into(const std::vector<uint8_t>& marked) {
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
  static_assert(sizeof(Candidate) == kRefineBytesPerCandidate, "the budget's candidate size");
  const RefineBudget& budget = params_.budget;
  std::string& stop = counters_.stopped_by;
  uint64_t refined = 0, splits = 0;
  // Per candidate, each element written by the parallel loop that first needs it.
  BulkVector<Refinement> action;  // the oracle's answer per candidate
  BulkVector<float> F, G;
  BulkVector<uint32_t> evaluations;
  BulkVector<uint32_t> split;      // candidates refined this pass, in candidate order
  BulkVector<uint8_t> child_mask;  // which of each split's child pairs face each other
  find_peaks();
  // The budget's estimate with this many elements and links: a round holds its old links'
  // arrays beside the new (the larger count charged) and the hidden links kept.
  const auto estimated_bytes = [&](size_t elements, size_t links) {
    return refinement_memory_bytes(elements, std::max(links, links_.size())) + hidden_.bytes();
  };
  while (!candidates.empty()) {
    Stopwatch refinement;
    const size_t n = candidates.size();
    action.resize(n);
    G.resize(n);
    parallel_over(n, [&](size_t i) { action[i] = decide(candidates[i], G[i]).action; });
    counters_.estimates += n;

    // Splits in candidate order, so element indices follow from the input alone. A budget is
    // checked before each refinement with the links projected from this pass: the finished
    // ones, one for each candidate, and each split's children in place of its candidate. A
    // surface pair the rays found wholly hidden (V = 0) is dropped if kept, so its slot is not
    // counted: at 10^6 faces counting it, and three more links for every split, took the
    // projection to 18 GiB where the process peaked at 10 GB. Once a budget is reached every
    // later candidate is kept, so the budget stops refinement at the same link in every run
    // (the time limit aside).
    size_t projected_links = out.size();
    for (size_t i = 0; i < n; ++i) projected_links += candidates[i].V > 0 ? 1 : 0;
    if (stop.empty() && budget.out_of_time()) stop = "time_limit";
    for (size_t i = 0; i < n; ++i) {
      if (action[i] == Refinement::keep) continue;
      const uint32_t e =
          action[i] == Refinement::split_receiver ? candidates[i].r : candidates[i].s;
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
      ++splits;
    }

    counters_.peak_estimated_bytes = std::max<uint64_t>(
        counters_.peak_estimated_bytes, estimated_bytes(elements_.size(), projected_links));

    if (unchanged != nullptr && refined == 0) {
      // A round over existing links that splits none would copy them all, in order.
      *unchanged = true;
      return 0;
    }
    unchanged = nullptr;  // only the first pass can leave them so
    F.resize(n);
    evaluations.resize(n);
    split.clear();
    for (size_t i = 0; i < n; ++i) {
      if (action[i] != Refinement::keep) split.push_back(static_cast<uint32_t>(i));
    }
    child_mask.resize(split.size());
    const int q = params_.quadrature;
    // Reciprocity, A_r F_rs = A_s F_sr: where both directions of a pair are kept in this pass,
    // one integral serves both (near pairs cost thousands of evaluations each), and one draw of
    // a cluster link's point pairs (its factor and visibility are those of the unordered pair).
    BulkVector<uint32_t> partner(n);
    parallel_over(n, [&](size_t i) { partner[i] = kNoElement; });
    if (!clusters_only_) {  // the clusters' pass computes no factor
      BulkVector<std::pair<uint64_t, uint32_t>> pairs;
      pairs.reserve(n);  // address space: only the pages written are resident
      for (size_t i = 0; i < n; ++i) {
        const Candidate& c = candidates[i];
        if (action[i] != Refinement::keep || c.V <= 0 || c.F >= 0) continue;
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
    // The factor of every candidate computed here (the one with r < s of a pair): a surface
    // pair's unoccluded, a cluster link's occluded; and the visible fraction of the cluster
    // links kept.
    BulkVector<float> F_open(n);
    BulkVector<float> V_traced(n);
    // Per thread, each on a cache line of its own (a shared atomic is contended a link).
    struct alignas(64) Nanoseconds {
      uint64_t n = 0;
    };
    tbb::enumerable_thread_specific<Nanoseconds> cluster_visibility_ns;
    parallel_over(n, [&](size_t i) {
      const Candidate& c = candidates[i];
      F[i] = kNothingCarried;
      evaluations[i] = 0;
      F_open[i] = -1.f;
      V_traced[i] = -1.f;
      if (action[i] != Refinement::keep) return;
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
      if (partner[i] != kNoElement && c.r > c.s) return;  // its partner computes it
      if (c.F >= 0) {
        F[i] = c.F;
      } else if (elements_.is_cluster(c.r) || elements_.is_cluster(c.s)) {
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
      } else {
        const LinkFF ff =
            link_form_factor(elements_.poly[c.r], elements_.poly[c.s], q, params_.near);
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
    const double cluster_rays_seconds = 1e-9 * static_cast<double>(cluster_ns) /
                                        std::max(1, tbb::this_task_arena::max_concurrency());
    counters_.seconds_visibility += cluster_rays_seconds;
    counters_.seconds_refinement -= cluster_rays_seconds;
    parallel_over(n, [&](size_t i) {
      const Candidate& c = candidates[i];
      if (partner[i] == kNoElement || c.r < c.s) return;
      if (elements_.is_cluster(c.r) || elements_.is_cluster(c.s)) {
        const uint32_t p = partner[i];
        V_traced[i] = V_traced[p];
        evaluations[i] = 1;
        if (F[p] < 0) {
          F[i] = F[p];  // the pair's marker: nothing to carry either way, hidden, unresolved
          return;
        }
        const double f = static_cast<double>(F_open[p]) * elements_.area(c.s) / elements_.area(c.r);
        check_link_factor(elements_, c.r, c.s, f);
        F[i] = static_cast<float>(f);
        return;
      }
      const double f =
          static_cast<double>(F_open[partner[i]]) * elements_.area(c.s) / elements_.area(c.r) * c.V;
      check_link_factor(elements_, c.r, c.s, f);
      F[i] = static_cast<float>(f);
    });
    // The split node's children: a surface's four, a cluster's two. A cluster's link to itself
    // splits at both ends (its children's links to each other and to themselves; a patch's
    // root has no link to itself). f(bit, r, s, self) for each child pair, in a fixed order,
    // bit its index in that order (four at most).
    const auto children_of = [&](uint32_t e, std::array<uint32_t, 4>& kids_out) {
      if (elements_.is_cluster(e)) {
        kids_out[0] = elements_.cluster[e].child[0];
        kids_out[1] = elements_.cluster[e].child[1];
        return 2;
      }
      for (uint32_t k = 0; k < 4; ++k) kids_out[k] = elements_.first_child[e] + k;
      return 4;
    };
    const auto for_each_child_pair = [&](const Candidate& c, bool split_r, auto&& f) {
      std::array<uint32_t, 4> kids{};
      if (c.r == c.s) {
        HRAD_CHECK(elements_.is_cluster(c.r));
        const int nk = children_of(c.r, kids);
        for (int a = 0; a < nk; ++a) {
          for (int b = 0; b < nk; ++b) {
            const uint32_t r = kids[a], s = kids[b];
            if (r == s && !elements_.is_cluster(r)) continue;
            f(a * nk + b, r, s, r == s);
          }
        }
      } else {
        const int nk = children_of(split_r ? c.r : c.s, kids);
        for (int k = 0; k < nk; ++k) {
          f(k, split_r ? kids[k] : c.r, split_r ? c.s : kids[k], false);
        }
      }
    };
    // Which child pairs face each other, a bit each: the pairs themselves are made in the
    // assembly below (a byte a split here, where a buffer of four candidates, 80 bytes, was
    // filled and copied; with the 4-byte counts and factors above, the 10^5-face hall's peak
    // resident size went from 4.01 to 3.02 x 10^9 bytes).
    parallel_over(split.size(), [&](size_t k_split) {
      const size_t i = split[k_split];
      uint8_t mask = 0;
      for_each_child_pair(candidates[i], action[i] == Refinement::split_receiver,
                          [&](int bit, uint32_t r, uint32_t s, bool self) {
                            if (self || nodes_face_each_other(elements_, r, s)) {
                              mask = static_cast<uint8_t>(mask | (1u << bit));
                            }
                          });
      child_mask[k_split] = mask;
    });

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
            for_each_child_pair(c, action[i] == Refinement::split_receiver,
                                [&](int bit, uint32_t r, uint32_t s, bool) {
              if (mask & (1u << bit)) next[k.next++] = Candidate{r, s, 0.f, -1.f, -1.f};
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
    counters_.seconds_refinement += refinement.seconds();

    Stopwatch visibility;
    trace_visibility(next);
    counters_.seconds_visibility += visibility.seconds();
    candidates.swap(next);
  }
  counters_.splits += splits;
  return refined;
}

void Hierarchy::finish_round(bool shares) {
  Stopwatch refinement;
  const std::vector<uint32_t> old_to_new =
      renumber_by_patch(elements_, scene_.patches.size(), ranges_);
  std::vector<RGB> B_new(B.size());
  for (size_t e = 0; e < B.size(); ++e) B_new[old_to_new[e]] = B[e];
  B.swap(B_new);
  pull_clusters();
  links_.renumber(old_to_new);
  for (uint32_t& e : hidden_.receiver) e = old_to_new[e];
  for (uint32_t& e : hidden_.source) e = old_to_new[e];
  links_.group_by_receiver(elements_.size());
  counters_.seconds_refinement += refinement.seconds();
  if (shares && params_.leaf_shares) {
    shares_ = leaf_shares(elements_, links_, ranges_);
    counters_.seconds_shares += shares_.seconds;
  }
}

int Hierarchy::max_depth() const {
  int d = 0;
  for (uint8_t l : elements_.level) d = std::max(d, static_cast<int>(l));
  return d;
}

size_t Hierarchy::leaves() const {
  size_t n = 0;
  for (uint32_t e = 0; e < elements_.size(); ++e) n += elements_.is_leaf(e);
  return n;
}

}  // namespace hrad
