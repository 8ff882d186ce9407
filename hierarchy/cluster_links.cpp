// Links with a cluster at an end (hierarchy/cluster.h): the nodes' projected areas, whether two
// nodes face each other, the oracle's bounds, and a link's far-field factor and visible fraction
// from one draw of point pairs between its ends.
#include <algorithm>
#include <cmath>

#include "hierarchy/cluster.h"
#include "kernels/random.h"
#include "util/check.h"

namespace hrad {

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

}  // namespace hrad
