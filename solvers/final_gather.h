// Final gather: the radiosity at given points of the surfaces from a solved hierarchy, each
// point gathering over the links its leaf receives through (the leaf's and its ancestors')
// with its own point factors and its own visibility, instead of reading its leaf's constant.
//
// A leaf's constant B is its area average: a point near a box standing on the floor, or in a
// shadow smaller than the minimum element, differs from it by what the leaf averages away.
// The final gather takes one more bounce at the point x of patch p, from the radiosity the
// hierarchy solved for:
//
//   B(x) = E_p + rho_p ( sum over surface links r <- s at x's leaf and its ancestors of
//                          V(x, s) sum over the parts m of s of F(x, m) B_m
//                        + sum over cluster links there of F_rs B_s->r
//                        + what the clusters above p hand down to it ),
//
// with F(x, m) the exact point-to-polygon factor (kernels/form_factor.h, point_polygon_ff),
// the parts m of s its leaves but where one is far from x (kGatherSourceRatio below), and
// V(x, s) the kernel-weighted visible share from x (Visibility::point_weighted_fraction,
// `rays` rays a link and point). Links with a cluster at an end are far by construction
// (--cluster-separation) and keep the hierarchy's values. The links are those the oracle
// built, so the gather costs points times links a leaf chain, not points times elements. It
// is the final gather of two-pass radiosity (Reichert 1992, "A two-pass radiosity method
// driven by lights and viewer position", M.Sc. thesis, Cornell), here over a hierarchy's links
// as in the local pass of Lischinski, Tampieri and Greenberg 1993 ("Combining hierarchical
// radiosity and discontinuity meshing", SIGGRAPH 93).
//
// The leaves, the per-face averages and the power balance are the hierarchy's, untouched: the
// gather only reads. Rays are seeded from the seed, the point's index and the source's
// identity, so the answer does not depend on the number of threads.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "hierarchy/hierarchy.h"
#include "scene/geometry.h"
#include "solvers/solution.h"
#include "solvers/stats.h"

namespace hrad {

// Rays a point traces to each surface it gathers from, by default (--gather-rays).
constexpr int kGatherRays = 16;
// The most it takes (--gather-rays' range).
constexpr int kMaxGatherRays = 1024;

// A point closer than kGatherInset times its patch's size to the patch's boundary is moved
// that far inside first, towards the patch's centroid. A point on an edge lies on the plane of
// the face meeting it there, and Lambert's factor to a polygon from a point on its plane is 0
// by kPlaneTolerance (kernels/form_factor.h), where B on the face is the limit from inside, in
// which the neighbour fills up to half the view: a furnace's edge points gathered half their
// light. The move is 1e-6 of the patch, far below any element's variation of B.
constexpr double kGatherInset = 1e-6;

// A source element linked at an inner level is not one uniform B at the point: its parts
// send by their own point factors, sum_m F(x, m) B_m, down to its leaves (as the leaves'
// sending shares do for a leaf receiver, hierarchy/leaf_shares.h), under the link's one
// visible share V(x, s). A part no larger than kGatherSourceRatio times its distance from x is
// taken whole, which bounds the parts a link opens to about (1 / ratio)^2 wherever its
// leaves are. On the hall of study f: L1 0.687% with every source whole, 0.627% at 0.25,
// 0.622% opened to the leaves, for 0.77, 0.88 and 0.96 s of gathering (with the points'
// visibility rays as they are drawn now, 0.623% at 0.25).
constexpr double kGatherSourceRatio = 0.25;

// What the gather at one point went through: its counts go to the caller's slot, so sums over
// points do not depend on the order the points run in.
struct GatherCounts {
  uint64_t surface = 0;  // surface links gathered by the point's own factor
  uint64_t cluster = 0;  // cluster links taken at the hierarchy's factor
  uint64_t opened = 0;   // inner source elements opened to their children
  GatherCounts& operator+=(const GatherCounts& o) {
    surface += o.surface;
    cluster += o.cluster;
    opened += o.opened;
    return *this;
  }
};

// The final gather point by point, for a caller that gathers at points it finds as it goes
// (the renderer's camera rays): made once from the radiosity h holds (what the clusters above
// each patch hand down is computed here), then at() is const and safe from many threads. The
// rays of the point whose identity is `key` are seeded from (seed, key), so a key names one
// point's rays whatever thread runs it. h must outlive it.
class PointGather {
 public:
  PointGather(const Hierarchy& h, int rays, uint64_t seed);
  ~PointGather();
  PointGather(const PointGather&) = delete;
  PointGather& operator=(const PointGather&) = delete;

  // B at x on patch p (moved inside the patch by kGatherInset first).
  RGB at(uint64_t key, uint32_t p, const Vec3& x, GatherCounts& count) const;
  const Hierarchy& hierarchy() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct PointRadiosity {
  std::vector<RGB> B;  // one per point
  FinalGatherStats stats;
};

// Which leaf of patch p holds x: down the patch's quadtree from its root, into the child x is
// deepest inside of (scene/geometry.h, inside_distance), so a point on an edge, or off the
// patch by rounding, still lands in one.
uint32_t leaf_holding(const Hierarchy& h, uint32_t patch, const Vec3& x);

// B at every point by the final gather above, from the radiosity h holds (Hierarchy::B, after
// a solve), tracing `rays` rays a (point, surface link) pair (0: every link unoccluded).
// Parallel over points; point k is PointGather's key k. Throws std::invalid_argument for a point whose patch does not exist.
PointRadiosity final_gather(const Hierarchy& h, const SurfacePoints& points, int rays,
                            uint64_t seed);

}  // namespace hrad
