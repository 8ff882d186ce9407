// The hierarchy of one scene: element quadtrees over its patches, the clusters above them, the
// links between elements, the radiosity held at every element, and refinement (Hanrahan,
// Salzman and Aupperle 1991). One store, built and refined by named steps, each its own pass
// over it; HierarchicalSolver::build (solvers/hierarchical.h) runs them in this order:
//
//   Hierarchy h(scene, params);  // the scene's ray-tracing structure (kernels/visibility.h)
//   h.find_dark_patches();       // prepare (prepare.cpp): the patches no light can reach,
//   h.build_clusters();          //   the cluster tree over the others and every patch's root,
//   h.measure_exposure();        //   each patch's exposure in its clusters (oriented)
//   h.link();                    // the initial links (refine.cpp)
//   h.trace_visibility();        // their visible fractions (link_visibility.cpp)
//   h.refine_initial();          // the oracle's refinement at B = E (refine.cpp)
//   h.compute_shares();          // the leaves' shares of the links (leaf_shares.h)
//   ...                          // a solve, then a multigridding round:
//   h.refine_again();            // every link judged again by the solved radiosity
//   h.compute_shares();
//
// Refinement runs breadth-first over candidate links, in passes that are each parallel and
// deterministic (Hierarchy::refine, refine.cpp): the oracle answers every candidate from cheap
// estimates (decide.cpp); the elements to split are split serially, in candidate order, while
// the budgets hold (budget.cpp); the kept candidates get their form factors, one integral for
// the two directions of a pair by reciprocity (link_factors.cpp); kept candidates become links
// and split ones their facing child pairs (link_assembly.cpp); the child pairs get their visible
// fraction (link_visibility.cpp) and are the next pass's candidates. Every result lands in the
// slot of its candidate, and random numbers derive from the elements' geometric identity, so
// the hierarchy does not depend on the thread count.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hierarchy/budget.h"
#include "hierarchy/cluster.h"
#include "hierarchy/element.h"
#include "hierarchy/leaf_shares.h"
#include "hierarchy/link.h"
#include "hierarchy/link_factors.h"
#include "hierarchy/link_visibility.h"
#include "hierarchy/oracle.h"
#include "kernels/random.h"
#include "kernels/visibility.h"
#include "scene/scene.h"
#include "util/bulk_array.h"
#include "util/check.h"

namespace hrad {

// The least reflectance the radiosity oracles weigh a receiver by (Hierarchy::rho_B). The
// oracles bound the error of the radiosity a link gives its receiver, rho_r B_s F; but what a
// receiver absorbs, (1 - rho_r) of what it gets, is the scene's power balance, and a black
// receiver's links, never refined by rho_r = 0, carried whatever a coarse link's visible
// fraction made of them: on RenderPark's cube (a black front wall, a lamp hung 1 cm below the
// ceiling) the black wall absorbed 1.4% of the emission more than reaches it. At 0.1 the
// absorbed irradiance is resolved to ten times the radiosity's tolerance: with the source's
// peak (Hierarchy::rho_B) the cube's balance holds to 0.02%, for 5% more links.
constexpr double kMinReceiverWeight = 0.1;

// The defaults of refinement's options (--quadrature, --dark-rays, --exposure-rays); the
// options table (solvers/options.h) and HierarchicalOptions take them from here.
constexpr int kQuadrature = 4;
constexpr int kDarkRays = 64;
constexpr int kExposureRays = 16;

// The settings refinement takes as the options give them: HierarchicalOptions
// (solvers/hierarchical.h) holds the same and hands them on whole.
struct RefineSettings {
  int quadrature = kQuadrature;  // receiver points a side for link form factors
  int rays = kVisibilityRays;    // visibility rays a candidate link; 0: every pair unoccluded
  uint64_t seed = kDefaultSeed;
  double cluster_separation = kClusterSeparation;  // hierarchy/cluster.h
  NearSplit near_split = kNearSplit;                // which end a too-close cluster link splits
  int cluster_rays = kClusterRays;  // rays a cluster link traces (at most rays): cluster.h
  // Rays a patch casts to find the patches no light can reach (lit_patches, kernels/
  // sampling.h), which stay out of the clusters and of every link; 0 (or rays 0): every patch
  // is kept.
  int dark_rays = kDarkRays;
  // Rays a patch inside oriented clusters casts to measure its exposure in each of them
  // (compute_cluster_exposure, hierarchy/cluster.h); 0 (or rays 0): every surface in a cluster
  // counts alike, by orientation alone.
  int exposure_rays = kExposureRays;
  // Each link's transfer divided over its receiver's leaves by their own factors to its source
  // (hierarchy/leaf_shares.h); false: every leaf below a link gets its average.
  bool leaf_shares = true;
};

struct RefineParams : RefineSettings {
  const Oracle* oracle = nullptr;
  double eps = 0;
  double min_area = 0;  // in scene units; no element is split into children smaller than it
  NearTolerance near;   // adaptive form factors of near pairs
  Clustering clustering = Clustering::none;  // none: every pair of patches linked first
  RefineBudget budget;
};

struct HierarchyCounters {
  uint64_t form_factors = 0;          // link form factors computed (average_point_ff calls)
  uint64_t reciprocal_factors = 0;    // link factors taken from the other direction's integral
  uint64_t ff_point_evaluations = 0;  // point-to-polygon evaluations inside them
  uint64_t estimates = 0;             // candidate links the oracle was asked about
  uint64_t links_created = 0;         // links that were kept after being computed
  uint64_t occluded_dropped = 0;      // candidates the rays found fully hidden, or clusters whose
                                      // surfaces all face away from each other (no link)
  uint64_t splits = 0;                // elements split
  uint64_t cluster_links = 0;         // links kept with a cluster at one end at least
  // Links the first round kept but its rays found wholly hidden, where an end can still split:
  // judged again after the first solve (Hierarchy::refine_again), and of those, the ones the
  // oracle asked to split then. A budget reached in that round keeps the rest of them from
  // splitting: they are dropped, and counted in occluded_dropped as well.
  uint64_t hidden_revisited = 0;
  uint64_t hidden_split = 0;
  // Cluster links a budget kept before their ends were apart (no far-field factor holds
  // there): they carry nothing, and the light they stand for is lost.
  uint64_t unresolved_cluster_links = 0;
  // The largest of the budget's estimates (refinement_memory_bytes of a pass's projected
  // elements and links, and the hidden links kept) over every refinement pass: what the
  // budget expected the peak to be.
  uint64_t peak_estimated_bytes = 0;
  uint64_t dark_patches = 0;      // patches no light reaches, left out (RefineParams::dark_rays)
  double dark_area = 0;           // their area
  double seconds_clusters = 0;    // prepare: dark patches, the cluster tree, the exposure
  double seconds_linking = 0;     // initial patch pairs (without their visibility)
  double seconds_refinement = 0;  // oracle, splits and form factors
  double seconds_visibility = 0;  // every visible fraction, initial pairs included
  double seconds_shares = 0;      // the leaves' shares of their ancestors' links
  // The budget that stopped refinement: max_links, max_elements, max_memory, time_limit; empty
  // while none has.
  std::string stopped_by;
};

class Hierarchy {
 public:
  // Only the scene's ray-tracing structure: the steps below build the rest, in order.
  Hierarchy(const Scene& scene, const RefineParams& params);
  ~Hierarchy();
  Hierarchy(Hierarchy&&) noexcept;

  // ---- prepare (prepare.cpp) ----
  // The patches no light can reach (lit_patches, kernels/sampling.h, RefineParams::dark_rays):
  // they stay out of the clusters and of every link (counters().dark_patches).
  void find_dark_patches();
  // The elements: the cluster tree over the lit patches (hierarchy/cluster.h, build_nodes;
  // none without clustering) and every patch's quadtree root, with B = E and the clusters' B
  // pulled from their patches.
  void build_clusters();
  // Oriented clustering: each patch's exposure in the clusters above it
  // (compute_cluster_exposure, RefineParams::exposure_rays), and the clusters' lobe radiosities
  // pulled again by it. Nothing otherwise.
  void measure_exposure();
  // The three above.
  void prepare();

  // ---- link, visibility, refinement at B = E (refine.cpp, link_visibility.cpp) ----
  // The initial links, as candidates for refinement: without clustering every ordered pair of
  // lit patches each with a part in front of the other; with it the root cluster's link to
  // itself.
  void link();
  // The initial links' visible fractions (a surface pair traced once for both directions).
  void trace_visibility();
  // Refines the initial links with the radiosity held now (B = E) into the hierarchy's links.
  // With clustering, first a pass that splits only the cluster links whose ends are not apart,
  // then the oracle over every link (so that a budget stops the surfaces' refinement and not
  // the clusters'). Returns the number of links the oracle refined.
  uint64_t refine_initial();

  // ---- multigridding rounds (refine.cpp) ----
  // Re-runs the oracle on every link with the radiosity held now, refines, and regroups (the
  // leaves' shares then wait for compute_shares, as after refine_into). Returns the number of
  // links refined (0: the oracle is satisfied everywhere). marked: as refine_into's, the links
  // into those elements are split in the same pass.
  uint64_t refine_again(const std::vector<uint8_t>* marked = nullptr);

  // Sends links back to refinement: the receiver of every link into a marked element is split
  // (where it can), and the children so made are judged alike while they are marked; the
  // oracle judges every other link as refine_again does. For leaves whose factor sum exceeds 1
  // (HierarchicalSolver::check_factor_sums marks their ancestors): coarse links carry one
  // factor and one visible fraction to every leaf below, and a leaf covered by a near
  // neighbour still got what its ancestors' other links bring (a key's underside 0.8 mm above
  // a keyboard: 1.32). The first round's hidden links wait for the radiosity as before.
  // Returns the links refined. marked: one entry per element.
  uint64_t refine_into(const std::vector<uint8_t>& marked);

  // For leaves whose factor sums stay above 1 where refinement can do no more (cut pieces at
  // the minimum area under sources that cross each other at a small angle: surfaces closer
  // than the visibility rays resolve, each source seen whole): each leaf's own surface links
  // are integrated again by first hits, F = the fraction of `rays` cosine-distributed rays from
  // stratified points of the leaf whose first hit is the front of that link's source (Malley's
  // method, Malley 1988). Overlapping sources then share the directions instead of each being
  // counted whole, so the leaf's own links add up to at most 1 (the estimate's standard error
  // is sqrt(F (1 - F) / rays)). Only the receiver's side changes: its sources gather from it
  // as before, and the leaves' shares are not derived again. Seeded by (seed, leaf). Returns
  // the links changed (first_hits.cpp).
  uint64_t reintegrate_by_first_hits(const std::vector<uint32_t>& leaves, int rays, uint64_t seed);

  // ---- shares (hierarchy.cpp) ----
  // The leaves' shares of their ancestors' links (hierarchy/leaf_shares.h), derived from the
  // links as they stand; after refine_initial, and after each refine_again or refine_into that
  // changed the links (nothing to do otherwise, or with RefineParams::leaf_shares off).
  void compute_shares();

  // prepare, link, trace_visibility, refine_initial and compute_shares: the hierarchy a first
  // solve runs on (HierarchicalSolver::build adds the separation retries). Returns what
  // refine_initial refined.
  uint64_t build();

  const Scene& scene() const { return scene_; }
  const Elements& elements() const { return elements_; }
  const Links& links() const { return links_; }
  // The leaves' shares of their ancestors' links (empty when RefineParams::leaf_shares is off);
  // compute_shares must have run since the links last changed.
  const LeafShares& shares() const {
    HRAD_CHECK(!shares_stale_);
    return shares_;
  }
  const PatchRanges& ranges() const { return ranges_; }
  const HierarchyCounters& counters() const { return counters_; }
  const Visibility& visibility() const { return *visibility_; }
  const RefineParams& params() const { return params_; }
  double radiosity_scale() const { return B_scale_; }
  Clustering clustering() const { return params_.clustering; }
  // B with the clusters' lobe radiosities, for a gather (hierarchy/cluster.h).
  NodeRadiosity radiosity() const { return {B, B_lobe}; }
  // Pulls the clusters' B (and lobes) from their patches' roots.
  void pull_clusters();
  int max_depth() const;
  size_t leaves() const;

  // Radiosity of every element (area average over its leaves after push-pull), indexed like
  // elements(). Solvers own the values; refinement gives new children their parent's value.
  std::vector<RGB> B;
  // Oriented clustering: each cluster's lobe radiosities (num_clusters entries), pulled with B.
  std::vector<LobeRGB> B_lobe;

 private:
  // Trivial, so that a BulkVector of them sized on one thread is first written by the parallel
  // assembly that fills it: every construction names all five fields.
  struct Candidate {
    uint32_t r, s;
    float V;
    float F;  // < 0: not computed yet
    float G;  // the oracle's geometric part, as Links::G; < 0: not known yet
  };
  using Candidates = BulkVector<Candidate>;
  // The per-candidate answers of one refinement pass, shared by its steps (refine_pass.h).
  struct Pass;

  // ---- refinement rounds (refine.cpp) ----
  // Refines candidates into out until the oracle keeps every link, consuming candidates, in
  // passes of the steps below. With unchanged given, a first pass that splits nothing returns
  // at once with *unchanged set, candidates as they were and out empty.
  uint64_t refine(Candidates& candidates, Links& out, bool* unchanged = nullptr);
  // refine_again's work; judge_hidden: the first round's hidden links too; may_stand: a pass
  // that splits nothing leaves the links as they are (not after the clusters' pass, whose
  // surface pairs still need their factors).
  uint64_t rerefine(bool judge_hidden, bool may_stand = true);
  // Renumbers the elements and groups the links by receiver; the shares are then stale.
  void finish_round();

  // ---- a pass's steps, in order ----
  // The oracle's answer for every candidate, and its geometric part (decide.cpp).
  void decide_all(const Candidates& candidates, Pass& pass);
  // The splits the oracle asked for, made in candidate order while every budget holds; a
  // candidate past a budget is kept (budget.cpp). Lists the split candidates. out_links: the
  // links the round has finished so far. Returns the candidates refined.
  uint64_t split_within_budget(const Candidates& candidates, size_t out_links, Pass& pass);
  // Pairs the two directions of a surface pair or cluster link kept in the pass, so that one
  // integral serves both (link_factors.cpp).
  void pair_reciprocal(const Candidates& candidates, Pass& pass) const;
  // Every kept candidate's factor (of a pair, the direction with r < s), or the marker of what
  // it becomes instead; a kept cluster link's visible fraction (link_factors.cpp).
  void compute_factors(const Candidates& candidates, Pass& pass);
  // The other direction's factor, by reciprocity A_r F_rs = A_s F_sr (link_factors.cpp).
  void take_reciprocal_factors(const Candidates& candidates, Pass& pass) const;
  // Which child pairs of each split candidate face each other (link_assembly.cpp).
  void face_child_pairs(const Candidates& candidates, Pass& pass) const;
  // In candidate order: a kept candidate becomes a link of out, a hidden link or nothing
  // (counted); a split one its facing child pairs, returned as the next pass's candidates
  // (link_assembly.cpp).
  Candidates assemble(const Candidates& candidates, Links& out, const Pass& pass);
  // Sets every candidate's V, tracing each surface pair once where both of its directions are
  // among the candidates (link_visibility.cpp).
  void trace_candidates(Candidates& candidates) const;

  // ---- the oracle's view of a candidate (decide.cpp) ----
  LinkEstimate estimate(const Candidate& c) const;
  // rho_r B_s relative to the radiosity scale, rho_r at least kMinReceiverWeight and B_s the
  // larger of the source's mean and, for a surface source, its leaves' peak (B_peak_) times
  // the fraction of it the link may hide.
  double rho_B(const Candidate& c) const;
  // Sets B_peak_ from B.
  void find_peaks();
  // The oracle's answer, and in G the link's geometric part for Links::G (-1 if none).
  OracleAnswer decide(const Candidate& c, float& G) const;
  bool splittable(uint32_t e) const;
  // The visible fraction of a candidate's two ends, a function of the unordered pair: traced
  // from the end of the smaller key, so r <- s and s <- r get the same value
  // (link_visibility.cpp).
  float visible_fraction(const Candidate& c) const;
  // The budget's estimate with this many elements and links: a round holds its old links'
  // arrays beside the new (the larger count charged) and the hidden links kept (budget.cpp).
  size_t estimated_bytes(size_t elements, size_t links) const;

  // The steps done, in order (each public step checks that the one before it ran).
  enum class Step : uint8_t { created, dark_patches, clusters, exposure, linked, traced, refined };
  Step step_ = Step::created;

  const Scene& scene_;
  RefineParams params_;
  Elements elements_;
  Links links_;
  LeafShares shares_;
  bool shares_stale_ = false;  // the links changed since compute_shares (with leaf_shares)
  PatchRanges ranges_;
  HierarchyCounters counters_;
  std::unique_ptr<Visibility> visibility_;
  std::vector<uint8_t> lit_;  // per patch: 0 if no light reaches it (left out of every link)
  double B_scale_ = 1;
  double area_scale_ = 1;  // the scene's area: LinkEstimate::receiver_area's unit
  // The initial links between link() and refine_initial().
  Candidates initial_;
  // The first round's links that its rays found wholly hidden, where an end can still split:
  // receiver, source and geometric part (Links::G). They carry nothing; the next round
  // (refine_again) judges them again by the solved radiosity, as it judges the links, and
  // splits those the oracle now asks to, instead of their being lost with the 16 rays that
  // missed (see refine_again). Element indices follow each renumbering.
  struct HiddenLinks {
    BulkVector<uint32_t> receiver, source;
    BulkVector<float> G;
    size_t size() const { return receiver.size(); }
    void resize(size_t n) {
      receiver.resize(n);
      source.resize(n);
      G.resize(n);
    }
    size_t bytes() const { return size() * (2 * sizeof(uint32_t) + sizeof(float)); }
  };
  HiddenLinks hidden_;
  bool keep_hidden_ = false;  // refine keeps them in hidden_ (the first round only)
  // The first round's first pass (refine_initial): only cluster links whose ends are not
  // apart split; every other link is kept without its factor (computed, or the link split,
  // when the oracle judges it in the pass that follows).
  bool clusters_only_ = false;
  // refine_into's marked receivers (one entry per element; empty outside refine_into).
  std::vector<uint8_t> split_receivers_;
  // Per surface element, the largest radiosity (max over channels) of a leaf below it (0 for
  // clusters), set from B at the start of each refinement (refine) and carried to new
  // children: what rho_B weighs a surface source's hidden fraction by.
  std::vector<float> B_peak_;
};

}  // namespace hrad
