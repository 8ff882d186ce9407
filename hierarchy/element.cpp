#include "hierarchy/element.h"

#include "util/check.h"

namespace hrad {

uint32_t Elements::add_root(uint32_t patch_id, const Polygon& p) {
  HRAD_CHECK_LT(size(), static_cast<size_t>(kNoElement));
  poly.push_back(p);
  parent.push_back(kNoElement);
  first_child.push_back(kNoElement);
  patch.push_back(patch_id);
  level.push_back(0);
  path.push_back(0);
  return static_cast<uint32_t>(size() - 1);
}

uint32_t Elements::split(uint32_t e) {
  if (first_child[e] != kNoElement) return first_child[e];
  HRAD_CHECK_LT(static_cast<int>(level[e]), kMaxElementLevel);
  HRAD_CHECK_LT(size() + 4, static_cast<size_t>(kNoElement));
  const std::array<Polygon, 4> children = split4(poly[e]);
  const uint32_t first = static_cast<uint32_t>(size());
  const uint8_t child_level = static_cast<uint8_t>(level[e] + 1);
  const uint64_t parent_path = path[e];
  const uint32_t patch_id = patch[e];
  for (int k = 0; k < 4; ++k) {
    poly.push_back(children[k]);
    parent.push_back(e);
    first_child.push_back(kNoElement);
    patch.push_back(patch_id);
    level.push_back(child_level);
    path.push_back(parent_path | (static_cast<uint64_t>(k) << (2 * (child_level - 1))));
  }
  first_child[e] = first;
  return first;
}

std::vector<uint32_t> renumber_by_patch(Elements& el, size_t num_patches, PatchRanges& ranges) {
  const size_t n = el.size();
  const uint32_t num_clusters = static_cast<uint32_t>(el.num_clusters());
  std::vector<uint32_t> roots(num_patches, kNoElement);
  for (uint32_t e = num_clusters; e < n; ++e) {
    if (el.parent[e] == kNoElement || el.is_cluster(el.parent[e])) {
      HRAD_CHECK_LT(static_cast<size_t>(el.patch[e]), num_patches);
      HRAD_CHECK_EQ(roots[el.patch[e]], kNoElement);
      roots[el.patch[e]] = e;
    }
  }
  std::vector<uint32_t> order;  // new index -> old index
  order.reserve(n);
  for (uint32_t c = 0; c < num_clusters; ++c) order.push_back(c);
  ranges.begin.assign(num_patches + 1, 0);
  for (size_t p = 0; p < num_patches; ++p) {
    ranges.begin[p] = static_cast<uint32_t>(order.size());
    HRAD_CHECK_NE(roots[p], kNoElement);
    // Breadth-first: the queue is the output itself.
    size_t head = order.size();
    order.push_back(roots[p]);
    while (head < order.size()) {
      const uint32_t e = order[head++];
      if (el.first_child[e] != kNoElement) {
        for (uint32_t k = 0; k < 4; ++k) order.push_back(el.first_child[e] + k);
      }
    }
  }
  ranges.begin[num_patches] = static_cast<uint32_t>(order.size());
  HRAD_CHECK_EQ(order.size(), n);

  std::vector<uint32_t> old_to_new(n);
  for (uint32_t i = 0; i < n; ++i) old_to_new[order[i]] = i;
  auto remap = [&](uint32_t e) { return e == kNoElement ? kNoElement : old_to_new[e]; };

  Elements out;
  out.poly.resize(n);
  out.parent.resize(n);
  out.first_child.resize(n);
  out.patch.resize(n);
  out.level.resize(n);
  out.path.resize(n);
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t o = order[i];
    out.poly[i] = el.poly[o];
    out.parent[i] = remap(el.parent[o]);
    out.first_child[i] = remap(el.first_child[o]);
    out.patch[i] = el.patch[o];
    out.level[i] = el.level[o];
    out.path[i] = el.path[o];
  }
  out.cluster = std::move(el.cluster);
  for (ClusterNode& c : out.cluster) {
    for (uint32_t& child : c.child) child = remap(child);
  }
  out.cluster_patches = std::move(el.cluster_patches);
  out.cluster_patch_cdf = std::move(el.cluster_patch_cdf);
  out.cluster_patch_poly = std::move(el.cluster_patch_poly);
  out.cluster_roots = std::move(el.cluster_roots);
  for (uint32_t& r : out.cluster_roots) r = remap(r);
  out.cluster_position = std::move(el.cluster_position);
  out.cluster_exposure = std::move(el.cluster_exposure);
  el = std::move(out);
  return old_to_new;
}

}  // namespace hrad
