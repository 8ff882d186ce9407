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

// A triangle (n = 3) or a convex quad (n = 4), counter-clockwise seen from the front.
// normal, area and centroid follow from the vertices (see make_polygon).
struct Polygon {
  std::array<Vec3, 4> v;
  int n = 0;
  Vec3 normal = Vec3::Zero();
  double area = 0;
  Vec3 centroid = Vec3::Zero();

  // The point at parameters (s, t) in [0,1]^2: bilinear for a quad (v0 at (0,0), v1 at (1,0),
  // v3 at (0,1)); for a triangle the square folds onto it uniformly in area.
  Vec3 point(double s, double t) const;
};

// Fills normal (Newell's method, unit), area and centroid (area-weighted).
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

// True if some part of b lies strictly in front of a's plane (relative tolerance on a's size).
bool has_part_in_front(const Polygon& a, const Polygon& b);

// Diameter-like size: the longest distance from the centroid to a vertex, times two.
double polygon_size(const Polygon& p);

}  // namespace hrad
