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

namespace {

// Every patch inside cluster c with its weight in each lobe k it faces: A e s_k, its area, its
// exposure in c and its normal's share of the lobe; f(root, k, weight).
template <class F>
void for_each_exposed_share(const Elements& el, uint32_t c, F&& f) {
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

}  // namespace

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

namespace {

// Node e's projected area P(w) (projected_area), its store looked up once for the many
// directions of a link's sample pairs.
class Projection {
 public:
  Projection(const Elements& el, Clustering mode, uint32_t e) {
    if (!el.is_cluster(e)) {
      area_ = el.poly[e].area;
      normal_ = el.poly[e].normal;
    } else if (mode != Clustering::oriented) {
      constant_ = true;
      area_ = 0.25 * el.poly[e].area;
    } else {
      axis_ = &el.cluster[e].axis_area;
    }
  }
  double operator()(const Vec3& w) const {
    if (constant_) return area_;
    if (axis_ == nullptr) return area_ * std::max(0.0, normal_.dot(w));
    const std::array<double, 6> lw = lobe_weights(w);
    double P = 0;
    for (int k = 0; k < 6; ++k) P += (*axis_)[k] * lw[k];
    return P;
  }

 private:
  const std::array<double, 6>* axis_ = nullptr;  // an oriented cluster's lobe areas
  bool constant_ = false;                        // an isotropic cluster's A / 4
  double area_ = 0;
  Vec3 normal_ = Vec3::Zero();
};

}  // namespace

double projected_area(const Elements& el, Clustering mode, uint32_t e, const Vec3& w) {
  return Projection(el, mode, e)(w);
}

namespace {

// The largest projected area of node e over all directions (a bound).
double max_projected_area(const Elements& el, Clustering mode, uint32_t e) {
  if (!el.is_cluster(e)) return el.poly[e].area;
  if (mode != Clustering::oriented) return 0.25 * el.poly[e].area;
  const std::array<double, 6>& a = el.cluster[e].axis_area;
  // sum_k a_k max(0, +-w_k) <= |(max(a+x, a-x), ...)| |w| (Cauchy-Schwarz).
  double s = 0;
  for (int k = 0; k < 3; ++k) {
    const double m = std::max(a[2 * k], a[2 * k + 1]);
    s += m * m;
  }
  return std::sqrt(s);
}

bool box_in_front(const ClusterNode& c, double cluster_size, const Polygon& p) {
  const double tol = kPlaneTolerance * std::max(cluster_size, p.size);
  for (int i = 0; i < 8; ++i) {
    const Vec3 q((i & 1) ? c.hi.x() : c.lo.x(), (i & 2) ? c.hi.y() : c.lo.y(),
                 (i & 4) ? c.hi.z() : c.lo.z());
    if (plane_distance(p, q) > tol) return true;
  }
  return false;
}

}  // namespace

bool nodes_face_each_other(const Elements& el, uint32_t a, uint32_t b) {
  const bool ca = el.is_cluster(a), cb = el.is_cluster(b);
  if (!ca && !cb) {
    return has_part_in_front(el.poly[a], el.poly[b]) && has_part_in_front(el.poly[b], el.poly[a]);
  }
  if (ca && cb) return true;
  const uint32_t c = ca ? a : b, s = ca ? b : a;
  return box_in_front(el.cluster[c], el.poly[c].size, el.poly[s]);
}

namespace {
// The ends of r <- s, centroids d apart with radii Rr and Rs, too close for the far field.
bool spheres_too_close(uint32_t r, uint32_t s, double d, double Rr, double Rs, double separation) {
  return r == s || !(d > separation * (Rr + Rs));
}
}  // namespace

bool cluster_link_must_split(const Elements& el, uint32_t r, uint32_t s, double separation) {
  const double d = (el.poly[s].centroid - el.poly[r].centroid).norm();
  return spheres_too_close(r, s, d, node_radius(el, r), node_radius(el, s), separation);
}

ClusterEstimate cluster_estimate(const Elements& el, Clustering mode, uint32_t r, uint32_t s,
                                 double separation) {
  ClusterEstimate e;
  const double d = (el.poly[s].centroid - el.poly[r].centroid).norm();
  const double Rr = node_radius(el, r), Rs = node_radius(el, s);
  if (spheres_too_close(r, s, d, Rr, Rs, separation)) {
    e.must_split = true;
    e.rs = {1, 0, 1};
    e.sr = {1, 0, 1};
    return e;
  }
  const auto bound = [&](uint32_t source, double gap) {
    const double F = std::min(1.0, max_projected_area(el, mode, source) / (kPi * gap * gap));
    return FFEstimate{F, 0, F};
  };
  e.rs = bound(s, d - Rr);
  e.sr = bound(r, d - Rs);
  return e;
}

double cluster_link_factor(const Elements& el, Clustering mode, uint32_t r, uint32_t s) {
  const Vec3 d = el.poly[s].centroid - el.poly[r].centroid;
  const double d2 = d.squaredNorm();
  if (!(d2 > 0) || !(el.poly[r].area > 0)) return 0;
  const Vec3 w = d / std::sqrt(d2);
  return projected_area(el, mode, s, -w) * projected_area(el, mode, r, w) /
         (kPi * el.poly[r].area * d2);
}

namespace {

// Points on node e drawn by area (u, v, t uniform), with the normal there; the node's patch
// range is looked up once for the many draws of a link.
class NodeSampler {
 public:
  NodeSampler(const Elements& el, uint32_t e) : el_(el) {
    if (!el.is_cluster(e)) {
      poly_ = &el.poly[e];
      return;
    }
    const ClusterNode& c = el.cluster[e];
    first_ = c.first;
    end_ = c.end;
    lo_ = el.cluster_patch_cdf[c.first];
    hi_ = el.cluster_patch_cdf[c.end];
  }
  void operator()(double u, double v, double t, Vec3& x, Vec3& n) const {
    if (poly_ != nullptr) {
      x = poly_->point(u, v);
      n = poly_->normal;
      return;
    }
    const double target = lo_ + t * (hi_ - lo_);
    // std::upper_bound over cdf[first + 1, end), with a select for its branch: the targets are
    // random, so upper_bound's branch mispredicted at half its steps (a cluster link draws 32
    // points). base[0 .. len] holds the answer throughout.
    const double* base = el_.cluster_patch_cdf.data() + first_ + 1;
    size_t len = end_ - first_ - 1;
    if (len > 0) {
      while (len > 1) {
        const size_t half = len / 2;
        base = base[half] <= target ? base + half : base;
        len -= half;
      }
      base += *base <= target ? 1 : 0;
    }
    const size_t i = static_cast<size_t>(base - el_.cluster_patch_cdf.data()) - 1;
    const Polygon& p = el_.cluster_patch_poly[std::min<size_t>(i, end_ - 1)];
    x = p.point(u, v);
    n = p.normal;
  }

 private:
  const Elements& el_;
  const Polygon* poly_ = nullptr;  // a surface element
  size_t first_ = 0, end_ = 0;     // a cluster's range of cluster_patches
  double lo_ = 0, hi_ = 0;
};

}  // namespace

namespace {

// Pair i of the n a link's key draws: a point and its normal on each end.
struct SamplePair {
  Vec3 x, nx, y, ny;
};
template <class F>
void for_each_sample_pair(const Elements& el, uint32_t r, uint32_t s, int n, uint64_t key, F&& f) {
  Rng rng(key);
  const NodeSampler sample_r(el, r), sample_s(el, s);
  for (int i = 0; i < n; ++i) {
    SamplePair p;
    const double a0 = rng.uniform(), a1 = rng.uniform(), a2 = rng.uniform();
    const double b0 = rng.uniform(), b1 = rng.uniform(), b2 = rng.uniform();
    sample_r(a0, a1, a2, p.x, p.nx);
    sample_s(b0, b1, b2, p.y, p.ny);
    f(p);
  }
}

}  // namespace

ClusterLinkSamples cluster_link_samples(const Elements& el, Clustering mode, uint32_t r, uint32_t s,
                                        int n, const Visibility* visibility, int rays,
                                        uint64_t key) {
  // The visible fraction is weighted by both cosines: a pair facing away (weight 0) cannot
  // change it, so it is traced only when no pair faces the other way (then the plain fraction
  // answers). Pairs to trace are kept on the stack, kMaxClusterRays at most.
  HRAD_CHECK_LE(rays, kMaxClusterRays);
  struct Segments {
    Vec3 x[kMaxClusterRays], nx[kMaxClusterRays], y[kMaxClusterRays], ny[kMaxClusterRays];
    double w[kMaxClusterRays];
    int size = 0;
    void add(const SamplePair& p, double weight) {
      x[size] = p.x, nx[size] = p.nx, y[size] = p.y, ny[size] = p.ny, w[size] = weight;
      ++size;
    }
  };
  const bool trace = visibility != nullptr && rays > 0;
  Segments facing, all;  // all: only while no facing pair has been drawn
  const Projection P_r(el, mode, r), P_s(el, mode, s);
  double transfer = 0;
  int count = 0, drawn = 0;
  for_each_sample_pair(el, r, s, std::max(n, trace ? rays : 0), key, [&](const SamplePair& p) {
    const Vec3 d = p.y - p.x;
    const double d2 = d.squaredNorm();
    const bool for_rays = trace && drawn < rays;
    ++drawn;
    if (!(d2 > 0)) return;
    if (drawn <= n) {
      const Vec3 w = d * (1 / std::sqrt(d2));
      transfer += P_s(-w) * P_r(w) / d2;
      ++count;
    }
    if (!for_rays) return;
    // The cosines' product, (n_x . d)(-n_y . d) / |d|^2.
    const double w = std::max(0.0, p.nx.dot(d)) * std::max(0.0, -p.ny.dot(d)) / d2;
    if (w > 0) {
      facing.add(p, w);
    } else if (facing.size == 0) {
      all.add(p, w);
    }
  });
  ClusterLinkSamples out;
  out.F = count > 0 && el.poly[r].area > 0 ? transfer / count / (kPi * el.poly[r].area) : 0;
  const Segments& traced = facing.size > 0 ? facing : all;
  if (traced.size == 0) return out;
  uint8_t visible[kMaxClusterRays];
  visibility->segments_visible(traced.x, traced.y, traced.nx, traced.ny, traced.size, visible);
  double seen = 0, weight = 0, weighted = 0;
  for (int i = 0; i < traced.size; ++i) {
    seen += visible[i] ? 1 : 0;
    weight += traced.w[i];
    weighted += visible[i] ? traced.w[i] : 0;
  }
  out.V = weight > 0 ? weighted / weight : seen / traced.size;
  return out;
}

Gatherer::Gatherer(const Elements& el, const Links& links, Clustering mode)
    : el_(el), links_(links), mode_(mode) {
  if (mode_ != Clustering::oriented || el_.num_clusters() == 0) return;
  centroid_.resize(el_.size());
  for (size_t e = 0; e < el_.size(); ++e) centroid_[e] = el_.poly[e].centroid;
}

RGB Gatherer::lobe_B(uint32_t s, const std::array<double, 6>& lw, const NodeRadiosity& B) const {
  const std::array<double, 6>& a = el_.cluster[s].exposed_area;
  double P = 0;
  RGB sum = RGB::Zero();
  for (int k = 0; k < 6; ++k) {
    const double w = a[k] * lw[k];
    P += w;
    sum += w * B.B_lobe[s][k];
  }
  return P > 0 ? RGB(sum / P) : RGB(RGB::Zero());
}

RGB Gatherer::source_B(size_t i, const NodeRadiosity& B) const {
  const uint32_t s = links_.source[i];
  if (!oriented_cluster(s)) return B.B[s];
  const uint32_t r = links_.receiver[i];
  const Vec3 d = centroid_[r] - centroid_[s];
  const double len = d.norm();
  if (!(len > 0)) return B.B[s];
  return lobe_B(s, lobe_weights(d / len), B);
}

double Gatherer::share(size_t i, uint32_t root) const {
  const uint32_t s = links_.source[i];
  const double A = el_.poly[root].area;
  if (mode_ != Clustering::oriented) return A / el_.poly[s].area;
  const uint32_t r = links_.receiver[i];
  const Vec3 d = centroid_[r] - centroid_[s];
  const double len = d.norm();
  if (!(len > 0)) return A / el_.poly[s].area;
  const std::array<double, 6> lw = lobe_weights(d / len);
  const std::array<double, 6> ns = normal_shares(el_.poly[root].normal);
  const std::array<double, 6>& a = el_.cluster[s].exposed_area;
  double P = 0, mine = 0;
  for (int k = 0; k < 6; ++k) {
    P += a[k] * lw[k];
    mine += ns[k] * lw[k];
  }
  return P > 0 ? A * exposure_in(el_, s, root) * mine / P : 0;
}

void Gatherer::add_to_lobes(size_t i, const RGB& x, LobeRGB& H) const {
  const uint32_t r = links_.receiver[i], s = links_.source[i];
  const Vec3 d = centroid_[s] - centroid_[r];
  const double len = d.norm();
  if (!(len > 0)) {
    add_to_every_lobe(i, x, H);
    return;
  }
  const Vec3 w = d / len;
  add_to_lobes(i, x, w, lobe_weights(w), H);
}

void Gatherer::add_to_every_lobe(size_t i, const RGB& x, LobeRGB& H) const {
  // A cluster's link to itself (kept by a budget) comes from no one direction: every lobe
  // gets the same irradiance, so every surface inside gets F x.
  const RGB G = static_cast<double>(links_.F[i]) * x;
  for (RGB& h : H) h += G;
}

void Gatherer::add_to_lobes(size_t i, const RGB& x, const Vec3& w, const std::array<double, 6>& lw,
                            LobeRGB& H) const {
  const uint32_t r = links_.receiver[i];
  const double P = projected_area(el_, Clustering::oriented, r, w);
  if (!(P > 0)) return;
  // F_rs = G P_r / A_r with G the irradiance on a surface facing the source: lobe k of the
  // receiver takes G w_k.
  const RGB G = (static_cast<double>(links_.F[i]) * el_.poly[r].area / P) * x;
  for (int k = 0; k < 6; ++k) {
    if (lw[k] > 0) H[k] += lw[k] * G;
  }
}

void Gatherer::lobes_at(uint32_t r, const NodeRadiosity& B, LobeRGB& H) const {
  for (RGB& h : H) h = RGB::Zero();
  for (uint32_t i = links_.receiver_begin[r], end = links_.receiver_begin[r + 1]; i < end; ++i) {
    // The link's direction once for both ends: the source's lobes towards r are the receiver's
    // towards s with each axis's two lobes swapped (the same doubles as source_B's, negated).
    const uint32_t s = links_.source[i];
    const Vec3 d = centroid_[s] - centroid_[r];
    const double len = d.norm();
    if (!(len > 0)) {
      add_to_every_lobe(i, B.B[s], H);
      continue;
    }
    const Vec3 w = d / len;
    const std::array<double, 6> lw = lobe_weights(w);
    if (!oriented_cluster(s)) {
      add_to_lobes(i, B.B[s], w, lw, H);
      continue;
    }
    const std::array<double, 6> lw_s = {lw[1], lw[0], lw[3], lw[2], lw[5], lw[4]};
    add_to_lobes(i, lobe_B(s, lw_s, B), w, lw, H);
  }
}

RGB Gatherer::at(uint32_t r, const NodeRadiosity& B) const {
  if (oriented_cluster(r)) {
    LobeRGB H;
    lobes_at(r, B, H);
    const std::array<double, 6>& a = el_.cluster[r].axis_area;
    RGB sum = RGB::Zero();
    for (int k = 0; k < 6; ++k) sum += a[k] * H[k];
    return el_.poly[r].area > 0 ? RGB(sum / el_.poly[r].area) : RGB(RGB::Zero());
  }
  RGB H = RGB::Zero();
  for (uint32_t i = links_.receiver_begin[r], end = links_.receiver_begin[r + 1]; i < end; ++i) {
    H += static_cast<double>(links_.F[i]) * source_B(i, B);
  }
  return H;
}

void push_clusters(const Elements& el, Clustering mode, const std::vector<RGB>& X,
                   std::vector<RGB>& X_total, const std::vector<LobeRGB>& X_lobe,
                   std::vector<LobeRGB>& X_lobe_total) {
  const uint32_t n = static_cast<uint32_t>(el.num_clusters());
  // With exposure each cluster's lobes go down level by level (handed_down): no totals.
  const bool lobe_totals = mode == Clustering::oriented && el.cluster_exposure.empty();
  if (lobe_totals) X_lobe_total.resize(n);
  for (uint32_t c = 0; c < n; ++c) {
    const uint32_t p = el.parent[c];
    X_total[c] = p == kNoElement ? X[c] : RGB(X[c] + X_total[p]);
    if (lobe_totals) {
      for (int k = 0; k < 6; ++k) {
        X_lobe_total[c][k] =
            p == kNoElement ? X_lobe[c][k] : RGB(X_lobe[c][k] + X_lobe_total[p][k]);
      }
    }
  }
}

RGB handed_down(const Elements& el, Clustering mode, uint32_t root, const std::vector<RGB>& X_total,
                const std::vector<LobeRGB>& X_lobe, const std::vector<LobeRGB>& X_lobe_total) {
  const uint32_t p = el.parent[root];
  if (p == kNoElement) return RGB::Zero();
  if (mode != Clustering::oriented) return X_total[p];
  const std::array<double, 6> s = normal_shares(el.poly[root].normal);
  RGB sum = RGB::Zero();
  if (el.cluster_exposure.empty()) {
    for (int k = 0; k < 6; ++k) sum += s[k] * X_lobe_total[p][k];
    return sum;
  }
  // Each cluster above hands lobe k to its surfaces by exposure, scaled so that the lobe's
  // power is kept: e a_k / ae_k (ClusterNode::exposed_area).
  for (uint32_t c = p; c != kNoElement; c = el.parent[c]) {
    const ClusterNode& node = el.cluster[c];
    const double e = exposure_in(el, c, root);
    for (int k = 0; k < 6; ++k) {
      if (s[k] > 0 && node.exposed_area[k] > 0) {
        sum += (s[k] * e * node.axis_area[k] / node.exposed_area[k]) * X_lobe[c][k];
      }
    }
  }
  return sum;
}

void pull_clusters(const Elements& el, Clustering mode, std::vector<RGB>& B,
                   std::vector<LobeRGB>& B_lobe) {
  const uint32_t n = static_cast<uint32_t>(el.num_clusters());
  const bool oriented = mode == Clustering::oriented;
  const bool exposure = !el.cluster_exposure.empty();
  // Without exposure a cluster's lobes are its children's; with it, below.
  const bool child_lobes = oriented && !exposure;
  if (oriented) B_lobe.resize(n);
  for (uint32_t c = n; c-- > 0;) {
    const ClusterNode& node = el.cluster[c];
    RGB sum = RGB::Zero();
    LobeRGB lobe;
    for (RGB& x : lobe) x = RGB::Zero();
    for (uint32_t child : node.child) {
      const double A = el.poly[child].area;
      sum += A * B[child];
      if (!child_lobes) continue;
      if (el.is_cluster(child)) {
        const std::array<double, 6>& a = el.cluster[child].axis_area;
        for (int k = 0; k < 6; ++k) lobe[k] += a[k] * B_lobe[child][k];
      } else {
        const std::array<double, 6> s = normal_shares(el.poly[child].normal);
        for (int k = 0; k < 6; ++k) lobe[k] += (A * s[k]) * B[child];
      }
    }
    const double A = el.poly[c].area;
    B[c] = A > 0 ? RGB(sum / A) : RGB(RGB::Zero());
    if (child_lobes) {
      for (int k = 0; k < 6; ++k) {
        const double a = node.axis_area[k];
        B_lobe[c][k] = a > 0 ? RGB(lobe[k] / a) : RGB(RGB::Zero());
      }
    }
  }
  if (!oriented || !exposure) return;
  // With exposure a cluster's lobe radiosity weighs each patch inside by its own exposure
  // there, which differs from level to level: summed over the patches, not the children.
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n, 16),
                    [&](const tbb::blocked_range<uint32_t>& range) {
                      for (uint32_t c = range.begin(); c != range.end(); ++c) {
                        LobeRGB lobe;
                        for (RGB& x : lobe) x = RGB::Zero();
                        for_each_exposed_share(
                            el, c, [&](uint32_t root, int k, double w) { lobe[k] += w * B[root]; });
                        for (int k = 0; k < 6; ++k) {
                          const double a = el.cluster[c].exposed_area[k];
                          B_lobe[c][k] = a > 0 ? RGB(lobe[k] / a) : RGB(RGB::Zero());
                        }
                      }
                    });
}

}  // namespace hrad
