#include "solvers/final_gather.h"

#include <tbb/parallel_for.h>

#include <array>
#include <stdexcept>
#include <string>

#include "kernels/form_factor.h"
#include "kernels/random.h"
#include "solvers/hier_iterate.h"
#include "util/timer.h"

namespace hrad {

uint32_t leaf_holding(const Hierarchy& h, uint32_t patch, const Vec3& x) {
  const Elements& el = h.elements();
  const Vec3& n = h.scene().patches[patch].poly.normal;
  uint32_t e = h.ranges().root(patch);
  while (!el.is_leaf(e)) {
    const uint32_t c0 = el.first_child[e];
    uint32_t best = c0;
    double best_d = inside_distance(el.poly[c0], x, n);
    for (uint32_t c = c0 + 1; c < c0 + 4; ++c) {
      const double d = inside_distance(el.poly[c], x, n);
      if (d > best_d) {
        best_d = d;
        best = c;
      }
    }
    e = best;
  }
  return e;
}

namespace {

// x moved inside its patch to at least kGatherInset times the patch's size from its boundary
// (final_gather.h): along the segment to the centroid, where inside_distance, a minimum of
// linear functions, is concave, so the fraction t below reaches the target.
Vec3 inset_point(const Polygon& poly, const Vec3& x) {
  const double target = kGatherInset * poly.size;
  const double d = inside_distance(poly, x, poly.normal);
  if (d >= target) return x;
  const double dc = inside_distance(poly, poly.centroid, poly.normal);
  if (!(dc > target)) return poly.centroid;
  return x + ((target - d) / (dc - d)) * (poly.centroid - x);
}

// A source element no larger than kGatherSourceRatio times its distance from x is taken whole.
bool is_far(const Elements& el, uint32_t e, const Vec3& x) {
  return el.poly[e].size <= kGatherSourceRatio * (el.poly[e].centroid - x).norm();
}

// sum_m F(x, m) B_m over the parts m of source s: s itself when it is a leaf or far from x
// (is_far; its factor F_s known), else its children, opened the same way down to the leaves;
// counts the parts opened.
RGB sent_to_point(const Hierarchy& h, uint32_t s, double F_s, const Vec3& x, const Vec3& n,
                  uint64_t& opened) {
  const Elements& el = h.elements();
  if (el.is_leaf(s) || is_far(el, s, x)) return F_s * h.B[s];
  // Depth first: at most three siblings wait at each level.
  std::array<uint32_t, 4 * (kMaxElementLevel + 1)> stack;
  size_t top = 0;
  RGB sum = RGB::Zero();
  const auto open = [&](uint32_t e) {
    ++opened;
    for (uint32_t c = el.first_child[e]; c < el.first_child[e] + 4; ++c) stack[top++] = c;
  };
  open(s);
  while (top > 0) {
    const uint32_t e = stack[--top];
    if (el.is_leaf(e) || is_far(el, e, x)) {
      sum += point_polygon_ff(x, n, el.poly[e]) * h.B[e];
    } else {
      open(e);
    }
  }
  return sum;
}

}  // namespace

// The final gather at one point (final_gather.h) with the clusters' hand-down H_in computed.
class PointGather::Impl {
 public:
  Impl(const Hierarchy& h, int rays, uint64_t seed)
      : h_(h),
        el_(h.elements()),
        links_(h.links()),
        g_(el_, links_, h.clustering()),
        R_(h.radiosity()),
        rays_(rays),
        seed_(seed) {
    // What the clusters above each patch hand down to its root, from the radiosity held now.
    clusters_.H.assign(el_.num_clusters(), RGB::Zero());
    clusters_.H_total.assign(el_.num_clusters(), RGB::Zero());
    gather_clusters(h_, g_, clusters_);
  }

  RGB at(uint64_t k, uint32_t p, const Vec3& position, GatherCounts& count) const {
    const Patch& patch = h_.scene().patches[p];
    const Vec3& n = patch.poly.normal;
    const Vec3 x = inset_point(patch.poly, position);
    const uint64_t point_key = hash_combine(mix64(seed_), k);
    RGB H = clusters_.H_in[p];
    for (uint32_t a = leaf_holding(h_, p, x); a != kNoElement && !el_.is_cluster(a);
         a = el_.parent[a]) {
      for (uint32_t i = links_.receiver_begin[a]; i < links_.receiver_begin[a + 1]; ++i) {
        const uint32_t s = links_.source[i];
        if (el_.is_cluster(s)) {
          H += static_cast<double>(links_.F[i]) * g_.source_B(i, R_);
          ++count.cluster;
          continue;
        }
        ++count.surface;
        const double F = point_polygon_ff(x, n, el_.poly[s]);
        if (!(F > 0)) continue;
        const double V = rays_ > 0
                             ? h_.visibility().point_weighted_fraction(
                                   x, n, el_.poly[s], rays_, hash_combine(point_key, el_.key(s)))
                             : 1.0;
        H += V * sent_to_point(h_, s, F, x, n, count.opened);
      }
    }
    return patch.E + patch.rho * H;
  }

 private:
  friend class PointGather;
  const Hierarchy& h_;
  const Elements& el_;
  const Links& links_;
  const Gatherer g_;
  const NodeRadiosity R_;
  GatherState clusters_;
  int rays_;
  uint64_t seed_;
};

PointGather::PointGather(const Hierarchy& h, int rays, uint64_t seed)
    : impl_(std::make_unique<Impl>(h, rays, seed)) {}

PointGather::~PointGather() = default;

RGB PointGather::at(uint64_t key, uint32_t p, const Vec3& x, GatherCounts& count) const {
  return impl_->at(key, p, x, count);
}

const Hierarchy& PointGather::hierarchy() const { return impl_->h_; }

PointRadiosity final_gather(const Hierarchy& h, const SurfacePoints& points, int rays,
                            uint64_t seed) {
  const Stopwatch time;
  const size_t num_patches = h.scene().patches.size();
  for (size_t k = 0; k < points.size(); ++k) {
    if (points.patch[k] < 0 || static_cast<size_t>(points.patch[k]) >= num_patches) {
      throw std::invalid_argument("final gather: point " + std::to_string(k) + " names patch " +
                                  std::to_string(points.patch[k]) + ", which does not exist");
    }
  }
  const uint64_t rays_before = h.visibility().rays();
  const PointGather gatherer(h, rays, seed);
  PointRadiosity out;
  out.B.assign(points.size(), RGB::Zero());
  std::vector<GatherCounts> count(points.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size(), 16),
                    [&](const tbb::blocked_range<size_t>& range) {
                      for (size_t k = range.begin(); k != range.end(); ++k) {
                        out.B[k] = gatherer.at(k, static_cast<uint32_t>(points.patch[k]),
                                               points.position[k], count[k]);
                      }
                    });
  out.stats.points = points.size();
  for (const GatherCounts& c : count) {
    out.stats.surface_links += c.surface;
    out.stats.cluster_links += c.cluster;
    out.stats.sources_opened += c.opened;
  }
  out.stats.rays = h.visibility().rays() - rays_before;
  out.stats.seconds = time.seconds();
  return out;
}

}  // namespace hrad
