// Cutting along contacts with CGAL (see cutting.h): box intersection finds the pairs of patches
// near each other (a spatial index, near-linear in the patches), and exact 2D predicates and
// constructions (Epeck) in each patch's plane decide which contact and crossing segments cross it and
// cut it into convex pieces.
//
// Cutting: a binary space partition of the patch by the segments' lines, each line cutting
// only the pieces its segment passes through, in an order drawn from the input (a random
// autopartition, as SPLASH-2 cuts every polygon with a BSP tree; Paterson and Yao 1990 bound
// its expected size by O(n log n)); every cut segment then lies along piece boundaries, so no
// piece straddles a contact.
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "scene/cgal_lock.h"
#include "scene/cutting.h"
#include "util/check.h"
#include "util/hash.h"
#include "util/timer.h"

namespace hrad {
namespace {

using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using P2 = EK::Point_2;
using FT = EK::FT;
using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::size_t>;

// A patch's plane, with 2D coordinates that drop the axis of the normal's largest component:
// the patch's own vertices map exactly, and a point of the plane comes back from its two.
struct Frame {
  int drop = 2, a = 0, b = 1;
  Vec3 c = Vec3::Zero(), n = Vec3::UnitZ();
  explicit Frame(const Polygon& p) : c(p.centroid), n(p.normal) {
    n.cwiseAbs().maxCoeff(&drop);
    a = (drop + 1) % 3;
    b = (drop + 2) % 3;
  }
  P2 to2(const Vec3& x) const { return P2(x[a], x[b]); }
  Vec3 to3(double u, double v) const {
    Vec3 x;
    x[a] = u;
    x[b] = v;
    x[drop] = c[drop] - (n[a] * (u - c[a]) + n[b] * (v - c[b])) / n[drop];
    return x;
  }
};

struct Segment2 {
  P2 p, q;
};

using D2 = std::array<double, 2>;

D2 approx(const P2& x) { return {CGAL::to_double(x.x()), CGAL::to_double(x.y())}; }

std::vector<D2> approx(const std::vector<P2>& poly) {
  std::vector<D2> out;
  out.reserve(poly.size());
  for (const P2& x : poly) out.push_back(approx(x));
  return out;
}

// True if cutting the convex counter-clockwise polygon (rounded coordinates) along s would
// leave a sliver thinner than tol: the part of s inside it is shorter than tol, or runs within
// tol of one edge's line (a neighbour's edge that misses this one by a rounding of its
// coordinates, a contact a hair inside the outline). Also true if s misses the polygon. Such
// a segment is not cut along: the contact tolerance of the planes, in the plane.
bool sliver_cut(const std::vector<D2>& poly, const D2& p, const D2& q, double tol) {
  const size_t n = poly.size();
  const auto f = [&](size_t i, const D2& x) {  // distance inside edge i's line (> 0: inside)
    const D2& e0 = poly[i];
    const D2& e1 = poly[(i + 1) % n];
    const double ex = e1[0] - e0[0], ey = e1[1] - e0[1];
    return (ex * (x[1] - e0[1]) - ey * (x[0] - e0[0])) / std::max(std::hypot(ex, ey), 1e-300);
  };
  double t0 = 0, t1 = 1;
  for (size_t i = 0; i < n; ++i) {
    const double fp = f(i, p), fq = f(i, q);
    if (fp < 0 && fq < 0) return true;
    if (fp >= 0 && fq >= 0) continue;
    const double t = fp / (fp - fq);
    if (fp < 0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (!(t0 < t1)) return true;
  }
  const D2 a = {p[0] + t0 * (q[0] - p[0]), p[1] + t0 * (q[1] - p[1])};
  const D2 b = {p[0] + t1 * (q[0] - p[0]), p[1] + t1 * (q[1] - p[1])};
  if (std::hypot(b[0] - a[0], b[1] - a[1]) <= tol) return true;
  for (size_t i = 0; i < n; ++i) {
    if (std::abs(f(i, a)) <= tol && std::abs(f(i, b)) <= tol) return true;
  }
  return false;
}

bool strictly_inside(const std::vector<P2>& poly, const P2& x) {
  for (size_t i = 0; i < poly.size(); ++i) {
    if (CGAL::orientation(poly[i], poly[(i + 1) % poly.size()], x) != CGAL::LEFT_TURN) return false;
  }
  return true;
}

// True if the relative interior of s meets the interior of the convex counter-clockwise
// polygon: a chord, not a segment along its boundary or outside it. By separating axes, with
// orientation predicates only (filtered, no constructions): the two are apart if s lies on the
// closed outer side of an edge's line, or the polygon on one closed side of s's line.
bool cuts(const std::vector<P2>& poly, const Segment2& s) {
  const size_t n = poly.size();
  for (size_t i = 0; i < n; ++i) {
    const P2& e0 = poly[i];
    const P2& e1 = poly[(i + 1) % n];
    if (CGAL::orientation(e0, e1, s.p) != CGAL::LEFT_TURN &&
        CGAL::orientation(e0, e1, s.q) != CGAL::LEFT_TURN) {
      return false;
    }
  }
  bool left = false, right = false;
  for (const P2& v : poly) {
    const CGAL::Orientation o = CGAL::orientation(s.p, s.q, v);
    left = left || o == CGAL::LEFT_TURN;
    right = right || o == CGAL::RIGHT_TURN;
  }
  return left && right;
}

// A convex piece of a patch being cut: its vertices, and for each edge (v[i] to v[i + 1]) the
// line it lies on, an index into the lines of the cut (the patch's outline edges, then the
// segments). A new vertex is made where two of those lines meet, by one lazy construction from
// the lines: made from the vertices of the edge it splits, as a dozen lazy operations, each cut
// built on the last, and the exact evaluation that rounds the vertices went deeper with every
// cut (a floor under 141 x 141 jittered boxes: 5.7 s and 1.1 GB that way, 2.0 s and 0.5 GB
// this).
struct CutPolygon {
  std::vector<P2> v;
  std::vector<uint32_t> line;
};

// The lines of a cut: the segments they run through, and each as a CGAL line, made once.
struct CutLines {
  std::vector<Segment2> through;
  std::vector<EK::Line_2> line;
  void add(const P2& p, const P2& q) {
    through.push_back({p, q});
    line.emplace_back(p, q);
  }
  // Where lines a and b meet (they cross: not parallel), one lazy construction from the two.
  P2 meet(uint32_t a, uint32_t b) const {
    const auto x = CGAL::intersection(line[a], line[b]);
    const P2* p = x ? boost::get<P2>(&*x) : nullptr;
    HRAD_CHECK(p != nullptr);
    return *p;
  }
};

// The convex polygon split by the line `k` of `lines`: left and right parts, both convex, each
// edge with its line (an edge along the cut, the cut's).
std::pair<CutPolygon, CutPolygon> split(const CutPolygon& poly, const CutLines& lines, uint32_t k) {
  const Segment2& s = lines.through[k];
  CutPolygon left, right;
  const size_t n = poly.v.size();
  for (size_t i = 0; i < n; ++i) {
    const P2& u = poly.v[i];
    const P2& w = poly.v[(i + 1) % n];
    const CGAL::Orientation ou = CGAL::orientation(s.p, s.q, u), ow = CGAL::orientation(s.p, s.q, w);
    const uint32_t edge = poly.line[i];
    if (ou != CGAL::RIGHT_TURN) {
      left.v.push_back(u);
      left.line.push_back(ou == CGAL::COLLINEAR && ow == CGAL::RIGHT_TURN ? k : edge);
    }
    if (ou != CGAL::LEFT_TURN) {
      right.v.push_back(u);
      right.line.push_back(ou == CGAL::COLLINEAR && ow == CGAL::LEFT_TURN ? k : edge);
    }
    if ((ou == CGAL::LEFT_TURN && ow == CGAL::RIGHT_TURN) ||
        (ou == CGAL::RIGHT_TURN && ow == CGAL::LEFT_TURN)) {
      const P2 x = lines.meet(edge, k);
      const bool leaving_left = ou == CGAL::LEFT_TURN;
      left.v.push_back(x);
      left.line.push_back(leaving_left ? k : edge);
      right.v.push_back(x);
      right.line.push_back(leaving_left ? edge : k);
    }
  }
  return {std::move(left), std::move(right)};
}

// Without the vertices where the boundary goes straight on (cuts of neighbouring pieces).
std::vector<P2> without_collinear(std::vector<P2> poly) {
  bool changed = true;
  while (changed && poly.size() > 3) {
    changed = false;
    for (size_t i = 0; i < poly.size() && poly.size() > 3; ++i) {
      const size_t n = poly.size();
      if (CGAL::orientation(poly[(i + n - 1) % n], poly[i], poly[(i + 1) % n]) == CGAL::COLLINEAR) {
        poly.erase(poly.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        break;
      }
    }
  }
  return poly;
}

// Shape quality of a triangle or quad: area over the square of its longest edge (0 for a
// sliver).
double quality(const std::vector<Vec3>& v) {
  double longest = 0;
  for (size_t i = 0; i < v.size(); ++i) longest = std::max(longest, (v[(i + 1) % v.size()] - v[i]).squaredNorm());
  const Polygon p = make_polygon(v.data(), static_cast<int>(v.size()));
  return longest > 0 ? p.area / longest : 0;
}

// A convex polygon as a fan of convex quads (and one triangle if the count is odd) from the
// apex that gives the best worst piece: no slivers where a better fan exists.
std::vector<std::vector<Vec3>> fan(const std::vector<Vec3>& w) {
  const size_t k = w.size();
  if (k <= 4) return {w};
  std::vector<std::vector<Vec3>> best;
  double best_quality = -1;
  for (size_t apex = 0; apex < k; ++apex) {
    std::vector<std::vector<Vec3>> pieces;
    size_t i = 1;
    while (i + 1 < k) {
      std::vector<Vec3> piece = {w[apex], w[(apex + i) % k], w[(apex + i + 1) % k]};
      if (i + 2 < k) piece.push_back(w[(apex + i + 2) % k]);
      i += piece.size() - 2;
      pieces.push_back(std::move(piece));
    }
    double worst = 1e300;
    for (const auto& p : pieces) worst = std::min(worst, quality(p));
    if (worst > best_quality) {
      best_quality = worst;
      best = std::move(pieces);
    }
  }
  return best;
}

// A convex quad cut into m strips across its longer midline, m the ratio of the midlines'
// lengths rounded, so that each strip is about as long as wide, but no strip smaller than
// min_area (and at most kMaxShapeStrips). Cutting a floor along the lines of the boxes on it
// leaves strips running the length of the room between them (100 x 8 in scenes/hall.obj); a
// quadtree keeps a patch's aspect at every level, and a strip's elements then reach from the
// open floor to a wall's foot, where the oracle's estimate from the centroid misses the near
// transfer that a square element would show (the strips' factor sums were 5% short). The
// floor of the least area keeps slivers (a cut a millimetre from an edge) from becoming
// thousands of patches: squared up to any size, RenderPark's classroom went from 16,239
// pieces to 150,373. Strips along the quad's own edge parametrization: each is convex, and
// together they cover the quad exactly.
constexpr int kMaxShapeStrips = 64;
std::vector<std::vector<Vec3>> square_up(const std::vector<Vec3>& q, double min_area) {
  if (q.size() != 4) return {q};
  const Vec3 along = 0.5 * (q[1] + q[2]) - 0.5 * (q[0] + q[3]);  // s: v0 -> v1, v3 -> v2
  const Vec3 across = 0.5 * (q[2] + q[3]) - 0.5 * (q[0] + q[1]);
  const bool s_long = along.squaredNorm() >= across.squaredNorm();
  const double ratio = s_long ? along.norm() / across.norm() : across.norm() / along.norm();
  const double area = make_polygon(q.data(), 4).area;
  const double most = min_area > 0 ? std::floor(area / min_area) : kMaxShapeStrips;
  const int m = std::isfinite(ratio) ? static_cast<int>(std::min<double>(
                                           {static_cast<double>(kMaxShapeStrips), most,
                                            static_cast<double>(std::lround(ratio))}))
                                     : 1;
  if (m < 2) return {q};
  // Rotate so that the long direction runs v0 -> v1 (and v3 -> v2).
  const std::vector<Vec3> w = s_long ? q : std::vector<Vec3>{q[1], q[2], q[3], q[0]};
  const auto at = [&](const Vec3& a, const Vec3& b, int i) {
    return i == 0 ? a : i == m ? b : Vec3(a + (b - a) * (static_cast<double>(i) / m));
  };
  std::vector<std::vector<Vec3>> out;
  for (int i = 0; i < m; ++i) {
    out.push_back({at(w[0], w[1], i), at(w[0], w[1], i + 1), at(w[3], w[2], i + 1), at(w[3], w[2], i)});
  }
  return out;
}

// Where patch b meets patch a's plane, as a segment in a's frame (an edge of b lying on the
// plane, or b's crossing of it); for b in the plane, its edges. True if b lies in the plane.
bool segments_on(const Polygon& a, const Frame& frame, const Polygon& b, std::vector<Segment2>& out) {
  const double tol = std::max(contact_tolerance(a), contact_tolerance(b));
  int s[4];
  bool all_on = true;
  for (int i = 0; i < b.n; ++i) {
    const double d = (b.v[i] - a.centroid).dot(a.normal);
    s[i] = std::abs(d) <= tol ? 0 : (d > 0 ? 1 : -1);
    all_on = all_on && s[i] == 0;
  }
  if (all_on) {
    for (int i = 0; i < b.n; ++i) out.push_back({frame.to2(b.v[i]), frame.to2(b.v[(i + 1) % b.n])});
    return true;
  }
  std::vector<Vec3> pts;
  for (int i = 0; i < b.n; ++i) {
    const int j = (i + 1) % b.n;
    if (s[i] == 0) pts.push_back(b.v[i]);
    if (s[i] * s[j] < 0) {
      const double di = (b.v[i] - a.centroid).dot(a.normal), dj = (b.v[j] - a.centroid).dot(a.normal);
      pts.push_back(b.v[i] + di / (di - dj) * (b.v[j] - b.v[i]));
    }
  }
  if (pts.size() < 2) return false;
  // b is convex: its section is the segment between the two points farthest apart.
  size_t bi = 0, bj = 1;
  double far = -1;
  for (size_t i = 0; i < pts.size(); ++i) {
    for (size_t j = i + 1; j < pts.size(); ++j) {
      const double d = (pts[i] - pts[j]).squaredNorm();
      if (d > far) {
        far = d;
        bi = i;
        bj = j;
      }
    }
  }
  if (!(far > 0)) return false;
  out.push_back({frame.to2(pts[bi]), frame.to2(pts[bj])});
  return false;
}

// True if the piece (of the patch whose frame this is) lies on patch b, coplanar with it: its
// centroid strictly inside b, in the frame.
bool lies_on(const Frame& frame, const Polygon& piece, const Polygon& b) {
  // Outside b's box in the frame's two coordinates, which the points take exactly from the
  // doubles: not inside (a ceiling's pieces against each of its lamps, without the exact test).
  for (const int d : {frame.a, frame.b}) {
    double lo = b.v[0][d], hi = lo;
    for (int k = 1; k < b.n; ++k) lo = std::min(lo, b.v[k][d]), hi = std::max(hi, b.v[k][d]);
    if (piece.centroid[d] < lo || piece.centroid[d] > hi) return false;
  }
  std::vector<P2> outline;
  for (int k = 0; k < b.n; ++k) outline.push_back(frame.to2(b.v[k]));
  if (CGAL::orientation(outline[0], outline[1], outline[2]) == CGAL::RIGHT_TURN) {
    std::reverse(outline.begin(), outline.end());
  }
  return strictly_inside(outline, frame.to2(piece.centroid));
}

// The pieces of patch a cut by the segments (exact), as triangles and convex quads in 3D.
// Pieces thinner than the contact tolerance (area over longest edge, after rounding to
// doubles) are left out and counted in slivers and sliver_area: exact cuts through points a
// rounding apart (chair parts that cross near a shared vertex) left a quad of area 2.4e-17
// whose normal and factors were noise (a factor of 1.5e7 to its neighbour).
std::vector<Polygon> cut_patch(const Polygon& a, const std::vector<Segment2>& segments,
                               double min_piece_area, bool& was_cut, size_t& slivers,
                               double& sliver_area) {
  const Frame frame(a);
  const double tol = contact_tolerance(a);
  std::vector<P2> outline;
  for (int i = 0; i < a.n; ++i) outline.push_back(frame.to2(a.v[i]));
  // Counter-clockwise in the frame (dropping an axis may mirror it).
  const bool mirrored = frame.n[frame.drop] < 0;
  if (mirrored) std::reverse(outline.begin(), outline.end());
  // Each piece with its bounding box (rounded outwards by a relative 1e-9), so that a
  // segment is tested exactly only against the pieces it may pass through.
  struct Piece {
    CutPolygon poly;
    std::vector<D2> rounded;
    double lo[2], hi[2];
  };
  const auto boxed = [](CutPolygon poly) {
    Piece p{std::move(poly), {}, {1e300, 1e300}, {-1e300, -1e300}};
    p.rounded = approx(p.poly.v);
    for (const D2& c : p.rounded) {
      for (int d = 0; d < 2; ++d) {
        p.lo[d] = std::min(p.lo[d], c[d] - 1e-9 * std::abs(c[d]) - 1e-300);
        p.hi[d] = std::max(p.hi[d], c[d] + 1e-9 * std::abs(c[d]) + 1e-300);
      }
    }
    return p;
  };
  // An autopartition computed as a recursion: a piece holds the segments, in the order of the
  // cuts, whose boxes meet its box; the first of them that cuts it splits it, and each half goes
  // on with the rest of that list that meets its own box. A segment that did not cut a piece
  // cannot cut a part of it, so the pieces, and their order (the left half's before the
  // right's), are those of cutting every piece by every segment in turn; but a segment is
  // looked at only where it lies, and the cost follows the segments instead of their product
  // with the pieces.
  // The lines pieces' edges lie on: the outline's edges, then the segments'.
  const uint32_t first_segment = static_cast<uint32_t>(outline.size());
  CutLines lines;
  for (size_t i = 0; i < outline.size(); ++i) lines.add(outline[i], outline[(i + 1) % outline.size()]);
  for (const Segment2& s : segments) lines.add(s.p, s.q);
  std::vector<D2> sp(segments.size()), sq(segments.size());
  for (size_t k = 0; k < segments.size(); ++k) sp[k] = approx(segments[k].p), sq[k] = approx(segments[k].q);
  const auto meets = [&](const Piece& piece, uint32_t k) {
    for (int d = 0; d < 2; ++d) {
      if (std::max(sp[k][d], sq[k][d]) < piece.lo[d] || std::min(sp[k][d], sq[k][d]) > piece.hi[d]) {
        return false;
      }
    }
    return true;
  };
  struct Work {
    Piece piece;
    std::vector<uint32_t> segments;  // indices into `segments`, in the order of the cuts
  };
  std::vector<Piece> pieces;
  std::vector<Work> stack;
  {
    CutPolygon whole{outline, {}};
    for (uint32_t i = 0; i < first_segment; ++i) whole.line.push_back(i);
    Work root{boxed(std::move(whole)), {}};
    for (uint32_t k = 0; k < segments.size(); ++k) {
      if (meets(root.piece, k)) root.segments.push_back(k);
    }
    // In an order that looks random and follows from the input: a random autopartition of
    // disjoint segments has O(n log n) pieces expected (Paterson and Yao 1990). In the order of
    // the cutting patches each box's outline ran on through the pieces of the row not yet cut
    // (141 x 141 jittered boxes on one floor, 84,424 segments: 2.3 million pieces in 96 s and
    // 14.5 GB; 265,000 in this order). Each object's segments taken together, in a random order
    // of the objects, made 1.8 times as many pieces there.
    std::sort(root.segments.begin(), root.segments.end(),
              [](uint32_t x, uint32_t y) { return mix64(x) < mix64(y); });
    stack.push_back(std::move(root));
  }
  while (!stack.empty()) {
    Work w = std::move(stack.back());
    stack.pop_back();
    size_t at = 0;
    for (; at < w.segments.size(); ++at) {
      const uint32_t k = w.segments[at];
      if (!sliver_cut(w.piece.rounded, sp[k], sq[k], tol) && cuts(w.piece.poly.v, segments[k])) break;
    }
    if (at == w.segments.size()) {
      pieces.push_back(std::move(w.piece));
      continue;
    }
    auto [left, right] = split(w.piece.poly, lines, first_segment + w.segments[at]);
    Work l{boxed(std::move(left)), {}}, r{boxed(std::move(right)), {}};
    for (size_t j = at + 1; j < w.segments.size(); ++j) {
      const uint32_t k = w.segments[j];
      if (meets(l.piece, k)) l.segments.push_back(k);
      if (meets(r.piece, k)) r.segments.push_back(k);
    }
    stack.push_back(std::move(r));  // the left half is done first, as it comes first
    stack.push_back(std::move(l));
  }
  was_cut = pieces.size() > 1;
  if (!was_cut) return {a};
  std::vector<Polygon> out;
  for (const auto& piece : pieces) {
    std::vector<P2> w = without_collinear(piece.poly.v);
    if (mirrored) std::reverse(w.begin(), w.end());
    std::vector<Vec3> v;
    for (const P2& x : w) {
      // The patch's own vertices as they were; new ones on its plane.
      // From the exact value, so that the same point made by different cuts (another piece's
      // corner) rounds to the same double.
      const double u = CGAL::to_double(CGAL::exact(x.x())), t = CGAL::to_double(CGAL::exact(x.y()));
      Vec3 p = frame.to3(u, t);
      for (int i = 0; i < a.n; ++i) {
        if (a.v[i][frame.a] == u && a.v[i][frame.b] == t) p = a.v[i];
      }
      v.push_back(p);
    }
    for (const auto& f : fan(v)) {
      for (const auto& g : square_up(f, min_piece_area)) {
        const Polygon poly = make_polygon(g.data(), static_cast<int>(g.size()));
        if (polygon_width(poly) > tol) {
          out.push_back(poly);
        } else {
          ++slivers;
          sliver_area += poly.area;
        }
      }
    }
  }
  return out;
}

}  // namespace

std::vector<HiddenTest> cut_along_contacts(Scene& scene, ConformReport& report) {
  const std::lock_guard<std::mutex> lock(cgal_mutex());  // first: CGAL's objects die before it
  const Stopwatch watch;
  const size_t n = scene.patches.size();
  report.patches_before = n;
  report.area_before = scene.total_area();
  const double min_piece_area = kShapeMinArea * report.area_before;
  report.face_area_dropped.assign(scene.faces.size(), 0.0);

  // Pairs of patches whose boxes (grown by the contact tolerance) meet.
  std::vector<Box> boxes;
  boxes.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const Polygon& p = scene.patches[i].poly;
    double lo[3], hi[3];
    for (int d = 0; d < 3; ++d) {
      lo[d] = hi[d] = p.v[0][d];
      for (int k = 1; k < p.n; ++k) {
        lo[d] = std::min(lo[d], p.v[k][d]);
        hi[d] = std::max(hi[d], p.v[k][d]);
      }
      const double grow = contact_tolerance(p) + 1e-300;
      lo[d] -= grow;
      hi[d] += grow;
    }
    boxes.emplace_back(lo, hi, i);
  }
  std::vector<std::vector<std::pair<size_t, Segment2>>> on(n);
  // Coplanar patches of different surfaces facing the other way, back to back (a box's bottom
  // on a floor). The two sides of one two-sided surface are not: each side's front looks into
  // its own half-space, which may see the scene only through a small solid angle (an object
  // floating in an open scene), and a test by a few dozen rays would take it for hidden.
  std::vector<std::vector<size_t>> back_to_back(n);
  // Coplanar patches facing the same way whose face is smaller (a picture on a wall): the
  // part of the larger lying on one is covered by it (the SPLASH room's picture, face 6, on its
  // back wall: every source linked to both, and the room created 4.6% of its emission).
  std::vector<std::vector<size_t>> covered_by(n);
  const auto twins = [&](size_t i, size_t j) {
    const Face& a = scene.faces[static_cast<size_t>(scene.patches[i].face)];
    const Face& b = scene.faces[static_cast<size_t>(scene.patches[j].face)];
    return a.input_face >= 0 && a.input_face == b.input_face;
  };

  auto pair = [&](const Box& ba, const Box& bb) {
    const size_t i = ba.info(), j = bb.info();
    if (scene.patches[i].face == scene.patches[j].face || twins(i, j)) return;
    for (const auto& [a, b] : {std::pair{i, j}, std::pair{j, i}}) {
      const Polygon& pa = scene.patches[a].poly;
      const Frame frame(pa);
      std::vector<Segment2> found;
      const Polygon& pb = scene.patches[b].poly;
      if (segments_on(pa, frame, pb, found)) {
        if (pa.normal.dot(pb.normal) < 0) {
          back_to_back[a].push_back(b);
        } else if (scene.faces[static_cast<size_t>(scene.patches[b].face)].area <
                   scene.faces[static_cast<size_t>(scene.patches[a].face)].area) {
          covered_by[a].push_back(b);
        }
      }
      if (found.empty()) continue;
      std::vector<P2> outline;
      for (int k = 0; k < pa.n; ++k) outline.push_back(frame.to2(pa.v[k]));
      if (frame.n[frame.drop] < 0) std::reverse(outline.begin(), outline.end());
      const std::vector<D2> rounded = approx(outline);
      const double tol = contact_tolerance(pa);
      bool any = false;
      for (const Segment2& s : found) {
        if (!sliver_cut(rounded, approx(s.p), approx(s.q), tol) && cuts(outline, s)) {
          on[a].push_back({b, s});
          ++report.segments;
          any = true;
        }
      }
      if (any) ++report.contact_pairs;
    }
  };
  CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), pair);

  std::vector<Patch> patches;
  std::vector<HiddenTest> tests;
  patches.reserve(n);
  tests.reserve(n);
  std::vector<Face> faces = scene.faces;
  for (size_t f = 0; f < scene.faces.size(); ++f) {
    const Face& face = scene.faces[f];
    faces[f].first_patch = static_cast<int>(patches.size());
    bool face_cut = false;
    for (int i = face.first_patch; i < face.first_patch + face.num_patches; ++i) {
      const Patch& patch = scene.patches[static_cast<size_t>(i)];
      auto& mine = on[static_cast<size_t>(i)];
      // The order of the cuts is the order of the cutting patches, whatever order the box
      // intersection reported them in (cut_patch draws its own order from it).
      std::stable_sort(mine.begin(), mine.end(),
                       [](const auto& x, const auto& y) { return x.first < y.first; });
      std::vector<Segment2> segments;
      for (const auto& entry : mine) segments.push_back(entry.second);
      bool was_cut = false;
      const std::vector<Polygon> pieces = segments.empty()
                                              ? std::vector<Polygon>{patch.poly}
                                              : cut_patch(patch.poly, segments, min_piece_area, was_cut,
                                                          report.slivers_dropped,
                                                          report.sliver_area);
      if (was_cut) {
        ++report.patches_cut;
        face_cut = true;
      }
      // An emitter stays, whatever it faces: its power is the user's, and the energy balance
      // accounts for where it goes.
      const bool emits = patch.E.maxCoeff() > 0;
      const Frame frame(patch.poly);
      const auto test = [&](const Polygon& piece) {
        if (emits) return HiddenTest::kNone;
        for (size_t b : covered_by[static_cast<size_t>(i)]) {
          if (lies_on(frame, piece, scene.patches[b].poly)) return HiddenTest::kCovered;
        }
        for (size_t b : back_to_back[static_cast<size_t>(i)]) {
          if (lies_on(frame, piece, scene.patches[b].poly)) return HiddenTest::kNoFrontOrEscape;
        }
        return segments.empty() ? HiddenTest::kNone : HiddenTest::kOnlyBacks;
      };
      for (const Polygon& piece : pieces) {
        Patch p = patch;
        p.poly = piece;
        if (was_cut) p.cut_from_area = patch.cut_from_area > 0 ? patch.cut_from_area : patch.poly.area;
        patches.push_back(p);
        tests.push_back(test(piece));
      }
    }
    faces[f].num_patches = static_cast<int>(patches.size()) - faces[f].first_patch;
    if (face_cut) ++report.faces_cut;
  }
  scene.patches = std::move(patches);
  scene.faces = std::move(faces);
  finish_scene(scene);
  report.patches_after = scene.patches.size();
  report.seconds_cut = watch.seconds();
  return tests;
}

std::string conform_summary(const ConformReport& r) {
  char line[512];
  std::snprintf(line, sizeof line,
                "conform: %zu contact segments cut %zu patches of %zu faces: %zu patches became "
                "%zu; %zu hidden pieces left out (%zu whole faces), %.4g%% of the area; %.3f s",
                r.segments, r.patches_cut, r.faces_cut, r.patches_before, r.patches_after,
                r.pieces_dropped, r.faces_dropped,
                r.area_before > 0 ? 100 * r.area_dropped / r.area_before : 0.0,
                r.seconds_cut + r.seconds_hidden);
  std::string text = line;
  if (r.slivers_dropped > 0) {
    std::snprintf(line, sizeof line,
                  "; %zu cut pieces thinner than the contact tolerance left out (%.3g of the area)",
                  r.slivers_dropped, r.area_before > 0 ? r.sliver_area / r.area_before : 0.0);
    text += line;
  }
  return text;
}

}  // namespace hrad
