#include "scene/face_builder.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

namespace hrad {
namespace {

// Per-face warnings of one kind beyond this many are counted in one summary line instead.
constexpr long kListedSplits = 20;

// Projects a face onto its plane, in a right-handed basis about n, so its outline runs
// counter-clockwise.
std::vector<Eigen::Vector2d> on_plane(const std::vector<Vec3>& p, const Vec3& n) {
  const Vec3 u = n.unitOrthogonal();
  const Vec3 w = n.cross(u);
  std::vector<Eigen::Vector2d> q;
  q.reserve(p.size());
  for (const auto& x : p) q.emplace_back(x.dot(u), x.dot(w));
  return q;
}

double orient2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d ab = b - a, ac = c - a;
  return ab.x() * ac.y() - ab.y() * ac.x();
}

// True if the closed segments ab and cd meet (eps: the orientation tolerance).
bool segments_meet(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                   const Eigen::Vector2d& d, double eps) {
  auto side = [&](double o) { return o > eps ? 1 : (o < -eps ? -1 : 0); };
  auto on_segment = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q,
                       const Eigen::Vector2d& r) { return (r - p).dot(r - q) <= 0; };
  const int o1 = side(orient2(a, b, c)), o2 = side(orient2(a, b, d));
  const int o3 = side(orient2(c, d, a)), o4 = side(orient2(c, d, b));
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) ||
         (o3 == 0 && on_segment(c, d, a)) || (o4 == 0 && on_segment(c, d, b));
}

// A face whose outline crosses or touches itself has no consistent inside; reject it rather
// than cut it into triangles that overlap.
void check_simple(const FaceBuilder& b, const Site& at, const std::vector<Vec3>& p, const Vec3& n,
                  double size) {
  const auto q = on_plane(p, n);
  const int k = static_cast<int>(q.size());
  const double eps = kZeroArea * size * size;
  for (int i = 0; i < k; ++i) {
    for (int j = i + 1; j < k; ++j) {
      if (j == i + 1 || (i == 0 && j == k - 1)) continue;  // neighbours share a vertex
      if (segments_meet(q[i], q[(i + 1) % k], q[j], q[(j + 1) % k], eps)) {
        throw b.error(at, "face outline crosses itself (edges " + std::to_string(i + 1) +
                              " and " + std::to_string(j + 1) + "); split it into simple polygons");
      }
    }
  }
}

// A face cut into triangles by ear clipping on its plane (it may be non-convex, and may run
// along seams to holes); each ear is counter-clockwise about n, so the triangles keep the
// face's front. Each triangle holds polygon indices.
std::vector<std::array<int, 3>> ear_clip(const FaceBuilder& b, const Site& at,
                                         const std::vector<Vec3>& p, const Vec3& n, double size) {
  const auto q = on_plane(p, n);
  const double eps = kZeroArea * size * size;
  auto orient = [&](int a, int c, int d) { return orient2(q[a], q[c], q[d]); };
  std::vector<int> ring(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) ring[i] = static_cast<int>(i);
  std::vector<std::array<int, 3>> out;
  while (ring.size() > 3) {
    const int m = static_cast<int>(ring.size());
    int best = -1;
    double best_len = 0;
    for (int i = 0; i < m; ++i) {
      const int a = ring[(i + m - 1) % m], c = ring[i], d = ring[(i + 1) % m];
      if (orient(a, c, d) <= eps) continue;  // reflex or straight: not an ear
      // Nothing else of the polygon may lie in the ear or on its border.
      bool empty = true;
      for (int j = 0; j < m && empty; ++j) {
        const int e = ring[j];
        if (e == a || e == c || e == d || q[e] == q[a] || q[e] == q[c] || q[e] == q[d]) continue;
        empty = !(orient(a, c, e) >= -eps && orient(c, d, e) >= -eps && orient(d, a, e) >= -eps);
      }
      if (!empty) continue;
      // The shortest new diagonal gives the best-shaped triangles.
      const double len = (q[a] - q[d]).squaredNorm();
      if (best < 0 || len < best_len) {
        best = i;
        best_len = len;
      }
    }
    if (best < 0) {
      throw b.error(at,
                    "face is self-intersecting (no triangle can be cut from it); split it into "
                    "simple polygons");
    }
    out.push_back({ring[(best + m - 1) % m], ring[best], ring[(best + 1) % m]});
    ring.erase(ring.begin() + best);
  }
  if (orient(ring[0], ring[1], ring[2]) > eps) out.push_back({ring[0], ring[1], ring[2]});
  if (out.empty()) throw b.error(at, "face has zero area once cut into triangles; remove it");
  return out;
}

struct Shape {
  Vec3 n;
  double size = 0;
};

Shape shape_of(const FaceBuilder& b, const Site& at, const std::vector<Vec3>& p) {
  Eigen::AlignedBox3d box;
  for (const auto& x : p) box.extend(x);
  const double size = box.diagonal().norm();
  Vec3 area_vec = Vec3::Zero();  // Newell, about p[0] (see make_polygon)
  for (std::size_t i = 1; i + 1 < p.size(); ++i) area_vec += (p[i] - p[0]).cross(p[i + 1] - p[0]);
  area_vec *= 0.5;
  if (!(area_vec.norm() > kZeroArea * size * size) || !std::isfinite(size)) {
    throw b.error(at, "face has zero area (its vertices are collinear); remove it");
  }
  return {area_vec.normalized(), size};
}

// Repeated consecutive vertices add nothing.
std::vector<Vec3> without_repeats(const std::vector<Vec3>& given) {
  std::vector<Vec3> p;
  for (const auto& x : given) {
    if (p.empty() || x != p.back()) p.push_back(x);
  }
  while (p.size() > 1 && p.front() == p.back()) p.pop_back();
  return p;
}

using Key = std::vector<std::array<double, 3>>;

// The outline as a cyclic sequence started at its smallest vertex: equal keys, the same
// polygon with the same orientation.
Key canonical(const std::vector<Vec3>& p) {
  Key k(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) k[i] = {p[i].x(), p[i].y(), p[i].z()};
  for (auto& a : k) {
    for (auto& x : a) x = x == 0 ? 0 : x;  // -0 is 0
  }
  std::rotate(k.begin(), std::min_element(k.begin(), k.end()), k.end());
  return k;
}

std::vector<Vec3> reversed(const std::vector<Vec3>& p) { return {p.rbegin(), p.rend()}; }

// Ray against a planar convex patch: the distance along d, or infinity.
double hit_distance(const Vec3& o, const Vec3& d, const Polygon& poly) {
  const double dn = d.dot(poly.normal);
  if (dn == 0) return std::numeric_limits<double>::infinity();
  const double t = (poly.centroid - o).dot(poly.normal) / dn;
  if (!(t > 0)) return std::numeric_limits<double>::infinity();
  const Vec3 x = o + t * d;
  for (int i = 0; i < poly.n; ++i) {
    const Vec3& a = poly.v[i];
    const Vec3& b = poly.v[(i + 1) % poly.n];
    if ((b - a).cross(x - a).dot(poly.normal) < 0) return std::numeric_limits<double>::infinity();
  }
  return t;
}

}  // namespace

FaceBuilder::FaceBuilder(Scene& scene, const ImportOptions& options)
    : scene_(scene), options_(options) {
  if (options.two_sided && options.one_sided) {
    throw InputError("--two-sided and --one-sided contradict each other; give one of them");
  }
}

int FaceBuilder::file_index(const std::string& name) {
  for (std::size_t i = 0; i < scene_.files.size(); ++i) {
    if (scene_.files[i] == name) return static_cast<int>(i);
  }
  scene_.files.push_back(name);
  return static_cast<int>(scene_.files.size()) - 1;
}

InputError FaceBuilder::error(const Site& at, const std::string& what) const {
  return input_error(scene_.files.at(at.file), at.line, what);
}

std::string FaceBuilder::other_place(const Site& from, const Site& other) const {
  if (other.file == from.file) return "line " + std::to_string(other.line);
  return scene_.files.at(other.file) + ":" + std::to_string(other.line);
}

std::string FaceBuilder::warning(const Site& at, const std::string& what) const {
  std::string s = scene_.files.at(at.file);
  if (at.line > 0) s += ":" + std::to_string(at.line);
  return s + ": " + what;
}

void FaceBuilder::warn(const Site& at, const std::string& what) {
  scene_.warnings.push_back(warning(at, what));
}

bool FaceBuilder::is_duplicate(const Site& at, const std::vector<Vec3>& p, bool two_sided,
                               int* back_of) {
  *back_of = -1;
  const Key front = canonical(p);
  const auto it = seen_.find(front);
  if (it != seen_.end()) {
    if (!options_.keep_duplicates) {
      if (duplicates_++ == 0) {
        first_duplicate_ = at;
        first_duplicate_of_ = it->second.at;
      }
      return true;
    }
    warn(at, "face coincides with the face at " + other_place(at, it->second.at) +
                 " (same vertices, same orientation); kept (--keep-duplicates)");
  }
  // A face and its reverse are the two sides of one surface: the second is kept. A kept
  // duplicate is the same surface again (its overlap was reported above).
  const Key back = canonical(reversed(p));
  const auto rev = seen_.find(back);
  const int surface = it != seen_.end()    ? it->second.surface
                      : rev != seen_.end() ? rev->second.surface
                                           : surfaces_++;
  // The reverse of a one-sided face (two-sided exports write each face and its reverse): the
  // same surface's back. Kept as a second front, the two coincide and a ray meets whichever
  // comes first: the energy check counted light reaching the twin's front as absorbed by the
  // back of a one-sided face (a lamp slab's two faces 0.5 mm apart: 32% of the emission), and
  // visibility took one side for a blocker of the other.
  if (it == seen_.end() && rev != seen_.end() && !rev->second.has_back && !two_sided) {
    *back_of = rev->second.input_face;
    rev->second.has_back = true;
    if (twins_++ == 0) first_twin_ = at, first_twin_of_ = rev->second.at;
    seen_.emplace(front, Seen{surface, at, *back_of, true});
  } else {
    seen_.emplace(front, Seen{surface, at, input_faces_, two_sided});
    if (two_sided) seen_.emplace(back, Seen{surface, at, input_faces_, true});
  }
  surface_.push_back(surface);
  return false;
}

void FaceBuilder::add(const Site& at, const std::vector<Vec3>& given, int material, int group,
                      bool two_sided, bool seams) {
  if (options_.two_sided) two_sided = true;
  if (options_.one_sided) two_sided = false;
  // A vertex visited twice (not along a seam) makes the outline touch itself.
  const std::vector<Vec3> p = without_repeats(given);
  if (p.size() < 3) throw error(at, "face has fewer than three distinct vertices; remove it");
  bool repeats = false;
  for (std::size_t i = 0; i < p.size() && !repeats; ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (p[i] == p[j]) {
        if (!seams) {
          throw error(at, "face passes through the same vertex twice; split it into simple "
                          "polygons");
        }
        repeats = true;
        break;
      }
    }
  }
  if (p.size() < given.size() && !seams) warn(at, "face repeats a vertex; the repeat was dropped");
  const Shape shape = shape_of(*this, at, p);
  const Vec3& n = shape.n;
  const int k = static_cast<int>(p.size());
  if (k >= 4 && !repeats) check_simple(*this, at, p, n, shape.size);

  std::vector<Vec3> q = p;
  std::string reason;
  if (repeats) {
    reason = "its outline runs along a seam to a hole";
  } else if (k > 4) {
    reason = "it has " + std::to_string(k) + " vertices (patches are triangles and convex quads)";
  } else if (k == 4) {
    const Vec3 c = 0.25 * (p[0] + p[1] + p[2] + p[3]);
    double off = 0;
    for (const auto& x : p) off = std::max(off, std::abs((x - c).dot(n)));
    bool convex = true;
    for (int i = 0; i < 4; ++i) {
      const Vec3 e0 = p[i] - p[(i + 3) % 4], e1 = p[(i + 1) % 4] - p[i];
      if (!(e0.cross(e1).dot(n) > kZeroArea * shape.size * shape.size)) convex = false;
    }
    std::ostringstream r;
    if (off > kPlanarTolerance * shape.size) {
      r << "the quad is not planar (a vertex is " << off << " off its plane)";
    } else if (!convex) {
      r << "the quad is not convex (an angle is 180 degrees or more)";
    } else if (off > 0) {
      // Onto the best-fit plane (Newell normal through the centroid), exactly once. The plane
      // is computed from the vertices in an order that does not depend on the orientation
      // (the lesser of the face's and its reverse's canonical sequences), so that a face and
      // its reverse, a two-sided export's twin, land on the same points and are found as one
      // surface (is_duplicate): from their own orders, the last bits differed on rotated
      // furniture, and 272 of 15,000 twins stayed two coincident fronts.
      const Key forward = canonical(p), backward = canonical(reversed(p));
      const bool flip = backward < forward;
      const Key& order = flip ? backward : forward;
      Vec3 plane_c = Vec3::Zero(), plane_n = Vec3::Zero();
      for (const auto& v : order) plane_c += Vec3(v[0], v[1], v[2]);
      plane_c *= 0.25;
      // Newell's sum about the centroid, not the origin: far from the origin the terms
      // a x b are |a|^2 and cancel to the area, leaving a normal wrong by eps |a|^2 / area (a
      // box 2e-4 wide 1e7 from the origin had a wall projected onto a line).
      for (std::size_t i = 0; i < order.size(); ++i) {
        const auto& a = order[i];
        const auto& b = order[(i + 1) % order.size()];
        plane_n += (Vec3(a[0], a[1], a[2]) - plane_c).cross(Vec3(b[0], b[1], b[2]) - plane_c);
      }
      plane_n.normalize();
      if (flip) plane_n = -plane_n;
      for (auto& x : q) x -= (x - plane_c).dot(plane_n) * plane_n;
      if (off > kReportedPlanarMove * shape.size) {
        ++projected_;
        if (off / shape.size > largest_move_) {
          largest_move_ = off / shape.size;
          largest_move_at_ = at;
        }
      }
    }
    reason = r.str();
  }
  // Cut before the duplicate check records the face: a face that cannot be cut throws with
  // nothing of it kept, so an importer may skip it (MGF, as RenderPark does).
  std::vector<std::array<int, 3>> cut;
  if (!reason.empty()) cut = ear_clip(*this, at, q, n, shape.size);
  int back_of = -1;
  if (is_duplicate(at, q, two_sided, &back_of)) return;
  if (!reason.empty()) {
    if (!repeats && ++splits_ <= kListedSplits) {
      warn(at, "face split into " + std::to_string(cut.size()) + " triangles because " + reason);
    }
  }
  if (back_of >= 0) {
    // The back of the earlier face, as --two-sided would have made it.
    add_side(at, q, reason.empty() ? nullptr : &cut, material, group, 1, back_of);
    return;
  }
  add_side(at, q, reason.empty() ? nullptr : &cut, material, group, 0);
  if (two_sided) {
    // The back: the same polygon reversed, its triangles reversed.
    const std::vector<Vec3> r = reversed(q);
    std::vector<std::array<int, 3>> rcut;
    for (const auto& t : cut) rcut.push_back({k - 1 - t[0], k - 1 - t[2], k - 1 - t[1]});
    surface_.push_back(surface_.back());
    add_side(at, r, reason.empty() ? nullptr : &rcut, material, group, 1);
  }
  ++input_faces_;
}

void FaceBuilder::add_side(const Site& at, const std::vector<Vec3>& p,
                           const std::vector<std::array<int, 3>>* cut, int material, int group,
                           int side, int input_face) {
  const int face_index = static_cast<int>(scene_.faces.size());
  const int k = static_cast<int>(p.size());
  const Material& mat = scene_.materials.at(material);
  Face face;
  face.line = at.line;
  face.file = at.file;
  face.material = material;
  face.group = group;
  face.input_face = input_face >= 0 ? input_face : input_faces_;
  face.side = side;
  face.first_patch = static_cast<int>(scene_.patches.size());
  auto add_patch = [&](const Polygon& poly) {
    Patch patch;
    patch.poly = poly;
    patch.face = face_index;
    patch.material = material;
    patch.rho = mat.rho;
    patch.E = kPi * mat.Ke;
    scene_.patches.push_back(patch);
  };
  auto outline = [k](int a, int b) { return b == (a + 1) % k || a == (b + 1) % k; };
  const bool front = side == 0;
  if (!cut) {
    add_patch(make_polygon(p.data(), k));
    if (front && k == 3) {
      triangles_.push_back({{p[0], p[1], p[2]}, face_index, {true, true, true}});
    } else if (front) {
      triangles_.push_back({{p[0], p[1], p[2]}, face_index, {true, true, false}});
      triangles_.push_back({{p[0], p[2], p[3]}, face_index, {false, true, true}});
    }
  } else {
    for (const auto& t : *cut) {
      add_patch(make_triangle(p[t[0]], p[t[1]], p[t[2]]));
      if (front) {
        triangles_.push_back({{p[t[0]], p[t[1]], p[t[2]]},
                              face_index,
                              {outline(t[0], t[1]), outline(t[1], t[2]), outline(t[2], t[0])}});
      }
    }
  }
  face.num_patches = static_cast<int>(scene_.patches.size()) - face.first_patch;
  scene_.faces.push_back(face);
}

void FaceBuilder::add_with_holes(const Site& at, const std::vector<Vec3>& outer_given,
                                 const std::vector<std::vector<Vec3>>& holes_given, int material,
                                 int group, bool two_sided) {
  std::vector<Vec3> ring = without_repeats(outer_given);
  if (ring.size() < 3) throw error(at, "the outline of the face has fewer than three vertices");
  const Shape shape = shape_of(*this, at, ring);
  const Vec3& n = shape.n;
  if (ring.size() >= 4) check_simple(*this, at, ring, n, shape.size);
  const double eps = kZeroArea * shape.size * shape.size;
  // Every polygon of the face in the plane's coordinates, to test seams against.
  std::vector<std::vector<Vec3>> holes;
  for (std::size_t h = 0; h < holes_given.size(); ++h) {
    std::vector<Vec3> hole = without_repeats(holes_given[h]);
    if (hole.size() < 3) {
      throw error(at, "hole " + std::to_string(h + 1) + " of the face has fewer than three "
                      "distinct vertices");
    }
    // A hole runs against the outline (MGF lets either order be written).
    const Shape hs = shape_of(*this, at, hole);
    if (hs.n.dot(n) > 0) hole = reversed(hole);
    holes.push_back(std::move(hole));
  }
  // Join each hole by the shortest seam from one of its vertices to a vertex of the ring built
  // so far that meets no edge of the ring or of any hole except at its own two ends.
  std::vector<bool> joined(holes.size(), false);
  for (std::size_t round = 0; round < holes.size(); ++round) {
    std::vector<std::pair<Vec3, Vec3>> edges;
    for (std::size_t i = 0; i < ring.size(); ++i) edges.push_back({ring[i], ring[(i + 1) % ring.size()]});
    for (std::size_t h = 0; h < holes.size(); ++h) {
      if (joined[h]) continue;
      for (std::size_t i = 0; i < holes[h].size(); ++i)
        edges.push_back({holes[h][i], holes[h][(i + 1) % holes[h].size()]});
    }
    const Vec3 u = n.unitOrthogonal(), w = n.cross(u);
    auto flat = [&](const Vec3& x) { return Eigen::Vector2d(x.dot(u), x.dot(w)); };
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_h = 0, best_i = 0, best_j = 0;
    for (std::size_t h = 0; h < holes.size(); ++h) {
      if (joined[h]) continue;
      for (std::size_t j = 0; j < holes[h].size(); ++j) {
        for (std::size_t i = 0; i < ring.size(); ++i) {
          const double d = (ring[i] - holes[h][j]).squaredNorm();
          if (!(d < best)) continue;
          const Eigen::Vector2d a = flat(ring[i]), b = flat(holes[h][j]);
          bool clear = true;
          for (const auto& e : edges) {
            if (e.first == ring[i] || e.second == ring[i] || e.first == holes[h][j] ||
                e.second == holes[h][j])
              continue;
            if (segments_meet(a, b, flat(e.first), flat(e.second), eps)) {
              clear = false;
              break;
            }
          }
          if (clear) {
            best = d;
            best_h = h;
            best_i = i;
            best_j = j;
          }
        }
      }
    }
    if (!std::isfinite(best)) {
      throw error(at, "a hole of the face cannot be joined to its outline (it crosses the "
                      "outline or another hole, or lies outside); correct the contours");
    }
    const auto& hole = holes[best_h];
    std::vector<Vec3> merged(ring.begin(), ring.begin() + best_i + 1);
    for (std::size_t k = 0; k <= hole.size(); ++k) merged.push_back(hole[(best_j + k) % hole.size()]);
    merged.insert(merged.end(), ring.begin() + best_i, ring.end());
    ring = std::move(merged);
    joined[best_h] = true;
  }
  add(at, ring, material, group, two_sided, /*seams=*/!holes.empty());
}

void FaceBuilder::check_orientation() {
  // Rays from both sides of a sample of the one-sided faces: the normal and three directions
  // tilted 60 degrees from it. A side is enclosed when all four rays meet a surface. In a
  // closed scene every face has an enclosed side; if for a good part of the faces it is the
  // back, the faces are oriented at random (an export that ignored orientation) and the power
  // their fronts emit or reflect leaves the scene. (Which side of a surface a ray meets is no
  // sign: thin one-sided plates, a stack of shelves, show their backs correctly.)
  constexpr std::size_t kSample = 128;
  const std::size_t nf = scene_.faces.size();
  if (nf < 8) return;
  Eigen::AlignedBox3d box;
  for (const auto& p : scene_.patches) {
    for (int i = 0; i < p.poly.n; ++i) box.extend(p.poly.v[i]);
  }
  const double offset = 1e-7 * box.diagonal().norm();
  // A surface's back need not follow its front (a reversed twin, is_duplicate): by input face.
  std::vector<bool> has_back(static_cast<std::size_t>(input_faces_), false);
  for (const Face& f : scene_.faces) {
    if (f.side == 1) has_back[static_cast<std::size_t>(f.input_face)] = true;
  }
  std::vector<bool> two_sided(nf, false);
  for (std::size_t f = 0; f < nf; ++f) {
    two_sided[f] = has_back[static_cast<std::size_t>(scene_.faces[f].input_face)];
  }
  auto hits = [&](const Vec3& o, const Vec3& d) {
    for (const auto& p : scene_.patches) {
      if (std::isfinite(hit_distance(o, d, p.poly))) return true;
    }
    return false;
  };
  auto enclosed = [&](const Polygon& poly, const Vec3& n) {
    const Vec3 u = n.unitOrthogonal(), w = n.cross(u);
    const Vec3 o = poly.centroid + offset * n;
    if (!hits(o, n)) return false;
    for (int k = 0; k < 3; ++k) {
      const double phi = 2 * kPi * k / 3;
      const Vec3 d = 0.5 * n + 0.8660254037844386 * (std::cos(phi) * u + std::sin(phi) * w);
      if (!hits(o, d)) return false;
    }
    return true;
  };
  const std::size_t stride = std::max<std::size_t>(1, nf / kSample);
  long sampled = 0, closed = 0, backwards = 0;
  for (std::size_t f = 0; f < nf; f += stride) {
    if (two_sided[f]) continue;
    const Polygon& poly = scene_.patches[scene_.faces[f].first_patch].poly;
    ++sampled;
    if (enclosed(poly, poly.normal)) {
      ++closed;
    } else if (enclosed(poly, -poly.normal)) {
      ++closed;
      ++backwards;
    }
  }
  if (sampled >= 8 && closed >= 0.95 * sampled && backwards > 0.2 * sampled) {
    std::ostringstream s;
    s << scene_.files.at(0) << ": the faces seem oriented at random: " << backwards << " of "
      << sampled << " sampled one-sided faces face out of a scene that rays find closed around "
      << "them, so light will escape through them. If the file's orientation is arbitrary, give "
         "--two-sided";
    scene_.warnings.push_back(s.str());
  }
}

void FaceBuilder::finish() {
  if (scene_.faces.empty()) {
    throw input_error(scene_.files.at(0), 0, "the file has no faces; a scene needs surfaces");
  }
  if (splits_ > kListedSplits) {
    scene_.warnings.push_back(scene_.files.at(0) + ": " + std::to_string(splits_ - kListedSplits) +
                              " more faces split into triangles (not convex planar quads or "
                              "triangles)");
  }
  if (duplicates_ > 0) {
    warn(first_duplicate_,
         std::to_string(duplicates_) + " coincident duplicate face" +
             (duplicates_ == 1 ? "" : "s") + " (the same polygon with the same orientation) "
             "dropped, the first of each kept; this is the first, a copy of the face at " +
             other_place(first_duplicate_, first_duplicate_of_) + "; give --keep-duplicates to keep them");
  }
  if (twins_ > 0) {
    warn(first_twin_,
         std::to_string(twins_) + " face" + (twins_ == 1 ? " is" : "s are") +
             " the reverse of another face (a two-sided export): each pair is one surface that "
             "reflects on both sides, the later face its back (\"side\": \"back\", the "
             "earlier face's \"input_face\"); this is the first, the reverse of the face at " +
             other_place(first_twin_, first_twin_of_));
  }
  if (projected_ > 0) {
    std::ostringstream s;
    s << projected_ << " near-planar quad" << (projected_ == 1 ? " was" : "s were")
      << " projected onto their best-fit planes (off by less than " << kPlanarTolerance
      << " of their size); the largest move, " << largest_move_ << " of the size, is at this face";
    warn(largest_move_at_, s.str());
  }
  // Faces that pass through each other: warnings, since the scene can still be solved, but
  // light may leak where surfaces cross. The two sides of a surface are not compared.
  const auto hits = find_face_intersections(triangles_);
  if (hits.size() >= kMaxFaceIntersections) {
    scene_.warnings.push_back(scene_.files.at(0) + ": at least " + std::to_string(hits.size()) +
                              " pairs of faces pass through or overlap each other; the check "
                              "stopped there (light-leak risk)");
  }
  // Faces made from one statement (a tessellated primitive) share a line: one warning a pair.
  std::set<std::string> said;
  for (const auto& hit : hits) {
    if (surface_[hit.face_a] == surface_[hit.face_b]) continue;
    const Face& a = scene_.faces[hit.face_a];
    const Face& b = scene_.faces[hit.face_b];
    const std::string where = other_place({a.file, a.line}, {b.file, b.line});
    const std::string key = std::to_string(a.file) + ":" + std::to_string(a.line) + " " + where +
                            (hit.contact == FaceContact::kCrossing ? " x" : " o");
    if (!said.insert(key).second) continue;
    if (hit.contact == FaceContact::kCrossing) {
      warn({a.file, a.line},
           "face passes through the face at " + where +
               ": light can leak through where they cross (light-leak risk); split them along "
               "the intersection or move them apart");
    } else {
      warn({a.file, a.line}, "face overlaps the face at " + where +
                                 " in the same plane (light-leak risk); remove the overlap");
    }
  }
  check_orientation();
  finish_scene(scene_);
}

}  // namespace hrad
