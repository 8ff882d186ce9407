// Building the clusters (hierarchy/cluster.h): the binary volume tree over the patches, and
// each patch's exposure in the oriented clusters above it. The links between clusters are in
// cluster_links.cpp, the transport through them (gather, push, pull) in cluster_transport.cpp.
#include "hierarchy/cluster.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "kernels/random.h"
#include "kernels/sampling.h"
#include "util/check.h"

namespace hrad {

namespace {

// A member of a set being split: a patch (ref < 0: patch -1 - ref) or a finished subtree
// (ref >= 0: a node of the temporary tree).
struct Item {
  int64_t ref;
  Vec3 center;
};

struct TempNode {
  std::array<int64_t, 2> child;
  Vec3 lo, hi;
};

struct TreeBuilder {
  const Scene& scene;
  std::vector<Vec3> patch_lo, patch_hi;
  std::vector<TempNode> nodes;

  Vec3 lo(int64_t ref) const { return ref < 0 ? patch_lo[-1 - ref] : nodes[ref].lo; }
  Vec3 hi(int64_t ref) const { return ref < 0 ? patch_hi[-1 - ref] : nodes[ref].hi; }

  // A binary tree over items[begin, end): median split along the widest axis of the centres.
  int64_t build(std::vector<Item>& items, size_t begin, size_t end) {
    if (end - begin == 1) return items[begin].ref;
    Vec3 cmin = items[begin].center, cmax = cmin;
    for (size_t i = begin + 1; i < end; ++i) {
      cmin = cmin.cwiseMin(items[i].center);
      cmax = cmax.cwiseMax(items[i].center);
    }
    int axis = 0;
    const Vec3 extent = cmax - cmin;
    if (extent.y() > extent[axis]) axis = 1;
    if (extent.z() > extent[axis]) axis = 2;
    const size_t mid = begin + (end - begin) / 2;
    std::nth_element(items.begin() + static_cast<std::ptrdiff_t>(begin),
                     items.begin() + static_cast<std::ptrdiff_t>(mid),
                     items.begin() + static_cast<std::ptrdiff_t>(end),
                     [axis](const Item& a, const Item& b) {
                       if (a.center[axis] != b.center[axis]) return a.center[axis] < b.center[axis];
                       return a.ref < b.ref;
                     });
    const int64_t left = build(items, begin, mid);
    const int64_t right = build(items, mid, end);
    TempNode node;
    node.child = {left, right};
    node.lo = lo(left).cwiseMin(lo(right));
    node.hi = hi(left).cwiseMax(hi(right));
    nodes.push_back(node);
    return static_cast<int64_t>(nodes.size() - 1);
  }

  Item item(int64_t ref) const { return {ref, 0.5 * (lo(ref) + hi(ref))}; }
};

}  // namespace

std::array<double, 6> lobe_weights(const Vec3& w) {
  return {std::max(0.0, w.x()),  std::max(0.0, -w.x()), std::max(0.0, w.y()),
          std::max(0.0, -w.y()), std::max(0.0, w.z()),  std::max(0.0, -w.z())};
}

std::array<double, 6> normal_shares(const Vec3& n) {
  std::array<double, 6> s{};
  for (int k = 0; k < 3; ++k) s[2 * k + (n[k] < 0 ? 1 : 0)] = n[k] * n[k];
  return s;
}

void build_nodes(const Scene& scene, Clustering mode, Elements& el,
                 const std::vector<uint8_t>* lit) {
  HRAD_CHECK_EQ(el.size(), 0u);
  const size_t num_patches = scene.patches.size();
  HRAD_CHECK(lit == nullptr || lit->size() == num_patches);
  const auto is_lit = [&](size_t p) { return lit == nullptr || (*lit)[p] != 0; };
  size_t num_lit = 0;
  for (size_t p = 0; p < num_patches; ++p) num_lit += is_lit(p) ? 1 : 0;
  if (mode == Clustering::none || num_lit < 2) {
    for (uint32_t p = 0; p < num_patches; ++p) el.add_root(p, scene.patches[p].poly);
    return;
  }
  TreeBuilder tb{scene, {}, {}, {}};
  tb.patch_lo.resize(num_patches);
  tb.patch_hi.resize(num_patches);
  for (size_t p = 0; p < num_patches; ++p) {
    const Polygon& poly = scene.patches[p].poly;
    Vec3 lo = poly.v[0], hi = poly.v[0];
    for (int i = 1; i < poly.n; ++i) {
      lo = lo.cwiseMin(poly.v[i]);
      hi = hi.cwiseMax(poly.v[i]);
    }
    tb.patch_lo[p] = lo;
    tb.patch_hi[p] = hi;
  }

  // Object groups: each a subtree over its own patches and its child groups, innermost first.
  // The members of group g (g = -1: the scene outside every group) are gathered in members[g + 1].
  const size_t num_groups = scene.groups.size();
  std::vector<std::vector<Item>> members(num_groups + 1);
  for (size_t p = 0; p < num_patches; ++p) {
    if (!is_lit(p)) continue;
    const int face = scene.patches[p].face;
    int g =
        face >= 0 && static_cast<size_t>(face) < scene.faces.size() ? scene.faces[face].group : -1;
    if (g < -1 || g >= static_cast<int>(num_groups)) g = -1;
    members[static_cast<size_t>(g + 1)].push_back(tb.item(-1 - static_cast<int64_t>(p)));
  }
  // Depth of every group (iteratively, so that a deep nesting cannot exhaust the stack; a
  // parent chain that loops or leaves the table ends at the scene).
  std::vector<int> parent(num_groups), depth(num_groups, -1);
  for (size_t g = 0; g < num_groups; ++g) {
    const int q = scene.groups[g].parent;
    parent[g] =
        q >= 0 && static_cast<size_t>(q) < num_groups && static_cast<size_t>(q) != g ? q : -1;
  }
  for (size_t g = 0; g < num_groups; ++g) {
    int d = 0;
    for (int q = parent[g]; q >= 0 && d <= static_cast<int>(num_groups); q = parent[q]) ++d;
    if (d > static_cast<int>(num_groups)) parent[g] = -1, d = 0;  // a loop: treat as top level
    depth[g] = d;
  }
  std::vector<size_t> by_depth(num_groups);
  for (size_t g = 0; g < num_groups; ++g) by_depth[g] = g;
  std::stable_sort(by_depth.begin(), by_depth.end(),
                   [&](size_t a, size_t b) { return depth[a] > depth[b]; });
  for (size_t g : by_depth) {
    std::vector<Item>& m = members[g + 1];
    if (m.empty()) continue;
    const int64_t ref = tb.build(m, 0, m.size());
    members[static_cast<size_t>(parent[g] + 1)].push_back(tb.item(ref));
    std::vector<Item>().swap(m);
  }
  std::vector<Item>& top = members[0];
  const int64_t root = tb.build(top, 0, top.size());
  HRAD_CHECK_GE(root, 0);

  // Cluster ids breadth-first from the root, so that parents precede children.
  std::vector<int64_t> order{root};
  std::vector<uint32_t> id_of(tb.nodes.size(), kNoElement);
  for (size_t head = 0; head < order.size(); ++head) {
    id_of[static_cast<size_t>(order[head])] = static_cast<uint32_t>(head);
    for (int64_t c : tb.nodes[static_cast<size_t>(order[head])].child) {
      if (c >= 0) order.push_back(c);
    }
  }
  const uint32_t num_clusters = static_cast<uint32_t>(order.size());
  HRAD_CHECK_LT(static_cast<size_t>(num_clusters) + num_patches, static_cast<size_t>(kNoElement));
  const auto element_of = [&](int64_t ref) {
    return ref < 0 ? num_clusters + static_cast<uint32_t>(-1 - ref)
                   : id_of[static_cast<size_t>(ref)];
  };

  el.cluster.resize(num_clusters);
  el.poly.resize(num_clusters);
  el.parent.assign(num_clusters, kNoElement);
  el.first_child.assign(num_clusters, kNoElement);
  el.patch.assign(num_clusters, kNoPatch);
  el.level.assign(num_clusters, 0);
  el.path.assign(num_clusters, 0);
  for (uint32_t p = 0; p < num_patches; ++p) el.add_root(p, scene.patches[p].poly);
  for (uint32_t c = 0; c < num_clusters; ++c) {
    const TempNode& t = tb.nodes[static_cast<size_t>(order[c])];
    ClusterNode& node = el.cluster[c];
    for (int k = 0; k < 2; ++k) {
      node.child[k] = element_of(t.child[k]);
      el.parent[node.child[k]] = c;
    }
    node.lo = t.lo;
    node.hi = t.hi;
  }
  // Sums bottom-up: area, centroid, orientation, reflectance, radius.
  for (uint32_t c = num_clusters; c-- > 0;) {
    ClusterNode& node = el.cluster[c];
    double area = 0, rho = 0;
    Vec3 moment = Vec3::Zero();
    std::array<double, 6> axis{};
    for (uint32_t child : node.child) {
      const double A = el.poly[child].area;
      area += A;
      moment += A * el.poly[child].centroid;
      if (el.is_cluster(child)) {
        const ClusterNode& cn = el.cluster[child];
        for (int k = 0; k < 6; ++k) axis[k] += cn.axis_area[k];
        rho = std::max(rho, cn.rho_max);
      } else {
        const std::array<double, 6> s = normal_shares(el.poly[child].normal);
        for (int k = 0; k < 6; ++k) axis[k] += A * s[k];
        rho = std::max(rho, scene.patches[el.patch[child]].rho.maxCoeff());
      }
    }
    Polygon& poly = el.poly[c];
    poly.n = 0;
    poly.area = area;
    poly.centroid = area > 0 ? Vec3(moment / area) : Vec3(0.5 * (node.lo + node.hi));
    poly.normal = Vec3::Zero();
    node.axis_area = axis;
    node.rho_max = rho;
    // The smaller of two bounds: the box's farthest corner, and the children's spheres.
    double corner = 0, spheres = 0;
    for (int i = 0; i < 8; ++i) {
      const Vec3 q((i & 1) ? node.hi.x() : node.lo.x(), (i & 2) ? node.hi.y() : node.lo.y(),
                   (i & 4) ? node.hi.z() : node.lo.z());
      corner = std::max(corner, (q - poly.centroid).norm());
    }
    for (uint32_t child : node.child) {
      spheres = std::max(spheres,
                         (el.poly[child].centroid - poly.centroid).norm() + node_radius(el, child));
    }
    node.radius = std::min(corner, spheres);
    poly.size = 2 * node.radius;
  }
  // Patch ranges in tree order (depth first), top-down: a parent's range splits between its
  // children in child order.
  std::vector<uint32_t> count(num_clusters, 0);
  for (uint32_t c = num_clusters; c-- > 0;) {
    for (uint32_t child : el.cluster[c].child) count[c] += el.is_cluster(child) ? count[child] : 1;
  }
  el.cluster_patches.assign(count[0], 0);  // the lit patches
  el.cluster_roots.assign(count[0], kNoElement);
  el.cluster_position.assign(num_patches, kNoElement);
  el.cluster[0].first = 0;
  el.cluster[0].end = count[0];
  for (uint32_t c = 0; c < num_clusters; ++c) {
    uint32_t at = el.cluster[c].first;
    el.cluster[c].exposed_area = el.cluster[c].axis_area;
    for (uint32_t child : el.cluster[c].child) {
      if (el.is_cluster(child)) {
        el.cluster[child].first = at;
        el.cluster[child].end = at + count[child];
        at += count[child];
      } else {
        el.cluster_position[el.patch[child]] = at;
        el.cluster_roots[at] = child;
        el.cluster_patches[at++] = el.patch[child];
      }
    }
  }
  el.cluster_patch_cdf.assign(el.cluster_patches.size() + 1, 0);
  el.cluster_patch_poly.resize(el.cluster_patches.size());
  for (size_t i = 0; i < el.cluster_patches.size(); ++i) {
    el.cluster_patch_poly[i] = scene.patches[el.cluster_patches[i]].poly;
    el.cluster_patch_cdf[i + 1] = el.cluster_patch_cdf[i] + el.cluster_patch_poly[i].area;
  }
}

void compute_cluster_exposure(const Scene& scene, const Visibility& visibility, Elements& el,
                              int rays, uint64_t seed) {
  HRAD_CHECK_GT(rays, 0);
  const uint32_t C = static_cast<uint32_t>(el.num_clusters());
  if (C == 0) return;
  uint64_t total = 0;
  for (uint32_t c = 0; c < C; ++c) {
    el.cluster[c].exposure = static_cast<uint32_t>(total);
    total += el.cluster[c].end - el.cluster[c].first;
    HRAD_CHECK_LT(total, static_cast<uint64_t>(kNoElement));
  }
  el.cluster_exposure.assign(static_cast<size_t>(total), 1.0f);
  const double offset = ray_offset(scene);
  const int m = std::max(1, static_cast<int>(std::lround(std::sqrt(static_cast<double>(rays)))));
  const int n = m * m;
  const size_t P = el.cluster_patches.size();
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, P, 16), [&](const tbb::blocked_range<size_t>& range) {
        std::vector<Vec3> hits;
        hits.reserve(static_cast<size_t>(n));
        for (size_t i = range.begin(); i != range.end(); ++i) {
          const uint32_t p = el.cluster_patches[i];
          const Polygon& poly = scene.patches[p].poly;
          Rng rng(hash_combine(seed, p));
          hits.clear();
          const PolygonSampler sample(poly);
          for (int k = 0; k < n; ++k) {
            const auto [x, d] = stratified_cosine_ray(sample, poly.normal, k, m, rng);
            const auto hit =
                first_hit_leaving(visibility, x, poly.normal, d, static_cast<int>(p), offset);
            if (hit) hits.push_back(hit->point);  // a ray that meets nothing leaves every cluster
          }
          // A ray starts inside every cluster above the patch, and a box is convex: it is blocked
          // inside cluster c when what it meets first lies in c's box (to the ray offset: Embree's
          // hit points are single precision).
          for (uint32_t c = el.parent[el.cluster_roots[i]]; c != kNoElement; c = el.parent[c]) {
            const ClusterNode& node = el.cluster[c];
            const Vec3 tol = Vec3::Constant(std::max(offset, kPlaneTolerance * el.poly[c].size));
            const Vec3 lo = node.lo - tol, hi = node.hi + tol;
            int blocked = 0;
            for (const Vec3& q : hits) {
              blocked += (q.array() >= lo.array()).all() && (q.array() <= hi.array()).all() ? 1 : 0;
            }
            // (k + 1/2) / (n + 1): never 0 or 1, so that no surface is cut off by its sample.
            el.cluster_exposure[node.exposure + (i - node.first)] =
                static_cast<float>((n - blocked + 0.5) / (n + 1));
          }
        }
      });
  tbb::parallel_for(uint32_t(0), C, [&](uint32_t c) {
    std::array<double, 6> a{};
    for_each_exposed_share(el, c, [&](uint32_t, int k, double w) { a[k] += w; });
    el.cluster[c].exposed_area = a;
  });
}

}  // namespace hrad
