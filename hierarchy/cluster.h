// Clustering (Sillion 1995, "A Unified Hierarchical Algorithm for Global Illumination with
// Scattering Volumes and Object Clusters"; Smits, Arvo and Greenberg 1994, "A Clustering
// Algorithm for Radiosity in Complex Environments"): a binary volume hierarchy over the
// patches, whose leaves are the patches' quadtree roots, so that refinement starts from the
// root cluster's link to itself and no pair of patches is linked unless the oracle asks.
//
// A cluster exchanges light as a whole. Its radiosity B is the area average over its patches
// (pull); the light it sends towards a direction w and receives from it depends on its
// projected area P(w):
//   isotropic (Sillion 1995): P = A / 4, the mean projected area of one-sided surfaces of
//     area A over all directions; what a cluster receives goes to every surface inside by
//     area (the same irradiance everywhere);
//   oriented (after Smits et al. 1994, who sum the surfaces inside per link): the surfaces'
//     orientation kept in six axis lobes, P(w) = sum_k a_k max(0, +-w_k), a_k the area of the
//     patches inside by the square of each normal component (ClusterNode::axis_area); what it
//     receives is held per lobe and goes to each surface by its normal's squared components,
//     and what it sends is the lobe-wise average radiosity of the surfaces facing that way,
//     both weighted by each surface's exposure in the cluster (compute_cluster_exposure).
//     Exact for axis-aligned surfaces (most of an interior); a smoothed cosine lobe with the
//     right mean (A / 4) for the others. One fixed cost a link, not one a surface.
// Both conserve energy by construction: what a link takes from its source, its receiver's
// surfaces get.
//
// Link factors between nodes of which one at least is a cluster are far-field factors,
// F_rs = V P_s(-w) P_r(w) <1/d^2> / (pi A_r), w the direction between the centroids, P =
// A max(0, n.w) for a surface and <1/d^2> the mean over the link's sample point pairs; the oracle
// sees upper bounds from the bounding spheres (cluster_estimate) and a link whose spheres overlap
// is always split. Visibility: rays between points on the patches inside the two nodes, drawn by
// area, weighted by the cosines at both ends.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "hierarchy/element.h"
#include "hierarchy/link.h"
#include "hierarchy/oracle.h"
#include "kernels/visibility.h"
#include "scene/scene.h"
#include "util/check.h"
#include "util/names.h"

namespace hrad {

enum class Clustering : uint8_t { none, isotropic, oriented };

template <>
struct Names<Clustering> {
  static constexpr NameTable<Clustering, 3> table = {{{Clustering::none, "none"},
                                                      {Clustering::isotropic, "isotropic"},
                                                      {Clustering::oriented, "oriented"}}};
};

// By the names above; parse_clustering throws InputError for another name.
inline const char* clustering_name(Clustering mode) { return name_of(mode); }
inline Clustering parse_clustering(const std::string& name) {
  if (const auto mode = from_name<Clustering>(name)) return *mode;
  throw input_error("--clustering", 0,
                    "unknown clustering '" + name + "'; use " + names_text(names_of<Clustering>()));
}

// One RGB a lobe (+x, -x, +y, -y, +z, -z).
using LobeRGB = std::array<RGB, 6>;

// The positive parts of a unit direction's components: max(0, +-w_k) in lobe order.
std::array<double, 6> lobe_weights(const Vec3& w);
// A unit normal's share of each lobe: n_k^2 on the side of n_k's sign (they add up to 1).
std::array<double, 6> normal_shares(const Vec3& n);

// Fills an empty element store with the cluster nodes of the scene (none for Clustering::none
// or a scene of fewer than two patches) and then the patches' roots, the root of patch p at
// index num_clusters() + p. The tree follows the scene's object groups (Scene::groups, nested)
// where it has them, each group a subtree, and splits every set of more than two members at
// the median of their centroids along the widest axis (ties by index): the same scene gives
// the same tree. With lit given (one flag a patch), the patches it marks 0 (no light reaches
// them: kernels/sampling.h, lit_patches) get their root but no place in any cluster.
void build_nodes(const Scene& scene, Clustering mode, Elements& elements,
                 const std::vector<uint8_t>* lit = nullptr);

// Exposure (oriented clusters): the fraction of each patch's cosine-weighted view, sampled by
// `rays` rays from stratified points on its front, that leaves each cluster above it before
// meeting anything (a ray is blocked in cluster c when its first hit lies in c's box),
// estimated as (k + 1/2) / (n + 1) of n rays. A cluster's projected area and lobe radiosities
// treat every surface inside alike, but the surfaces its own parts hide (a box's faces
// turned to its neighbour, the underside of a table, the back twin of a thin two-sided
// plate) are darker than the exposed ones and are also the ones a link's rays find hidden:
// the link's V times the plain average then sends less than the exposed surfaces emit, a
// loss that grows with the clusters (the 10^5-face hall lost 1.4% of its emission, the
// two-sided classroom 3.2%). With exposure the lobe radiosity a cluster sends is the
// exposure-weighted average (exposed_area), its patches' shares of what it sends follow, and
// what it receives goes to its surfaces by orientation and exposure, each lobe's power kept.
// This is a statistical form of Sillion's (1995) attenuation inside a cluster, measured once
// per patch instead of per link; seeded by (seed, patch), the same at any thread count. Fills
// Elements::cluster_exposure and every ClusterNode's exposure and exposed_area.
void compute_cluster_exposure(const Scene& scene, const Visibility& visibility, Elements& el,
                              int rays, uint64_t seed);

// The exposure of patch root `root` in cluster c above it (1 without exposure).
inline double exposure_in(const Elements& el, uint32_t c, uint32_t root) {
  if (el.cluster_exposure.empty()) return 1;
  const ClusterNode& node = el.cluster[c];
  return el.cluster_exposure[node.exposure + (el.cluster_position[el.patch[root]] - node.first)];
}

// Every patch inside cluster c with its weight in each lobe k it faces: A e s_k, its area, its
// exposure in c and its normal's share of the lobe; f(root, k, weight).
template <class F>
inline void for_each_exposed_share(const Elements& el, uint32_t c, F&& f) {
  const ClusterNode& node = el.cluster[c];
  for (uint32_t i = node.first; i < node.end; ++i) {
    const uint32_t root = el.cluster_roots[i];
    const double w = el.poly[root].area * el.cluster_exposure[node.exposure + (i - node.first)];
    const std::array<double, 6> s = normal_shares(el.poly[root].normal);
    for (int k = 0; k < 6; ++k) {
      if (s[k] > 0) f(root, k, w * s[k]);
    }
  }
}

// Projected area of node e towards the unit direction w (leaving e).
double projected_area(const Elements& el, Clustering mode, uint32_t e, const Vec3& w);

// A node's bounding-sphere radius (a surface element's: half its size).
inline double node_radius(const Elements& el, uint32_t e) {
  return el.is_cluster(e) ? el.cluster[e].radius : 0.5 * el.poly[e].size;
}

// Whether a has a part in front of b and b one in front of a, for any two nodes: the polygon
// test for two surfaces, a box corner in front of the surface's plane for a surface and a
// cluster, always for two clusters.
bool nodes_face_each_other(const Elements& el, uint32_t a, uint32_t b);

// A link with a cluster at one end is kept only when its ends' centroids are this many times
// the sum of their radii apart. A cluster hands what it receives to every surface inside by
// orientation alone, so a surface in the open gets the average over the cluster's surfaces,
// those in its own shadow included, and light that should have been reflected goes into
// cavities that absorb it. Measured on RenderPark's classroom (oriented, defaults, against
// the unclustered answer): separation 1, L1 of patch luminance 5.2% and 10% of the emission
// lost; 2, 3.1%; 3, 1.9% at 1.6 times the links of 1 (office2: 1.27%, 0.85%, 0.50%).
// (The default of --cluster-separation.)
constexpr double kClusterSeparation = 3;
// Which end a link with a cluster at an end splits when its ends are closer than the
// separation (--near-split):
//   larger: the end of the larger bounding sphere (a surface end at the minimum area leaves it
//     to the other), so that a wall beside a small cluster is refined until its elements are
//     smaller than the cluster, whatever the light;
//   cluster: the cluster end (of two clusters the larger), so that the separation opens
//     clusters down to their patches and no surface is refined but by the oracle. On office2
//     with ε = 10^6 and min area 5e-5, larger makes 4,664 leaves of the 617 patches, cluster
//     none (experiments/results/oracle_fronts.md).
enum class NearSplit : uint8_t { larger, cluster };

template <>
struct Names<NearSplit> {
  static constexpr NameTable<NearSplit, 2> table = {
      {{NearSplit::larger, "larger"}, {NearSplit::cluster, "cluster"}}};
};

// --near-split's default.
constexpr NearSplit kNearSplit = NearSplit::larger;

// Where a budget cannot hold the cluster links at a separation, the hierarchy is built again at
// this times it (3, 2, 1.33, 1: HierarchicalSolver::build).
constexpr double kSeparationStep = 2.0 / 3.0;

// The oracle's view of a link r <- s of which one at least is a cluster: rs and sr are upper
// bounds of the point factor between the nodes' bounding spheres (F_min 0). must_split when
// the ends are closer than kClusterSeparation (or r = s): the far field does not hold there.
struct ClusterEstimate {
  FFEstimate rs, sr;
  bool must_split = false;
};
ClusterEstimate cluster_estimate(const Elements& el, Clustering mode, uint32_t r, uint32_t s,
                                 double separation = kClusterSeparation);
// cluster_estimate's must_split alone, without the bounds.
bool cluster_link_must_split(const Elements& el, uint32_t r, uint32_t s,
                             double separation = kClusterSeparation);

// The unoccluded far-field factor F_rs of a link of which one at least is a cluster, along the
// line between the ends' centroids alone: P_s(-w) P_r(w) / (pi A_r d^2). Links take theirs
// from cluster_link_samples, each pair with its own direction and distance (this one is low by
// Jensen's inequality); this one says whether any surface of either end faces that line, which
// is how the transport hands a cluster's power on (Gatherer).
double cluster_link_factor(const Elements& el, Clustering mode, uint32_t r, uint32_t s);

// Rays a cluster link traces at most (cluster_link_samples).
constexpr int kMaxClusterRays = 64;

// Point pairs a cluster link draws for its factor (its mean inverse square distance); its
// visibility rays go between the first of the same pairs.
constexpr int kClusterSamples = 16;

// Rays a cluster link traces by default (--cluster-rays): of the kClusterSamples pairs it draws
// for its factor, the first 8.
// A cluster link is far field by construction and each receiver gathers over many, so the noise
// of one link's V (standard error sqrt(V (1 - V) / 8) at most 0.18) averages out over its
// receiver's links. Measured at 16 and 8 rays (2 cores, the defaults otherwise): RenderPark's
// classroom (one-sided), 7.63 -> 7.23 s, face-luminance L1 against the unclustered answer 0.94%
// -> 0.94%; the 10^4-face scale hall, 9.36 -> 8.64 s, L1 against unclustered 0.56% -> 0.54%; the
// 10^5-face hall, 118.4 -> 110.5 s (rays 664 M -> 533 M), L1 between the two 0.11%.
constexpr int kClusterRays = 8;

// What a cluster link's factor needs, from one draw of point pairs by area on the patches of
// r and of s (the key fixes the draw): over the first n pairs the factor F (below); over the
// first `rays` (at most kMaxClusterRays; V = 1 without a
// visibility or rays) the visible fraction, each segment weighted by max(0, cos) at both ends
// (the fraction of the transfer that gets through), the plain fraction when no drawn pair
// faces the other end.
//
// F is the far-field factor with each pair's own direction w_i and distance d_i,
//   F_rs = mean_i P_s(-w_i) P_r(w_i) / d_i^2 / (pi A_r),
// where cluster_link_factor takes every pair along the centroids' direction. The projected
// areas are convex in w (sums of max(0, n . w)), so the centroids' direction alone is low by
// Jensen's inequality wherever the ends' surfaces are seen at a slant: a desk's top from
// across the room, level with it, projects nothing along the centroids' line but does along
// half of the lines between the two volumes. The 10^4-face scale hall lost 1.01% of the
// emission with the centroids' line, 0.76% with the pairs' own directions.
struct ClusterLinkSamples {
  double F = 0;  // unoccluded; 0 when no pair was drawn
  double V = 1;
};
ClusterLinkSamples cluster_link_samples(const Elements& el, Clustering mode, uint32_t r, uint32_t s,
                                        int n, const Visibility* visibility, int rays,
                                        uint64_t key);

// Radiosity at every node for a solver's gather: B for every node, and for an oriented
// hierarchy each cluster's lobe radiosities (what the surfaces inside facing each lobe emit,
// area-averaged; zero where no surface faces that way).
struct NodeRadiosity {
  const std::vector<RGB>& B;
  const std::vector<LobeRGB>& B_lobe;  // num_clusters() entries (oriented only)
};

// Gathering over one receiver's links: sum_s F_rs B_s with B_s the source's radiosity towards
// r (a cluster's lobe radiosities weighted by its lobes towards r, when oriented).
// A cluster receiver under the oriented model gathers per lobe instead (gather_cluster_lobes).
class Gatherer {
 public:
  Gatherer(const Elements& el, const Links& links, Clustering mode);
  // Irradiance at r (any node; for an oriented cluster, the area average over its lobes).
  RGB at(uint32_t r, const NodeRadiosity& B) const;
  // Per-lobe irradiance at an oriented cluster r: H_lobe[k], the irradiance on a surface
  // facing lobe k; sum_k axis_area[k] H_lobe[k] / A_r is at(r, B).
  void lobes_at(uint32_t r, const NodeRadiosity& B, LobeRGB& H_lobe) const;
  // Adds what link i brings its oriented-cluster receiver when its source sends x, per lobe.
  void add_to_lobes(size_t i, const RGB& x, LobeRGB& H_lobe) const;
  // The radiosity link i's source sends towards its receiver.
  RGB source_B(size_t i, const NodeRadiosity& B) const;
  // What link i's source sends per unit of a patch's radiosity, when the source is a cluster
  // holding patch p (root element `root`): dH_r / dB_p (shooting's share of p).
  double share(size_t i, uint32_t root) const;
  Clustering mode() const { return mode_; }
  bool oriented_cluster(uint32_t e) const {
    return mode_ == Clustering::oriented && el_.is_cluster(e);
  }

 private:
  const Elements& el_;
  const Links& links_;
  Clustering mode_;
  // Oriented: every node's centroid, 24 bytes a node where el_.poly holds a whole polygon, for
  // the links' directions (a sweep reads its sources' at random).
  std::vector<Vec3> centroid_;

  // An oriented cluster s's radiosity towards a direction whose lobe weights are lw.
  RGB lobe_B(uint32_t s, const std::array<double, 6>& lw, const NodeRadiosity& B) const;
  // add_to_lobes with the unit direction w from receiver to source and its lobe weights.
  void add_to_lobes(size_t i, const RGB& x, const Vec3& w, const std::array<double, 6>& lw,
                    LobeRGB& H_lobe) const;
  // add_to_lobes for a link of no direction (a cluster's link to itself).
  void add_to_every_lobe(size_t i, const RGB& x, LobeRGB& H_lobe) const;
};

// Push and pull through the clusters. Clusters come before surfaces and parents before
// children, so push runs forward over 0 .. num_clusters() and pull backward.
//   push: X_total[c] = X[c] + X_total[parent] (the lobes likewise, when oriented without
//     exposure; with it X_lobe_total is left alone, handed_down reading X_lobe).
//   handed_down: what the clusters above patch root `root` hand to it: X_total of its parent
//     (isotropic), or its parent's lobes by the root's normal shares (oriented; with exposure
//     each cluster above's own lobes X_lobe, by normal shares and exposure); zero for a root
//     without a cluster above.
//   pull: B[c] = area average of its children; when oriented the lobes too (with exposure,
//     the exposure-weighted average of the patches inside).
void push_clusters(const Elements& el, Clustering mode, const std::vector<RGB>& X,
                   std::vector<RGB>& X_total, const std::vector<LobeRGB>& X_lobe,
                   std::vector<LobeRGB>& X_lobe_total);
RGB handed_down(const Elements& el, Clustering mode, uint32_t root, const std::vector<RGB>& X_total,
                const std::vector<LobeRGB>& X_lobe, const std::vector<LobeRGB>& X_lobe_total);
void pull_clusters(const Elements& el, Clustering mode, std::vector<RGB>& B,
                   std::vector<LobeRGB>& B_lobe);

}  // namespace hrad
