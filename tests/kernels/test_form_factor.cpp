// Tests of the form-factor kernels against the analytic references (tests/data/form_factors.json,
// Howell's catalog) and against the same closed forms at random sizes and placements.
#include "kernels/form_factor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "kernels/closed_forms.h"
#include "kernels/random.h"
#include "scene/geometry.h"

namespace hrad {
namespace {

using nlohmann::json;

// ---- closed forms (Howell's catalog, as written in the reference file; C-11 and C-14 in
// kernels/closed_forms.h) ----

// B-3: differential area to a parallel a x b rectangle at height c, one corner above it.
double b3_point_parallel(double a, double b, double c) {
  const double X = a / c, Y = b / c;
  const double sx = std::sqrt(1 + X * X), sy = std::sqrt(1 + Y * Y);
  return (X / sx * std::atan(Y / sx) + Y / sy * std::atan(X / sy)) / (2 * kPi);
}

// B-4: differential area to a perpendicular rectangle (edge a parallel to the element's plane,
// height h, at distance d, the element on the perpendicular from a bottom corner).
double b4_point_perpendicular(double a, double h, double d) {
  const double X = h / a, Y = d / a, S = std::sqrt(X * X + Y * Y);
  return (std::atan(1 / Y) - Y / S * std::atan(1 / S)) / (2 * kPi);
}

// ---- geometry helpers ----

Vec3 vec(const json& j) { return Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>()); }

Polygon polygon_of(const json& j) {
  std::vector<Vec3> v;
  for (const auto& p : j.at("vertices")) v.push_back(vec(p));
  return make_polygon(v.data(), static_cast<int>(v.size()));
}

// A rigid motion: rotation by a random unit quaternion, then a translation.
struct Motion {
  Eigen::Matrix3d R;
  Vec3 t;
  Vec3 operator()(const Vec3& p) const { return R * p + t; }
  Polygon operator()(const Polygon& p) const {
    Vec3 v[4];
    for (int i = 0; i < p.n; ++i) v[i] = (*this)(p.v[i]);
    return make_polygon(v, p.n);
  }
};

Motion random_motion(Rng& rng) {
  Eigen::Quaterniond q(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5,
                       rng.uniform() - 0.5);
  q.normalize();
  return {q.toRotationMatrix(), Vec3(4 * rng.uniform() - 2, 4 * rng.uniform() - 2, 4 * rng.uniform() - 2)};
}

double uniform(Rng& rng, double lo, double hi) { return lo + (hi - lo) * rng.uniform(); }

// A disc as a fan of N triangles (centre, v_k, v_k+1), counter-clockwise seen from its front.
std::vector<Polygon> disc_fan(const Vec3& centre, const Vec3& normal, double radius, int N) {
  const Vec3 n = normal.normalized();
  const Vec3 u = n.unitOrthogonal(), w = n.cross(u);
  std::vector<Polygon> fan;
  for (int k = 0; k < N; ++k) {
    const double a0 = 2 * kPi * k / N, a1 = 2 * kPi * (k + 1) / N;
    fan.push_back(make_triangle(centre, centre + radius * (std::cos(a0) * u + std::sin(a0) * w),
                                centre + radius * (std::cos(a1) * u + std::sin(a1) * w)));
  }
  return fan;
}

// The inscribed N-gon's factor approaches the disc's as F + c2/N^2 + c4/N^4 + ... (its
// boundary is a smooth periodic function sampled at N points), so two Richardson steps on
// N, 2N, 4N leave an O(N^-6) error.
template <class FofN>
double richardson_disc(FofN F, int N) {
  const double f1 = F(N), f2 = F(2 * N), f4 = F(4 * N);
  const double r12 = (4 * f2 - f1) / 3, r24 = (4 * f4 - f2) / 3;
  return (16 * r24 - r12) / 15;
}

double point_disc_exact_by_polygons(const Vec3& x, const Vec3& nx, const Vec3& centre,
                                    const Vec3& normal, double radius) {
  return richardson_disc(
      [&](int N) {
        double f = 0;
        for (const Polygon& t : disc_fan(centre, normal, radius, N)) f += point_polygon_ff(x, nx, t);
        return f;
      },
      256);
}

// Coaxial discs, by symmetry: F(N-gon 1 -> N-gon 2) = sum_j F(triangle 0 of 1 -> triangle j
// of 2). Each call at rel_tol 1e-9 so that the sum (and Richardson's weights, which add to
// at most 85/45 < 2) keep the result within 1e-8, well inside the 1e-6 asserted.
double coaxial_discs_by_polygons(const Vec3& c1, const Vec3& n1, double r1, const Vec3& c2,
                                 const Vec3& n2, double r2) {
  return richardson_disc(
      [&](int N) {
        const auto fan1 = disc_fan(c1, n1, r1, N);
        double f = 0;
        for (const Polygon& t : disc_fan(c2, n2, r2, N)) f += area_form_factor(fan1[0], t, 1e-9).F;
        return f;
      },
      32);
}

json load_reference() {
  const std::string path = std::string(HRAD_TEST_DATA) + "/form_factors.json";
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  return json::parse(in);
}

Polygon cube_face(const json& faces, std::string name) {
  // "x=0 face (share edge x=0,z=0)" names the face "x=0 (normal +x)".
  const auto face = name.find(" face");
  if (face != std::string::npos) name.erase(face);
  for (auto it = faces.begin(); it != faces.end(); ++it) {
    if (it.key().rfind(name + " ", 0) == 0) return polygon_of(it.value());
  }
  ADD_FAILURE() << "no cube face named " << name;
  return Polygon{};
}

// ---- the reference cases ----

// Every case of the reference, whatever its layout; a case this test cannot read fails it.
// Area cases at the default tolerance (1e-6 relative) must be within 1e-6; point cases are
// exact up to rounding (a few atan2 per edge), so 1e-9 is loose for them.
TEST(FormFactorReference, EveryCase) {
  const json ref = load_reference();
  ASSERT_TRUE(ref.contains("cases"));
  json cube_faces;
  int checked = 0;
  for (const auto& c : ref["cases"]) {
    const std::string id = c.at("id");
    const double value = c.at("value_float");
    const json& g = c.at("geometry");
    SCOPED_TRACE(id);
    if (id.rfind("dA_", 0) == 0) {
      const Vec3 x = vec(g.at("dA1").at("point")), nx = vec(g.at("dA1").at("normal"));
      const json& s = g.at("A2");
      double F;
      if (s.value("type", "") == "disk") {
        F = point_disc_exact_by_polygons(x, nx, vec(s.at("center")), vec(s.at("normal")),
                                         s.at("radius").get<double>());
      } else {
        F = point_polygon_ff(x, nx, polygon_of(s));
      }
      EXPECT_NEAR(F, value, 1e-9 * value);
      ++checked;
    } else if (g.contains("A1") && g.at("A1").contains("vertices")) {
      const Polygon A1 = polygon_of(g["A1"]), A2 = polygon_of(g["A2"]);
      const AreaFF f12 = area_form_factor(A1, A2);
      EXPECT_NEAR(f12.F, value, 1e-6 * value);
      EXPECT_LE(std::abs(f12.F - value), f12.error + 1e-15) << "error estimate not honest";
      if (c.contains("F21")) {
        const double F21 = std::stod(c["F21"].get<std::string>());
        const AreaFF f21 = area_form_factor(A2, A1);
        EXPECT_NEAR(f21.F, F21, 1e-6 * F21);
        EXPECT_LE(std::abs(f21.F - F21), f21.error + 1e-15);
      }
      ++checked;
    } else if (g.contains("A1") && g.at("A1").value("type", "") == "disk") {
      const json &d1 = g["A1"], &d2 = g["A2"];
      const Vec3 c1 = vec(d1.at("center")), c2 = vec(d2.at("center"));
      const Vec3 n1 = vec(d1.at("normal")), n2 = vec(d2.at("normal"));
      // The symmetry used needs coaxial discs.
      ASSERT_LT((c2 - c1).normalized().cross(n1).norm(), 1e-12);
      ASSERT_LT(n1.cross(n2).norm(), 1e-12);
      const double F = coaxial_discs_by_polygons(c1, n1, d1.at("radius"), c2, n2, d2.at("radius"));
      EXPECT_NEAR(F, value, 1e-6 * value);
      ++checked;
    } else if (g.contains("sphere")) {
      // Every line joining the two caps crosses the two discs that close them, and conversely,
      // so A_i F_ij(caps) = A_disc_i F(disc_i -> disc_j) (the exchange is a measure of lines).
      const json& p = c.at("params");
      const double R = p.at("R");
      const double ti0 = p["patch_i"]["theta"][0], ti1 = p["patch_i"]["theta"][1];
      const double tj0 = p["patch_j"]["theta"][0], tj1 = p["patch_j"]["theta"][1];
      ASSERT_EQ(ti0, 0.0);  // caps: patch i round the north pole, patch j round the south
      ASSERT_NEAR(tj1, kPi, 1e-15);
      ASSERT_NEAR(p["patch_i"]["phi"][1].get<double>(), 2 * kPi, 1e-15);
      ASSERT_NEAR(p["patch_j"]["phi"][1].get<double>(), 2 * kPi, 1e-15);
      const Vec3 z(0, 0, 1);
      const double ri = R * std::sin(ti1), rj = R * std::sin(tj0);
      const double F_discs = coaxial_discs_by_polygons(R * std::cos(ti1) * z, -z, ri,
                                                       R * std::cos(tj0) * z, z, rj);
      const double cap_area_i = 2 * kPi * R * R * (1 - std::cos(ti1));
      const double F = kPi * ri * ri / cap_area_i * F_discs;
      EXPECT_NEAR(F, value, 1e-6 * value);
      ++checked;
    } else if (g.contains("faces") || g.contains("pair")) {
      if (g.contains("faces")) cube_faces = g["faces"];
      ASSERT_FALSE(cube_faces.is_null()) << "cube pair before the cube's faces";
      const std::string pair = g.at("pair");
      const auto arrow = pair.find(" -> ");
      ASSERT_NE(arrow, std::string::npos);
      const Polygon from = cube_face(cube_faces, pair.substr(0, arrow));
      const Polygon to = cube_face(cube_faces, pair.substr(arrow + 4));
      const AreaFF f = area_form_factor(from, to);
      EXPECT_NEAR(f.F, value, 1e-6 * value);
      EXPECT_LE(std::abs(f.F - value), f.error + 1e-15);
      ++checked;
    } else {
      ADD_FAILURE() << "case layout not understood";
    }
  }
  EXPECT_EQ(checked, static_cast<int>(ref["cases"].size()));
}

// The closed forms of this file reproduce the reference's 20-digit values, so the randomized
// tests below compare against the same functions the catalog defines.
TEST(FormFactorReference, ClosedFormsMatchTheReference) {
  const json ref = load_reference();
  for (const auto& c : ref["cases"]) {
    const std::string id = c.at("id");
    const double v = c.at("value_float");
    if (id == "parallel_rect_2x1_at_0.5") {
      EXPECT_NEAR(c11_parallel(2, 1, 0.5), v, 1e-14);
    }
    if (id == "perp_common_edge_w2_h1_l1") {
      EXPECT_NEAR(c14_perpendicular(2, 1, 1), v, 1e-14);
    }
    if (id == "dA_parallel_rect_corner_1x1_at_1") {
      EXPECT_NEAR(b3_point_parallel(1, 1, 1), v, 1e-15);
    }
    if (id == "dA_perp_rect_a1_h1_d1") {
      EXPECT_NEAR(b4_point_perpendicular(1, 1, 1), v, 1e-15);
    }
  }
}

// ---- the point kernel at random parameters ----

// Rectangle a x b at height c above the element at the origin (normal +z), facing down.
Polygon b3_rectangle(double a, double b, double c) {
  return make_quad(Vec3(0, 0, c), Vec3(0, b, c), Vec3(a, b, c), Vec3(a, 0, c));
}
// Rectangle in the plane y = d, x in [0, a], z in [z0, h], facing -y.
Polygon b4_rectangle(double a, double h, double d, double z0 = 0) {
  return make_quad(Vec3(a, d, z0), Vec3(a, d, h), Vec3(0, d, h), Vec3(0, d, z0));
}

// The closed forms are evaluated in double with mild cancellation (B-4 subtracts two atan
// terms of similar size): 1e-11 relative covers both sides' rounding at these ratios.
TEST(PointPolygonFF, ClosedFormsAtRandomParameters) {
  Rng rng(11);
  for (int trial = 0; trial < 500; ++trial) {
    const Motion m = random_motion(rng);
    const double a = uniform(rng, 0.1, 5), b = uniform(rng, 0.1, 5), c = uniform(rng, 0.1, 5);
    const double F3 = b3_point_parallel(a, b, c);
    EXPECT_NEAR(point_polygon_ff(m(Vec3(0, 0, 0)), m.R * Vec3(0, 0, 1), m(b3_rectangle(a, b, c))), F3,
                1e-11 * F3);
    const double F4 = b4_point_perpendicular(a, b, c);
    EXPECT_NEAR(point_polygon_ff(m(Vec3(0, 0, 0)), m.R * Vec3(0, 0, 1), m(b4_rectangle(a, b, c))), F4,
                1e-11 * F4);
    // The same rectangle as two triangles: the factor is additive over the source.
    const Polygon q = m(b3_rectangle(a, b, c));
    const double Ft = point_polygon_ff(m(Vec3(0, 0, 0)), m.R * Vec3(0, 0, 1), make_triangle(q.v[0], q.v[1], q.v[2])) +
                      point_polygon_ff(m(Vec3(0, 0, 0)), m.R * Vec3(0, 0, 1), make_triangle(q.v[0], q.v[2], q.v[3]));
    EXPECT_NEAR(Ft, F3, 1e-11 * F3);
  }
}

// On the axis of a disc of radius r at height h: F = r^2 / (h^2 + r^2).
TEST(PointPolygonFF, DiscOnAxisAtRandomParameters) {
  Rng rng(12);
  for (int trial = 0; trial < 10; ++trial) {
    const double r = uniform(rng, 0.2, 3), h = uniform(rng, 0.2, 3);
    const double exact = r * r / (h * h + r * r);
    EXPECT_NEAR(point_disc_exact_by_polygons(Vec3::Zero(), Vec3(0, 0, 1), Vec3(0, 0, h), Vec3(0, 0, -1), r),
                exact, 1e-9 * exact);
    // The disc estimate is exact on the axis of a real disc.
    EXPECT_NEAR(point_disc_ff(Vec3::Zero(), Vec3(0, 0, 1), Vec3(0, 0, h), Vec3(0, 0, -1), kPi * r * r),
                exact, 1e-14);
  }
}

// ---- edge cases of the point kernel ----

TEST(PointPolygonFF, OneSidedAndBehind) {
  const Polygon s = b3_rectangle(1, 1, 1);  // faces -z, at z = 1
  // x behind s (above it): nothing.
  EXPECT_EQ(point_polygon_ff(Vec3(0.5, 0.5, 2), Vec3(0, 0, -1), s), 0.0);
  // x on s's plane: nothing.
  EXPECT_EQ(point_polygon_ff(Vec3(3, 0.5, 1), Vec3(-1, 0, 0), s), 0.0);
  // s behind x (x faces away): nothing.
  EXPECT_EQ(point_polygon_ff(Vec3(0.5, 0.5, 0), Vec3(0, 0, -1), s), 0.0);
  // s entirely behind x's plane although x faces sideways.
  EXPECT_EQ(point_polygon_ff(Vec3(2, 0.5, 0.5), Vec3(1, 0, 0), s), 0.0);
  // A degenerate (collinear) source.
  EXPECT_EQ(point_polygon_ff(Vec3(0, 0, 0), Vec3(0, 0, 1),
                             make_triangle(Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(2, 0, 1))),
            0.0);
  // Facing it straight on a huge square, the factor tends to 1 from below.
  const double big = 1e4;
  const double F = point_polygon_ff(Vec3(0, 0, 0), Vec3(0, 0, 1),
                                    make_quad(Vec3(-big, -big, 1), Vec3(-big, big, 1), Vec3(big, big, 1), Vec3(big, -big, 1)));
  EXPECT_LT(F, 1.0);
  EXPECT_NEAR(F, 4 * b3_point_parallel(big, big, 1), 1e-12);
}

// A source crossing x's plane counts only in front: the rectangle of B-4 extended below the
// element's plane has B-4's factor.
TEST(PointPolygonFF, ClippedToTheFrontHalfSpace) {
  Rng rng(13);
  for (int trial = 0; trial < 200; ++trial) {
    const Motion m = random_motion(rng);
    const double a = uniform(rng, 0.2, 3), h = uniform(rng, 0.2, 3), d = uniform(rng, 0.2, 3);
    const double below = uniform(rng, 0.1, 3);
    const double exact = b4_point_perpendicular(a, h, d);
    const Vec3 x = m(Vec3::Zero()), nx = m.R * Vec3(0, 0, 1);
    EXPECT_NEAR(point_polygon_ff(x, nx, m(b4_rectangle(a, h, d, -below))), exact, 1e-11 * exact);
    // A triangle with one vertex below the plane clips to a quad: it equals the two pieces.
    const Vec3 p0(0, d, -below), p1(a, d, h), p2(0, d, h);
    const double t = below / (below + h);  // where p0-p1 crosses z = 0
    const Vec3 c01 = p0 + t * (p1 - p0), c20(0, d, 0);
    const double whole = point_polygon_ff(x, nx, m(make_triangle(p0, p2, p1)));
    const double pieces = point_polygon_ff(x, nx, m(make_triangle(c01, c20, p2))) +
                          point_polygon_ff(x, nx, m(make_triangle(c01, p2, p1)));
    EXPECT_NEAR(whole, pieces, 1e-12 * pieces);
  }
}

// A quad with one corner below x's plane clips to a pentagon: equal to its three pieces in front.
TEST(PointPolygonFF, ClippedQuadToPentagon) {
  const Vec3 x(0.3, 0.2, 0), nx = Vec3(0, 0.3, 1).normalized();
  // In the plane y = 2 facing -y, corners around z = 0 so that only a is behind.
  const Vec3 a(0, 2, -1.5), b(0, 2, 1.5), c(2, 2, 1.5), d(2, 2, 0.3);
  const Polygon s = make_quad(a, d, c, b);
  ASSERT_LT(s.normal.y(), 0);
  const auto h = [&](const Vec3& p) { return (p - x).dot(nx); };
  ASSERT_LT(h(a), 0);
  ASSERT_GT(h(b), 0);
  ASSERT_GT(h(c), 0);
  ASSERT_GT(h(d), 0);
  const Vec3 ab = a + h(a) / (h(a) - h(b)) * (b - a);
  const Vec3 da = d + h(d) / (h(d) - h(a)) * (a - d);
  // The pentagon da, d, c, b, ab as a fan from da.
  const double pieces = point_polygon_ff(x, nx, make_triangle(da, d, c)) +
                        point_polygon_ff(x, nx, make_triangle(da, c, b)) +
                        point_polygon_ff(x, nx, make_triangle(da, b, ab));
  EXPECT_GT(pieces, 0.01);
  EXPECT_NEAR(point_polygon_ff(x, nx, s), pieces, 1e-12 * pieces);
}

// ---- the area kernel at random sizes ----

Polygon c11_receiver(double a, double b) { return make_quad(Vec3(0, 0, 0), Vec3(a, 0, 0), Vec3(a, b, 0), Vec3(0, b, 0)); }
Polygon c11_source(double a, double b, double c) { return b3_rectangle(a, b, c); }
Polygon c14_receiver(double w, double l, double x0 = 0) {
  return make_quad(Vec3(x0, 0, 0), Vec3(w, 0, 0), Vec3(w, l, 0), Vec3(x0, l, 0));
}
Polygon c14_source(double h, double l) { return make_quad(Vec3(0, 0, 0), Vec3(0, l, 0), Vec3(0, l, h), Vec3(0, 0, h)); }

// F to 1e-6 relative as asked, and the estimate honest: the true error is below it (up to
// the closed forms' own rounding, 1e-13 relative).
void expect_honest(const AreaFF& f, double exact, double rel_tol) {
  EXPECT_NEAR(f.F, exact, rel_tol * exact);
  EXPECT_LE(std::abs(f.F - exact), f.error + 1e-13 * exact) << "estimate " << f.error;
  EXPECT_GT(f.evaluations, 0);
}

// The two area-to-area kernels, which every test below holds to the same closed forms and
// identities: the adaptive area rule and the double contour integral.
struct Kernel {
  const char* name;
  AreaFF (*f)(const Polygon&, const Polygon&, double, double, long);
  AreaFF operator()(const Polygon& r, const Polygon& s, double rel_tol = 1e-6,
                    double abs_tol = 1e-14) const {
    return f(r, s, rel_tol, abs_tol, kMaxFFEvaluations);
  }
};

class AreaKernel : public ::testing::TestWithParam<Kernel> {
 protected:
  const Kernel& ff = GetParam();
};

INSTANTIATE_TEST_SUITE_P(Kernels, AreaKernel,
                         ::testing::Values(Kernel{"area", &area_form_factor},
                                           Kernel{"contour", &contour_form_factor}),
                         [](const ::testing::TestParamInfo<Kernel>& kernel) {
                           return std::string(kernel.param.name);
                         });

// Well separated pairs are the bulk of a flat solution: one cell and its children suffice.
TEST(AreaFormFactor, SeparatedPairsAreCheap) {
  const Polygon r = c11_receiver(1, 1);
  const Polygon s = make_quad(Vec3(0, 0, 10), Vec3(0, 1, 10), Vec3(1, 1, 10), Vec3(1, 0, 10));
  const AreaFF f = area_form_factor(r, s);
  EXPECT_EQ(f.evaluations, 5 * 9);  // a 3 x 3 Gauss rule on the cell and on its four children
  expect_honest(f, c11_parallel(1, 1, 10), 1e-6);
}

TEST_P(AreaKernel, ParallelRectanglesAtRandomSizes) {
  Rng rng(21);
  for (int trial = 0; trial < 60; ++trial) {
    const Motion m = random_motion(rng);
    const double a = uniform(rng, 0.1, 4), b = uniform(rng, 0.1, 4), c = uniform(rng, 0.1, 4);
    const double tol = trial % 2 ? 1e-6 : 1e-4;
    expect_honest(ff(m(c11_receiver(a, b)), m(c11_source(a, b, c)), tol), c11_parallel(a, b, c), tol);
  }
}

TEST_P(AreaKernel, PerpendicularCommonEdgeAtRandomSizes) {
  Rng rng(22);
  for (int trial = 0; trial < 60; ++trial) {
    const Motion m = random_motion(rng);
    const double w = uniform(rng, 0.1, 4), h = uniform(rng, 0.1, 4), l = uniform(rng, 0.1, 4);
    const double tol = trial % 2 ? 1e-6 : 1e-4;
    const Polygon r = m(c14_receiver(w, l)), s = m(c14_source(h, l));
    expect_honest(ff(r, s, tol), c14_perpendicular(w, h, l), tol);
    expect_honest(ff(s, r, tol), c14_perpendicular(h, w, l), tol);
  }
}

// Squares closing in (study b): the point factor's departure from its interior value lies in
// a layer as wide as the gap along each edge of the source's shadow, which a cell wider than
// the gap does not sample, so both its rules agree and the estimate says nothing (it stopped
// after 45 evaluations, 2.6e-3 off, claiming 9e-5, at a gap of 1.3e-3). At every gap from 1 to
// 1e-6: the tolerance met, the error claimed above the true one. Parallel squares (C-11) and
// perpendicular ones whose edges approach across the gap (C-14 by superposition).
TEST_P(AreaKernel, SquaresAtEveryGap) {
  for (int k = 0; k <= 24; ++k) {
    const double g = std::pow(10.0, -6.0 * k / 24);
    SCOPED_TRACE(g);
    const double tol = 1e-4;
    expect_honest(ff(c11_receiver(1, 1), c11_source(1, 1, g), tol),
                  c11_parallel(1, 1, g), tol);
    const Polygon s = make_quad(Vec3(0, 0, g), Vec3(0, 1, g), Vec3(0, 1, g + 1), Vec3(0, 0, g + 1));
    const double perpendicular = c14_perpendicular(1, g + 1, 1) - c14_perpendicular(1, g, 1);
    expect_honest(ff(c14_receiver(1, 1), s, tol), perpendicular, tol);
  }
}

// The same pairs as triangles: shared edges between triangles, and triangles that touch the
// other rectangle's pieces at a single vertex. A_1 F_12 = sum_ij A_i F_ij.
TEST_P(AreaKernel, TrianglesSharingEdgesAndVertices) {
  Rng rng(23);
  for (int trial = 0; trial < 20; ++trial) {
    const Motion m = random_motion(rng);
    const double w = uniform(rng, 0.2, 3), h = uniform(rng, 0.2, 3), l = uniform(rng, 0.2, 3);
    const Polygon r = m(c14_receiver(w, l)), s = m(c14_source(h, l));
    const Polygon rt[2] = {make_triangle(r.v[0], r.v[1], r.v[2]), make_triangle(r.v[0], r.v[2], r.v[3])};
    const Polygon st[2] = {make_triangle(s.v[0], s.v[1], s.v[3]), make_triangle(s.v[1], s.v[2], s.v[3])};
    double AF = 0, error = 0;
    for (const Polygon& a : rt) {
      for (const Polygon& b : st) {
        const AreaFF f = ff(a, b);
        AF += a.area * f.F;
        error += a.area * f.error;
      }
    }
    const double exact = c14_perpendicular(w, h, l);
    EXPECT_NEAR(AF / r.area, exact, 1e-6 * exact);
    EXPECT_LE(std::abs(AF / r.area - exact), error / r.area + 1e-13 * exact);
  }
}

// The part of r behind s's plane receives nothing: F = (w / (w + w_behind)) F_C14(w).
TEST_P(AreaKernel, ReceiverPartlyBehindTheSource) {
  Rng rng(24);
  for (int trial = 0; trial < 20; ++trial) {
    const Motion m = random_motion(rng);
    const double w = uniform(rng, 0.2, 3), h = uniform(rng, 0.2, 3), l = uniform(rng, 0.2, 3);
    const double behind = uniform(rng, 0.1, 2);
    const double exact = w / (w + behind) * c14_perpendicular(w, h, l);
    expect_honest(ff(m(c14_receiver(w, l, -behind)), m(c14_source(h, l))), exact, 1e-6);
  }
}

TEST_P(AreaKernel, NothingWhenBehindCoplanarOrDegenerate) {
  const Polygon r = c11_receiver(1, 1);
  // s above r but facing up, away from r.
  const Polygon s_away = make_quad(Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(1, 1, 1), Vec3(0, 1, 1));
  EXPECT_EQ(ff(r, s_away).F, 0.0);
  // s below r's plane, facing up at it: r is behind s's... r's back faces s.
  const Polygon s_below = make_quad(Vec3(0, 0, -1), Vec3(1, 0, -1), Vec3(1, 1, -1), Vec3(0, 1, -1));
  EXPECT_EQ(ff(r, s_below).F, 0.0);
  // Coplanar neighbours.
  const Polygon s_side = make_quad(Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(2, 1, 0), Vec3(1, 1, 0));
  const AreaFF coplanar = ff(r, s_side);
  EXPECT_EQ(coplanar.F, 0.0);
  EXPECT_EQ(coplanar.evaluations, 0);
  // Degenerate receiver or source.
  const Polygon line = make_triangle(Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(2, 0, 1));
  EXPECT_EQ(ff(r, line).F, 0.0);
  EXPECT_EQ(ff(line, c11_source(1, 1, 1)).F, 0.0);
}

// ---- reciprocity ----

// A random convex planar polygon: a triangle, or a quad with corners at sorted angles on an
// ellipse, placed by a random motion.
Polygon random_polygon(Rng& rng, const Motion& m, double scale) {
  const int n = rng.uniform() < 0.5 ? 3 : 4;
  double angle[4];
  for (int i = 0; i < n; ++i) angle[i] = 2 * kPi * (i + 0.8 * rng.uniform()) / n;
  const double ax = uniform(rng, 0.3, 1) * scale, ay = uniform(rng, 0.3, 1) * scale;
  Vec3 v[4];
  for (int i = 0; i < n; ++i) v[i] = m(Vec3(ax * std::cos(angle[i]), ay * std::sin(angle[i]), 0));
  return make_polygon(v, n);
}

// Where the contour integral pays: the two faces of a thin plate facing each other across its
// 5 mm interior (RenderPark's classroom at two sides has its radiators and sills so), a layer
// as wide as the gap along 10 m of edge that the area rule resolves cell by cell.
TEST(ContourFormFactor, ThinPlateTakesAThousandLineIntegrals) {
  const Polygon r = c11_receiver(5, 0.05), s = c11_source(5, 0.05, 0.005);
  const double exact = c11_parallel(5, 0.05, 0.005);
  const AreaFF c = contour_form_factor(r, s, 1e-5, 1e-8);
  expect_honest(c, exact, 1e-5);
  EXPECT_LE(c.evaluations, 2000);
  EXPECT_GT(area_form_factor(r, s, 1e-5, 1e-8).evaluations, 100000);
}

// Against the area rule at a far tighter tolerance, on the pairs the near path gets: sharing an
// edge (either direction), a vertex, or hovering a hundredth of the receiver's size above it.
// Each asked for 1e-7; the tolerance 1e-6 relative (plus 1e-12) is ten times that.
TEST(ContourFormFactor, AgreesWithTheAreaRuleOnTouchingAndHoveringPairs) {
  Rng rng(41);
  int seen = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Motion m = random_motion(rng);
    const Polygon r = random_polygon(rng, m, uniform(rng, 0.3, 2));
    Vec3 v[4];
    const int n = trial % 3 == 0 ? 4 : 3;
    for (int k = 0; k < 4; ++k) {
      v[k] = r.centroid + 0.01 * r.size * r.normal +
             r.size * Vec3(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    }
    const int mode = trial % 4;
    if (mode == 0) v[0] = r.v[1], v[1] = r.v[0];  // the shared edge, reversed
    if (mode == 1) v[0] = r.v[0];                 // a shared vertex
    if (n == 4) v[3] = v[0] + v[2] - v[1];        // a parallelogram: planar
    const Polygon s = make_polygon(v, n);
    if (!(s.area > 1e-3 * r.area)) continue;
    const AreaFF a = area_form_factor(r, s, 1e-10, 1e-15);
    const AreaFF c = contour_form_factor(r, s, 1e-7, 1e-14);
    EXPECT_NEAR(c.F, a.F, 1e-6 * a.F + 1e-12) << "trial " << trial << " mode " << mode;
    EXPECT_LE(std::abs(c.F - a.F), c.error + a.error + 1e-12) << "trial " << trial;
    if (a.F > 1e-3) ++seen;
  }
  EXPECT_GE(seen, 100);  // most of them exchange light
}

// A_r F_rs = A_s F_sr to 1e-9. Each side is asked for 2e-10 so that the two errors (which
// the estimates bound) add to at most 4e-10; the default 1e-6 would allow a 2e-6 mismatch.
void expect_reciprocal(const Kernel& ff, const Polygon& r, const Polygon& s) {
  const AreaFF rs = ff(r, s, 2e-10, 1e-16);
  const AreaFF sr = ff(s, r, 2e-10, 1e-16);
  const double a = r.area * rs.F, b = s.area * sr.F;
  EXPECT_NEAR(a, b, 1e-9 * std::max(a, b));
}

TEST_P(AreaKernel, ReciprocityOfTheReferenceGeometries) {
  const json ref = load_reference();
  int pairs = 0;
  for (const auto& c : ref["cases"]) {
    const json& g = c.at("geometry");
    if (!g.contains("A1") || !g["A1"].contains("vertices")) continue;
    SCOPED_TRACE(c.at("id").get<std::string>());
    expect_reciprocal(ff, polygon_of(g["A1"]), polygon_of(g["A2"]));
    ++pairs;
  }
  EXPECT_GE(pairs, 4);
}

TEST_P(AreaKernel, ReciprocityOfRandomPairs) {
  Rng rng(31);
  int pairs = 0;
  while (pairs < 40) {
    const Polygon r = random_polygon(rng, random_motion(rng), uniform(rng, 0.3, 2));
    const Polygon s = random_polygon(rng, random_motion(rng), uniform(rng, 0.3, 2));
    if (!has_part_in_front(r, s) || !has_part_in_front(s, r)) continue;
    // Polygons that pass through each other are no surface exchange: skip any pair where each
    // straddles the other's plane (a necessary condition for crossing).
    if (straddles(r, s) && straddles(s, r)) continue;
    if (ff(r, s, 1e-3).F < 1e-6) continue;  // barely seen
    expect_reciprocal(ff, r, s);
    ++pairs;
  }
}

// Triangles hinged on a common edge at random dihedral angles, and touching at one vertex.
TEST_P(AreaKernel, ReciprocityWithSharedEdgesAndVertices) {
  Rng rng(32);
  for (int trial = 0; trial < 20; ++trial) {
    const Motion m = random_motion(rng);
    const double L = uniform(rng, 0.3, 2), angle = uniform(rng, 0.3, 2.8);
    const Vec3 a(0, 0, 0), b(0, L, 0);
    const Vec3 p(uniform(rng, 0.3, 2), uniform(rng, -0.5, 1) * L, 0);
    const double d = uniform(rng, 0.3, 2);
    const Vec3 q(d * std::cos(angle), uniform(rng, -0.5, 1) * L, d * std::sin(angle));
    // r in z = 0 facing +z; s through the edge, turned by `angle`, facing r.
    const Polygon r = m(make_triangle(a, p, b));
    Polygon s = m(make_triangle(a, b, q));
    if (s.normal.dot(r.centroid - s.centroid) < 0) s = m(make_triangle(a, q, b));
    expect_reciprocal(ff, r, s);
    // Touching at one vertex only.
    const Polygon s_vertex = m(make_triangle(a, Vec3(-0.3, -0.4 * L, 0.9), Vec3(0.2, -L, 0.7)));
    if (has_part_in_front(r, s_vertex) && has_part_in_front(s_vertex, r)) expect_reciprocal(ff, r, s_vertex);
  }
}

// ---- closed boxes ----

// Inward faces of the box [0,X] x [0,Y] x [0,Z].
std::vector<Polygon> box_faces(double X, double Y, double Z) {
  const Vec3 p[8] = {{0, 0, 0}, {X, 0, 0}, {X, Y, 0}, {0, Y, 0}, {0, 0, Z}, {X, 0, Z}, {X, Y, Z}, {0, Y, Z}};
  return {make_quad(p[0], p[1], p[2], p[3]), make_quad(p[4], p[7], p[6], p[5]),
          make_quad(p[0], p[4], p[5], p[1]), make_quad(p[3], p[2], p[6], p[7]),
          make_quad(p[0], p[3], p[7], p[4]), make_quad(p[1], p[5], p[6], p[2])};
}

// Every row of a closed enclosure sums to 1. Each factor is within 1e-6 of its value
// relative, so a row (which sums to 1) is within 1e-6; the estimates must cover the miss.
void expect_rows_sum_to_one(const Kernel& ff, const std::vector<Polygon>& elements) {
  for (size_t i = 0; i < elements.size(); ++i) {
    double sum = 0, error = 0;
    for (size_t j = 0; j < elements.size(); ++j) {
      if (i == j) continue;
      const AreaFF f = ff(elements[i], elements[j]);
      sum += f.F;
      error += f.error;
    }
    EXPECT_NEAR(sum, 1.0, 1e-6) << "row " << i;
    EXPECT_LE(std::abs(sum - 1), error + 1e-13) << "row " << i;
  }
}

TEST_P(AreaKernel, UnitCubeRowsSumToOne) {
  const auto faces = box_faces(1, 1, 1);
  for (const Polygon& f : faces) ASSERT_GT(f.normal.dot(Vec3(0.5, 0.5, 0.5) - f.centroid), 0);
  expect_rows_sum_to_one(ff, faces);
}

// A box whose faces are cut into quads and triangles of several sizes (with T-vertices):
// elements share edges, parts of edges and single vertices.
TEST_P(AreaKernel, SplitBoxRowsSumToOne) {
  std::vector<Polygon> elements;
  for (const Polygon& face : box_faces(1, 1.4, 0.7)) {
    const auto q = split4(face);
    elements.push_back(make_triangle(q[0].v[0], q[0].v[1], q[0].v[2]));
    elements.push_back(make_triangle(q[0].v[0], q[0].v[2], q[0].v[3]));
    elements.push_back(q[1]);
    for (const Polygon& c : split4(q[2])) elements.push_back(c);
    const Polygon t = make_triangle(q[3].v[1], q[3].v[2], q[3].v[3]);
    elements.push_back(make_triangle(q[3].v[1], q[3].v[3], q[3].v[0]));
    for (const Polygon& c : split4(t)) elements.push_back(c);
  }
  expect_rows_sum_to_one(ff, elements);
}

// ---- fixed rules and estimates ----

TEST(AveragePointFF, ConvergesToTheAreaFactor) {
  const Polygon r = c11_receiver(1, 1.5);
  const Polygon s = c11_source(1, 1.5, 2);
  const double exact = c11_parallel(1, 1.5, 2);
  const double e2 = std::abs(average_point_ff(r, s, 2) - exact);
  const double e4 = std::abs(average_point_ff(r, s, 4) - exact);
  const double e8 = std::abs(average_point_ff(r, s, 8) - exact);
  EXPECT_LT(e4, e2);
  EXPECT_LT(e8, 1e-10 * exact);  // an analytic integrand: Gauss converges geometrically
  // Triangles (the Duffy collapse) and a tilted general quad, against the adaptive kernel.
  const Polygon rt = make_triangle(Vec3(0, 0, 0), Vec3(1.2, 0.1, 0), Vec3(0.3, 1, 0));
  const Polygon rq = make_quad(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1.3, 0.8, 0), Vec3(-0.2, 1.1, 0));
  for (const Polygon& rr : {rt, rq}) {
    const AreaFF f = area_form_factor(rr, s, 1e-12, 1e-16);
    EXPECT_NEAR(average_point_ff(rr, s, 10), f.F, 1e-9 * f.F);
  }
  // n = 1 on a parallelogram is the factor at its centroid.
  EXPECT_NEAR(average_point_ff(r, s, 1), point_polygon_ff(r.centroid, r.normal, s), 1e-15);
}

TEST(EstimateFF, SpreadAndFarLimit) {
  const Polygon r = c11_receiver(1, 1);
  // Far away, the disc estimate approaches the exact factor: relative gap O((size/d)^2).
  const double d = 30;
  const Polygon s = c11_source(1, 1, d);
  const FFEstimate e = estimate_ff(r, s);
  const double exact = c11_parallel(1, 1, d);
  EXPECT_NEAR(e.F, exact, 3.0 / (d * d) * exact);
  EXPECT_LE(e.F_min, e.F);
  EXPECT_GE(e.F_max, e.F);
  EXPECT_LT(e.F_min, e.F_max);  // the corners see it at a slant
  // Nothing behind.
  EXPECT_EQ(estimate_ff(r, make_quad(Vec3(0, 0, -1), Vec3(0, 1, -1), Vec3(1, 1, -1), Vec3(1, 0, -1))).F_max, 0.0);
}

// A face standing on a floor, near the floor's edge, facing out: the floor's centroid is
// behind the face, so a disc there stands for none of what the face sees. The estimate must
// come from the floor's part in front of the face (and before it did, it was 0 where the
// exact factor is 0.2, so no oracle refined the pair: the Cornell Box's short block front
// face came out 20% too bright). The disc formula is crude next to a shared line; a factor of
// 2 either way is what an oracle's threshold tolerates, zero is not.
TEST(EstimateFF, UsesTheFrontPartsOfAStraddlingPair) {
  const Polygon floor = make_quad(Vec3(-5, -5, 0), Vec3(5, -5, 0), Vec3(5, 5, 0), Vec3(-5, 5, 0));
  const Polygon face =
      make_quad(Vec3(-0.5, -3, 0), Vec3(0.5, -3, 0), Vec3(0.5, -3, 1), Vec3(-0.5, -3, 1));
  ASSERT_LT(face.normal.y(), -0.99);
  const double face_to_floor = area_form_factor(face, floor, 1e-8, 1e-14).F;
  const double floor_to_face = face_to_floor * face.area / floor.area;
  const FFEstimate e = estimate_ff(face, floor);
  EXPECT_GT(e.F, 0.5 * face_to_floor);
  EXPECT_LT(e.F, 2.0 * face_to_floor);
  EXPECT_EQ(e.F_min, 0.0);  // the face's top corners see the floor's front part at 90 degrees
  EXPECT_GE(e.F_max, e.F);
  // The other way, most of the floor (behind the face) sees nothing, so F_min is 0. The disc
  // at the centroid of the floor's front strip (10 wide, 2 deep) overstates what the strip's
  // far ends see at a slant: measured 0.0162 against 0.0038. An over-estimate only refines
  // more; the bound asserts it is not zero and not off by an order of magnitude.
  const FFEstimate b = estimate_ff(floor, face);
  EXPECT_EQ(b.F_min, 0.0);
  EXPECT_GT(b.F, 0.5 * floor_to_face);
  EXPECT_LT(b.F, 10.0 * floor_to_face);
}

TEST(PointFFUpperBound, BoundsThePointFactor) {
  Rng rng(41);
  int bounded = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Polygon r = random_polygon(rng, random_motion(rng), 1);
    const Polygon s = random_polygon(rng, random_motion(rng), uniform(rng, 0.1, 1));
    const double bound = point_ff_upper_bound(r, s);
    EXPECT_LE(bound, 1.0);
    if (bound < 1) ++bounded;
    for (int k = 0; k < 20; ++k) {
      const Vec3 x = r.point(rng.uniform(), rng.uniform());
      EXPECT_LE(point_polygon_ff(x, r.normal, s), bound);
      EXPECT_LE(point_polygon_ff(x, -r.normal, s), bound);
    }
  }
  EXPECT_GT(bounded, 20);
  // Unit squares 10 apart on their axis: spheres of radius sqrt(1/2), seen from 10 - sqrt(1/2).
  const double R = std::sqrt(0.5), D = 10 - R;
  EXPECT_NEAR(point_ff_upper_bound(c11_receiver(1, 1), c11_source(1, 1, 10)),
              2 * (1 - std::sqrt(1 - R * R / (D * D))), 1e-14);
  // Spheres that overlap (a shared edge).
  EXPECT_EQ(point_ff_upper_bound(c14_receiver(1, 1), c14_source(1, 1)), 1.0);
}

// The distance from x to the segment q0 + t uq, 0 <= t <= Lq (projection, clamped).
double point_segment_distance(const Vec3& x, const Vec3& q0, const Vec3& uq, double Lq) {
  const double t = std::clamp(uq.dot(x - q0), 0.0, Lq);
  return (x - q0 - t * uq).norm();
}

// The reference: the point-to-segment distance from p0 + s up is convex in s, so a ternary
// search over [0, Lp] finds its minimum (to 1e-13 of the segments' size after 200 steps).
double segment_distance_by_search(const Vec3& p0, const Vec3& up, double Lp, const Vec3& q0,
                                  const Vec3& uq, double Lq) {
  double a = 0, b = Lp;
  for (int step = 0; step < 200; ++step) {
    const double m1 = a + (b - a) / 3, m2 = b - (b - a) / 3;
    if (point_segment_distance(p0 + m1 * up, q0, uq, Lq) <
        point_segment_distance(p0 + m2 * up, q0, uq, Lq)) {
      b = m2;
    } else {
      a = m1;
    }
  }
  return point_segment_distance(p0 + 0.5 * (a + b) * up, q0, uq, Lq);
}

TEST(SegmentDistance, AgreesWithASearchOverOneSegment) {
  Rng rng(43);
  const auto unit = [&] {
    Vec3 v;
    do {
      v = Vec3(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    } while (!(v.norm() > 0.1 && v.norm() < 1));
    return Vec3(v.normalized());
  };
  // Tolerance: both are exact but for rounding, a few dozen operations on coordinates of order
  // 1 (the search's distance is flat about a smooth minimum, so its parameter's 1e-8 costs
  // nothing in the value); measured, at most 1.3e-15 apart, and the two orders 4.4e-16.
  const auto check = [](const Vec3& p0, const Vec3& up, double Lp, const Vec3& q0, const Vec3& uq,
                        double Lq) {
    const double d = segment_distance(p0, up, Lp, q0, uq, Lq);
    const double ref = segment_distance_by_search(p0, up, Lp, q0, uq, Lq);
    EXPECT_NEAR(d, ref, 1e-14 * (1 + Lp + Lq)) << p0.transpose() << " " << q0.transpose();
    // Symmetric in the two segments.
    EXPECT_NEAR(segment_distance(q0, uq, Lq, p0, up, Lp), d, 1e-14 * (1 + Lp + Lq));
  };
  for (int trial = 0; trial < 500; ++trial) {
    const Vec3 p0(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    const Vec3 q0(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    const Vec3 up = unit(), uq = unit();
    const double Lp = uniform(rng, 0.01, 2), Lq = uniform(rng, 0.01, 2);
    check(p0, up, Lp, q0, uq, Lq);                             // general position
    check(p0, up, Lp, q0, up, Lq);                             // parallel
    check(p0, up, Lp, q0, -up, Lq);                            // antiparallel
    check(p0, up, Lp, p0 + uniform(rng, -1, 1) * up, up, Lq);  // collinear
  }
  const Vec3 x(1, 0, 0), y(0, 1, 0), z(0, 0, 1), o(0, 0, 0);
  // Crossing: distance 0; one above the other: their gap; end to end; end to middle.
  EXPECT_NEAR(segment_distance(-x, x, 2, -y, y, 2), 0.0, 1e-15);
  EXPECT_NEAR(segment_distance(-x, x, 2, 0.25 * z - y, y, 2), 0.25, 1e-15);
  EXPECT_NEAR(segment_distance(o, x, 1, 3 * x, x, 1), 2.0, 1e-15);
  EXPECT_NEAR(segment_distance(o, x, 1, 2 * x + 0.5 * y - y, y, 2), 1.0, 1e-15);
  // Collinear and overlapping, and touching at an end (a shared vertex): 0.
  EXPECT_NEAR(segment_distance(o, x, 2, x, x, 2), 0.0, 1e-15);
  EXPECT_NEAR(segment_distance(o, x, 1, x, y, 1), 0.0, 1e-15);
  // Parallel, side by side, overlapping in their projection: the gap between the lines.
  EXPECT_NEAR(segment_distance(o, x, 2, 0.5 * x + 0.3 * y, -x, 1), 0.3, 1e-15);
}

}  // namespace
}  // namespace hrad
