// Form-factor kernels.
//
// Point to polygon: Lambert's contour integral (Lambert 1760; Baum, Rushmeier and Winget
// 1989, eq. 7): F = 1/(2 pi) sum_i gamma_i n_x . (R_{i+1} x R_i) / |R_{i+1} x R_i|, with the
// polygon first clipped to the front half-space of x (Sutherland and Hodgman 1974).
// Area to area: globally adaptive cubature over the receiver (in the manner of Berntsen,
// Espelid and Genz 1991): cells in a heap keyed by |Q(cell) - sum Q(children)|, the cell
// with the largest estimate split with split4 until the total is below the tolerance.
// Estimates: the point-to-disc factor of Hanrahan, Salzman and Aupperle 1991.
#include "kernels/form_factor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "kernels/angle.h"
#include "util/check.h"

namespace hrad {

double point_polygon_ff(const Vec3& x, const Vec3& nx, const Polygon& s) {
  if (s.n < 3 || !(s.area > 0)) return 0;
  // One-sided source: only x in front of s sees it. Without the tolerance a point on s's plane
  // (a coplanar or duplicate face) would see s by rounding: its contour winds once around x,
  // a factor of 1 from a point that sees nothing.
  if (!(plane_distance(s, x) > kPlaneTolerance * s.size)) return 0;

  double h[4];
  bool all_front = true, any_front = false;
  for (int i = 0; i < s.n; ++i) {
    h[i] = (s.v[i] - x).dot(nx);
    const bool front = h[i] > 0;
    all_front = all_front && front;
    any_front = any_front || front;
  }
  if (!any_front) return 0;

  // R_i = v_i - x of the clipped polygon. Every vertex adds at most itself and one crossing,
  // so 2n bounds the output for any input: a planar convex s crosses x's plane at most twice
  // (n + 1 vertices), but s a rounding error off its plane, seen from a point near that plane,
  // can cross it at every edge (the Sutherland-Hodgman output then has zero-width bridges
  // along x's plane, traversed both ways, whose contour terms cancel).
  Vec3 R[2 * 4];
  int m = 0;
  if (all_front) {
    for (int i = 0; i < s.n; ++i) R[m++] = s.v[i] - x;
  } else {
    for (int i = 0; i < s.n; ++i) {
      const int j = (i + 1) % s.n;
      const Vec3 Ri = s.v[i] - x;
      if (h[i] > 0) R[m++] = Ri;
      if ((h[i] > 0) != (h[j] > 0)) {
        const double t = h[i] / (h[i] - h[j]);
        R[m++] = Ri + t * (s.v[j] - s.v[i]);
      }
    }
  }

  double sum = 0;
  for (int i = 0; i < m; ++i) {
    const Vec3& a = R[i];
    const Vec3& b = R[(i + 1) % m];
    const Vec3 c = b.cross(a);
    const double c_norm = c.norm();
    // A zero cross product is an edge through x's line of sight: it spans no solid angle.
    if (c_norm > 0) sum += nx.dot(c) * angle_over_sine(c_norm, a.dot(b));
  }
  return std::max(0.0, sum / (2 * kPi));
}

namespace {

// Degree-5 rules, one per cell shape. Quads: 3 x 3 Gauss-Legendre on the bilinear map.
// Triangles: Radon's 7-point symmetric rule (Stroud 1971, T2:5-1).
constexpr double kG3Node[3] = {0.5 - 0.5 * 0.77459666924148337704, 0.5,
                               0.5 + 0.5 * 0.77459666924148337704};
constexpr double kG3Weight[3] = {5.0 / 18, 8.0 / 18, 5.0 / 18};
constexpr double kSqrt15 = 3.87298334620741688518;
constexpr double kRadonA1 = (6 - kSqrt15) / 21, kRadonA2 = (6 + kSqrt15) / 21;
constexpr double kRadonW0 = 9.0 / 40, kRadonW1 = (155 - kSqrt15) / 1200,
                 kRadonW2 = (155 + kSqrt15) / 1200;

struct Counter {
  long evaluations = 0;
};

// Integral over the cell (not the average) of the point factor to s.
double cell_rule(const Polygon& cell, const Vec3& nx, const Polygon& s, Counter& count) {
  const auto f = [&](const Vec3& x) {
    ++count.evaluations;
    return point_polygon_ff(x, nx, s);
  };
  if (cell.n == 3) {
    const Vec3 &a = cell.v[0], &b = cell.v[1], &c = cell.v[2];
    double q = kRadonW0 * f((a + b + c) / 3.0);
    const double a1 = kRadonA1, b1 = 1 - 2 * kRadonA1;
    q += kRadonW1 * (f(a1 * a + a1 * b + b1 * c) + f(a1 * a + b1 * b + a1 * c) +
                     f(b1 * a + a1 * b + a1 * c));
    const double a2 = kRadonA2, b2 = 1 - 2 * kRadonA2;
    q += kRadonW2 * (f(a2 * a + a2 * b + b2 * c) + f(a2 * a + b2 * b + a2 * c) +
                     f(b2 * a + a2 * b + a2 * c));
    return cell.area * q;
  }
  const Vec3 &v0 = cell.v[0], &v1 = cell.v[1], &v2 = cell.v[2], &v3 = cell.v[3];
  double q = 0;
  for (int j = 0; j < 3; ++j) {
    const double t = kG3Node[j];
    const Vec3 xs = (1 - t) * (v1 - v0) + t * (v2 - v3);
    for (int i = 0; i < 3; ++i) {
      const double u = kG3Node[i];
      const Vec3 xt = (1 - u) * (v3 - v0) + u * (v2 - v1);
      const Vec3 x = (1 - u) * (1 - t) * v0 + u * (1 - t) * v1 + u * t * v2 + (1 - u) * t * v3;
      q += kG3Weight[i] * kG3Weight[j] * xs.cross(xt).norm() * f(x);
    }
  }
  return q;
}

// |Q(cell) - sum Q(children)| estimates the error of Q(cell); for the children's sum, which
// is the value used, it is an overestimate once the cell is fine enough (by 64 where the
// point factor is smooth, by about 3 along a shared edge, where it goes as d log d in the
// distance d to the edge). Cells not yet that fine, wide ones along a shared edge, can
// under-estimate; the factor covers them (measured on random closed-form cases, see the tests).
constexpr double kSafety = 2;

// A cell of the adaptive cubature: its own rule value and those of its four children, whose
// sum is the cell's value and whose difference from q is its error estimate.
struct Cell {
  Polygon p;
  double q = 0;
  std::array<double, 4> q_child{};
  double value = 0;
  double error = 0;
};

// A lower bound on the distance from the cell (in the receiver's plane, normal nx) to the
// segment ab: the larger of the segment's least height over that plane and the distance from
// the cell's centre to the segment less the cell's radius.
double cell_segment_distance(const Polygon& cell, double radius, const Vec3& nx, const Vec3& a,
                             const Vec3& b) {
  const double ha = (a - cell.centroid).dot(nx), hb = (b - cell.centroid).dot(nx);
  const double height = (ha > 0) != (hb > 0) ? 0.0 : std::min(std::abs(ha), std::abs(hb));
  const Vec3 ab = b - a;
  const double t = std::clamp((cell.centroid - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
  return std::max(height, (a + t * ab - cell.centroid).norm() - radius);
}

// The point factor from x to s varies on the scale of x's distance delta to s's boundary:
// near a parallel source at height c, across a layer of width c along each edge of s's
// shadow, holding c/2 of the integral per unit edge length (the half-plane's point factor is
// (1 + u / sqrt(u^2 + c^2)) / 2 at offset u). A cell much wider than delta samples none of
// that layer, and the difference of its two rules, both blind to it, says nothing (the false
// convergence of near pairs, experiments/stability/form_factor_gap.py): such a cell is
// unresolved, and its error is bounded instead by what the layer can hold, delta / 2 along
// each edge of s over the cell's diameter. Resolved, delta >= diameter / kResolution, its
// rules see the layer. A shared edge (delta = 0) holds nothing and is the estimate's.
constexpr double kResolution = 2;

double unresolved_bound(const Polygon& cell, const Polygon& s, const Vec3& nx) {
  double radius = 0;
  for (int i = 0; i < cell.n; ++i) radius = std::max(radius, (cell.v[i] - cell.centroid).norm());
  const double diameter = 2 * radius;
  double bound = 0;
  for (int i = 0; i < s.n; ++i) {
    const double delta = cell_segment_distance(cell, radius, nx, s.v[i], s.v[(i + 1) % s.n]);
    if (diameter > kResolution * delta) bound += 0.5 * diameter * delta;
  }
  return bound;
}

Cell make_cell(const Polygon& p, double q, const Vec3& nx, const Polygon& s, Counter& count) {
  Cell cell;
  cell.p = p;
  cell.q = q;
  const auto children = split4(p);
  for (int k = 0; k < 4; ++k) {
    cell.q_child[k] = cell_rule(children[k], nx, s, count);
    cell.value += cell.q_child[k];
  }
  cell.error = kSafety * std::max(std::abs(cell.value - q), unresolved_bound(p, s, nx));
  return cell;
}

bool by_error(const Cell& a, const Cell& b) { return a.error < b.error; }

// A quad longer one way than the other by more than 3/2 as strips of aspect near 1 (images
// of parameter strips, so each is again a planar convex quad); a sliver triangle likewise as
// a tip and trapezoids; other triangles as they are. At most
// kMaxStrips strips: a sliver (a receiver clipped to a thin front part) would otherwise become
// millions of cells, whose own adaptivity handles what aspect remains.
constexpr long kMaxStrips = 64;
void near_square_cells(const Polygon& p, std::vector<Polygon>& cells) {
  if (p.n == 3) {
    // A sliver triangle (apex far from its shortest edge, the base) as a tip triangle and
    // trapezoids cut parallel to the base, each about as long as the base is wide: split4
    // keeps a sliver a sliver, and at a gap g its cells had to shrink to g along the long
    // axis while already far thinner across (two facing slivers 3 mm apart in the RenderPark
    // classroom took 2.5 million evaluations a pair, 25 thousand as strips).
    int apex = 0;
    double base = 0;
    for (int i = 0; i < 3; ++i) {
      const double len = (p.v[(i + 2) % 3] - p.v[(i + 1) % 3]).norm();
      if (i == 0 || len < base) base = len, apex = i;
    }
    const Vec3& a = p.v[apex];
    const Vec3& b = p.v[(apex + 1) % 3];
    const Vec3& c = p.v[(apex + 2) % 3];
    const double length = (0.5 * (b + c) - a).norm();
    const int n = length > 1.5 * base
                      ? static_cast<int>(std::min<double>(std::lround(length / base), kMaxStrips))
                      : 1;
    if (n == 1) {
      cells.push_back(p);
      return;
    }
    const auto at = [&](double t, const Vec3& end) { return Vec3(a + t * (end - a)); };
    cells.push_back(make_triangle(a, at(1.0 / n, b), at(1.0 / n, c)));
    for (int i = 1; i < n; ++i) {
      const double t0 = double(i) / n, t1 = double(i + 1) / n;
      cells.push_back(make_quad(at(t0, b), at(t1, b), at(t1, c), at(t0, c)));
    }
    return;
  }
  if (p.n != 4) {
    cells.push_back(p);
    return;
  }
  const double ls = 0.5 * ((p.v[1] - p.v[0]).norm() + (p.v[2] - p.v[3]).norm());
  const double lt = 0.5 * ((p.v[3] - p.v[0]).norm() + (p.v[2] - p.v[1]).norm());
  const int ns = ls > 1.5 * lt ? static_cast<int>(std::min<double>(std::lround(ls / lt), kMaxStrips)) : 1;
  const int nt = lt > 1.5 * ls ? static_cast<int>(std::min<double>(std::lround(lt / ls), kMaxStrips)) : 1;
  if (ns == 1 && nt == 1) {
    cells.push_back(p);
    return;
  }
  for (int j = 0; j < nt; ++j) {
    for (int i = 0; i < ns; ++i) {
      const double s0 = double(i) / ns, s1 = double(i + 1) / ns;
      const double t0 = double(j) / nt, t1 = double(j + 1) / nt;
      cells.push_back(make_quad(p.point(s0, t0), p.point(s1, t0), p.point(s1, t1), p.point(s0, t1)));
    }
  }
}

}  // namespace

FrontPieces front_pieces(const Polygon& p, const Polygon& q) {
  FrontPieces out;
  const double tol = plane_tolerance(p, q);
  std::array<double, 4> d{};
  bool all_in_front = true;
  for (int i = 0; i < p.n; ++i) {
    d[i] = plane_distance(q, p.v[i]);
    all_in_front = all_in_front && d[i] > -tol;
  }
  if (all_in_front) {
    out.p[out.count++] = p;
    return out;
  }
  // Sutherland-Hodgman against q's plane: each vertex adds at most itself and one crossing.
  Vec3 v[2 * 4];
  int m = 0;
  for (int i = 0; i < p.n; ++i) {
    const int j = (i + 1) % p.n;
    if (d[i] > tol) v[m++] = p.v[i];
    if ((d[i] > tol) != (d[j] > tol) && std::abs(d[i] - d[j]) > 0) {
      // Where the edge meets the plane, kept on the edge: the test is against the tolerance,
      // so both ends may lie on one side of the plane itself (within the tolerance of it) and
      // the crossing extrapolate past an end, which made a piece larger than p (a patch 1e7
      // from the origin clipped by a coplanar one: 1.037 times its area, crash-5d100bd6...).
      const double t = std::clamp(d[i] / (d[i] - d[j]), 0.0, 1.0);
      v[m++] = p.v[i] + t * (p.v[j] - p.v[i]);
    }
  }
  // A fan of quads (and a last triangle) from v[0]: v0 v1 v2 v3, v0 v3 v4 v5, v0 v5 v6 v7.
  for (int k = 1; k + 1 < m; k += 2) {
    const int n = std::min(4, m - k + 1);
    Vec3 w[4] = {v[0], v[k], v[k + 1], n == 4 ? v[k + 2] : v[k + 1]};
    const Polygon piece = make_polygon(w, n);
    if (piece.area > 0) out.p[out.count++] = piece;
  }
  // A needle thinner than its vertices' skew (a quad 2.8e-11 wide and 5.5e-3 long whose short
  // edges run 8e-10 along it) is not resolved by the clip: its pieces twist, and their areas,
  // each a norm, came out 6.6 times its own (crash-03d9cbda...). Such a polygon is taken whole
  // or not at all, by where its centroid lies.
  double area = 0;
  for (int k = 0; k < out.count; ++k) area += out.p[k].area;
  if (area > p.area * (1 + kFrontPiecesAreaSlack)) {
    out.count = 0;
    if (plane_distance(q, p.centroid) > 0) out.p[out.count++] = p;
  }
  return out;
}

namespace {

// The adaptive integral of the point factor over r (area_form_factor without its choice of
// side).
AreaFF integrate_over_receiver(const Polygon& r, const Polygon& s, double rel_tol,
                               double abs_tol, long max_evaluations) {
  AreaFF out;
  if (r.n < 3 || s.n < 3 || !(r.area > 0) || !(s.area > 0)) return out;
  // Exchange needs some of each polygon in front of the other; the plane tolerance makes
  // coplanar pairs exactly zero (within it, what is in front is a sliver of relative width
  // kPlaneTolerance and carries at most that fraction of the factor).
  if (!has_part_in_front(r, s) || !has_part_in_front(s, r)) return out;

  Counter count;
  const Vec3& nx = r.normal;
  // Integrals over r; divided by A_r at the end.
  const double abs_floor = abs_tol * r.area;
  const auto target = [&](double value) { return std::max(rel_tol * std::abs(value), abs_floor); };

  // The point factor vanishes on the part of r behind s's plane and can jump there (to 1/2
  // where r meets s's edge), a jump no cell rule would see; so integrate over the part of r
  // in front of s only. (The source needs no such care: every x of r clips s by the same
  // plane, r's own.)
  const auto pieces = front_pieces(r, s);
  if (pieces.count == 0) return out;
  // split4 keeps a cell's shape, and a long thin cell along a shared edge samples the
  // singular direction too coarsely for its estimate to hold: start from near-square cells.
  thread_local std::vector<Polygon> roots;
  roots.clear();
  for (int k = 0; k < pieces.count; ++k) near_square_cells(pieces.p[k], roots);
  thread_local std::vector<Cell> heap;  // reused: this runs for millions of element pairs
  heap.clear();
  double value = 0, error = 0;
  for (const Polygon& p : roots) {
    heap.push_back(make_cell(p, cell_rule(p, nx, s, count), nx, s, count));
    value += heap.back().value;
    error += heap.back().error;
    std::push_heap(heap.begin(), heap.end(), by_error);
  }
  if (error <= target(value)) {
    out.F = value / r.area;
    out.error = error / r.area;
    out.evaluations = count.evaluations;
    return out;
  }

  while (count.evaluations < max_evaluations) {
    if (error <= target(value)) {
      // The running sums drift by rounding; decide on exact sums.
      value = error = 0;
      for (const Cell& c : heap) {
        value += c.value;
        error += c.error;
      }
      if (error <= target(value)) break;
    }
    std::pop_heap(heap.begin(), heap.end(), by_error);
    const Cell worst = heap.back();
    heap.pop_back();
    value -= worst.value;
    error -= worst.error;
    const auto children = split4(worst.p);
    for (int k = 0; k < 4; ++k) {
      heap.push_back(make_cell(children[k], worst.q_child[k], nx, s, count));
      value += heap.back().value;
      error += heap.back().error;
      std::push_heap(heap.begin(), heap.end(), by_error);
    }
  }
  value = error = 0;
  for (const Cell& c : heap) {
    value += c.value;
    error += c.error;
  }
  out.F = value / r.area;
  out.error = error / r.area;
  out.evaluations = count.evaluations;
  return out;
}

}  // namespace

AreaFF area_form_factor(const Polygon& r, const Polygon& s, double rel_tol, double abs_tol,
                        long max_evaluations) {
  // Over the smaller of the two, by reciprocity (A_r F_rs = A_s F_sr): a small polygon close
  // to a large one is a feature narrower than the large one's first cells, which their rule
  // may miss altogether, error estimate included (a sliver 1e-5 wide along r's edge: F_rs came
  // out at 1e-4 of its value, claiming an error of 1e-10, a finding of the geometry fuzzer);
  // over the small one it is the whole domain, and the integral is cheaper. Equal areas: over r.
  if (s.area < r.area && s.area > 0) {
    const double ratio = s.area / r.area;
    AreaFF a = integrate_over_receiver(s, r, rel_tol, abs_tol / ratio, max_evaluations);
    a.F *= ratio;
    a.error *= ratio;
    return a;
  }
  return integrate_over_receiver(r, s, rel_tol, abs_tol, max_evaluations);
}

namespace {

// Gauss-Legendre nodes and weights on [0, 1] (Newton on the three-term recurrence).
GaussRule compute_gauss_legendre(int n) {
  GaussRule g;
  g.node.resize(n);
  g.weight.resize(n);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 1;
    for (int iter = 0; iter < 100; ++iter) {
      double p0 = 1, p1 = z;
      for (int k = 1; k < n; ++k) {
        const double p2 = ((2 * k + 1) * z * p1 - k * p0) / (k + 1);
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    g.node[n - 1 - i] = 0.5 * (1 + z);
    g.weight[n - 1 - i] = 1.0 / ((1 - z * z) * dp * dp);  // 2/((1-z^2)p'^2), halved for [0,1]
  }
  return g;
}

}  // namespace

const GaussRule& gauss_legendre(int n) {
  constexpr int kCached = kCachedGaussRules;
  static const std::vector<GaussRule> cache = [] {
    std::vector<GaussRule> c(kCached + 1);
    for (int k = 1; k <= kCached; ++k) c[k] = compute_gauss_legendre(k);
    return c;
  }();
  if (n <= kCached) return cache[n];
  thread_local GaussRule big;
  if (static_cast<int>(big.node.size()) != n) big = compute_gauss_legendre(n);
  return big;
}

namespace {

// int_0^L ln|x - (q0 + t u)| dt for a unit u: with a the projection of x - q0 on u and h its
// distance from the line, the primitive of ln sqrt(tau^2 + h^2) in tau = t - a is
// tau ln sqrt(tau^2 + h^2) - tau + h atan(tau / h) (tau ln |tau| - tau on the line). The two
// arctangents are taken as one: for tau1 > tau0 and h > 0, atan(tau1 / h) - atan(tau0 / h)
// lies in (0, pi) and is the angle of (h (tau1 - tau0), h^2 + tau0 tau1).
inline double log_distance_integral(const Vec3& x, const Vec3& q0, const Vec3& u, double L) {
  const Vec3 w = x - q0;
  const double a = w.dot(u);
  const double h = w.cross(u).norm();  // not sqrt(|w|^2 - a^2): no cancellation near the line
  const auto G = [h](double tau) {
    const double r2 = tau * tau + h * h;
    return r2 > 0 ? 0.5 * tau * std::log(r2) - tau : -tau;
  };
  const double t1 = L - a, t0 = -a;
  const double angle = h > 0 ? h * atan2_upper(h * (t1 - t0), h * h + t0 * t1) : 0.0;
  return G(t1) - G(t0) + angle;
}

// |Q(interval) - Q(halves)| bounds the halves' error once the interval resolves the integrand,
// by far where it is smooth. Before that (an interval wider than the distance at which two
// edges pass each other, whose feature its nodes straddle) the two can agree by chance, as in
// the area rule (kSafety there): every edge starts in kContourFirstIntervals intervals and the
// estimate counts kContourSafety times the difference. With one first interval and the plain
// difference, parallel squares at gaps 1 .. 1e-6 had errors up to 4.5 times the estimate, and
// a pair touching at a vertex with F = 4.4e-8 came out at 3.4e-5 (its edge pairs' integrals,
// of order 1, cancel to 1e-7 of themselves, and one interval each missed that by chance); with
// four, neither (tests/kernels/test_form_factor.cpp), for 15% more time on the classroom.
// Four are needed only where the edges pass closer than the interval is wide: an edge farther
// from the other than its own length starts in one interval, one farther than half of it in
// two (EdgePair::first_intervals). On RenderPark's two-sided classroom that took the near
// pairs' evaluations from 370 M to 149 M, its face luminances within 5e-11 of what they were.
constexpr int kContourFirstIntervals = 4;
constexpr double kContourSafety = 2;

}  // namespace

// The closest points by the clamped solution of the two-line problem (Ericson 2005,
// "Real-Time Collision Detection", 5.1.9).
double segment_distance(const Vec3& p0, const Vec3& up, double Lp, const Vec3& q0, const Vec3& uq,
                        double Lq) {
  const Vec3 r = p0 - q0;
  const double b = up.dot(uq), c = up.dot(r), f = uq.dot(r);
  const double denom = 1 - b * b;  // |up|^2 |uq|^2 - (up . uq)^2
  double s = denom > 1e-12 ? std::clamp((b * f - c) / denom, 0.0, Lp) : 0.0;
  double t = b * s + f;
  if (t < 0) {
    t = 0;
    s = std::clamp(-c, 0.0, Lp);
  } else if (t > Lq) {
    t = Lq;
    s = std::clamp(b * Lq - c, 0.0, Lp);
  }
  return (r + s * up - t * uq).norm();
}

namespace {

struct Interval {
  double a, b, q;  // its ends along the edge and its rule's value
};

struct EdgePair {
  Vec3 p0, up, q0, uq;
  double Lp = 0, Lq = 0, dot = 0;
  int first_intervals = kContourFirstIntervals;
};

// int_a^b of the inner integral along p, by the 5-point Gauss-Legendre rule.
double outer_rule(const EdgePair& e, double a, double b, long& evaluations) {
  const GaussRule& g = gauss_legendre(5);
  double sum = 0;
  for (int k = 0; k < 5; ++k) {
    sum += g.weight[k] * log_distance_integral(e.p0 + (a + (b - a) * g.node[k]) * e.up, e.q0,
                                               e.uq, e.Lq);
  }
  evaluations += 5;
  return (b - a) * sum;
}

// The edges of the piece pairs of r and s in front of each other, with u_p . u_q != 0.
void edge_pairs(const FrontPieces& rp, const FrontPieces& sp, std::vector<EdgePair>& out) {
  out.clear();
  for (int i = 0; i < rp.count; ++i) {
    const Polygon& a = rp.p[i];
    for (int j = 0; j < sp.count; ++j) {
      const Polygon& b = sp.p[j];
      for (int k = 0; k < a.n; ++k) {
        const Vec3 dp = a.v[(k + 1) % a.n] - a.v[k];
        const double Lp = dp.norm();
        if (!(Lp > 0)) continue;
        for (int l = 0; l < b.n; ++l) {
          const Vec3 dq = b.v[(l + 1) % b.n] - b.v[l];
          const double Lq = dq.norm();
          if (!(Lq > 0)) continue;
          EdgePair e;
          e.p0 = a.v[k];
          e.up = dp / Lp;
          e.q0 = b.v[l];
          e.uq = dq / Lq;
          e.Lp = Lp;
          e.Lq = Lq;
          e.dot = e.up.dot(e.uq);
          if (e.dot == 0) continue;  // contributes nothing
          // The rule's nodes need intervals narrower than the distance at which the edges
          // pass each other (above); edges farther apart than that start in fewer.
          const double gap = segment_distance(e.p0, e.up, Lp, e.q0, e.uq, Lq);
          e.first_intervals = gap >= Lp ? 1 : gap >= 0.5 * Lp ? 2 : kContourFirstIntervals;
          out.push_back(e);
        }
      }
    }
  }
}

}  // namespace

AreaFF contour_form_factor(const Polygon& r, const Polygon& s, double rel_tol, double abs_tol,
                           long max_evaluations) {
  AreaFF out;
  if (r.n < 3 || s.n < 3 || !(r.area > 0) || !(s.area > 0)) return out;
  if (!has_part_in_front(r, s) || !has_part_in_front(s, r)) return out;
  const FrontPieces rp = front_pieces(r, s), sp = front_pieces(s, r);
  if (rp.count == 0 || sp.count == 0) return out;
  // Scratch reused by each thread, as the area rule's: this runs for millions of near pairs.
  thread_local std::vector<EdgePair> pairs;
  edge_pairs(rp, sp, pairs);
  if (pairs.empty()) return out;
  const double scale = 1 / (2 * kPi * r.area);  // F = scale * sum
  // Every edge starts in kContourFirstIntervals intervals, whose rules give a first value of
  // F: it sets the tolerance of the sum (the edge pairs' integrals cancel to a sum far smaller
  // than each, so the target is the sum's).
  long evaluations = 0;
  thread_local std::vector<Interval> first, stack;
  first.resize(pairs.size() * kContourFirstIntervals);
  double F0 = 0;
  for (size_t k = 0; k < pairs.size(); ++k) {
    const EdgePair& e = pairs[k];
    const int m = e.first_intervals;
    for (int j = 0; j < m; ++j) {
      const double a = e.Lp * j / m;
      const double b = e.Lp * (j + 1) / m;
      const double q = outer_rule(e, a, b, evaluations);
      first[k * kContourFirstIntervals + static_cast<size_t>(j)] = {a, b, q};
      F0 += scale * e.dot * q;
    }
  }
  const double target = std::max(rel_tol * std::abs(F0), abs_tol) / scale;
  // Each edge pair gets an equal share of the target, spread over its length: an interval is
  // accepted when kContourSafety times the difference of its rule and its halves' sum is below
  // its share (the halves' sum, the value kept, is then closer still).
  const double share = target / static_cast<double>(pairs.size());
  double sum = 0, error = 0;
  for (size_t k = 0; k < pairs.size(); ++k) {
    const EdgePair& e = pairs[k];
    const double per_length = share / (std::abs(e.dot) * e.Lp);
    double value = 0;
    stack.assign(
        first.begin() + static_cast<std::ptrdiff_t>(k * kContourFirstIntervals),
        first.begin() + static_cast<std::ptrdiff_t>(k * kContourFirstIntervals +
                                                    static_cast<size_t>(e.first_intervals)));
    while (!stack.empty()) {
      const Interval iv = stack.back();
      stack.pop_back();
      const double m = 0.5 * (iv.a + iv.b);
      const double left = outer_rule(e, iv.a, m, evaluations);
      const double right = outer_rule(e, m, iv.b, evaluations);
      const double diff = kContourSafety * std::abs(left + right - iv.q);
      if (diff <= per_length * (iv.b - iv.a) || evaluations >= max_evaluations ||
          !(iv.b - iv.a > 1e-15 * e.Lp)) {
        value += left + right;
        error += std::abs(e.dot) * diff;
        continue;
      }
      stack.push_back({iv.a, m, left});
      stack.push_back({m, iv.b, right});
    }
    sum += e.dot * value;
  }
  out.F = std::max(0.0, scale * sum);
  out.error = scale * error;
  out.evaluations = evaluations;
  return out;
}

double average_point_ff(const Polygon& r, const Polygon& s, int n) {
  HRAD_CHECK_GE(n, 1);
  if (r.n < 3 || !(r.area > 0)) return 0;
  const GaussRule& g = gauss_legendre(n);
  double sum = 0, weight_sum = 0;
  if (r.n == 3) {
    // Duffy's collapse of the square onto the triangle at v0: x = v0 + u (v1 - v0) +
    // u w (v2 - v1), Jacobian 2 A u, smooth where Polygon::point folds.
    const Vec3 e1 = r.v[1] - r.v[0], e2 = r.v[2] - r.v[1];
    for (int i = 0; i < n; ++i) {
      const double u = g.node[i];
      for (int j = 0; j < n; ++j) {
        const double w = g.weight[i] * g.weight[j] * u;
        sum += w * point_polygon_ff(r.v[0] + u * e1 + u * g.node[j] * e2, r.normal, s);
        weight_sum += w;
      }
    }
  } else {
    const Vec3 &v0 = r.v[0], &v1 = r.v[1], &v2 = r.v[2], &v3 = r.v[3];
    for (int j = 0; j < n; ++j) {
      const double t = g.node[j];
      const Vec3 xs = (1 - t) * (v1 - v0) + t * (v2 - v3);
      for (int i = 0; i < n; ++i) {
        const double u = g.node[i];
        const Vec3 xt = (1 - u) * (v3 - v0) + u * (v2 - v1);
        const double w = g.weight[i] * g.weight[j] * xs.cross(xt).norm();
        sum += w * point_polygon_ff(r.point(u, t), r.normal, s);
        weight_sum += w;
      }
    }
  }
  // The rule integrates the (linear) Jacobian exactly, so weight_sum is the area.
  return weight_sum > 0 ? sum / weight_sum : 0;
}

double point_disc_ff(const Vec3& x, const Vec3& nx, const Vec3& y, const Vec3& ny, double area) {
  const Vec3 d = y - x;
  const double d2 = d.squaredNorm();
  if (!(d2 > 0)) return 0;
  const double inv_d = 1 / std::sqrt(d2);
  const double cos_x = nx.dot(d) * inv_d;
  const double cos_y = -ny.dot(d) * inv_d;
  if (cos_x <= 0 || cos_y <= 0) return 0;
  return area * cos_x * cos_y / (kPi * d2 + area);
}

namespace {

// The disc estimate from the receiver piece rp (normal and vertices of r) to the source piece
// sp, at rp's centroid and its vertices.
FFEstimate disc_estimate(const Polygon& rp, const Polygon& sp) {
  FFEstimate e;
  const auto at = [&](const Vec3& x) {
    return point_disc_ff(x, rp.normal, sp.centroid, sp.normal, sp.area);
  };
  e.F = e.F_min = e.F_max = at(rp.centroid);
  for (int i = 0; i < rp.n; ++i) {
    const double f = at(rp.v[i]);
    e.F_min = std::min(e.F_min, f);
    e.F_max = std::max(e.F_max, f);
  }
  return e;
}

}  // namespace

FFEstimate estimate_ff(const Polygon& r, const Polygon& s) {
  // Only the parts of r and s in front of each other exchange light, and a disc at s's
  // centroid stands for s only if that centroid is among them: a block face standing on a
  // floor has the floor's centroid behind it, and the whole-polygon estimate would call a
  // factor of 0.2 zero and never refine it. So the disc is put at the centroid of each front
  // piece of s, with that piece's area, and evaluated over the front pieces of r.
  // The common case, each wholly in front of the other, without clipping (the tolerance is
  // front_pieces' own).
  const double tol = plane_tolerance(r, s);
  const auto wholly_in_front = [tol](const Polygon& p, const Polygon& q) {
    for (int i = 0; i < p.n; ++i) {
      if (!(plane_distance(q, p.v[i]) > -tol)) return false;
    }
    return true;
  };
  if (wholly_in_front(r, s) && wholly_in_front(s, r)) return disc_estimate(r, s);
  const FrontPieces pr = front_pieces(r, s);
  const FrontPieces ps = front_pieces(s, r);
  if (pr.count == 0 || ps.count == 0) return {};
  FFEstimate e;
  double front_area = 0;
  for (int i = 0; i < pr.count; ++i) front_area += pr.p[i].area;
  // Points of r behind s's plane see none of it.
  e.F_min = front_area < r.area * (1 - 1e-9) ? 0.0 : std::numeric_limits<double>::infinity();
  e.F_max = 0;
  for (int i = 0; i < pr.count; ++i) {
    FFEstimate piece;  // from piece i of r to all of s's front
    piece.F_min = piece.F_max = 0;
    for (int j = 0; j < ps.count; ++j) {
      const FFEstimate d = disc_estimate(pr.p[i], ps.p[j]);
      piece.F += d.F;
      piece.F_min += d.F_min;
      piece.F_max += d.F_max;
    }
    // By the pieces' share of r, whose sum rounding can push past 1 (by 2e-9 for a sliver
    // 1e-6 wide at 35 from the origin), which would put F above F_max.
    e.F += pr.p[i].area / std::max(r.area, front_area) * piece.F;
    e.F_min = std::min(e.F_min, piece.F_min);
    e.F_max = std::max(e.F_max, piece.F_max);
  }
  return e;
}

namespace {

struct Sphere {
  Vec3 center;
  double radius;
};

// Smallest sphere around a triangle's or a convex quad's vertices: it is fixed by two
// (a diameter) or three (a circumcircle) of them, so try all such candidates.
Sphere bounding_sphere(const Polygon& p) {
  const auto encloses = [&](const Sphere& b) {
    for (int i = 0; i < p.n; ++i) {
      if ((p.v[i] - b.center).norm() > b.radius * (1 + 1e-12)) return false;
    }
    return true;
  };
  Sphere best{p.centroid, 0};
  for (int i = 0; i < p.n; ++i) best.radius = std::max(best.radius, (p.v[i] - p.centroid).norm());
  for (int i = 0; i < p.n; ++i) {
    for (int j = i + 1; j < p.n; ++j) {
      const Sphere b{0.5 * (p.v[i] + p.v[j]), 0.5 * (p.v[i] - p.v[j]).norm()};
      if (b.radius < best.radius && encloses(b)) best = b;
      for (int k = j + 1; k < p.n; ++k) {
        const Vec3 u = p.v[j] - p.v[i], w = p.v[k] - p.v[i];
        const Vec3 uw = u.cross(w);
        const double uw2 = uw.squaredNorm();
        if (!(uw2 > 0)) continue;
        const Vec3 offset = (u.squaredNorm() * w - w.squaredNorm() * u).cross(uw) / (2 * uw2);
        const Sphere c{p.v[i] + offset, offset.norm()};
        if (c.radius < best.radius && encloses(c)) best = c;
      }
    }
  }
  return best;
}

}  // namespace

double point_ff_upper_bound(const Polygon& r, const Polygon& s) {
  const Sphere sr = bounding_sphere(r), ss = bounding_sphere(s);
  const double D = (ss.center - sr.center).norm() - sr.radius;
  if (D <= ss.radius) return 1;
  // The point factor is the cosine-weighted solid angle over pi, at most the solid angle of
  // the sphere around s, 2 pi (1 - cos alpha), over pi.
  const double sin_alpha = ss.radius / D;
  const double one_minus_cos = sin_alpha * sin_alpha / (1 + std::sqrt(1 - sin_alpha * sin_alpha));
  return std::min(1.0, 2 * one_minus_cos);
}

}  // namespace hrad
