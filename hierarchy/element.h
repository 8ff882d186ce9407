// The element quadtree (Hanrahan, Salzman and Aupperle 1991, section 3): every input patch is
// the root of a tree whose elements split into four children (scene/geometry.h split4).
//
// Flat arrays linked by 32-bit indices, not a pointer tree. The four children of an element
// are contiguous (first_child .. first_child + 3). After renumber_by_patch() the elements of
// each patch are contiguous and in breadth-first order, so a parent always precedes its
// children: push runs forward over a patch's range and pull backward, without recursion.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "kernels/random.h"
#include "scene/geometry.h"

namespace hrad {

constexpr uint32_t kNoElement = 0xffffffffu;
// Elements::patch of a cluster node.
constexpr uint32_t kNoPatch = 0xffffffffu;

// element_key packs (path << 6) | level into 64 bits: 2 bits a level leaves room for 29 levels.
constexpr int kMaxElementLevel = 28;

// What a cluster node holds besides the fields every node has (hierarchy/cluster.h): a volume
// over patches (Sillion 1995; Smits, Arvo and Greenberg 1994) with two children, each a
// cluster or a patch's quadtree root.
struct ClusterNode {
  std::array<uint32_t, 2> child{kNoElement, kNoElement};
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // bounding box of its patches
  double radius = 0;  // bounding sphere about the node's centroid (poly.centroid)
  // Its patches' area by orientation: axis_area[2k] sums A n_k^2 over patches with n_k > 0,
  // axis_area[2k + 1] over n_k < 0 (k = x, y, z); the six add up to the area.
  std::array<double, 6> axis_area{};
  double rho_max = 0;           // largest reflectance channel of its patches
  uint32_t first = 0, end = 0;  // its patches: Elements::cluster_patches[first .. end)
  // The exposure of its patches (hierarchy/cluster.h, compute_cluster_exposure): patch
  // cluster_patches[first + j] has Elements::cluster_exposure[exposure + j]; exposed_area is
  // axis_area with each patch's area weighted by it (axis_area itself without exposure).
  uint32_t exposure = 0;
  std::array<double, 6> exposed_area{};
};

struct Elements {
  // Every node: a cluster (indices 0 .. num_clusters() - 1, parents before children, built once
  // and never renumbered) or a surface element (a polygon of one patch). A cluster's poly holds
  // no vertices (n = 0): only its area (of the patches inside), area-weighted centroid and size
  // (twice its radius).
  std::vector<Polygon> poly;
  std::vector<uint32_t> parent;
  std::vector<uint32_t> first_child;  // kNoElement for a leaf
  std::vector<uint32_t> patch;
  std::vector<uint8_t> level;
  std::vector<uint64_t> path;  // quadtree path: child index k at level l in bits 2(l-1)..2l-1
  // Cluster nodes only, indexed by node: cluster[c] for c < num_clusters().
  std::vector<ClusterNode> cluster;
  // The lit patches' ids in tree order (ClusterNode::first/end).
  std::vector<uint32_t> cluster_patches;
  std::vector<double> cluster_patch_cdf;   // prefix sums of their areas (one more entry)
  // Their polygons in the same order, so that a cluster link's draws on the patches of one
  // cluster read neighbouring memory (scene order scattered them over the scene's patches).
  std::vector<Polygon> cluster_patch_poly;
  std::vector<uint32_t> cluster_roots;     // the root element of each (renumbering carries it)
  std::vector<uint32_t> cluster_position;  // a patch's index in cluster_patches (kNoElement: none)
  // The fraction of each patch's view that leaves each cluster above it unblocked
  // (ClusterNode::exposure); empty: every patch counts as fully exposed.
  std::vector<float> cluster_exposure;

  size_t size() const { return poly.size(); }
  size_t num_clusters() const { return cluster.size(); }
  bool is_cluster(uint32_t e) const { return e < cluster.size(); }
  // A leaf is a surface element without children (a cluster always has two).
  bool is_leaf(uint32_t e) const { return first_child[e] == kNoElement && !is_cluster(e); }
  double area(uint32_t e) const { return poly[e].area; }
  const Vec3& centroid(uint32_t e) const { return poly[e].centroid; }
  uint64_t key(uint32_t e) const {
    return is_cluster(e) ? hash_combine(0x636c757374ull, e)
                         : element_key(patch[e], path[e], level[e]);
  }

  // Appends the root element of a patch; returns its index.
  uint32_t add_root(uint32_t patch_id, const Polygon& p);

  // Splits a leaf into four children (appended, contiguous); returns the first child.
  // An element already split returns its existing first child.
  uint32_t split(uint32_t e);
};

// Per-patch index ranges after renumber_by_patch: the elements of patch p are
// [begin[p], begin[p + 1]), the root at begin[p].
struct PatchRanges {
  std::vector<uint32_t> begin;
  uint32_t root(uint32_t p) const { return begin[p]; }
  uint32_t end(uint32_t p) const { return begin[p + 1]; }
  size_t patches() const { return begin.empty() ? 0 : begin.size() - 1; }
};

// Reorders the surface elements patch by patch (after the clusters, which keep their indices), each
// patch breadth-first from its root, children in order 0..3. Returns old_to_new (size elements) and
// fills ranges. The order depends only on the trees' shapes, never on the order the splits happened
// in.
std::vector<uint32_t> renumber_by_patch(Elements& elements, size_t num_patches,
                                        PatchRanges& ranges);

}  // namespace hrad
