// OBJ/MTL import: the Cornell Box, splitting, every input error and every warning.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "scene/scene.h"
#include "tests/scene/bad_input_cases.h"
#include "util/check.h"

namespace hrad {
namespace {

using testing::TempDir;

using testing::contains;

int count_containing(const std::vector<std::string>& v, const std::string& part) {
  int n = 0;
  for (const auto& s : v) n += contains(s, part);
  return n;
}

using testing::all;

Scene load_text(TempDir& dir, const std::string& obj, const std::string& mtl = testing::kGoodMtl,
                const ImportOptions& options = {}) {
  dir.write("test.mtl", mtl);
  return load_scene(dir.write("test.obj", obj), options);
}

// Coordinates in the OBJ are millimetres with one decimal; areas of 1e5 mm^2 summed in double
// carry a relative error near 1e-15, so 1e-12 relative is a safe bound.
constexpr double kAreaTol = 1e-12;

TEST(CornellBox, BuiltInHasTheShippedFacesAndMaterials) {
  const Scene s = load_scene("cornell");
  EXPECT_EQ(s.name, "cornell");
  // Light, floor, 4 ceiling pieces around the light, back, green, 2 red triangles, 5 faces of
  // each block.
  ASSERT_EQ(s.faces.size(), 20u);
  // The two red triangles stay triangles; every other face is a planar convex quad.
  ASSERT_EQ(s.patches.size(), 20u);
  int triangles = 0;
  for (const auto& p : s.patches) triangles += p.poly.n == 3;
  EXPECT_EQ(triangles, 2);
  EXPECT_TRUE(s.warnings.empty()) << all(s.warnings);
  ASSERT_EQ(s.materials.size(), 4u);
  EXPECT_EQ(s.faces[0].line, 12);  // the light's `f` line
  EXPECT_EQ(s.materials[s.faces[0].material].name, "light");

  // Only the light emits, E = pi * Ke.
  for (std::size_t f = 0; f < s.faces.size(); ++f) {
    const Patch& p = s.patches[s.faces[f].first_patch];
    if (f == 0) {
      EXPECT_NEAR(p.E[0], kPi * 17, 1e-12);
      EXPECT_NEAR(p.E[1], kPi * 12, 1e-12);
      EXPECT_NEAR(p.E[2], kPi * 4, 1e-12);
      EXPECT_LT(p.poly.normal.y(), -0.999);  // faces down into the box
    } else {
      EXPECT_EQ(p.E.maxCoeff(), 0) << "face " << f;
    }
  }
  EXPECT_TRUE(s.has_emitter());
  EXPECT_DOUBLE_EQ(s.patches[s.faces[1].first_patch].rho[0], 0.725);  // white floor

  // The light is 130 x 105 mm; the floor a trapezoid 559.2 deep with sides 552.8 and 549.6.
  EXPECT_NEAR(s.faces[0].area, 130.0 * 105.0, kAreaTol * 13650);
  const double floor = 559.2 * (552.8 + 549.6) / 2;
  EXPECT_NEAR(s.faces[1].area, floor, kAreaTol * floor);
  double sum = 0;
  for (const auto& f : s.faces) sum += f.area;
  EXPECT_NEAR(s.total_area(), sum, kAreaTol * sum);

  ASSERT_TRUE(s.camera.has_value());
  EXPECT_EQ(s.camera->from, Vec3(278, 273, -800));
  EXPECT_EQ(s.camera->at, Vec3(278, 273, 0));
  EXPECT_NEAR(s.camera->fov_deg, 2 * std::atan(12.5 / 35) * 180 / kPi, 1e-12);
  EXPECT_NEAR(s.camera->fov_deg, 39.3076, 1e-4);
  EXPECT_EQ(s.content_hash.size(), 16u);
}

TEST(CornellBox, FileAndBuiltInAreTheSameScene) {
  const std::string path = std::string(HRAD_SOURCE_DIR) + "/scenes/cornell_box.obj";
  const Scene file = load_scene(path);
  const Scene builtin = load_scene("cornell");
  EXPECT_EQ(file.name, path);
  EXPECT_EQ(file.content_hash, builtin.content_hash);
  EXPECT_FALSE(file.camera.has_value());
}

// The SPLASH-2 rooms are triangles and parallelograms: nothing to split. (They do draw
// warnings: a picture lying in the plane of its wall, a few crossing triangles in the
// furniture, and a reflectance of 1.)
TEST(Import, ShippedSplashScenesImportWithoutSplits) {
  for (const auto& [name, faces] :
       {std::pair<const char*, std::size_t>{"splash_room", 216}, {"splash_largeroom", 305}}) {
    const Scene s = load_scene(std::string(HRAD_SOURCE_DIR) + "/scenes/" + name + ".obj");
    EXPECT_EQ(s.faces.size(), faces) << name;
    EXPECT_EQ(s.patches.size(), faces) << name;
    EXPECT_TRUE(s.has_emitter()) << name;
    EXPECT_EQ(count_containing(s.warnings, "face split into"), 0) << all(s.warnings);
  }
}

TEST(Import, TextureAndNormalIndicesAndNegativeIndices) {
  TempDir dir;
  const Scene s = load_text(dir, std::string(testing::kHead) +
                                     "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"    // 7-10
                                     "v 0 0 1\nv 2 0 1\nv 2 2 1\nv 0 2 1\n"  // 11-14: v 5-8
                                     "f 1/1/1 2/2/1 3/3/1\nf 1//1 3//1 4//1\nf -4/1 -3/2 -2/3\n"
                                     "# a comment line\nf 5 7 8 # and one after a face\n");
  ASSERT_EQ(s.faces.size(), 4u);
  EXPECT_EQ(s.faces[0].line, 15);
  EXPECT_EQ(s.faces[3].line, 19);
  EXPECT_NEAR(s.faces[0].area, 0.5, 1e-15);
  EXPECT_NEAR(s.faces[2].area, 2, 1e-15);  // -4 -3 -2 is 5 6 7
  EXPECT_EQ(s.patches[s.faces[2].first_patch].poly.v[1], Vec3(2, 0, 1));
  EXPECT_NEAR(s.faces[3].area, 2, 1e-15);
  EXPECT_TRUE(s.warnings.empty()) << all(s.warnings);
  EXPECT_FALSE(s.has_emitter());
}

// The triangles of a split face must tile it: same total area, the face's orientation, each
// one non-degenerate, and the face keeps them as one result.
void expect_tiles(const Scene& s, int face, int triangles, double area, const Vec3& normal) {
  const Face& f = s.faces[face];
  ASSERT_EQ(f.num_patches, triangles);
  double sum = 0;
  for (int i = f.first_patch; i < f.first_patch + f.num_patches; ++i) {
    const Patch& p = s.patches[i];
    EXPECT_EQ(p.poly.n, 3);
    EXPECT_EQ(p.face, face);
    EXPECT_GT(p.poly.area, 0);
    EXPECT_GT(p.poly.normal.dot(normal), 0.99);
    sum += p.poly.area;
  }
  EXPECT_NEAR(sum, area, 1e-14);
  EXPECT_NEAR(f.area, area, 1e-14);
}

TEST(Import, SplitsPolygonsAndWarns) {
  TempDir dir;
  const Scene s =
      load_text(dir,
                "mtllib test.mtl\nusemtl white\n"
                // 3-7: convex pentagon (unit square with a roof point at (0.5, 1.5)), z = 0
                "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0.5 1.5 0\nv 0 1 0\nf 1 2 3 4 5\n"
                // 9-14: L-shaped hexagon, z = 5, area 3
                "v 0 0 5\nv 2 0 5\nv 2 1 5\nv 1 1 5\nv 1 2 5\nv 0 2 5\nf 6 7 8 9 10 11\n"
                // 16-19 (15 is the f above): dart (non-convex quad), z = 10, area 0.5
                "v 0 0 10\nv 2 0 10\nv 1 0.5 10\nv 1 2 10\n"
                "f 12 13 14 15\n"
                // 20-24: non-planar quad, one corner lifted 0.1 in z, z = 20
                "v 0 0 20\nv 1 0 20\nv 1 1 20.1\nv 0 1 20\nf 16 17 18 19\n");
  ASSERT_EQ(s.faces.size(), 4u);
  expect_tiles(s, 0, 3, 1.25, Vec3(0, 0, 1));
  expect_tiles(s, 1, 4, 3.0, Vec3(0, 0, 1));
  expect_tiles(s, 2, 2, 2.0 - 0.75, Vec3(0, 0, 1));
  ASSERT_EQ(s.faces[3].num_patches, 2);
  EXPECT_EQ(
      count_containing(s.warnings, "test.obj:8: face split into 3 triangles because it has 5"), 1)
      << all(s.warnings);
  EXPECT_EQ(count_containing(s.warnings, "test.obj:15: face split into 4 triangles"), 1);
  EXPECT_EQ(count_containing(s.warnings,
                             "test.obj:20: face split into 2 triangles because the "
                             "quad is not convex"),
            1)
      << all(s.warnings);
  EXPECT_EQ(count_containing(s.warnings,
                             "test.obj:25: face split into 2 triangles because the "
                             "quad is not planar"),
            1)
      << all(s.warnings);
  EXPECT_EQ(s.warnings.size(), 4u) << all(s.warnings);
}

TEST(Import, EveryBadInputNamesFileLineAndProblem) {
  for (const auto& c : testing::bad_inputs()) {
    TempDir dir;
    dir.write("test.mtl", c.mtl);
    const std::string obj = dir.write("test.obj", c.obj);
    try {
      load_scene(obj);
      ADD_FAILURE() << c.name << ": no error";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      const std::string where = dir.path() + "/" + c.file + ":" + std::to_string(c.line) + ":";
      EXPECT_TRUE(contains(msg, where)) << c.name << ": " << msg;
      EXPECT_TRUE(contains(msg, c.problem)) << c.name << ": " << msg;
    }
  }
}

TEST(Import, MissingFileNamesIt) {
  try {
    load_scene("/nonexistent/room.obj");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "/nonexistent/room.obj")) << e.what();
    EXPECT_TRUE(contains(e.what(), "No such file")) << e.what();
    EXPECT_TRUE(contains(e.what(), "cornell")) << e.what();  // suggests the built-in names
  }
}

TEST(Import, WarnsAboutHighReflectance) {
  TempDir dir;
  const Scene s = load_text(dir, std::string(testing::kHead) + "f 1 2 3 4\n",
                            "newmtl white\nKd 0.5 0.97 0.5\n");
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_TRUE(contains(s.warnings[0], "test.mtl:2:")) << s.warnings[0];
  EXPECT_TRUE(contains(s.warnings[0], "above 0.95")) << s.warnings[0];
}

// Two unit squares: the first in z = 0, the second given by its own four vertices.
std::string two_squares(const std::string& second) {
  return std::string(testing::kHead) + "f 1 2 3 4\n" + second + "f 5 6 7 8\n";
}

TEST(Import, WarnsWhenFacesPassThroughEachOther) {
  TempDir dir;
  // A vertical square through the middle of the floor square.
  const Scene s = load_text(dir, two_squares("v 0.5 -0.5 -0.5\nv 0.5 1.5 -0.5\nv 0.5 1.5 0.5\n"
                                             "v 0.5 -0.5 0.5\n"));
  ASSERT_EQ(s.warnings.size(), 1u) << all(s.warnings);
  EXPECT_TRUE(contains(s.warnings[0], "test.obj:7: face passes through the face at line 12"))
      << s.warnings[0];
  EXPECT_TRUE(contains(s.warnings[0], "leak"));
}

TEST(Import, WarnsWhenAFaceCrossesExactlyAlongADiagonal) {
  TempDir dir;
  // The vertical square's crossing with the floor square is the floor's diagonal, which is
  // only an internal edge of its two check triangles: it must still count as crossing.
  const Scene s = load_text(dir, two_squares("v -0.5 -0.5 -1\nv 1.5 1.5 -1\nv 1.5 1.5 1\n"
                                             "v -0.5 -0.5 1\n"));
  EXPECT_EQ(count_containing(s.warnings, "passes through"), 1) << all(s.warnings);
}

TEST(Import, TouchingFacesAreNotWarned) {
  TempDir dir;
  // A wall standing on the floor square's edge (shared edge), a wall standing inside it
  // (its bottom edge lies on the floor: a T-junction), one meeting it at a corner only, and a
  // coplanar neighbour sharing an edge.
  const Scene s =
      load_text(dir, std::string(testing::kHead) + "f 1 2 3 4\n" +
                         "v 0 0 1\nv 1 0 1\nf 1 2 6 5\n"  // shared edge
                         "v 0.2 0.5 0\nv 0.8 0.5 0\nv 0.8 0.5 1\nv 0.2 0.5 1\nf 7 8 9 10\n"  // T
                         "v 1 1 1\nv 2 1 1\nv 2 2 1\nf 3 11 12\n"  // corner
                         "v 2 0 0\nv 2 1 0\nf 2 14 15 3\n");       // coplanar neighbour
  ASSERT_EQ(s.faces.size(), 5u);
  EXPECT_TRUE(s.warnings.empty()) << all(s.warnings);
}

TEST(Import, WarnsAboutCoplanarOverlap) {
  TempDir dir;
  const Scene s = load_text(dir, two_squares("v 0.5 0.5 0\nv 1.5 0.5 0\nv 1.5 1.5 0\n"
                                             "v 0.5 1.5 0\n"));
  ASSERT_EQ(s.warnings.size(), 1u) << all(s.warnings);
  EXPECT_TRUE(contains(s.warnings[0], "test.obj:7: face overlaps the face at line 12"))
      << s.warnings[0];
}

// The same polygon with the same orientation (any starting vertex) is dropped, the first kept,
// with one warning counting them; its reverse is the back of a two-sided surface and is kept.
TEST(Import, DropsCoincidentDuplicatesAndKeepsTheReverse) {
  TempDir dir;
  const std::string obj =
      std::string(testing::kHead) + "f 1 2 3 4\nf 2 3 4 1\nf 4 3 2 1\nf 3 4 1 2\n";
  const Scene s = load_text(dir, obj);
  ASSERT_EQ(s.faces.size(), 2u) << all(s.warnings);
  EXPECT_EQ(s.faces[0].line, 7);
  EXPECT_EQ(s.faces[1].line, 9);  // the reverse: the same surface's back
  EXPECT_EQ(s.faces[1].side, 1);
  EXPECT_EQ(s.faces[1].input_face, s.faces[0].input_face);
  ASSERT_EQ(s.warnings.size(), 2u) << all(s.warnings);
  EXPECT_TRUE(contains(s.warnings[0], "test.obj:8: 2 coincident duplicate faces")) << s.warnings[0];
  EXPECT_TRUE(contains(s.warnings[0], "face at line 7")) << s.warnings[0];
  EXPECT_TRUE(contains(s.warnings[0], "--keep-duplicates")) << s.warnings[0];
  EXPECT_TRUE(contains(s.warnings[1], "test.obj:9: 1 face is the reverse of another face"))
      << s.warnings[1];

  ImportOptions keep;
  keep.keep_duplicates = true;
  const Scene k = load_text(dir, obj, testing::kGoodMtl, keep);
  ASSERT_EQ(k.faces.size(), 4u);
  EXPECT_EQ(count_containing(k.warnings, "coincides with the face at line 7"), 2) << all(k.warnings);
  EXPECT_EQ(count_containing(k.warnings, "1 face is the reverse of another face"), 1)
      << all(k.warnings);
  EXPECT_EQ(k.warnings.size(), 3u) << all(k.warnings);
}

TEST(Import, MaterialsAreTakenFromTheLibrary) {
  TempDir dir;
  const Scene s = load_text(dir, std::string(testing::kHead) + "f 1 2 3\nusemtl light\nf 1 3 4\n");
  ASSERT_EQ(s.patches.size(), 2u);
  EXPECT_EQ(s.materials[s.patches[0].material].name, "white");
  EXPECT_EQ(s.materials[s.patches[1].material].name, "light");
  EXPECT_EQ(s.patches[0].E.maxCoeff(), 0);
  EXPECT_NEAR(s.patches[1].E[0], kPi, 1e-15);
  EXPECT_NEAR(s.patches[1].rho[2], 0.5, 0);
  EXPECT_TRUE(s.has_emitter());
}

TEST(Scene, ContentHashFollowsGeometryAndMaterials) {
  TempDir dir;
  const std::string obj = std::string(testing::kHead) + "f 1 2 3 4\n";
  const std::string base = load_text(dir, obj).content_hash;
  EXPECT_EQ(load_text(dir, obj).content_hash, base);
  std::string moved = obj;
  moved.replace(moved.find("v 1 1 0"), 7, "v 1 1.5 0");
  EXPECT_NE(load_text(dir, moved).content_hash, base);
  EXPECT_NE(load_text(dir, obj, "newmtl white\nKd 0.5 0.5 0.6\n").content_hash, base);
  EXPECT_NE(load_text(dir, obj, "newmtl white\nKd 0.5 0.5 0.5\nKe 0 0 1\n").content_hash, base);
}

}  // namespace
}  // namespace hrad
