#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <array>
#include <cmath>
#include <optional>
#include <string>

#include "kernels/closed_forms.h"
#include "kernels/conditioning.h"
#include "scene/obj_import.h"
#include "scene/scene.h"
#include "solvers/energy_balance.h"
#include "solvers/flat.h"
#include "solvers/hierarchical.h"

namespace hrad {
namespace {

// Two unit squares facing each other at distance c, each its own face, both emitting E = 1
// with rho = 0: B = 1 on both, and each sends 1 - F_12 (Howell C-11) of its power out of the
// scene.
Scene facing_squares(double c) {
  Scene scene;
  scene.name = "facing squares";
  scene.materials.push_back({"light", RGB::Zero(), RGB::Constant(1 / kPi)});
  const Polygon polys[2] = {make_quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}),
                            make_quad({0, 0, c}, {0, 1, c}, {1, 1, c}, {1, 0, c})};
  for (int f = 0; f < 2; ++f) {
    scene.faces.push_back({f, 1, 0, 0, 0});
    scene.patches.push_back({polys[f], f, 0, RGB::Zero(), RGB::Ones()});
  }
  finish_scene(scene);
  return scene;
}

// A solution of B = 1 on every patch, split n x n into leaves, escaping `escaped` a face.
Solution uniform_solution(const Scene& scene, int n, double escaped) {
  Solution s;
  s.face_escaped.assign(scene.faces.size(), RGB::Constant(escaped));
  for (size_t p = 0; p < scene.patches.size(); ++p) {
    const Polygon& poly = scene.patches[p].poly;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const double s0 = double(i) / n, s1 = double(i + 1) / n, t0 = double(j) / n,
                     t1 = double(j + 1) / n;
        s.leaves.add(make_quad(poly.point(s0, t0), poly.point(s1, t0), poly.point(s1, t1),
                               poly.point(s0, t1)),
                     RGB::Ones(), static_cast<int32_t>(p), 1, i * n + j);
      }
    }
    s.power.emitted += RGB::Ones() * poly.area;
    s.power.escaped += RGB::Constant(escaped);
  }
  return s;
}

// The Monte Carlo estimate of what the geometry lets escape against the closed form, at a
// significance of 1e-3 (|z| < 3.29) for each of four separations (Bonferroni: 2.5e-4 each,
// |z| < 3.66) with the reported standard error.
TEST(EnergyBalance, GeometricEscapeOfFacingSquaresMatchesC11) {
  for (const double c : {0.1, 0.5, 1.0, 3.0}) {
    const Scene scene = facing_squares(c);
    const double exact = 2 * (1 - c11_parallel(1, 1, c));  // times 3 channels below
    EnergyBalanceOptions o;
    o.rays = 1 << 15;
    const EnergyBalance b = energy_balance(scene, uniform_solution(scene, 4, 0), o);
    const double se = b.standard_error[0];
    ASSERT_GT(se, 0);
    EXPECT_LT(se, 0.005 * 2);  // well below the 1% of the emission the check warns at
    EXPECT_LT(std::abs(b.geometric[0] - exact), 3.66 * se)
        << c << " " << b.geometric[0] << " " << exact;
    EXPECT_EQ(b.geometric[0], b.geometric[2]);  // the same rays for every channel
    EXPECT_NEAR((b.face_geometric[0] + b.face_geometric[1])[0], b.geometric[0], 1e-12);
  }
}

// The second square turned away (facing +z, out of the scene): what the first sends towards it,
// F_12 of its power, reaches a one-sided face's back, which absorbs it; the rest escapes, and
// all of the second's. Against C-11 at a significance of 1e-3 (|z| < 3.29), the standard error
// that of a binomial share over the first square's half of the rays (stratified sampling has
// at most that variance). Made two-sided (a back face of the same input face, its own patch),
// no back is reached and the light the twin receives is not lost.
TEST(EnergyBalance, BacksOfOneSidedFacesAbsorbWhatReachesThem) {
  const double c = 0.5, F = c11_parallel(1, 1, c);
  Scene scene = facing_squares(c);
  Polygon& away = scene.patches[1].poly;
  away = make_quad(away.v[0], away.v[3], away.v[2], away.v[1]);
  ASSERT_GT(away.normal.z(), 0);
  EnergyBalanceOptions o;
  o.rays = 1 << 15;
  const EnergyBalance b = energy_balance(scene, uniform_solution(scene, 4, 0), o);
  const double se = std::sqrt(F * (1 - F) / (b.rays / 2.0));
  EXPECT_LT(std::abs(b.back[0] - F), 3.29 * se) << b.back[0] << " " << F;
  EXPECT_NEAR(b.geometric[0] + b.back[0], 2.0, 1e-12);  // every ray escapes or meets a back
  EXPECT_GT(b.face_back[1][0], 0);
  EXPECT_EQ(b.face_back[0][0], 0);
  EXPECT_NEAR(b.departure, -2.0 * 3 / b.emitted.sum(), 1e-12);  // the solution lost nothing
  const std::string w = back_face_warning(scene, b);
  EXPECT_NE(w.find("reaches the backs of one-sided faces"), std::string::npos) << w;
  EXPECT_NE(w.find("most on faces 1 "), std::string::npos) << w;

  // Two-sided: face 2 is face 1's back, both of input face 1.
  Scene two = scene;
  two.faces[1].input_face = 1;
  two.faces.push_back(two.faces[1]);
  two.faces[2].first_patch = 2;
  two.faces[2].side = 1;
  two.patches.push_back(two.patches[1]);
  two.patches[2].face = 2;
  const Polygon& p = two.patches[1].poly;
  two.patches[2].poly = make_quad(p.v[0], p.v[3], p.v[2], p.v[1]);
  finish_scene(two);
  const EnergyBalance t = energy_balance(two, uniform_solution(two, 4, 0), o);
  EXPECT_EQ(t.back.sum(), 0.0);
  EXPECT_TRUE(back_face_warning(two, t).empty());
}

// A closed cube lets nothing escape: every ray hits a face, exactly 0 with error 0.
TEST(EnergyBalance, ClosedCubeLetsNothingEscape) {
  const Scene scene = load_scene("furnace");
  const EnergyBalance b = energy_balance(scene, uniform_solution(scene, 3, 0));
  EXPECT_GT(b.rays, 60000);
  EXPECT_EQ(b.geometric.sum(), 0.0);
  EXPECT_EQ(b.standard_error.sum(), 0.0);
  EXPECT_TRUE(energy_balance_warning(scene, b).empty());
}

// A solution that creates or loses power is named, with the face that does it; one within the
// 1% of the emission is not.
TEST(EnergyBalance, WarnsBeyondOnePercentNamingTheFace) {
  const Scene scene = load_scene("furnace");
  Solution s = uniform_solution(scene, 2, 0);
  const double emitted = s.power.emitted.sum();
  s.face_escaped[4] = RGB::Constant(-0.02 * emitted / 3);  // face 4 creates 2% of the emission
  s.power.escaped = s.face_escaped[4];
  const EnergyBalance created = energy_balance(scene, s);
  EXPECT_NEAR(created.departure, -0.02, 1e-12);
  const std::string w = energy_balance_warning(scene, created);
  EXPECT_NE(w.find("creates 2%"), std::string::npos) << w;
  EXPECT_NE(w.find("faces 4 gains 2%"), std::string::npos) << w;
  s.face_escaped[4] = RGB::Constant(0.009 * emitted / 3);
  s.power.escaped = s.face_escaped[4];
  EXPECT_TRUE(energy_balance_warning(scene, energy_balance(scene, s)).empty());
}

// The flat solution of the Cornell Box: the same balance, bit for bit, with one thread or two.
TEST(EnergyBalance, SameAnswerWithAnyNumberOfThreads) {
  const Scene scene = load_scene("cornell");
  FlatOptions fo;
  fo.subdiv = 2;
  const Solution s = solve_flat(scene, fo);
  EnergyBalance one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = energy_balance(scene, s);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = energy_balance(scene, s);
  }
  EXPECT_EQ(one.rays, two.rays);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(one.geometric[c], two.geometric[c]);
    EXPECT_EQ(one.standard_error[c], two.standard_error[c]);
  }
  EXPECT_GT(one.geometric.sum(), 0.2 * one.emitted.sum());  // the open front
}

// The faces' parts of the escaped power add up to it: flat (row sums) and hierarchical with
// and without clusters (the leaves' shooting sums), on the open Cornell Box, to the rounding
// of sums over some 10^4 links (1e-9 of the emission).
TEST(EnergyBalance, FacesEscapedAddUpToTheSolutionsEscaped) {
  const Scene scene = load_scene("cornell");
  std::vector<Solution> solutions;
  FlatOptions fo;
  fo.subdiv = 2;
  solutions.push_back(solve_flat(scene, fo));
  for (const char* mode : {"none", "oriented", "isotropic"}) {
    HierarchicalOptions ho;
    ho.clustering = parse_clustering(mode);
    ho.eps = 0.05;
    solutions.push_back(solve_hierarchical(scene, ho));
  }
  for (const Solution& s : solutions) {
    ASSERT_EQ(s.face_escaped.size(), scene.faces.size());
    RGB sum = RGB::Zero();
    for (const RGB& f : s.face_escaped) sum += f;
    EXPECT_NEAR(sum.sum(), s.power.escaped.sum(), 1e-9 * s.power.emitted.sum())
        << name_of(s.method);
    EXPECT_GT(s.power.escaped.sum(), 0.2 * s.power.emitted.sum())  // the open front
        << name_of(s.method);
  }
}

// A scene written as OBJ text quad by quad and imported from memory with its MTL.
struct ObjText {
  std::string obj = "mtllib m.mtl\n";
  int vertices = 0;
  void quad(const char* material, const std::array<Vec3, 4>& v) {
    for (const Vec3& p : v) {
      obj += "v " + std::to_string(p.x()) + " " + std::to_string(p.y()) + " " +
             std::to_string(p.z()) + "\n";
    }
    obj += std::string("usemtl ") + material + "\nf";
    for (int i = 1; i <= 4; ++i) obj += " " + std::to_string(vertices + i);
    obj += "\n";
    vertices += 4;
  }
  Scene import(const char* name, const std::string& mtl, bool two_sided) const {
    ImportOptions io;
    io.two_sided = two_sided;
    return import_obj(
        NamedText{name, obj},
        [&](const std::string&, std::string*) {
          return std::optional<NamedText>(NamedText{"m.mtl", mtl});
        },
        io);
  }
};

// RenderPark's cube in miniature: a closed room 10 m on a side with one black wall, lit by a
// 1 m square lamp hung 1 cm below the ceiling, every face two-sided (as MGF has it), so the
// lamp's back lights a bright spot on the ceiling that the lamp itself hides from the room.
// The links from that ceiling into the black wall carry the coarse elements' visible fraction
// (their rays miss the lamp), and the radiosity oracles, weighing a receiver by its
// reflectance, never refined links into a black one: its radiosity is 0 whatever they carry.
// The wall then absorbed more than reached it: 3.7% of the emission was created (the cube
// itself: 1.42%). Weighed at least by kMinReceiverWeight, the power balance holds to issue
// 13's 0.5%. The spot itself, where the oracles weighed a source by its mean alone and not
// also by its peak times the fraction a link may hide (Hierarchy::rho_B), still created
// 0.36-0.42% of the emission over seeds 1-6; with it the room loses 0.14-0.23% and creates
// none, so creating more than 0.1% fails too. Deterministic (same seed), so the margins are
// not a matter of noise.
Scene room_with_black_wall_and_hung_lamp() {
  ObjText text;
  const double L = 10;
  text.quad("white", {Vec3(0, 0, 0), Vec3(L, 0, 0), Vec3(L, L, 0), Vec3(0, L, 0)});  // floor, up
  text.quad("white",
            {Vec3(0, 0, L), Vec3(0, L, L), Vec3(L, L, L), Vec3(L, 0, L)});  // ceiling, down
  text.quad("black", {Vec3(0, 0, 0), Vec3(0, 0, L), Vec3(L, 0, L), Vec3(L, 0, 0)});  // y = 0
  text.quad("white", {Vec3(0, L, 0), Vec3(L, L, 0), Vec3(L, L, L), Vec3(0, L, L)});  // y = L
  text.quad("white", {Vec3(0, 0, 0), Vec3(0, L, 0), Vec3(0, L, L), Vec3(0, 0, L)});  // x = 0
  text.quad("white", {Vec3(L, 0, 0), Vec3(L, 0, L), Vec3(L, L, L), Vec3(L, L, 0)});  // x = L
  const double a = 4.5, b = 5.5, z = L - 0.01;
  text.quad("lamp", {Vec3(a, a, z), Vec3(a, b, z), Vec3(b, b, z), Vec3(b, a, z)});  // faces down
  const std::string mtl =
      "newmtl lamp\nKd 0 0 0\nKe 100 100 100\nnewmtl white\nKd 0.6 0.6 0.6\n"
      "newmtl black\nKd 0 0 0\n";
  return text.import("hung_lamp.obj", mtl, true);
}

TEST(EnergyBalance, BlackReceiversAbsorbNoMoreThanReachesThem) {
  const Scene scene = room_with_black_wall_and_hung_lamp();
  for (const char* mode : {"oriented", "none"}) {
    HierarchicalOptions o;
    o.clustering = parse_clustering(mode);
    const Solution s = solve_hierarchical(scene, o);
    const EnergyBalance b = energy_balance(scene, s);
    EXPECT_EQ(b.geometric.sum(), 0.0) << mode;  // closed
    EXPECT_LT(std::abs(b.departure), 0.005) << mode;
    EXPECT_GT(b.departure, -0.001) << mode;  // creates at most 0.1%
  }
}

// Lamps in housings under a ceiling, RenderPark's classroom in miniature: a closed room 10 m
// on a side and 4 m high, 16 housings 1.2 x 0.4 x 0.3 m open at the bottom (reflecting inner
// faces, a shell 1 cm outside them), each with a 1 m tube facing down 5 cm below its top,
// every face two-sided. The housings' inner faces, lit by the tubes, see the floor only
// through the openings. The first round judges every link by the emission alone, so it keeps
// the coarse links of the inner faces (they emit nothing); those whose 16 rays were all
// blocked carried nothing and were dropped for good, while the ones their rays found partly
// visible were judged again by the solved radiosity and split. The room lost 2.24% of the
// emission so (the classroom, two-sided: 2.8%; the same room written to an OBJ file, over
// seeds 1-3 of `hrad solve --two-sided`: 1.35-2.36%). Judged again after the first solve
// (Hierarchy::refine_again), those links are split where the oracle asks: the room loses
// 0.39% (the OBJ, seeds 1-3: 0.54%, 0.00%, -0.29%). Deterministic (same seed), so the margin
// is not a matter of noise.
Scene room_with_lamps_in_housings() {
  ObjText text;
  const auto quad = [&](const char* material, std::array<Vec3, 4> v, const Vec3& facing) {
    // Turned so that the normal (right-handed in the vertex order) points along facing.
    if ((v[1] - v[0]).cross(v[2] - v[0]).dot(facing) < 0) std::swap(v[1], v[3]);
    text.quad(material, v);
  };
  // The five faces of a box open at the bottom, their normals inward or outward.
  const auto open_box = [&](const char* material, const Vec3& lo, const Vec3& hi, bool inward) {
    const double s = inward ? -1 : 1;
    const double x0 = lo.x(), y0 = lo.y(), z0 = lo.z(), x1 = hi.x(), y1 = hi.y(), z1 = hi.z();
    quad(material, {Vec3(x0, y0, z1), Vec3(x1, y0, z1), Vec3(x1, y1, z1), Vec3(x0, y1, z1)},
         Vec3(0, 0, s));
    quad(material, {Vec3(x0, y0, z0), Vec3(x1, y0, z0), Vec3(x1, y0, z1), Vec3(x0, y0, z1)},
         Vec3(0, -s, 0));
    quad(material, {Vec3(x0, y1, z0), Vec3(x1, y1, z0), Vec3(x1, y1, z1), Vec3(x0, y1, z1)},
         Vec3(0, s, 0));
    quad(material, {Vec3(x0, y0, z0), Vec3(x0, y1, z0), Vec3(x0, y1, z1), Vec3(x0, y0, z1)},
         Vec3(-s, 0, 0));
    quad(material, {Vec3(x1, y0, z0), Vec3(x1, y1, z0), Vec3(x1, y1, z1), Vec3(x1, y0, z1)},
         Vec3(s, 0, 0));
  };
  const double L = 10, H = 4, t = 0.01;
  open_box("wall", Vec3(0, 0, 0), Vec3(L, L, H), true);  // walls and ceiling, facing in
  quad("wall", {Vec3(0, 0, 0), Vec3(L, 0, 0), Vec3(L, L, 0), Vec3(0, L, 0)}, Vec3(0, 0, 1));
  const int n = 4;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const Vec3 c(L * (i + 0.5) / n, L * (j + 0.5) / n, H - 0.05);
      const Vec3 half(0.6, 0.2, 0);
      open_box("reflector", c - half - Vec3(0, 0, 0.3), c + half, true);
      open_box("shell", c - half - Vec3(t, t, 0.3), c + half + Vec3(t, t, t), false);
      const double z = c.z() - 0.05;
      quad("lamp",
           {Vec3(c.x() - 0.5, c.y() - 0.03, z), Vec3(c.x() + 0.5, c.y() - 0.03, z),
            Vec3(c.x() + 0.5, c.y() + 0.03, z), Vec3(c.x() - 0.5, c.y() + 0.03, z)},
           Vec3(0, 0, -1));
    }
  }
  const std::string mtl =
      "newmtl wall\nKd 0.6 0.6 0.6\nnewmtl reflector\nKd 0.8 0.8 0.8\n"
      "newmtl shell\nKd 0.5 0.5 0.5\nnewmtl lamp\nKd 0 0 0\nKe 50 50 50\n";
  return text.import("housings.obj", mtl, true);
}

TEST(EnergyBalance, HiddenLinksOfTheFirstRoundAreJudgedAgain) {
  const Scene scene = room_with_lamps_in_housings();
  const Solution s = solve_hierarchical(scene, HierarchicalOptions{});
  const EnergyBalance b = energy_balance(scene, s);
  EXPECT_EQ(b.geometric.sum(), 0.0);  // closed
  EXPECT_LT(std::abs(b.departure), 0.01);
  const HierarchicalStats& st = s.hierarchical_stats();
  EXPECT_GT(st.hidden_links_split, 0u);
}

// Issue 11's target on the two furnished scenes of study f, closed boxes the geometry lets
// nothing escape from: at the defaults, conditioned, the hierarchical solution loses less than
// 1% of the emission (measured 0.45% on the hall, 0.60% on the partition); without
// conditioning it loses several times that (4.4%, 2.8%), which shows the check can tell.
// Part of what is lost reaches the backs of one-sided faces (the walls of the hall's boxes,
// from the floor under them, where the uncut floor's elements carry light): the check counts
// that apart (3.0% and 2.0% as given; 0 and 0.51% conditioned), so the loss
// asserted is the departure and the backs' share together, against twice the conditioned
// bound as given. Deterministic (same seed), so the margins are not a matter of noise.
TEST(EnergyBalance, FurnishedScenesKeepTheirPowerWhenConditioned) {
  for (const char* name : {"scenes/hall.obj", "scenes/studies/leak_t_junction.obj"}) {
    const Scene uncut = load_scene(std::string(HRAD_SOURCE_DIR) + "/" + name);
    Scene cut = uncut;
    conform_scene(cut);
    double departure[2] = {0, 0};
    for (int k = 0; k < 2; ++k) {
      const Scene& scene = k == 0 ? cut : uncut;
      const Solution s = solve_hierarchical(scene, HierarchicalOptions{});
      const EnergyBalance b = energy_balance(scene, s);
      // Closed: a ray or two may slip through a seam of the unconditioned hall (5.6e-11).
      EXPECT_LT(b.geometric.sum(), 1e-9 * b.emitted.sum()) << name << " " << k;
      departure[k] = b.departure + b.back.sum() / b.emitted.sum();
    }
    EXPECT_LT(std::abs(departure[0]), 0.01) << name << " conditioned";
    EXPECT_GT(departure[1], 0.02) << name << " as given";
  }
}

}  // namespace
}  // namespace hrad
