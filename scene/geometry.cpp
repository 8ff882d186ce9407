#include "scene/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "util/check.h"

namespace hrad {

Polygon make_polygon(const Vec3* vin, int n) {
  HRAD_CHECK(n == 3 || n == 4);
  Polygon p;
  p.n = n;
  for (int i = 0; i < n; ++i) p.v[i] = vin[i];
  for (int i = n; i < 4; ++i) p.v[i] = vin[n - 1];
  // Newell's method: the area vector of a planar polygon, exact for any vertex order. Summed
  // about v0, not the origin: far from the origin the terms v_i x v_i+1 are |v|^2 and cancel
  // to the area, leaving a normal wrong by eps |v|^2 / area (1e-6 at 1e5 from the origin for a
  // unit face, which put coplanar faces in front of each other).
  Vec3 area_vec = Vec3::Zero();
  for (int i = 1; i + 1 < n; ++i) area_vec += (vin[i] - vin[0]).cross(vin[i + 1] - vin[0]);
  area_vec *= 0.5;
  p.area = area_vec.norm();
  p.normal = p.area > 0 ? Vec3(area_vec / p.area) : Vec3::Zero();
  // Area-weighted centroid of the triangle fan from v0.
  Vec3 c = Vec3::Zero();
  double w = 0;
  for (int i = 1; i + 1 < n; ++i) {
    const double a = 0.5 * (vin[i] - vin[0]).cross(vin[i + 1] - vin[0]).norm();
    c += a * (vin[0] + vin[i] + vin[i + 1]) / 3.0;
    w += a;
  }
  p.centroid = w > 0 ? Vec3(c / w) : vin[0];
  double r2 = 0;
  for (int i = 0; i < n; ++i) r2 = std::max(r2, (vin[i] - p.centroid).squaredNorm());
  p.size = 2 * std::sqrt(r2);
  return p;
}

double polygon_width(const Polygon& p) {
  double longest = 0;
  for (int i = 0; i < p.n; ++i) longest = std::max(longest, (p.v[(i + 1) % p.n] - p.v[i]).norm());
  return longest > 0 ? p.area / longest : 0;
}

double coordinate_rounding(const Polygon& p) {
  double reach = 0;
  for (int i = 0; i < p.n; ++i) reach = std::max(reach, p.v[i].cwiseAbs().maxCoeff());
  return kRoundingUlps * std::numeric_limits<double>::epsilon() * reach;
}

std::array<Polygon, 4> split4(const Polygon& p) {
  const auto& v = p.v;
  if (p.n == 4) {
    const Vec3 m01 = 0.5 * (v[0] + v[1]), m12 = 0.5 * (v[1] + v[2]);
    const Vec3 m23 = 0.5 * (v[2] + v[3]), m30 = 0.5 * (v[3] + v[0]);
    const Vec3 c = 0.25 * (v[0] + v[1] + v[2] + v[3]);
    return {make_quad(v[0], m01, c, m30), make_quad(m01, v[1], m12, c),
            make_quad(c, m12, v[2], m23), make_quad(m30, c, m23, v[3])};
  }
  const Vec3 m01 = 0.5 * (v[0] + v[1]), m12 = 0.5 * (v[1] + v[2]), m20 = 0.5 * (v[2] + v[0]);
  return {make_triangle(v[0], m01, m20), make_triangle(m01, v[1], m12),
          make_triangle(m20, m12, v[2]), make_triangle(m01, m12, m20)};
}

bool straddles(const Polygon& p, const Polygon& q) {
  const double tol = plane_tolerance(p, q);
  bool front = false, back = false;
  for (int i = 0; i < p.n; ++i) {
    const double d = plane_distance(q, p.v[i]);
    front = front || d > tol;
    back = back || d < -tol;
  }
  return front && back;
}

bool has_part_in_front(const Polygon& a, const Polygon& b) {
  const double tol = plane_tolerance(a, b);
  for (int i = 0; i < b.n; ++i) {
    if (plane_distance(a, b.v[i]) > tol) return true;
  }
  return false;
}

double ray_polygon_t(const Polygon& p, const Vec3& o, const Vec3& d) {
  const double along = d.dot(p.normal);
  if (along == 0) return -1;
  const double t = (p.centroid - o).dot(p.normal) / along;
  if (!(t > 0)) return -1;
  const Vec3 x = o + t * d;
  // Inside a convex polygon: on the inner side of every edge (counter-clockwise about the
  // normal, as make_polygon orders them).
  for (int i = 0; i < p.n; ++i) {
    const Vec3& a = p.v[static_cast<size_t>(i)];
    const Vec3& b = p.v[static_cast<size_t>((i + 1) % p.n)];
    if ((b - a).cross(x - a).dot(p.normal) < 0) return -1;
  }
  return t;
}

double inside_distance(const Polygon& p, const Vec3& x, const Vec3& n) {
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < p.n; ++i) {
    const Vec3& a = p.v[static_cast<size_t>(i)];
    const Vec3 edge = p.v[static_cast<size_t>((i + 1) % p.n)] - a;
    const double len = edge.norm();
    if (!(len > 0)) continue;
    d = std::min(d, edge.cross(x - a).dot(n) / len);
  }
  return d;
}

}  // namespace hrad
