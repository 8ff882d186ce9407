// Geometry in MGF import (scene/mgf_import.h): vertices, faces with and without holes, and the
// primitives (sph, cyl, cone, ring, torus, prism) tessellated with ImportOptions::tessellation
// segments a full circle, vertices on the exact surface; every polygon transformed by the
// current `xf` and added through the face builder.
#include <algorithm>
#include <cmath>

#include "scene/face_builder.h"
#include "scene/mgf_reader.h"

namespace hrad {
namespace mgf {

void Reader::vertex_entity(const Site& at, const std::vector<std::string>& t) {
  const std::string& e = t[0];
  if (e == "v") {
    if (t.size() == 1) throw b_.error(at, "'v' needs a vertex name");
    context(at, t, vertices_, vertex_name_, unnamed_vertex_, Vertex());
    if (vertex_name_.empty()) throw b_.error(at, "'v' needs a vertex name");
  } else if (e == "p" || e == "n") {
    expect(at, t, 3, 3, "three numbers");
    if (vertex_name_.empty()) throw b_.error(at, "'" + e + "' before any vertex ('v NAME =')");
    Vertex& v = vertices_.at(vertex_name_);
    const Vec3 x(number(at, t[1]), number(at, t[2]), number(at, t[3]));
    if (e == "p") {
      v.p = x;
      v.has_p = true;
    } else {
      v.n = x;
    }
  }
}

const Vertex& Reader::vertex(const Site& at, const std::string& name) const {
  const auto it = vertices_.find(name);
  if (it == vertices_.end()) throw b_.error(at, "unknown vertex '" + name + "'");
  if (!it->second.has_p) throw b_.error(at, "vertex '" + name + "' has no position ('p')");
  return it->second;
}

Vec3 Reader::normal(const Site& at, const std::string& name) const {
  const Vec3 n = vertex(at, name).n;
  if (!(n.norm() > 0)) {
    throw b_.error(at, "vertex '" + name + "' needs a normal ('n') to orient the primitive");
  }
  return n.normalized();
}

void Reader::face(const Site& at, const std::vector<std::string>& t) {
  if (t.size() < 4) {
    skip_face(at, b_.error(at, "a face needs at least three vertices").what());
    return;
  }
  std::vector<Vec3> p;
  for (std::size_t k = 1; k < t.size(); ++k) p.push_back(point(at, t[k]));
  emit(at, p, /*seams=*/true);
}

void Reader::emit(const Site& at, std::vector<Vec3> p, bool seams) {
  const Affine& x = xf_.back();
  for (auto& v : p) {
    v = x * v;
    if (!v.allFinite()) throw b_.error(at, "a transformed vertex is not finite");
  }
  if (x.linear().determinant() < 0) std::reverse(p.begin(), p.end());
  current_site_ = at;
  const int m = scene_material();
  if (options_.max_faces > 0 && static_cast<long>(scene_.faces.size()) >= options_.max_faces) {
    throw b_.error(at, "the scene has more than " + std::to_string(options_.max_faces) +
                           " faces; hrad stops reading here");
  }
  // A polygon the builder cannot make (zero area, fewer than three distinct vertices, an
  // outline crossing itself) is skipped, as RenderPark skips a degenerate face and reads on;
  // it throws before keeping anything of the face.
  try {
    b_.add(at, p, m, groups_.empty() ? -1 : groups_.back(), material().sides == 2, seams);
  } catch (const InputError& error) {
    skip_face(at, error.what());
  }
}

void Reader::skip_face(const Site& at, const std::string& why) {
  if (report_.faces_skipped++ == 0) {
    report_.skipped_file = at.file;
    report_.skipped_line = at.line;
    report_.skipped_why = why;
  }
}

void Reader::face_with_holes(const Site& at, const std::vector<std::string>& t) {
  std::vector<std::vector<Vec3>> contours(1);
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (t[k] == "-") {
      contours.emplace_back();
      continue;
    }
    contours.back().push_back(point(at, t[k]));
  }
  for (std::size_t c = 0; c < contours.size(); ++c) {
    if (contours[c].size() < 3) {
      throw b_.error(at, c == 0 ? "the outline of 'fh' needs at least three vertices"
                                : "hole " + std::to_string(c) +
                                      " of 'fh' needs at least three "
                                      "vertices (contours are separated by '-')");
    }
  }
  const Affine& x = xf_.back();
  const bool mirror = x.linear().determinant() < 0;
  for (auto& c : contours) {
    for (auto& v : c) v = x * v;
    if (mirror) std::reverse(c.begin(), c.end());
  }
  current_site_ = at;
  const int m = scene_material();
  b_.add_with_holes(at, contours[0], {contours.begin() + 1, contours.end()}, m,
                    groups_.empty() ? -1 : groups_.back(), material().sides == 2);
}

Reader::Frame Reader::frame(const Vec3& axis) {
  const Vec3 a = axis.normalized();
  const Vec3 u = a.unitOrthogonal();
  return {u, a.cross(u), a};
}

void Reader::emit_oriented(const Site& at, std::vector<Vec3> p, bool inward) {
  if (inward) std::reverse(p.begin(), p.end());
  emit(at, std::move(p));
}

void Reader::primitive(const Site& at, const std::vector<std::string>& t) {
  const std::string& e = t[0];
  const int N = options_.tessellation;
  const double step = 2 * kPi / N;
  if (e == "sph") {
    expect(at, t, 2, 2, "a centre vertex and a radius");
    const Vec3 c = point(at, t[1]);
    const double r = length(at, t[2]);
    if (r == 0) throw b_.error(at, "a sphere of radius 0 has no surface");
    const Frame F = frame(Vec3::UnitZ());
    const int bands = std::max(2, N / 2);
    auto S = [&](int k, int i) {
      const double th = kPi * k / bands, ph = step * i;
      return Vec3(c + F.at(std::abs(r) * std::sin(th), ph) + std::abs(r) * std::cos(th) * F.a);
    };
    for (int k = 0; k < bands; ++k) {
      for (int i = 0; i < N; ++i) {
        if (k == 0) {
          emit_oriented(at, {S(0, 0), S(1, i), S(1, i + 1)}, r < 0);
        } else if (k == bands - 1) {
          emit_oriented(at, {S(k, i), S(k + 1, 0), S(k, i + 1)}, r < 0);
        } else {
          emit_oriented(at, {S(k, i), S(k + 1, i), S(k + 1, i + 1), S(k, i + 1)}, r < 0);
        }
      }
    }
  } else if (e == "cyl" || e == "cone") {
    const bool cyl = e == "cyl";
    if (cyl) {
      expect(at, t, 3, 3, "a vertex, a radius and a vertex");
    } else {
      expect(at, t, 4, 4, "a vertex, a radius, a vertex and a radius");
    }
    const Vec3 p1 = point(at, t[1]);
    const double r1 = length(at, t[2]);
    const Vec3 p2 = point(at, t[3]);
    const double r2 = cyl ? r1 : length(at, t[4]);
    if (r1 * r2 < 0 || (r1 == 0 && r2 == 0)) {
      throw b_.error(at,
                     "the radii must not both be 0 and must have the same sign (negative: "
                     "the surface faces inward)");
    }
    if (!((p2 - p1).norm() > 0)) throw b_.error(at, "the two end vertices coincide");
    const bool inward = r1 < 0 || r2 < 0;
    const Frame F = frame(p2 - p1);
    const double a1 = std::abs(r1), a2 = std::abs(r2);
    for (int i = 0; i < N; ++i) {
      const Vec3 q1 = p1 + F.at(a1, step * i), q1n = p1 + F.at(a1, step * (i + 1));
      const Vec3 q2 = p2 + F.at(a2, step * i), q2n = p2 + F.at(a2, step * (i + 1));
      if (a1 == 0) {
        emit_oriented(at, {p1, q2n, q2}, inward);
      } else if (a2 == 0) {
        emit_oriented(at, {q1, q1n, p2}, inward);
      } else {
        emit_oriented(at, {q1, q1n, q2n, q2}, inward);
      }
    }
  } else if (e == "ring") {
    expect(at, t, 3, 3, "a centre vertex with a normal and two radii");
    const Vec3 c = point(at, t[1]);
    const Frame F = frame(normal(at, t[1]));
    const double r0 = length(at, t[2]), r1 = length(at, t[3]);
    if (!(r0 >= 0 && r1 > r0)) throw b_.error(at, "a ring needs 0 <= r0 < r1");
    for (int i = 0; i < N; ++i) {
      const Vec3 o = c + F.at(r1, step * i), on = c + F.at(r1, step * (i + 1));
      if (r0 == 0) {
        emit(at, {c, o, on});
      } else {
        emit(at, {c + F.at(r0, step * i), o, on, c + F.at(r0, step * (i + 1))});
      }
    }
  } else if (e == "torus") {
    expect(at, t, 3, 3, "a centre vertex with a normal and two radii");
    const Vec3 c = point(at, t[1]);
    const Frame F = frame(normal(at, t[1]));
    const double r0 = length(at, t[2]), r1 = length(at, t[3]);
    if (r0 * r1 < 0 || !(std::abs(r1) > std::abs(r0))) {
      throw b_.error(at,
                     "a torus needs |rmin| < |rmax|, both of the same sign (negative: "
                     "the surface faces inward)");
    }
    const double R = 0.5 * (std::abs(r0) + std::abs(r1)), a = 0.5 * (std::abs(r1) - std::abs(r0));
    auto T = [&](int i, int j) {
      const double ps = step * j;
      return Vec3(c + F.at(R + a * std::cos(ps), step * i) + a * std::sin(ps) * F.a);
    };
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) {
        emit_oriented(at, {T(i, j), T(i + 1, j), T(i + 1, j + 1), T(i, j + 1)}, r1 < 0);
      }
    }
  } else {  // prism
    if (t.size() < 5) throw b_.error(at, "'prism' needs at least three vertices and a length");
    std::vector<Vec3> base;
    for (std::size_t k = 1; k + 1 < t.size(); ++k) base.push_back(point(at, t[k]));
    const double L = length(at, t.back());
    if (L == 0) throw b_.error(at, "a prism of length 0 has no volume");
    Vec3 area_vec = Vec3::Zero();
    for (std::size_t i = 0; i < base.size(); ++i)
      area_vec += base[i].cross(base[(i + 1) % base.size()]);
    if (!(area_vec.norm() > 0)) throw b_.error(at, "the prism's base has zero area");
    const Vec3 n = area_vec.normalized();
    // Extruded against the base's normal, so a positive length has every face outward.
    std::vector<Vec3> top;
    for (const auto& x : base) top.push_back(x - L * n);
    emit(at, base);
    emit(at, {top.rbegin(), top.rend()});
    const std::size_t k = base.size();
    for (std::size_t i = 0; i < k; ++i) {
      emit(at, {base[i], top[i], top[(i + 1) % k], base[(i + 1) % k]});
    }
  }
}

void Reader::report_skipped() {
  if (report_.faces_skipped == 0) return;
  std::ostringstream s;
  s << report_.faces_skipped << " face(s) make no polygon and were skipped, as RenderPark skips "
    << "them; the first: " << report_.skipped_why;
  // The builder's message already names the file and line.
  scene_.warnings.push_back(s.str());
}

}  // namespace mgf
}  // namespace hrad
