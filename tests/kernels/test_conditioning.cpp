// Scene conditioning (kernels/conditioning.h): cuts along contacts and crossings, and the pieces
// left out as hidden.
#include "kernels/conditioning.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <vector>

namespace hrad {
namespace {

// A scene of quads, each its own face, all of one white material.
Scene quads(const std::vector<std::array<Vec3, 4>>& faces) {
  Scene scene;
  scene.name = "test";
  scene.materials.push_back({"white", RGB::Constant(0.5), RGB::Zero()});
  for (const auto& q : faces) {
    const int f = static_cast<int>(scene.faces.size());
    scene.faces.push_back({f, 1, 0, 0, 0});
    scene.patches.push_back({make_quad(q[0], q[1], q[2], q[3]), f, 0, RGB::Constant(0.5), RGB::Zero()});
  }
  finish_scene(scene);
  return scene;
}

Scene conditioned(const Scene& before) {
  Scene s = before;
  conform_scene(s);
  return s;
}

// The floor z = 0 over [0, 10]^2, facing up.
std::array<Vec3, 4> floor10() { return {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(10, 10, 0), Vec3(0, 10, 0)}; }

// The faces of an axis-aligned box [x0, x1] x [y0, y1] x [0, h], facing out; with_bottom adds
// the bottom, facing down onto the floor.
std::vector<std::array<Vec3, 4>> box(double x0, double y0, double x1, double y1, double h, bool with_bottom) {
  std::vector<std::array<Vec3, 4>> f = {
      {Vec3(x0, y0, 0), Vec3(x1, y0, 0), Vec3(x1, y0, h), Vec3(x0, y0, h)},  // -y
      {Vec3(x1, y0, 0), Vec3(x1, y1, 0), Vec3(x1, y1, h), Vec3(x1, y0, h)},  // +x
      {Vec3(x1, y1, 0), Vec3(x0, y1, 0), Vec3(x0, y1, h), Vec3(x1, y1, h)},  // +y
      {Vec3(x0, y1, 0), Vec3(x0, y0, 0), Vec3(x0, y0, h), Vec3(x0, y1, h)},  // -x
      {Vec3(x0, y0, h), Vec3(x1, y0, h), Vec3(x1, y1, h), Vec3(x0, y1, h)},  // top
  };
  if (with_bottom) f.push_back({Vec3(x0, y0, 0), Vec3(x0, y1, 0), Vec3(x1, y1, 0), Vec3(x1, y0, 0)});
  return f;
}

double face_area(const Scene& s, int f) {
  double a = 0;
  for (int p = s.faces[f].first_patch; p < s.faces[f].first_patch + s.faces[f].num_patches; ++p) a += s.patches[p].poly.area;
  return a;
}

// Every piece a triangle or a strictly convex quad on its face's plane, facing the same way.
void expect_valid_pieces(const Scene& before, const Scene& after) {
  for (const Patch& p : after.patches) {
    ASSERT_TRUE(p.poly.n == 3 || p.poly.n == 4);
    const Polygon& original = before.patches[before.faces[p.face].first_patch].poly;
    EXPECT_GT(p.poly.normal.dot(original.normal), 1 - 1e-12);
    for (int k = 0; k < p.poly.n; ++k) {
      EXPECT_NEAR((p.poly.v[k] - original.centroid).dot(original.normal), 0, 1e-12);
      const Vec3 e0 = p.poly.v[(k + 1) % p.poly.n] - p.poly.v[k];
      const Vec3 e1 = p.poly.v[(k + 2) % p.poly.n] - p.poly.v[(k + 1) % p.poly.n];
      EXPECT_GT(e0.cross(e1).dot(p.poly.normal), 0) << "not strictly convex";
    }
  }
}

// The pieces kept and the area left out add up to each face's area, to rounding.
void expect_areas_add_up(const Scene& before, const Scene& after, const ConformReport& r) {
  for (size_t f = 0; f < before.faces.size(); ++f) {
    const double a = before.faces[f].area;
    EXPECT_NEAR(face_area(after, int(f)) + r.face_area_dropped[f], a, 1e-12 * a) << "face " << f;
    EXPECT_EQ(after.faces[f].area, face_area(after, int(f)));
  }
}

// Conditions the quads and checks what every conditioned scene must satisfy: valid pieces,
// and the pieces kept with the area left out adding up to each face.
struct Conditioned {
  Scene before, after;
  ConformReport report;
};
// Every quad cut out of a patch is about as long as wide (square_up in scene/cutting_cgal.cpp):
// a quad of midlines L >= W is cut into m = round(L / W) strips, which leaves each strip's
// ratio under 1.5 whichever way (L / W < 1.5 uncut; (m + 1/2) / m <= 1.25 or its inverse,
// m / (m - 1/2) <= 1.34, when cut), unless the strips would be smaller than kShapeMinArea of
// the scene's area.
void expect_square_pieces(const Scene& s, double area_before) {
  for (const Face& face : s.faces) {
    if (face.num_patches < 2) continue;
    for (int p = face.first_patch; p < face.first_patch + face.num_patches; ++p) {
      const Polygon& q = s.patches[static_cast<size_t>(p)].poly;
      if (q.n != 4) continue;
      const double along = (0.5 * (q.v[1] + q.v[2]) - 0.5 * (q.v[0] + q.v[3])).norm();
      const double across = (0.5 * (q.v[2] + q.v[3]) - 0.5 * (q.v[0] + q.v[1])).norm();
      const double ratio = std::max(along, across) / std::min(along, across);
      if (q.area < 1.5 * ratio * kShapeMinArea * area_before) continue;  // kept whole
      EXPECT_LT(ratio, 1.5 + 1e-12)
          << "patch " << p << " at " << q.centroid.transpose();
    }
  }
}

Conditioned condition_checked(const std::vector<std::array<Vec3, 4>>& faces) {
  Conditioned c{quads(faces), {}, {}};
  c.after = c.before;
  c.report = conform_scene(c.after);
  EXPECT_TRUE(c.after.conform.has_value());
  expect_valid_pieces(c.before, c.after);
  expect_areas_add_up(c.before, c.after, c.report);
  expect_square_pieces(c.after, c.report.area_before);
  return c;
}

// An open-bottomed box on a floor: the floor is cut along the box's walls, and the part under
// the box (which sees only the backs of the walls) is left out: exactly the footprint.
TEST(Conform, BoxOnFloorDropsTheFootprint) {
  std::vector<std::array<Vec3, 4>> f = {floor10()};
  for (const auto& q : box(3, 4, 5.5, 7, 2, false)) f.push_back(q);
  const auto [before, s, r] = condition_checked(f);
  EXPECT_EQ(r.faces_cut, 1u);
  EXPECT_EQ(r.segments, 4u);
  EXPECT_NEAR(r.face_area_dropped[0], 2.5 * 3, 1e-12 * 7.5);
  EXPECT_EQ(r.area_dropped, r.face_area_dropped[0]);
  EXPECT_EQ(r.faces_dropped, 0u);
  // No piece of the floor left reaches under the box.
  for (int p = s.faces[0].first_patch; p < s.faces[0].first_patch + s.faces[0].num_patches; ++p) {
    const Vec3& c = s.patches[p].poly.centroid;
    EXPECT_FALSE(c.x() > 3 && c.x() < 5.5 && c.y() > 4 && c.y() < 7) << c.transpose();
  }
  // The box's own faces are neither cut nor dropped.
  for (int k = 1; k <= 5; ++k) EXPECT_EQ(s.faces[k].num_patches, 1);
}

// A closed box (with a bottom facing down onto the floor): the floor loses exactly the
// footprint, and the bottom, which faces the floor's back, is left out whole.
TEST(Conform, ClosedBoxOnFloorDropsExactlyItsFootprint) {
  std::vector<std::array<Vec3, 4>> f = {floor10()};
  for (const auto& q : box(1.25, 2.5, 4.75, 3.5, 1, true)) f.push_back(q);
  const auto [before, s, r] = condition_checked(f);
  const double footprint = 3.5 * 1.0;
  EXPECT_NEAR(r.face_area_dropped[0], footprint, 1e-12 * footprint);
  EXPECT_NEAR(r.face_area_dropped[6], footprint, 1e-12 * footprint);
  EXPECT_EQ(s.faces[6].num_patches, 0);
  EXPECT_EQ(r.faces_dropped, 1u);
}

// A wall standing on the middle of a floor, its top ending on the middle of a ceiling (a
// T-junction at both ends), seen from both sides: floor and ceiling are cut along it, nothing
// is left out.
TEST(Conform, TWallCutsFloorAndCeiling) {
  const std::vector<std::array<Vec3, 4>> f = {
      floor10(),
      {Vec3(0, 0, 3), Vec3(0, 10, 3), Vec3(10, 10, 3), Vec3(10, 0, 3)},  // ceiling, facing down
      {Vec3(4, 2, 0), Vec3(4, 8, 0), Vec3(4, 8, 3), Vec3(4, 2, 3)},      // wall, one side
      {Vec3(4, 8, 0), Vec3(4, 2, 0), Vec3(4, 2, 3), Vec3(4, 8, 3)},      // and its other side
  };
  const auto [before, s, r] = condition_checked(f);
  EXPECT_EQ(r.faces_cut, 2u);
  EXPECT_EQ(r.pieces_dropped, 0u);
  EXPECT_EQ(r.area_dropped, 0.0);
  EXPECT_GT(s.faces[0].num_patches, 1);
  EXPECT_GT(s.faces[1].num_patches, 1);
  EXPECT_EQ(s.faces[2].num_patches, 1);
  // The wall's foot x = 4, y in [2, 8] is an edge of floor pieces on both sides.
  for (int p = s.faces[0].first_patch; p < s.faces[0].first_patch + s.faces[0].num_patches; ++p) {
    const Polygon& q = s.patches[p].poly;
    bool left = false, right = false;
    for (int k = 0; k < q.n; ++k) {
      left = left || q.v[k].x() < 4;
      right = right || q.v[k].x() > 4;
    }
    EXPECT_FALSE(left && right && q.centroid.y() > 2 && q.centroid.y() < 8) << "a piece straddles the wall";
  }
}

// Two faces passing through each other: each is cut along the crossing, nothing left out.
TEST(Conform, CrossingFacesCutEachOther) {
  const std::vector<std::array<Vec3, 4>> f = {
      {Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(4, 4, 0), Vec3(0, 4, 0)},
      {Vec3(1, 1, -1), Vec3(3, 3, -1), Vec3(3, 3, 1), Vec3(1, 1, 1)},
  };
  const auto [before, s, r] = condition_checked(f);
  EXPECT_EQ(r.faces_cut, 2u);
  EXPECT_EQ(r.segments, 2u);
  EXPECT_EQ(r.pieces_dropped, 0u);
  // The upright quad, above and below z = 0: two pieces of 2 sqrt(2) x 1, each squared up
  // into three strips (square_up in scene/cutting_cgal.cpp).
  EXPECT_EQ(s.faces[1].num_patches, 6);
}

// A rug on a floor, coplanar and facing the same way: the floor is cut along the rug's
// outline, and its piece under the rug is left out (covered), exactly the rug's area; the rug
// stays. Kept, both would take the light that reaches the rug, each by its own links: the
// SPLASH room's picture on its back wall made the room create 4.6% of its emission.
TEST(Conform, CoplanarOverlapCutsAlongTheOutlineAndDropsTheCoveredPiece) {
  const std::vector<std::array<Vec3, 4>> f = {
      floor10(), {Vec3(2, 2, 0), Vec3(5, 2, 0), Vec3(5, 6, 0), Vec3(2, 6, 0)}};
  const auto [before, s, r] = condition_checked(f);
  EXPECT_EQ(r.faces_cut, 1u);
  EXPECT_EQ(r.segments, 4u);
  EXPECT_EQ(r.pieces_dropped, 1u);
  EXPECT_NEAR(r.area_dropped, 12, 1e-12 * 12);
  EXPECT_EQ(s.faces[1].num_patches, 1);
  EXPECT_NEAR(s.patches[s.faces[1].first_patch].poly.area, 12, 1e-12 * 12);
  for (int p = s.faces[0].first_patch; p < s.faces[0].first_patch + s.faces[0].num_patches; ++p) {
    const Vec3& c = s.patches[p].poly.centroid;
    EXPECT_FALSE(c.x() > 2 && c.x() < 5 && c.y() > 2 && c.y() < 6) << "a floor piece under the rug";
  }
}

// Faces that only share edges (a closed cube) are left as they are; conditioning twice gives
// the same scene, bit for bit.
TEST(Conform, TouchingAlongEdgesIsNoContactAndTheResultIsDeterministic) {
  Scene cube = load_scene("furnace");
  const std::string hash = cube.content_hash;
  const ConformReport r = conform_scene(cube);
  EXPECT_EQ(r.segments, 0u);
  EXPECT_EQ(r.pieces_dropped, 0u);
  EXPECT_EQ(cube.content_hash, hash);
  Scene a = load_scene("cornell"), b = load_scene("cornell");
  conform_scene(a);
  conform_scene(b);
  EXPECT_EQ(a.content_hash, b.content_hash);
  EXPECT_NE(a.content_hash, load_scene("cornell").content_hash);
}

// Cutting alone: every face's pieces add up to its area to 1e-12 relative, on the Cornell Box
// and on a floor crossed by boxes at awkward (non-representable) positions.
TEST(Conform, PiecesAddUpToTheFaceArea) {
  std::vector<std::array<Vec3, 4>> f = {floor10()};
  for (const auto& q : box(0.1, 0.2, 3.3, 1.7, 0.3, false)) f.push_back(q);
  for (const auto& q : box(2.9, 1.1, 6.1, 4.7, 0.7, true)) f.push_back(q);  // overlaps the first
  for (const Scene& before : {quads(f), load_scene("cornell")}) {
    Scene s = before;
    ConformReport r;
    const std::vector<HiddenTest> tests = cut_along_contacts(s, r);
    ASSERT_EQ(tests.size(), s.patches.size());
    EXPECT_GT(r.patches_cut, 0u);
    for (size_t k = 0; k < s.faces.size(); ++k) {
      const double a = before.faces[k].area;
      EXPECT_NEAR(s.faces[k].area, a, 1e-12 * a) << before.name << " face " << k;
    }
    expect_valid_pieces(before, s);
  }
}

// An emitter is never left out, even where it faces only backs; a two-sided surface (two faces
// back to back) standing in a room keeps both sides.
TEST(Conform, EmittersAndTwoSidedSurfacesStay) {
  std::vector<std::array<Vec3, 4>> f = {floor10()};
  for (const auto& q : box(3, 3, 6, 6, 2, false)) f.push_back(q);
  f.push_back({Vec3(1, 1, 0), Vec3(2, 1, 0), Vec3(2, 2, 0), Vec3(1, 2, 0)});  // a rug
  f.push_back({Vec3(8, 1, 0), Vec3(8, 9, 0), Vec3(8, 9, 2), Vec3(8, 1, 2)});  // a partition
  f.push_back({Vec3(8, 9, 0), Vec3(8, 1, 0), Vec3(8, 1, 2), Vec3(8, 9, 2)});  // its other side
  Scene before = quads(f);
  before.materials.push_back({"lamp", RGB::Zero(), RGB::Constant(1)});
  before.faces[0].material = 1;  // the floor emits: its part under the box stays
  for (int p = 0; p < before.faces[0].num_patches; ++p) {
    before.patches[static_cast<size_t>(before.faces[0].first_patch + p)].E = RGB::Constant(kPi);
  }
  finish_scene(before);
  Scene s = before;
  const ConformReport r = conform_scene(s);
  EXPECT_GT(r.segments, 0u);
  EXPECT_EQ(r.pieces_dropped, 0u);
  EXPECT_NEAR(s.faces[0].area, 100, 1e-12 * 100);
  EXPECT_EQ(s.faces[7].num_patches, 1);
  EXPECT_EQ(s.faces[8].num_patches, 1);
}

// The same pieces, bit for bit, on one thread and on two.
TEST(Conform, SameSceneOnAnyNumberOfThreads) {
  std::vector<std::array<Vec3, 4>> f = {floor10()};
  for (int i = 0; i < 4; ++i) {
    for (const auto& q : box(0.5 + 2.3 * i, 1.1 + 1.7 * i, 1.9 + 2.3 * i, 2.6 + 1.7 * i, 1.3, i % 2 == 0)) {
      f.push_back(q);
    }
  }
  const Scene before = quads(f);
  std::string hash[2];
  for (int threads = 1; threads <= 2; ++threads) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                    static_cast<size_t>(threads));
    hash[threads - 1] = conditioned(before).content_hash;
  }
  EXPECT_EQ(hash[0], hash[1]);
  EXPECT_NE(hash[0], before.content_hash);
}

// A wall standing a hair (1e-9, far below the contact tolerance) inside the floor's edge, and a
// neighbour whose shared edge misses this face's by a rounding: no sliver is cut along either.
TEST(Conform, NoSliverAlongAnEdgeThatMissesByARounding) {
  const std::vector<std::array<Vec3, 4>> f = {
      floor10(),
      {Vec3(1e-9, 10, 0), Vec3(1e-9, 0, 0), Vec3(1e-9, 0, 3), Vec3(1e-9, 10, 3)},  // wall, x ~ 0
      {Vec3(10, 0, 0), Vec3(10, 10, 0), Vec3(10, 10, 3), Vec3(10, 0, 3)},         // wall, x = 10
      {Vec3(0, 10 + 3e-13, 0), Vec3(10, 10 - 2e-13, 0), Vec3(10, 12, 0), Vec3(0, 12, 0)},
  };
  const Scene before = quads(f);
  Scene s = before;
  const ConformReport r = conform_scene(s);
  EXPECT_EQ(r.segments, 0u);
  EXPECT_EQ(s.patches.size(), before.patches.size());
  EXPECT_EQ(s.content_hash, before.content_hash);
}

}  // namespace
}  // namespace hrad
