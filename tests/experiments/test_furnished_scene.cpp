// The furnished-room generator (experiments/furnished_scene.h): deterministic text, face counts
// near the target, reversed twins, materials at the reflectance bound, range checks, a closed
// room, and a scene the importer loads with every face written and a light.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "experiments/furnished_scene.h"
#include "scene/scene.h"
#include "util/check.h"

namespace hrad {
namespace {

std::vector<std::string> lines_starting(const std::string& text, const std::string& prefix) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) {
    if (l.rfind(prefix, 0) == 0) out.push_back(l.substr(prefix.size()));
  }
  return out;
}

std::vector<long> indices(const std::string& face) {
  std::vector<long> v;
  std::istringstream in(face);
  for (long i; in >> i;) v.push_back(i);
  return v;
}

// The scene written to a fresh folder and loaded as the command line would load it.
Scene write_and_load(const FurnishedSceneParams& p) {
  std::string dir = ::testing::TempDir() + "/hrad_furnished_scene_XXXXXX";
  HRAD_CHECK(mkdtemp(dir.data()) != nullptr);
  const std::string stem = dir + "/furnished";
  std::ofstream(stem + ".mtl") << furnished_scene_mtl(p);
  std::ofstream(stem + ".obj") << furnished_scene_obj(p, "furnished.mtl");
  Scene scene = load_scene(stem + ".obj");
  std::remove((stem + ".obj").c_str());
  std::remove((stem + ".mtl").c_str());
  rmdir(dir.c_str());
  return scene;
}

TEST(FurnishedScene, SameParametersSameText) {
  FurnishedSceneParams p;
  p.faces = 2000;
  p.seed = 7;
  const std::string obj = furnished_scene_obj(p), mtl = furnished_scene_mtl(p);
  EXPECT_EQ(obj, furnished_scene_obj(p));
  EXPECT_EQ(mtl, furnished_scene_mtl(p));
  EXPECT_NE(obj.find("mtllib furnished.mtl\n"), std::string::npos);
  p.seed = 8;
  EXPECT_NE(obj, furnished_scene_obj(p));
  EXPECT_NE(mtl, furnished_scene_mtl(p));
}

TEST(FurnishedScene, FaceCountNearTheTarget) {
  for (long target : {100L, 1000L, 3000L, 30000L}) {
    for (bool two_sided : {true, false}) {
      for (uint64_t seed : {1u, 2u, 3u}) {
        SCOPED_TRACE(std::to_string(target) + (two_sided ? " two-sided" : " one-sided") +
                     ", seed " + std::to_string(seed));
        FurnishedSceneParams p;
        p.faces = target, p.seed = seed, p.two_sided = two_sided;
        const long n = static_cast<long>(lines_starting(furnished_scene_obj(p), "f ").size());
        EXPECT_GE(n, 0.85 * target);
        EXPECT_LE(n, 1.15 * target);
      }
    }
  }
}

TEST(FurnishedScene, TwoSidedFacesComeWithTheirReversedTwin) {
  FurnishedSceneParams p;
  p.faces = 3000;
  const std::vector<std::string> faces = lines_starting(furnished_scene_obj(p), "f ");
  ASSERT_EQ(faces.size() % 2, 0u);
  for (size_t k = 0; k < faces.size(); k += 2) {
    std::vector<long> back = indices(faces[k + 1]);
    ASSERT_GE(back.size(), 3u);
    std::reverse(back.begin(), back.end());
    EXPECT_EQ(indices(faces[k]), back) << "face " << k << ": " << faces[k];
  }
  // One-sided: no face is the reverse of another.
  p.two_sided = false;
  std::set<std::vector<long>> seen;
  for (const std::string& f : lines_starting(furnished_scene_obj(p), "f ")) seen.insert(indices(f));
  for (std::vector<long> f : seen) {
    std::reverse(f.begin(), f.end());
    EXPECT_EQ(seen.count(f), 0u);
  }
}

TEST(FurnishedScene, MaterialsReachTheReflectanceBound) {
  for (double R : {0.999999, 0.9, 1.0}) {
    SCOPED_TRACE(R);
    FurnishedSceneParams p;
    p.max_reflectance = R;
    p.seed = 5;
    const std::string mtl = furnished_scene_mtl(p);
    const std::vector<std::string> names = lines_starting(mtl, "newmtl ");
    const std::vector<std::string> kd = lines_starting(mtl, "Kd "), ke = lines_starting(mtl, "Ke ");
    ASSERT_EQ(names.size(), kd.size());
    EXPECT_GE(names.size(), 7u);  // 6 to 10, and the light
    EXPECT_LE(names.size(), 11u);
    ASSERT_EQ(ke.size(), 1u);
    int at_bound = 0;
    for (size_t m = 0; m < names.size(); ++m) {
      std::istringstream in(kd[m]);
      std::array<double, 3> c;
      in >> c[0] >> c[1] >> c[2];
      if (names[m] == "light") {
        EXPECT_EQ(c, (std::array<double, 3>{0, 0, 0}));
        continue;
      }
      for (double x : c) {
        EXPECT_GE(x, 0.05);
        EXPECT_LE(x, R);
      }
      at_bound += c[0] == R && c[1] == R && c[2] == R;
    }
    EXPECT_GE(at_bound, 1);
    double e[3];
    std::istringstream(ke[0]) >> e[0] >> e[1] >> e[2];
    for (double x : e) EXPECT_NEAR(x, 3, 0.5);
  }
}

TEST(FurnishedScene, OutOfRangeParametersThrow) {
  for (long faces : {-1L, 0L, 99L, 30001L, 1000000L}) {
    SCOPED_TRACE(faces);
    FurnishedSceneParams p;
    p.faces = faces;
    EXPECT_THROW(furnished_scene_obj(p), InputError);
    EXPECT_THROW(furnished_scene_mtl(p), InputError);
  }
  for (double R : {0.01, 1.5, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    SCOPED_TRACE(R);
    FurnishedSceneParams p;
    p.max_reflectance = R;
    EXPECT_THROW(furnished_scene_obj(p), InputError);
    EXPECT_THROW(furnished_scene_mtl(p), InputError);
  }
  FurnishedSceneParams p;
  p.faces = kFurnishedMinFaces;
  EXPECT_NO_THROW(furnished_scene_obj(p));
  p.faces = kFurnishedMaxFaces;
  EXPECT_NO_THROW(furnished_scene_obj(p));
}

// The room (the `g` groups: floor, ceiling, walls) is a closed shell: written one-sided, every
// directed edge of its faces is the reverse of exactly one other, coordinates compared exactly.
// The table legs reach 1-20 mm below the floor; nothing else does.
TEST(FurnishedScene, ClosedRoomAndLegsThroughTheFloor) {
  for (uint64_t seed : {1u, 2u, 3u, 4u}) {
    SCOPED_TRACE(seed);
    FurnishedSceneParams p;
    p.faces = 3000, p.seed = seed, p.two_sided = false;
    std::istringstream in(furnished_scene_obj(p));
    std::vector<std::array<double, 3>> v;
    std::map<std::array<double, 6>, int> edges;
    bool in_room = false;
    double lowest = 0;
    for (std::string l; std::getline(in, l);) {
      if (l.rfind("g ", 0) == 0) in_room = true;
      if (l.rfind("o ", 0) == 0) in_room = false;
      if (l.rfind("v ", 0) == 0) {
        std::array<double, 3> x;
        std::istringstream(l.substr(2)) >> x[0] >> x[1] >> x[2];
        v.push_back(x);
        lowest = std::min(lowest, x[2]);
      }
      if (l.rfind("f ", 0) == 0 && in_room) {
        const std::vector<long> f = indices(l.substr(2));
        for (size_t i = 0; i < f.size(); ++i) {
          const auto &a = v.at(f[i] - 1), &b = v.at(f[(i + 1) % f.size()] - 1);
          ++edges[{a[0], a[1], a[2], b[0], b[1], b[2]}];
        }
      }
    }
    ASSERT_FALSE(edges.empty());
    for (const auto& [e, count] : edges) {
      EXPECT_EQ(count, 1);
      const auto reverse = edges.find({e[3], e[4], e[5], e[0], e[1], e[2]});
      EXPECT_TRUE(reverse != edges.end() && reverse->second == 1)
          << "open edge " << e[0] << "," << e[1] << "," << e[2] << " - " << e[3] << "," << e[4]
          << "," << e[5];
    }
    EXPECT_LT(lowest, -0.001);
    EXPECT_GE(lowest, -0.02);
  }
}

TEST(FurnishedScene, LoadsWithEveryFaceWrittenAndALight) {
  for (bool two_sided : {true, false}) {
    SCOPED_TRACE(two_sided);
    FurnishedSceneParams p;
    p.faces = 1000, p.seed = 3, p.two_sided = two_sided;
    const Scene scene = write_and_load(p);
    const size_t written = lines_starting(furnished_scene_obj(p), "f ").size();
    EXPECT_EQ(scene.faces.size(), written);
    ASSERT_TRUE(scene.has_emitter());
    long lit = 0;
    for (const Face& f : scene.faces) {
      const Material& m = scene.materials[f.material];
      EXPECT_EQ(m.Ke.maxCoeff() > 0, m.name == "light");
      lit += m.Ke.maxCoeff() > 0;
    }
    EXPECT_GT(lit, 0);
    double top = 0;
    for (const Material& m : scene.materials) top = std::max(top, m.rho.maxCoeff());
    EXPECT_DOUBLE_EQ(top, p.max_reflectance);
  }
}

}  // namespace
}  // namespace hrad
