// The face builder both importers share: near-planar quads made planar once, two-sided
// surfaces, object groups, the random-orientation warning.
#include <gtest/gtest.h>

#include <limits>
#include <sstream>
#include <string>

#include "util/check.h"
#include "scene/face_builder.h"
#include "scene/scene.h"
#include "tests/scene/bad_input_cases.h"

namespace hrad {
namespace {

using testing::TempDir;

using testing::contains;

using testing::all;

Scene load_obj(TempDir& dir, const std::string& obj, const ImportOptions& options = {}) {
  dir.write("test.mtl", testing::kGoodMtl);
  return load_scene(dir.write("test.obj", obj), options);
}

// The largest distance of a patch's vertex from the patch's own plane (as the kernels compute it
// from the vertices), in units of the rounding of the coordinates: the double epsilon times
// the largest coordinate of the patch. A projected quad keeps a few of those, from rounding the
// projection and the recomputed normal; a quad never made planar is 1e6 of them off.
double worst_off_plane(const Scene& s) {
  double worst = 0;
  for (const auto& p : s.patches) {
    double scale = 0;
    for (int k = 0; k < p.poly.n; ++k) scale = std::max(scale, p.poly.v[k].cwiseAbs().maxCoeff());
    for (int k = 0; k < p.poly.n; ++k) {
      const double off = std::abs((p.poly.v[k] - p.poly.centroid).dot(p.poly.normal));
      worst = std::max(worst, off / (std::numeric_limits<double>::epsilon() * scale));
    }
  }
  return worst;
}

constexpr double kOnPlane = 8;  // roundings of the coordinates

// Two edge-sharing quads of a real office scene about 1e-8 (relative) off planar crashed the
// point-to-polygon kernel; after import they are planar to rounding (4e-15 of their size:
// coordinates near 3 on quads of size 0.15), still quads.
TEST(FaceBuilder, NearPlanarReproducerIsMadePlanar) {
  const Scene s = load_scene(std::string(HRAD_SOURCE_DIR) +
                             "/tests/data/reproducers/near_planar_crash.obj");
  ASSERT_EQ(s.patches.size(), 3u);
  for (const auto& p : s.patches) EXPECT_EQ(p.poly.n, 4);
  EXPECT_LT(worst_off_plane(s), kOnPlane);
  ASSERT_EQ(s.warnings.size(), 1u) << all(s.warnings);
  EXPECT_TRUE(contains(s.warnings[0], "2 near-planar quads were projected")) << s.warnings[0];
}

std::string quad_lifted(double dz) {
  std::ostringstream s;
  s.precision(17);
  s << "mtllib test.mtl\nusemtl white\nv 0 0 0\nv 1 0 0\nv 1 1 " << dz << "\nv 0 1 0\nf 1 2 3 4\n";
  return s.str();
}

TEST(FaceBuilder, QuadWithinTheToleranceIsProjectedOnce) {
  TempDir dir;
  // One vertex 1e-7 up (7e-8 of the size): the best-fit plane passes the vertices alternately
  // dz/4 above and below, so each moves dz/4, 1.8e-8 of the size.
  const Scene s = load_obj(dir, quad_lifted(1e-7));
  ASSERT_EQ(s.patches.size(), 1u);
  EXPECT_EQ(s.patches[0].poly.n, 4);
  EXPECT_LT(worst_off_plane(s), kOnPlane);
  ASSERT_EQ(s.warnings.size(), 1u) << all(s.warnings);
  EXPECT_TRUE(contains(s.warnings[0], "test.obj:7: 1 near-planar quad was projected"))
      << s.warnings[0];
  EXPECT_TRUE(contains(s.warnings[0], "1.76777e-08")) << s.warnings[0];
  for (int k = 0; k < 4; ++k) {
    const double moved = std::abs(s.patches[0].poly.v[k].z() - (k == 2 ? 1e-7 : 0));
    EXPECT_NEAR(moved, 0.25e-7, 1e-15);
  }
  // Below 1e-9 of the size a move is not worth a warning (but the quad is still made planar).
  const Scene tiny = load_obj(dir, quad_lifted(1e-12));
  EXPECT_TRUE(tiny.warnings.empty()) << all(tiny.warnings);
  EXPECT_LT(worst_off_plane(tiny), kOnPlane);
  // Beyond the tolerance the quad is cut into triangles, as before.
  const Scene bent = load_obj(dir, quad_lifted(1e-3));
  EXPECT_EQ(bent.patches.size(), 2u);
  EXPECT_TRUE(contains(all(bent.warnings), "the quad is not planar")) << all(bent.warnings);
}

// A closed box of side 2, each wall cut into 2 x 2 quads facing inward; flip: walls whose
// quads face outward.
std::string box(int flipped_walls) {
  std::ostringstream s;
  s << "mtllib test.mtl\nusemtl white\n";
  int nv = 0;
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const int wall = 2 * axis + side;
      const bool flip = wall < flipped_walls;
      for (int a = 0; a < 2; ++a) {
        for (int b = 0; b < 2; ++b) {
          Vec3 q[4];
          const double u[4] = {0, 1, 1, 0}, w[4] = {0, 0, 1, 1};
          for (int k = 0; k < 4; ++k) {
            Vec3 p;
            p[axis] = 2.0 * side;
            p[(axis + 1) % 3] = a + u[k];
            p[(axis + 2) % 3] = b + w[k];
            q[k] = p;
          }
          // (axis+1, axis+2) counter-clockwise faces +axis: inward on side 0.
          const bool inward_order = side == 0;
          for (int k = 0; k < 4; ++k) s << "v " << q[k].x() << " " << q[k].y() << " " << q[k].z() << "\n";
          const bool forward = inward_order != flip;
          if (forward) {
            s << "f " << nv + 1 << " " << nv + 2 << " " << nv + 3 << " " << nv + 4 << "\n";
          } else {
            s << "f " << nv + 4 << " " << nv + 3 << " " << nv + 2 << " " << nv + 1 << "\n";
          }
          nv += 4;
        }
      }
    }
  }
  return s.str();
}

TEST(FaceBuilder, RandomOrientationIsWarnedAboutWithTheFix) {
  TempDir dir;
  const Scene good = load_obj(dir, box(0));
  ASSERT_EQ(good.faces.size(), 24u);
  for (const auto& p : good.patches) EXPECT_GT((Vec3(1, 1, 1) - p.poly.centroid).dot(p.poly.normal), 0);
  EXPECT_TRUE(good.warnings.empty()) << all(good.warnings);
  const Scene bad = load_obj(dir, box(3));
  ASSERT_EQ(bad.warnings.size(), 1u) << all(bad.warnings);
  EXPECT_TRUE(contains(bad.warnings[0], "oriented at random")) << bad.warnings[0];
  EXPECT_TRUE(contains(bad.warnings[0], "12 of 24")) << bad.warnings[0];
  EXPECT_TRUE(contains(bad.warnings[0], "--two-sided")) << bad.warnings[0];
  // One wall out of six (17%) is below the threshold of 20%: a scene may have a few.
  EXPECT_TRUE(load_obj(dir, box(1)).warnings.empty());
  ImportOptions two;
  two.two_sided = true;
  const Scene fixed = load_obj(dir, box(3), two);
  EXPECT_EQ(fixed.faces.size(), 48u);
  EXPECT_TRUE(fixed.warnings.empty()) << all(fixed.warnings);
}

// --two-sided: each OBJ face is a front and a back face, reported per face and side.
TEST(FaceBuilder, TwoSidedFacesComeInPairs) {
  TempDir dir;
  ImportOptions two;
  two.two_sided = true;
  const Scene s = load_obj(dir, std::string(testing::kHead) + "f 1 2 3 4\nusemtl light\nf 1 2 3\n", two);
  ASSERT_EQ(s.faces.size(), 4u);
  for (int f = 0; f < 4; ++f) {
    EXPECT_EQ(s.faces[f].input_face, f / 2);
    EXPECT_EQ(s.faces[f].side, f % 2);
    EXPECT_EQ(s.faces[f].line, 7 + (f / 2) * 2);
  }
  EXPECT_NEAR(s.patches[s.faces[1].first_patch].poly.normal.z(), -1, 0);
  EXPECT_EQ(s.patches[s.faces[3].first_patch].E[0], s.patches[s.faces[2].first_patch].E[0]);
  ImportOptions both = two;
  both.one_sided = true;
  EXPECT_THROW(load_obj(dir, std::string(testing::kHead) + "f 1 2 3\n", both), InputError);
}

TEST(FaceBuilder, ObjGroupsAreKept) {
  TempDir dir;
  const Scene s = load_obj(dir, std::string(testing::kHead) +
                                    "f 1 2 3\no chair\nf 1 3 4\ng leg front\nf 2 3 4\no chair\nf 1 2 4\n");
  ASSERT_EQ(s.groups.size(), 2u);
  EXPECT_EQ(s.groups[0].name, "chair");
  EXPECT_EQ(s.groups[1].name, "leg front");
  ASSERT_EQ(s.faces.size(), 4u);
  EXPECT_EQ(s.faces[0].group, -1);
  EXPECT_EQ(s.faces[1].group, 0);
  EXPECT_EQ(s.faces[2].group, 1);
  EXPECT_EQ(s.faces[3].group, 0);
}

}  // namespace
}  // namespace hrad
