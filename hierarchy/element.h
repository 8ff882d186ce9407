// The element quadtree (Hanrahan, Salzman and Aupperle 1991, section 3): every input patch is
// the root of a tree whose elements split into four children (scene/geometry.h split4).
//
// Flat arrays linked by 32-bit indices, not a pointer tree. The four children of an element
// are contiguous (first_child .. first_child + 3). After renumber_by_patch() the elements of
// each patch are contiguous and in breadth-first order, so a parent always precedes its
// children: push runs forward over a patch's range and pull backward, without recursion.
#pragma once

#include <cstdint>
#include <vector>

#include "kernels/random.h"
#include "scene/geometry.h"

namespace hrad {

constexpr uint32_t kNoElement = 0xffffffffu;

// element_key packs (path << 6) | level into 64 bits: 2 bits a level leaves room for 29 levels.
constexpr int kMaxElementLevel = 28;

struct Elements {
  std::vector<Polygon> poly;
  std::vector<uint32_t> parent;
  std::vector<uint32_t> first_child;  // kNoElement for a leaf
  std::vector<uint32_t> patch;
  std::vector<uint8_t> level;
  std::vector<uint64_t> path;  // quadtree path: child index k at level l in bits 2(l-1)..2l-1

  size_t size() const { return poly.size(); }
  bool is_leaf(uint32_t e) const { return first_child[e] == kNoElement; }
  double area(uint32_t e) const { return poly[e].area; }
  const Vec3& centroid(uint32_t e) const { return poly[e].centroid; }
  uint64_t key(uint32_t e) const { return element_key(patch[e], path[e], level[e]); }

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

// Reorders the elements patch by patch, each patch breadth-first from its root, children in
// order 0..3. Returns old_to_new (size elements) and fills ranges. The order depends only on
// the trees' shapes, never on the order the splits happened in.
std::vector<uint32_t> renumber_by_patch(Elements& elements, size_t num_patches,
                                        PatchRanges& ranges);

}  // namespace hrad
