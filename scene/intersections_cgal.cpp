// Face-against-face intersection with CGAL: bounding boxes prune the pairs
// (box_self_intersection_d), then exact triangle-triangle intersection decides.
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <array>
#include <map>
#include <optional>
#include <utility>

#include "scene/cgal_lock.h"
#include "scene/intersections.h"

namespace hrad {
namespace {

using K = CGAL::Exact_predicates_exact_constructions_kernel;
// The input's vertices are doubles, so predicates on them are exact in this kernel too, without
// the lazy objects (an allocation each) that K's constructions, a triangle's vertex included,
// make: the pruning test below runs on every pair of overlapping boxes.
using Ki = CGAL::Exact_predicates_inexact_constructions_kernel;
using Corners = std::array<Ki::Point_3, 3>;
using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::size_t>;

K::Point_3 to_point(const Vec3& p) { return K::Point_3(p.x(), p.y(), p.z()); }

// True if the segment pq lies on one outline edge of t: then the other face only touches it.
bool on_outline(const K::Point_3& p, const K::Point_3& q, const K::Triangle_3& t,
                const FaceTriangle& ft) {
  for (int k = 0; k < 3; ++k) {
    if (!ft.on_outline[k]) continue;
    const K::Segment_3 edge(t.vertex(k), t.vertex((k + 1) % 3));
    if (edge.has_on(p) && edge.has_on(q)) return true;
  }
  return false;
}

// True if u cannot cross t nor overlap it, decided by exact predicates alone, without the
// exact constructions of CGAL::intersection (which took the import of a 10^5-face hall, whose
// boxes stand on its floor tiles, 25 s): u lies in one closed half-space of t's plane and
// meets the plane in at most one vertex, or in one edge that is on its face's outline (then
// what the two share is on that outline, a touch). A u not strictly on one side of t's plane
// everywhere else, or one in t's plane, is left to the exact test.
bool only_touches(const Corners& t, const Corners& u, const FaceTriangle& fu) {
  std::array<CGAL::Orientation, 3> o;
  int positive = 0, negative = 0;
  for (int k = 0; k < 3; ++k) {
    o[k] = CGAL::orientation(t[0], t[1], t[2], u[k]);
    positive += o[k] == CGAL::POSITIVE;
    negative += o[k] == CGAL::NEGATIVE;
  }
  if (positive > 0 && negative > 0) return false;  // u passes through t's plane
  const int on_plane = 3 - positive - negative;
  if (on_plane <= 1) return true;  // apart, or meeting the plane in one vertex
  if (on_plane == 3) return false;  // coplanar (or t degenerate)
  for (int k = 0; k < 3; ++k) {
    // The edge k .. k + 1 is the one in the plane when the third vertex is not.
    if (o[(k + 2) % 3] != CGAL::COPLANAR) return fu.on_outline[k];
  }
  return false;
}

Vec3 to_vec(const K::Point_3& p) {
  return Vec3(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
}

double distance_to_segment(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double t = std::clamp((x - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (x - (a + t * ab)).norm();
}

// Scene files print 6 or 7 significant digits, so vertices meant to coincide can miss by a
// relative 1e-6; a crossing that stays this close to an outline edge is such a near-touch,
// and its leak is as small as the mismatch.
constexpr double kTouchTolerance = 1e-5;

bool near_outline(const Vec3& p, const Vec3& q, const FaceTriangle& ft) {
  double size = 0;
  for (int k = 0; k < 3; ++k) size = std::max(size, (ft.v[k] - ft.v[(k + 1) % 3]).norm());
  const double tol = kTouchTolerance * size;
  if ((p - q).norm() <= tol) return true;
  for (int k = 0; k < 3; ++k) {
    if (!ft.on_outline[k]) continue;
    const Vec3& a = ft.v[k];
    const Vec3& b = ft.v[(k + 1) % 3];
    if (distance_to_segment(p, a, b) <= tol && distance_to_segment(q, a, b) <= tol) return true;
  }
  return false;
}

}  // namespace

std::mutex& cgal_mutex() {
  static std::mutex m;
  return m;
}

std::vector<FaceIntersection> find_face_intersections(const std::vector<FaceTriangle>& triangles) {
  const std::lock_guard<std::mutex> lock(cgal_mutex());  // first: CGAL's objects die before it
  std::vector<Corners> corners;
  std::vector<Box> boxes;
  corners.reserve(triangles.size());
  boxes.reserve(triangles.size());
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const auto& t = triangles[i];
    Corners c;
    for (int k = 0; k < 3; ++k) c[k] = Ki::Point_3(t.v[k].x(), t.v[k].y(), t.v[k].z());
    corners.push_back(c);
    double lo[3], hi[3];
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min({t.v[0][d], t.v[1][d], t.v[2][d]});
      hi[d] = std::max({t.v[0][d], t.v[1][d], t.v[2][d]});
    }
    boxes.emplace_back(lo, hi, i);
  }

  std::map<std::pair<int, int>, FaceContact> found;
  struct Enough {};  // thrown to leave box_self_intersection_d, which cannot be stopped otherwise
  auto test_pair = [&](const Box& ba, const Box& bb) {
    const std::size_t ia = ba.info(), ib = bb.info();
    const FaceTriangle& fa = triangles[ia];
    const FaceTriangle& fb = triangles[ib];
    if (fa.face == fb.face) return;
    if (only_touches(corners[ia], corners[ib], fb) || only_touches(corners[ib], corners[ia], fa)) {
      return;
    }
    const K::Triangle_3 ta(to_point(fa.v[0]), to_point(fa.v[1]), to_point(fa.v[2]));
    const K::Triangle_3 tb(to_point(fb.v[0]), to_point(fb.v[1]), to_point(fb.v[2]));
    if (!CGAL::do_intersect(ta, tb)) return;
    const auto result = CGAL::intersection(ta, tb);
    if (!result) return;
    const bool coplanar = CGAL::coplanar(ta.vertex(0), ta.vertex(1), ta.vertex(2), tb.vertex(0)) &&
                          CGAL::coplanar(ta.vertex(0), ta.vertex(1), ta.vertex(2), tb.vertex(1)) &&
                          CGAL::coplanar(ta.vertex(0), ta.vertex(1), ta.vertex(2), tb.vertex(2));
    std::optional<FaceContact> contact;
    if (const K::Segment_3* s = boost::get<K::Segment_3>(&*result)) {
      // A segment off the outline of both faces has points inside both: they cross. Between
      // coplanar faces a segment is only ever a shared border.
      if (!coplanar && !on_outline(s->source(), s->target(), ta, fa) &&
          !on_outline(s->source(), s->target(), tb, fb)) {
        const Vec3 p = to_vec(s->source()), q = to_vec(s->target());
        if (!near_outline(p, q, fa) && !near_outline(p, q, fb)) contact = FaceContact::kCrossing;
      }
    } else if (boost::get<K::Triangle_3>(&*result) ||
               boost::get<std::vector<K::Point_3>>(&*result)) {
      contact = FaceContact::kCoplanarOverlap;
    }
    // A single point is a touch: two planar faces that cross meet along a segment.
    if (!contact) return;
    const auto key = std::minmax(fa.face, fb.face);
    auto it = found.find(key);
    if (it == found.end()) {
      found.emplace(key, *contact);
      if (found.size() >= kMaxFaceIntersections) throw Enough{};
    } else if (*contact == FaceContact::kCrossing) {
      it->second = FaceContact::kCrossing;
    }
  };
  try {
    CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), test_pair);
  } catch (const Enough&) {
  }

  std::vector<FaceIntersection> out;
  out.reserve(found.size());
  for (const auto& [key, contact] : found) out.push_back({key.first, key.second, contact});
  return out;
}

}  // namespace hrad
