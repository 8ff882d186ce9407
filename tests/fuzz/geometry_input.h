// What a geometry fuzz input means, shared by the libFuzzer target (fuzz_geometry.cpp) and the
// test that replays its regression corpus (tests/solvers/test_geometry_fuzz_regressions.cpp).
//
// The bytes build a small scene of 2 to 8 polygons, biased towards the near-degenerate
// geometry real files are full of: polygons coplanar with, overlapping, sharing an edge or a
// vertex with, or parallel at a tiny gap to the one before; exact and reversed duplicates;
// slivers; quads bent off their plane by 1e-12 to 1e-5 of their size; everything scaled and
// moved far from the origin; and, as real exports have them, a small face piercing a large
// one, reflectances within 1e-6 of 1, every polygon written again reversed (a two-sided
// export) and the scene conditioned (cut along its contacts and crossings) before the checks.
// One input in four is instead a closed box (its faces possibly
// cut in two, bent and moved), where the form factors of every face must add up to one. The
// scene goes through the OBJ import as text, then every kernel, one refinement and a short
// solve of both methods run on it, and check_geometry returns the first property broken:
//   - point, area and link form factors finite and in [0, 1]; estimates ordered and finite;
//     the point-factor upper bound above the point factors it bounds;
//   - front pieces within the polygon's area;
//   - reciprocity A_i F_ij = A_j F_ji within the kernel's tolerance;
//   - in a closed box, every face's factors add up to 1 within the kernel's tolerance, and
//     every pair is exactly visible;
//   - visible fractions in [0, 1]; link factors in [0, 1]; B finite and >= 0 everywhere, and
//     a converged iteration on a physical scene (every reflectance below 1), or one stopped at
//     the iteration budget with a finite error estimate; the hierarchy never diverging.
// A refusal of the OBJ (InputError) is not a finding.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "hierarchy/numerical_guard.h"
#include "kernels/conditioning.h"
#include "kernels/form_factor.h"
#include "kernels/random.h"
#include "kernels/visibility.h"
#include "scene/obj_import.h"
#include "solvers/flat.h"
#include "solvers/form_factor_matrix.h"
#include "solvers/hierarchical.h"

namespace hrad::fuzz {

// Reads the fuzz bytes as a stream of small numbers; zeros once they run out, so every prefix
// of an input is an input.
class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  uint32_t byte() { return pos_ < size_ ? data_[pos_++] : 0u; }
  uint32_t below(uint32_t n) { return byte() % n; }
  // In [0, 1], 16 bits.
  double unit() {
    const uint32_t hi = byte(), lo = byte();
    return ((hi << 8) | lo) / 65535.0;
  }
  double range(double a, double b) { return a + (b - a) * unit(); }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

struct GeometryInput {
  std::string obj, mtl;
  bool closed = false;  // a closed box: row sums 1, every pair visible
  const char* solver = "gather-gs";  // the hierarchical solver to run
  bool conform = false;  // the scene conditioned (cut along contacts) before the checks
};

namespace detail {

inline Vec3 unit_vector(ByteReader& in) {
  const double z = in.range(-1, 1), phi = in.range(0, 2 * kPi);
  const double r = std::sqrt(std::max(0.0, 1 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

// The polygon's vertices, counter-clockwise about u x w: a rectangle or a triangle spanned by
// u and w at o.
inline std::vector<Vec3> shape(const Vec3& o, const Vec3& u, const Vec3& w, bool triangle) {
  if (triangle) return {o, o + u, o + w};
  return {o, o + u, o + u + w, o + w};
}

// Moves a quad's vertices off its plane by +-bend times its size, alternating in sign.
inline void bend(std::vector<Vec3>& v, double amount) {
  if (v.size() != 4) return;
  const Vec3 n = (v[2] - v[0]).cross(v[3] - v[1]);
  if (!(n.norm() > 0)) return;
  const double h = amount * (v[2] - v[0]).norm();
  for (int i = 0; i < 4; ++i) v[i] += (i % 2 ? -h : h) * n.normalized();
}

}  // namespace detail

inline GeometryInput decode_geometry(const uint8_t* data, size_t size) {
  ByteReader in(data, size);
  using detail::bend;
  using detail::shape;
  using detail::unit_vector;
  GeometryInput g;
  const double scale = std::pow(10.0, static_cast<int>(in.below(7)) - 3);
  const double offset = in.below(2) ? std::pow(10.0, static_cast<int>(in.below(8))) : 0.0;
  const Vec3 shift = offset * unit_vector(in);
  std::vector<std::vector<Vec3>> polys;
  g.closed = in.below(4) == 0;
  if (g.closed) {
    // A box, faces inward; some faces cut in two along a midline (a shared edge).
    // One read a statement: the order of a call's arguments is unspecified, and the fuzzer
    // (clang) and the replaying test (gcc) must decode the same scene.
    const double ex = in.range(0.2, 1), ey = in.range(0.2, 1), ez = in.range(0.05, 1);
    const Vec3 e(ex, ey, ez);
    const Vec3 c[8] = {{0, 0, 0},          {e.x(), 0, 0},          {e.x(), e.y(), 0},
                       {0, e.y(), 0},      {0, 0, e.z()},          {e.x(), 0, e.z()},
                       {e.x(), e.y(), e.z()}, {0, e.y(), e.z()}};
    const int quads[6][4] = {{0, 1, 2, 3}, {4, 7, 6, 5}, {0, 4, 5, 1},
                             {3, 2, 6, 7}, {0, 3, 7, 4}, {1, 5, 6, 2}};
    int budget = 2;  // at most 8 faces
    for (const auto& q : quads) {
      std::vector<Vec3> v = {c[q[0]], c[q[1]], c[q[2]], c[q[3]]};
      if (budget > 0 && in.below(3) == 0) {
        --budget;
        const double t = in.range(0.05, 0.95);
        const Vec3 a = v[0] + t * (v[1] - v[0]), b = v[3] + t * (v[2] - v[3]);
        polys.push_back({v[0], a, b, v[3]});
        polys.push_back({a, v[1], v[2], b});
      } else {
        polys.push_back(v);
      }
    }
  } else {
    const int n = 2 + static_cast<int>(in.below(7));
    for (int k = 0; k < n; ++k) {
      const bool triangle = in.below(3) == 0;
      const uint32_t mode = k == 0 ? 0 : in.below(9);
      std::vector<Vec3> v;
      const std::vector<Vec3>& prev = k > 0 ? polys.back() : v;
      const double u_length = in.range(0.05, 1);
      const Vec3 u = u_length * unit_vector(in);
      Vec3 w = unit_vector(in).cross(u);
      if (!(w.norm() > 1e-3)) w = u.unitOrthogonal() * u.norm();
      w *= in.range(0.05, 1) / w.norm();
      if (mode == 0) {  // anywhere
        const double r = in.range(-1, 1);
        v = shape(r * unit_vector(in), u, w, triangle);
      } else if (mode <= 6) {
        const Vec3 a = prev[0], b = prev[1], c = prev[2];
        const Vec3 pu = b - a, pw = c - b;
        const Vec3 nrm = pu.cross(pw).normalized();
        const double s = in.range(-0.5, 1.5), t = in.range(-0.5, 1.5);
        if (mode == 1) {  // coplanar with prev, overlapping or beside it, either facing
          const Vec3 o = a + s * pu + t * pw;
          const double su = in.range(0.1, 1.5), sw = in.range(0.1, 1.5);
          v = shape(o, su * pu, sw * pw, triangle);
          if (in.below(2)) std::reverse(v.begin(), v.end());
        } else if (mode == 2) {  // shares prev's edge a-b, folded by any angle
          const double angle = in.below(4) == 0 ? kPi * in.below(3) / 2 : in.range(0, 2 * kPi);
          const Vec3 out = std::cos(angle) * (-pw.normalized()) + std::sin(angle) * nrm;
          v = triangle ? std::vector<Vec3>{b, a, a + 0.5 * (b - a) + in.range(0.01, 1) * out}
                       : std::vector<Vec3>{b, a, a + in.range(0.01, 1) * out,
                                           b + in.range(0.01, 1) * out};
        } else if (mode == 3) {  // touches prev at its vertex a
          v = shape(a, u, w, triangle);
        } else if (mode == 4) {  // parallel to prev at a gap of 1e-12 ... 1 of its size
          const double gap = std::pow(10.0, -static_cast<double>(in.below(13))) * pu.norm();
          v = shape(a + s * pu + t * pw + (in.below(2) ? gap : -gap) * nrm, pu, pw, triangle);
          if (in.below(2)) std::reverse(v.begin(), v.end());
        } else if (mode == 5) {  // a sliver: aspect 1e-2 ... 1e-9
          const double thin = std::pow(10.0, -2.0 - in.below(8));
          v = shape(a + s * pu, in.range(0.5, 2) * pu, thin * pw, triangle);
        } else {  // a duplicate of prev, as it is or reversed
          v = prev;
          if (in.below(2)) std::reverse(v.begin(), v.end());
        }
      } else {  // prev's neighbour in a random direction
        const double r = in.range(-2, 2);
        v = shape(prev[0] + r * unit_vector(in), u, w, triangle);
      }
      polys.push_back(v);
    }
  }
  // Bends, within the import's planarity tolerance (1e-6) and beyond it, where the import cuts
  // the quad into two triangles along a crease; in a closed box only within it, since a crease
  // may fold inwards and the box would no longer be convex.
  for (auto& v : polys) {
    if (in.below(3) == 0) bend(v, std::pow(10.0, (g.closed ? -7.0 : -5.0) - in.below(8)));
  }
  // Materials: one emitter at least; reflectances below 1, so every system converges.
  std::vector<double> rho(polys.size()), Ke(polys.size());
  for (size_t k = 0; k < polys.size(); ++k) {
    rho[k] = in.below(4) == 0 ? 0.99 : in.range(0, 0.95);
    Ke[k] = k == 0 || in.below(4) == 0 ? in.range(0.01, 10) : 0.0;
  }
  static const char* const kSolvers[3] = {"gather-gs", "gather-jacobi", "shoot"};
  g.solver = kSolvers[in.below(3)];
  // What real exports add, chosen by one byte after all the above (an input that ends before
  // it reads 0 there and decodes as it did before these were added): conditioning before the
  // checks; a small face
  // piercing the first polygon through its interior; every reflectance that is not an
  // emitter's within 1e-6 of 1 (RenderPark's rule for rd + rs >= 1); every polygon written
  // again reversed, as two-sided exports do.
  const uint32_t extra = in.byte();
  g.conform = (extra & 1) != 0;
  // A closed box keeps its own faces only (its rows must add up to 1): no piercing face and no
  // outward twins there.
  if ((extra & 2) != 0 && !g.closed && polys.size() < 8 && polys[0].size() >= 3) {
    const std::vector<Vec3>& p0 = polys[0];
    const Vec3 pu = p0[1] - p0[0], pw = p0[2] - p0[1];
    const Vec3 nrm = pu.cross(pw).normalized();
    const double s = in.range(0.2, 0.6), t = in.range(0.2, 0.6), extent = in.range(0.01, 0.3);
    const Vec3 centre = p0[0] + s * pu + t * pw;
    const Vec3 along = extent * pu, up = extent * pu.norm() * nrm;
    polys.push_back({centre - 0.5 * along - 0.5 * up, centre + 0.5 * along - 0.5 * up,
                     centre + 0.5 * along + 0.5 * up, centre - 0.5 * along + 0.5 * up});
    rho.push_back(in.range(0, 0.95));
    Ke.push_back(0);
  }
  if ((extra & 4) != 0) {
    for (size_t k = 0; k < rho.size(); ++k) {
      if (!(Ke[k] > 0)) rho[k] = 0.999999;
    }
  }
  if ((extra & 8) != 0 && !g.closed && polys.size() <= 4) {
    const size_t m = polys.size();
    for (size_t k = 0; k < m; ++k) {
      polys.push_back({polys[k].rbegin(), polys[k].rend()});
      rho.push_back(rho[k]);
      Ke.push_back(Ke[k]);
    }
  }
  std::ostringstream obj, mtl;
  obj << "mtllib fuzz.mtl\n";
  char line[256];
  for (size_t k = 0; k < polys.size(); ++k) {
    std::snprintf(line, sizeof line, "newmtl m%zu\nKd %.17g %.17g %.17g\nKe %.17g %.17g %.17g\n", k,
                  rho[k], rho[k], rho[k], Ke[k], Ke[k], Ke[k]);
    mtl << line;
  }
  for (size_t k = 0; k < polys.size(); ++k) {
    for (const Vec3& p : polys[k]) {
      const Vec3 q = scale * p + shift;
      std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", q.x(), q.y(), q.z());
      obj << line;
    }
  }
  int first = 1;
  for (size_t k = 0; k < polys.size(); ++k) {
    obj << "usemtl m" << k << "\nf";
    for (size_t i = 0; i < polys[k].size(); ++i) obj << " " << first + i;
    obj << "\n";
    first += static_cast<int>(polys[k].size());
  }
  g.obj = obj.str();
  g.mtl = mtl.str();
  return g;
}

inline Scene import_geometry(const GeometryInput& g) {
  Scene scene = import_obj(NamedText{"fuzz.obj", g.obj}, [&](const std::string&, std::string*) {
    return std::optional<NamedText>(NamedText{"fuzz.mtl", g.mtl});
  });
  if (g.conform) conform_scene(scene);
  return scene;
}

namespace detail {

inline std::string at_pair(const char* what, size_t i, size_t j, double value) {
  std::ostringstream s;
  s.precision(17);
  s << what << " (patches " << i << ", " << j << "): " << value;
  return s.str();
}

inline bool unit_interval(double x, double slack = 1e-9) {
  return std::isfinite(x) && x >= 0 && x <= 1 + slack;
}

}  // namespace detail

// Tolerances asked of area_form_factor here (relative, and absolute on F): loose, so that
// near-singular pairs stay cheap under the sanitizers; reciprocity and row sums are checked
// against them.
constexpr double kFuzzFFTol = 1e-3;
constexpr double kFuzzFFAbs = 1e-7;
// And the adaptive rule's evaluation limit: a pair that reaches it (polygons crossing each
// other, a singular line inside the receiver) answers with its honest, larger error estimate,
// which the checks below allow for. At the library's 4 million a single such pair took 40 s
// under the sanitizers and coverage, which libFuzzer reports as a hang.
constexpr long kFuzzMaxEvaluations = 50'000;
// A conditioned scene can have dozens of pieces, and every pair of them (the checks below, the
// flat method's matrix) may be a near pair: the evaluations of one input are bounded in total,
// as if 8 x 8 pairs at the limit above (a conditioned twin scene of 60 pieces took 4 minutes
// with the per-pair limit alone), and no pair gets fewer than kFuzzLeastEvaluations.
constexpr long kFuzzTotalEvaluations = 64 * kFuzzMaxEvaluations;
constexpr long kFuzzLeastEvaluations = 800;
// Past this many patches (or flat elements) the pairwise checks and the flat method are left
// out: 64 x 64 pairs at the least evaluations above is the budget. Such scenes (conditioning
// cut the 8 faces into that many pieces) still get the hierarchical solve and its checks.
constexpr size_t kFuzzMostPairwise = 64;

inline long fuzz_evaluations(size_t pairs) {
  if (pairs == 0) return kFuzzMaxEvaluations;
  const long share = kFuzzTotalEvaluations / static_cast<long>(pairs);
  return std::clamp(share, kFuzzLeastEvaluations, kFuzzMaxEvaluations);
}

// The first property the scene breaks, or an empty string. See the top of the file.
inline std::string check_geometry(const Scene& scene, bool closed,
                                  const char* solver = "gather-gs") {
  using detail::at_pair;
  using detail::unit_interval;
  const size_t n = scene.patches.size();
  // One limit for every factor below, the flat method's too, so that its rows stay within the
  // bound these factors and their errors give.
  FlatOptions flat;
  flat.subdiv = 1;
  const size_t most = std::max(n, flat_elements(scene, flat.subdiv).size());
  const long evaluations = fuzz_evaluations(most * most);
  const bool pairwise = most <= kFuzzMostPairwise;
  std::vector<std::vector<double>> F(n, std::vector<double>(n, 0.0));
  std::vector<std::vector<double>> F_err(n, std::vector<double>(n, 0.0));
  for (size_t i = 0; pairwise && i < n; ++i) {
    const Polygon& r = scene.patches[i].poly;
    for (size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      const Polygon& s = scene.patches[j].poly;
      // Point factors at r's vertices, centroid, edge midpoints and points just off r.
      const double bound = point_ff_upper_bound(r, s);
      std::vector<Vec3> xs = {r.centroid};
      for (int k = 0; k < r.n; ++k) {
        xs.push_back(r.v[k]);
        xs.push_back(0.5 * (r.v[k] + r.v[(k + 1) % r.n]));
        xs.push_back(0.999 * r.v[k] + 0.001 * r.centroid);
      }
      for (const Vec3& x : xs) {
        const double f = point_polygon_ff(x, r.normal, s);
        if (!unit_interval(f)) return at_pair("point factor outside [0, 1]", i, j, f);
        if (f > bound * (1 + 1e-9) + 1e-12)
          return at_pair("point factor above point_ff_upper_bound", i, j, f - bound);
      }
      const FrontPieces pieces = front_pieces(r, s);
      double piece_area = 0;
      for (int k = 0; k < pieces.count; ++k) piece_area += pieces.p[k].area;
      // Within rounding: a clipped vertex is off by a few ulps of the coordinates, which moves
      // the area by that times the perimeter, a relative 2e-9 for a sliver 1e-6 wide at 35
      // from the origin (a finding of the fuzzer, crash-1e1e30b5...).
      double perimeter = 0;
      for (int k = 0; k < r.n; ++k) perimeter += (r.v[(k + 1) % r.n] - r.v[k]).norm();
      const double rounding = coordinate_rounding(r) * perimeter;
      // Within what front_pieces promises (kFrontPiecesAreaSlack: a needle it cannot clip, a
      // quad 8.6e-12 wide and 0.14 long 86 from the origin whose pieces came out 1.5 times its
      // area, crash-6e837cb5..., is taken whole or not at all).
      if (!(piece_area <= r.area * (1 + kFrontPiecesAreaSlack) + rounding))
        return at_pair("front pieces larger than the polygon", i, j, piece_area / r.area);
      const FFEstimate e = estimate_ff(r, s);
      // Ordered within rounding: F is an area-weighted mean of pieces whose areas add up to
      // r's within kPlaneTolerance.
      const double slack = 1e-9 * e.F + 1e-300;
      if (!std::isfinite(e.F) || !std::isfinite(e.F_max) || e.F < 0 || e.F_min > e.F + slack ||
          e.F > e.F_max + slack) {
        std::ostringstream what;
        what.precision(17);
        what << "estimate not finite or not ordered (F_min " << e.F_min << ", F_max " << e.F_max
             << ", F)";
        return at_pair(what.str().c_str(), i, j, e.F);
      }
      const double avg = average_point_ff(r, s, 3);
      if (!unit_interval(avg)) return at_pair("average point factor outside [0, 1]", i, j, avg);
      const AreaFF a = area_form_factor(r, s, kFuzzFFTol, kFuzzFFAbs, evaluations);
      if (!unit_interval(a.F, kFuzzFFTol)) return at_pair("area factor outside [0, 1]", i, j, a.F);
      if (!std::isfinite(a.error) || a.error < 0)
        return at_pair("area factor error not finite", i, j, a.error);
      F[i][j] = a.F;
      F_err[i][j] = a.error;
    }
  }
  // Reciprocity within what the kernel claims (twice, for its estimate's own error) and the
  // tolerance asked, on both directions. Not for a pair within a few plane tolerances of each
  // other's planes: there "in front" is decided point by point at the resolution of the
  // geometry, and the exchange between two surfaces that close (touching, for the method) is
  // not defined; the scene conditioning cuts such overlaps.
  const auto nearly_coplanar = [](const Polygon& a, const Polygon& b) {
    const double tol = 100 * plane_tolerance(a, b);
    for (int k = 0; k < b.n; ++k) {
      if (std::abs(plane_distance(a, b.v[k])) > tol) return false;
    }
    for (int k = 0; k < a.n; ++k) {
      if (std::abs(plane_distance(b, a.v[k])) > tol) return false;
    }
    return true;
  };
  // Nor for polygons passing through each other (a modelling error the import warns about and
  // the scene conditioning cuts along the crossing before a solve): the point factor is
  // singular along the crossing line inside both, which no cell rule resolves.
  for (size_t i = 0; i < n; ++i) {
    const double Ai = scene.patches[i].poly.area;
    for (size_t j = i + 1; j < n; ++j) {
      const Polygon &pi = scene.patches[i].poly, &pj = scene.patches[j].poly;
      if (nearly_coplanar(pi, pj) || (straddles(pi, pj) && straddles(pj, pi))) continue;
      const double Aj = scene.patches[j].poly.area;
      const double ij = Ai * F[i][j], ji = Aj * F[j][i];
      const double allowed = 2 * (Ai * F_err[i][j] + Aj * F_err[j][i]) +
                             2 * kFuzzFFTol * std::max(ij, ji) + 2 * kFuzzFFAbs * std::max(Ai, Aj);
      if (std::abs(ij - ji) > allowed)
        return at_pair("reciprocity A_i F_ij = A_j F_ji broken by", i, j,
                       std::abs(ij - ji) / std::max(ij, ji));
    }
  }
  // The closed box's identities (rows of 1, every pair seen whole) are not asked of a cut piece
  // thinner than 1e-5 of the box (conditioning cut it at a corner): the box's walls are bent by
  // up to 1e-7 of their size, and whether such a piece is in front of the wall it meets at the
  // corner is decided at that scale (a piece 4.7e-10 wide, 6e-7 of a 7.5e-4 box, found itself
  // behind its neighbour wall and summed 0.515, crash-a6103a65...). Uncut walls and their
  // halves keep them.
  std::vector<uint8_t> unresolved(n, 0);
  if (closed) {
    Eigen::AlignedBox3d box;
    for (const Patch& p : scene.patches) {
      for (int k = 0; k < p.poly.n; ++k) box.extend(p.poly.v[k]);
    }
    const double resolved = 1e-5 * box.diagonal().norm();
    for (size_t i = 0; i < n; ++i) {
      const Polygon& r = scene.patches[i].poly;
      unresolved[i] = scene.patches[i].cut_from_area > 0 && polygon_width(r) < resolved;
    }
  }
  if (closed && pairwise) {
    for (size_t i = 0; i < n; ++i) {
      if (unresolved[i]) continue;
      double sum = 0, err = 0;
      for (size_t j = 0; j < n; ++j) sum += F[i][j], err += F_err[i][j];
      if (std::abs(sum - 1) > 2 * err + 2 * kFuzzFFTol + 2 * n * kFuzzFFAbs)
        return at_pair("closed box: factor sum is not 1", i, i, sum);
    }
  }
  enable_ftz_daz();
  const Visibility visibility(scene);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      const double V = visibility.fraction(scene.patches[i].poly, scene.patches[j].poly, 16,
                                           pair_key(1, i, j));
      if (!unit_interval(V, 0)) return at_pair("visible fraction outside [0, 1]", i, j, V);
      if (closed && F[i][j] > 0 && V != 1 && !unresolved[i] && !unresolved[j])
        return at_pair("closed box: pair not exactly visible", i, j, V);
    }
  }

  // Both methods, small: one or two refinement rounds and a short solve. B = E + rho K B is a
  // contraction when rho times every leaf's gathering factor sum is below 1 (the infinity
  // norm of rho K), and then every solver must converge to a non-negative answer. Beyond that
  // (faces closer than the visibility rays can resolve, one hiding another, are counted twice)
  // the scene is not one the discrete method can represent; the solver must still stop and
  // say so, with finite numbers, but a non-converged answer is not a finding.
  double max_rho = 0;
  for (const Patch& p : scene.patches) max_rho = std::max(max_rho, p.rho.maxCoeff());
  const auto check_solution = [&](const Solution& sol, const char* method,
                                  double max_factor_sum) -> std::string {
    const bool contraction = max_rho * max_factor_sum < 1 - 1e-9;
    // Non-negative up to rounding: shooting and push-pull subtract, so a leaf that gets nothing
    // ends at the rounding of the values it was made from (-3.4e-18 beside radiosities of order
    // 1, crash-62ff4247...).
    double largest = 0;
    for (size_t k = 0; k < sol.leaves.size(); ++k) {
      if (!sol.leaves.B[k].isFinite().all())
        return std::string(method) + ": leaf radiosity not finite";
      largest = std::max(largest, static_cast<double>(sol.leaves.B[k].abs().maxCoeff()));
    }
    const double rounding = 64 * std::numeric_limits<double>::epsilon() * largest;
    for (size_t k = 0; k < sol.leaves.size(); ++k) {
      if (contraction && !(sol.leaves.B[k] >= -rounding).all())
        return std::string(method) + ": leaf radiosity negative in a contraction";
    }
    // A contraction converges, or (rho within 1e-6 of 1: thousands of sweeps a decade) stops at
    // the iteration budget with a finite error estimate.
    const bool hierarchical = sol.method == Method::hierarchical;
    const bool honest_stop = hierarchical && sol.hierarchical_stats().stopped_by == "max_iterations" &&
                             std::isfinite(sol.hierarchical_stats().error_estimate);
    if (contraction && !sol.core_stats().converged && !honest_stop)
      return std::string(method) + ": a contraction did not converge (" +
             (hierarchical ? sol.hierarchical_stats().stopped_by : "?") + ")";
    // The hierarchy keeps every sweep a contraction whatever its sums (the guard), so it never
    // diverges where visibility is traced.
    if (hierarchical && sol.hierarchical_stats().stopped_by == "diverged")
      return std::string(method) + ": diverged, with the contraction guard on";
    return {};
  };
  {
    // One solver an input (the bytes choose), coarse: at most 100 elements a patch and one
    // multigridding round, so that a near pair's adaptive factors stay affordable under the
    // sanitizers.
    HierarchicalOptions h;
    h.solver = parse_name<HierSolver>(solver, "solver");
    h.max_refinements = 1;
    h.max_links = 5000;
    h.max_elements = 1000;
    h.min_area = 1e-2;
    h.max_iterations = 3000;
    h.near_tol = kFuzzFFTol;
    h.near_max_evaluations = evaluations;
    Solution sol;
    try {
      sol = solve_hierarchical(scene, h);
    } catch (const NumericalError& e) {
      return std::string(solver) + ": " + e.what();
    }
    const double sums = sol.hierarchical_stats().leaf_factor_sums.gather.max;
    const std::string broken = check_solution(sol, solver, sums);
    if (!broken.empty()) return broken;
  }
  if (!pairwise) return {};
  // The flat method's rows are the patches': bounded by the patch-level
  // unoccluded sums, which exceed 1 only where faces overlap.
  double max_row = 0;
  for (size_t i = 0; i < n; ++i) {
    double row = 0;
    for (size_t j = 0; j < n; ++j) row += F[i][j] + F_err[i][j];
    max_row = std::max(max_row, row);
  }
  flat.ff_tol = kFuzzFFTol;
  flat.ff_abs = kFuzzFFAbs;
  flat.ff_max_evaluations = evaluations;
  return check_solution(solve_flat(scene, flat), "flat", max_row * (1 + 4 * kFuzzFFTol));
}

}  // namespace hrad::fuzz
