// Planar convex polygons (triangles and quads): the geometry of patches and elements.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>

namespace hrad {

using Vec3 = Eigen::Vector3d;
using RGB = Eigen::Array3d;

constexpr double kPi = 3.14159265358979323846;

// "On the plane", relative to the size of the polygons compared: a point or vertex closer to a
// polygon's plane than kPlaneTolerance times the larger size is on it, neither in front nor
// behind. Every front/behind decision (the kernels' clipping, linking, visibility, estimates)
// uses this one tolerance, so that no two stages disagree about a near-coplanar pair.
constexpr double kPlaneTolerance = 1e-9;

// A triangle (n = 3) or a convex quad (n = 4), counter-clockwise seen from the front.
// normal, area and centroid follow from the vertices (see make_polygon).
struct Polygon {
  std::array<Vec3, 4> v;
  int n = 0;
  Vec3 normal = Vec3::Zero();
  double area = 0;
  Vec3 centroid = Vec3::Zero();
  double size = 0;  // polygon_size(), kept since every plane test scales by it

  // The point at parameters (s, t) in [0,1]^2: bilinear for a quad (v0 at (0,0), v1 at (1,0),
  // v3 at (0,1)); for a triangle the square folds onto it uniformly in area.
  // Inline: the rays' sampling calls it twice a ray.
  Vec3 point(double s, double t) const {
    if (n == 4) {
      return (1 - s) * (1 - t) * v[0] + s * (1 - t) * v[1] + s * t * v[2] + (1 - s) * t * v[3];
    }
    if (s + t > 1) {
      s = 1 - s;
      t = 1 - t;
    }
    return v[0] + s * (v[1] - v[0]) + t * (v[2] - v[0]);
  }
};

// Fills normal (Newell's method, unit), area, centroid (area-weighted) and size. n is 3 or 4.
Polygon make_polygon(const Vec3* v, int n);
inline Polygon make_triangle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 v[3] = {a, b, c};
  return make_polygon(v, 3);
}
inline Polygon make_quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 v[4] = {a, b, c, d};
  return make_polygon(v, 4);
}

// The four children of a split: a quad at its parametric midpoints (child k holds corner k),
// a triangle at its edge midpoints (children 0..2 hold the corners, 3 is the middle one).
// Every child keeps the parent's orientation.
std::array<Polygon, 4> split4(const Polygon& p);

// Diameter-like size: the longest distance from the centroid to a vertex, times two.
inline double polygon_size(const Polygon& p) { return p.size; }

// The distance below which a point counts as on the plane of a or b (kPlaneTolerance).
inline double plane_tolerance(const Polygon& a, const Polygon& b) {
  return kPlaneTolerance * (a.size > b.size ? a.size : b.size);
}

// Signed distance of x from a's plane (positive in front).
inline double plane_distance(const Polygon& a, const Vec3& x) {
  return (x - a.centroid).dot(a.normal);
}

// True if some vertex of b lies in front of a's plane by more than plane_tolerance(a, b).
bool has_part_in_front(const Polygon& a, const Polygon& b);

// True if p has vertices beyond plane_tolerance(p, q) on both sides of q's plane.
bool straddles(const Polygon& p, const Polygon& q);

// Area over the longest edge: how thin p is (about its width across the longest edge). A piece
// whose width is below a length tolerance is a sliver (scene conditioning drops those).
double polygon_width(const Polygon& p);

// The rounding a polygon's vertices carry: kRoundingUlps ulps of its largest absolute
// coordinate. A width or distance below it is not resolved by the doubles that store the
// vertices (a piece 1.5 ulps wide, cut at 7e6 from the origin, had a normal and factors that
// were noise: an area factor of 8 to its neighbour).
inline constexpr double kRoundingUlps = 64;
double coordinate_rounding(const Polygon& p);

// How far inside the convex polygon p the point x lies, measured in the plane of the unit
// normal n (p's vertices counter-clockwise about it): the smallest signed distance from x to
// p's edge lines, positive inside, negative outside (0 on the boundary). Which leaf of a patch
// holds a point (reference/error_metrics.h, solvers/final_gather.h).
double inside_distance(const Polygon& p, const Vec3& x, const Vec3& n);

// Where the ray o + t d (t > 0) crosses the plane of the convex polygon p inside p: t, or a
// negative value if it misses (parallel to the plane, behind o, or outside an edge).
double ray_polygon_t(const Polygon& p, const Vec3& o, const Vec3& d);

}  // namespace hrad
