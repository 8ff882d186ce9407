// The scale series' scene family (experiments/scale_scene.h): deterministic text, a face
// count formula that matches what the importer loads, positive areas, a closed hall with the
// boxes inside it and standing on the floor or on each other, reflectances below 1 and lamps.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "experiments/scale_scene.h"
#include "scene/scene.h"
#include "util/check.h"

namespace hrad {
namespace {

// The scene written to a fresh folder and loaded as the command line would load it.
Scene write_and_load(const ScaleSceneParams& params) {
  std::string dir = ::testing::TempDir() + "/hrad_scale_scene_XXXXXX";
  HRAD_CHECK(mkdtemp(dir.data()) != nullptr);
  const std::string stem = dir + "/hall_" + std::to_string(params.boxes);
  std::ofstream(stem + ".mtl") << scale_scene_mtl();
  std::ofstream(stem + ".obj") << scale_scene_obj(params,
                                                  "hall_" + std::to_string(params.boxes) + ".mtl");
  Scene scene = load_scene(stem + ".obj");
  std::remove((stem + ".obj").c_str());
  std::remove((stem + ".mtl").c_str());
  rmdir(dir.c_str());
  return scene;
}

long count_faces(const std::string& obj) {
  long n = 0;
  for (size_t at = 0; (at = obj.find("\nf ", at)) != std::string::npos; ++at) ++n;
  return n;
}

// Box areas from the layout (millimetres to square metres): a top and four sides.
double box_area(const ScaleSceneBox& b) {
  const double sx = (b.hi[0] - b.lo[0]) * 1e-3, sy = (b.hi[1] - b.lo[1]) * 1e-3,
               sz = (b.hi[2] - b.lo[2]) * 1e-3;
  return sx * sz + 2 * sy * (sx + sz);
}

int64_t mm(double metres) { return std::llround(metres * 1000); }

TEST(ScaleScene, SameParametersSameText) {
  ScaleSceneParams p;
  p.boxes = 300;
  p.seed = 7;
  const std::string a = scale_scene_obj(p);
  EXPECT_EQ(a, scale_scene_obj(p));
  EXPECT_EQ(scale_scene_mtl(), scale_scene_mtl());
  p.seed = 8;
  const std::string b = scale_scene_obj(p);
  EXPECT_NE(a, b);
  // The seed moves the boxes, not the counts.
  EXPECT_EQ(count_faces(a), count_faces(b));
}

TEST(ScaleScene, FaceCountFormulaMatchesTheImport) {
  for (long boxes : {1L, 7L, 40L, 150L}) {
    SCOPED_TRACE(boxes);
    ScaleSceneParams p;
    p.boxes = boxes;
    const Scene scene = write_and_load(p);
    EXPECT_EQ(static_cast<long>(scene.faces.size()), scale_scene_faces(p));
    // Every face is a planar convex quad: one patch each, none split, nothing dropped.
    EXPECT_EQ(scene.patches.size(), scene.faces.size());
    EXPECT_TRUE(scene.warnings.empty()) << scene.warnings.front();
    for (const Face& f : scene.faces) EXPECT_GT(f.area, 0);
    for (const Patch& q : scene.patches) EXPECT_EQ(q.poly.n, 4);
  }
  // Larger ones by their text alone (the import of 10^5 faces takes seconds).
  ScaleSceneParams p;
  p.boxes = 15000;
  EXPECT_EQ(count_faces(scale_scene_obj(p)), scale_scene_faces(p));
}

TEST(ScaleScene, ParametersForAFaceCount) {
  for (long target : {300L, 1000L, 3000L, 10000L, 100000L, 1000000L}) {
    SCOPED_TRACE(target);
    const ScaleSceneParams p = scale_scene_params_for_faces(target, 3);
    EXPECT_EQ(p.seed, 3u);
    const long got = scale_scene_faces(p);
    EXPECT_LE(std::labs(got - target), std::max(10L, target / 200));
    for (long n : {p.boxes - 1, p.boxes + 1}) {
      if (n < 1) continue;
      ScaleSceneParams q = p;
      q.boxes = n;
      EXPECT_GE(std::labs(scale_scene_faces(q) - target), std::labs(got - target));
    }
  }
  EXPECT_THROW(scale_scene_params_for_faces(28), InputError);
  EXPECT_EQ(scale_scene_params_for_faces(29).boxes, 1);
  ScaleSceneParams none;
  none.boxes = 0;
  EXPECT_THROW(scale_scene_faces(none), InputError);
  EXPECT_THROW(scale_scene_obj(none), InputError);
}

// Closed: the hall's tiles face in and every directed edge of one is the reverse of exactly
// one edge of another (a watertight shell); the area is the hall's plus the boxes' (nothing
// missing, nothing extra); every box lies inside the hall, stands on the floor or on the top
// of the box below it, and no two boxes overlap.
TEST(ScaleScene, ClosedHallWithTheBoxesInsideAndStanding) {
  ScaleSceneParams p;
  p.boxes = 300;
  p.seed = 11;
  const ScaleSceneLayout L = scale_scene_layout(p);
  const Scene scene = write_and_load(p);
  const double W = L.width * 1e-3, D = L.depth * 1e-3, H = L.height * 1e-3;
  ASSERT_EQ(static_cast<long>(L.boxes.size()), p.boxes);
  EXPECT_EQ(L.width, L.cells_x * L.cell);
  EXPECT_EQ(L.depth, L.cells_z * L.cell);
  // The hall grows with n at about one box a cell, as near 3:2 as whole cells allow.
  EXPECT_GE(L.cells_x * L.cells_z, p.boxes - p.boxes / 6);
  EXPECT_LT(L.cells_x * L.cells_z, p.boxes - p.boxes / 6 + L.cells_z);
  EXPECT_NEAR(double(L.cells_x) / L.cells_z, 1.5, 0.3);

  const Vec3 middle(W / 2, H / 2, D / 2);
  std::map<std::tuple<int64_t, int64_t, int64_t, int64_t, int64_t, int64_t>, int> edges;
  double hall_area = 0, total_area = 0;
  for (const Face& f : scene.faces) {
    total_area += f.area;
    const std::string& m = scene.materials[f.material].name;
    const Polygon& poly = scene.patches[f.first_patch].poly;
    if (m.rfind("box_", 0) == 0) continue;
    hall_area += f.area;
    EXPECT_GT(poly.normal.dot(middle - poly.centroid), 0) << "a hall face facing out";
    for (int i = 0; i < 4; ++i) {
      const Vec3 &a = poly.v[i], &b = poly.v[(i + 1) % 4];
      ++edges[{mm(a.x()), mm(a.y()), mm(a.z()), mm(b.x()), mm(b.y()), mm(b.z())}];
    }
  }
  for (const auto& [e, count] : edges) {
    const auto [ax, ay, az, bx, by, bz] = e;
    EXPECT_EQ(count, 1);
    const auto reverse = edges.find({bx, by, bz, ax, ay, az});
    EXPECT_TRUE(reverse != edges.end() && reverse->second == 1)
        << "open edge " << ax << "," << ay << "," << az << " - " << bx << "," << by << "," << bz;
  }
  EXPECT_NEAR(hall_area, 2 * W * D + 2 * H * (W + D), 1e-9 * hall_area);
  double boxes_area = 0;
  for (const ScaleSceneBox& b : L.boxes) boxes_area += box_area(b);
  EXPECT_NEAR(total_area, hall_area + boxes_area, 1e-9 * total_area);
  EXPECT_EQ(scene.faces.size(), static_cast<size_t>(scale_scene_faces(p)));

  long stacked = 0, touching = 0;
  for (size_t i = 0; i < L.boxes.size(); ++i) {
    const ScaleSceneBox& b = L.boxes[i];
    for (int a = 0; a < 3; ++a) EXPECT_LT(b.lo[a], b.hi[a]);
    EXPECT_GE(b.lo[0], 0);
    EXPECT_GE(b.lo[2], 0);
    EXPECT_LE(b.hi[0], L.width);
    EXPECT_LE(b.hi[2], L.depth);
    EXPECT_LT(b.hi[1], L.height);  // clear of the ceiling
    if (b.below < 0) {
      EXPECT_EQ(b.lo[1], 0) << "box " << i << " off the floor";
    } else {
      ++stacked;
      ASSERT_LT(b.below, static_cast<long>(L.boxes.size()));
      const ScaleSceneBox& c = L.boxes[b.below];
      EXPECT_EQ(c.below, -1);
      EXPECT_EQ(b.lo[1], c.hi[1]) << "box " << i << " not on its carrier";
      EXPECT_TRUE(b.lo[0] >= c.lo[0] && b.hi[0] <= c.hi[0] && b.lo[2] >= c.lo[2] &&
                  b.hi[2] <= c.hi[2])
          << "box " << i << " overhangs its carrier";
    }
    for (size_t j = 0; j < i; ++j) {
      const ScaleSceneBox& o = L.boxes[j];
      bool apart = false;
      for (int a = 0; a < 3; ++a) apart = apart || b.hi[a] <= o.lo[a] || o.hi[a] <= b.lo[a];
      EXPECT_TRUE(apart) << "boxes " << j << " and " << i << " overlap";
      // Side by side along a common vertical edge (the touching pairs).
      if (b.lo[1] == 0 && o.lo[1] == 0 && b.lo[0] == o.hi[0] && b.lo[2] == o.hi[2]) ++touching;
    }
  }
  EXPECT_EQ(stacked, p.boxes / 6);
  EXPECT_GT(touching, 0);

  // The file's boxes are the layout's (every corner of the five faces a corner of the box, in
  // the layout's order, after the hall), and every box face faces out of its box.
  size_t face = scene.faces.size() - 5 * L.boxes.size();
  for (const ScaleSceneBox& b : L.boxes) {
    const Vec3 centre(0.5e-3 * (b.lo[0] + b.hi[0]), 0.5e-3 * (b.lo[1] + b.hi[1]),
                      0.5e-3 * (b.lo[2] + b.hi[2]));
    for (int k = 0; k < 5; ++k, ++face) {
      const Polygon& poly = scene.patches[scene.faces[face].first_patch].poly;
      EXPECT_GT(poly.normal.dot(poly.centroid - centre), 0);
      for (int i = 0; i < 4; ++i) {
        for (int a = 0; a < 3; ++a) {
          const int64_t c = mm(poly.v[i][a]);
          EXPECT_TRUE(c == b.lo[a] || c == b.hi[a]) << "face " << face << " axis " << a;
        }
      }
    }
  }
}

TEST(ScaleScene, ReflectancesBelowOneAndLampsOverhead) {
  ScaleSceneParams p;
  p.boxes = 150;
  const ScaleSceneLayout L = scale_scene_layout(p);
  const Scene scene = write_and_load(p);
  ASSERT_TRUE(scene.has_emitter());
  for (const Material& m : scene.materials) {
    SCOPED_TRACE(m.name);
    EXPECT_LT(m.rho.maxCoeff(), 1);
    EXPECT_GE(m.rho.minCoeff(), 0.25);
    EXPECT_EQ(m.Ke.maxCoeff() > 0, m.name == "lamp");
  }
  double emitting = 0;
  long lamps = 0;
  for (const Face& f : scene.faces) {
    if (scene.materials[f.material].Ke.maxCoeff() > 0) emitting += f.area, ++lamps;
  }
  EXPECT_EQ(lamps, L.lamps);
  EXPECT_GT(lamps, 0);
  EXPECT_NEAR(emitting, lamps * 1e-6 * L.cell * L.cell, 1e-9 * emitting);
  // Every ceiling cell within two cells of a lamp (Chebyshev), so that the floor around any
  // box is in a lamp's view or one bounce from it.
  std::vector<std::pair<long, long>> at;
  for (const Face& f : scene.faces) {
    if (scene.materials[f.material].name != "lamp") continue;
    const Vec3& c = scene.patches[f.first_patch].poly.centroid;
    EXPECT_EQ(mm(c.y()), L.height);
    at.emplace_back(mm(c.x()) / L.cell, mm(c.z()) / L.cell);
  }
  for (long i = 0; i < L.cells_x; ++i) {
    for (long j = 0; j < L.cells_z; ++j) {
      long nearest = L.cells_x + L.cells_z;
      for (const auto& [li, lj] : at) {
        nearest = std::min(nearest, std::max(std::labs(li - i), std::labs(lj - j)));
      }
      EXPECT_LE(nearest, 2) << "cell " << i << ", " << j;
    }
  }
}

}  // namespace
}  // namespace hrad
