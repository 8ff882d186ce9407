#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "render/ply.h"
#include "tests/render/helpers.h"

namespace hrad {
namespace {

using test::add_leaves;
using test::make_patch;
using test::scene_of;
using test::temp_dir;

struct Ply {
  std::string format;
  size_t vertices = 0, faces = 0;
  std::vector<std::string> vertex_properties;
  std::string body;
};

Ply read_ply(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(f)), {});
  Ply p;
  const size_t end = all.find("end_header\n");
  EXPECT_NE(end, std::string::npos);
  EXPECT_EQ(all.rfind("ply\n", 0), 0u);
  std::istringstream header(all.substr(0, end));
  std::string line, element;
  while (std::getline(header, line)) {
    std::istringstream in(line);
    std::string word;
    in >> word;
    if (word == "format") in >> p.format;
    if (word == "element") {
      size_t n = 0;
      in >> element >> n;
      (element == "vertex" ? p.vertices : p.faces) = n;
    }
    if (word == "property" && element == "vertex") {
      std::string type, name;
      in >> type >> name;
      p.vertex_properties.push_back(type + " " + name);
    }
  }
  p.body = all.substr(end + 11);
  return p;
}

TEST(Ply, HeaderCountsAndValues) {
  const RGB white(0.7, 0.7, 0.7);
  const Scene scene =
      scene_of({make_patch(make_quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}), white),
                make_patch(make_triangle({1, 0, 0}, {2, 0.5, 0}, {1, 1, 0}), white)});
  LeafMesh mesh;
  Rng rng(11);
  add_leaves(mesh, scene.patches[0].poly, 0, 0, 0, rng,
             [](int level, uint64_t path) { return level == 0 || (level == 1 && path == 3); });
  add_leaves(mesh, scene.patches[1].poly, 1, 0, 0, rng,
             [](int level, uint64_t) { return level == 0; });
  const Reconstruction rec(scene, mesh);
  const std::vector<std::string> props = {
      "float x",           "float y",   "float z",           "float nx",
      "float ny",          "float nz",  "float radiosity_r", "float radiosity_g",
      "float radiosity_b", "uchar red", "uchar green",       "uchar blue"};
  size_t corners = 0;
  for (const Polygon& p : mesh.poly) corners += p.n;
  for (Shading shading : {Shading::smooth, Shading::flat}) {
    const std::string path = temp_dir() + "mesh.ply";
    const PlyCounts counts = write_ply(path, rec, shading);
    const Ply ply = read_ply(path);
    EXPECT_EQ(ply.format, "binary_little_endian");
    EXPECT_EQ(ply.vertex_properties, props);
    EXPECT_EQ(ply.faces, mesh.size());
    EXPECT_EQ(ply.vertices, counts.vertices);
    // Smooth: the shared vertices (corners met by several leaves, and across the edge x = 1
    // between the two patches, are one vertex); flat: every leaf's own corners.
    EXPECT_EQ(ply.vertices, shading == Shading::smooth ? rec.num_vertices() : corners);
    EXPECT_LT(rec.num_vertices(), corners);
    const size_t vertex_bytes = 9 * 4 + 3;
    size_t face_bytes = 0, face_vertices = 0;
    for (size_t l = 0; l < mesh.size(); ++l) {
      const size_t n = shading == Shading::smooth ? rec.boundary(static_cast<int>(l)).size()
                                                  : static_cast<size_t>(mesh.poly[l].n);
      face_bytes += 1 + 4 * n;
      face_vertices += n;
    }
    // Smooth faces carry the T-vertices too (the square's split child puts 2 on its
    // neighbours' edges, the triangle's split 1 on the square's edge and vice versa).
    if (shading == Shading::smooth) {
      EXPECT_GT(face_vertices, corners);
    }
    ASSERT_EQ(ply.body.size(), ply.vertices * vertex_bytes + face_bytes);
    // First vertex: position and radiosity as floats.
    float v[9];
    std::memcpy(v, ply.body.data(), sizeof v);
    const Vec3 x = shading == Shading::smooth ? rec.vertex_position(0) : mesh.poly[0].v[0];
    const RGB B = shading == Shading::smooth ? rec.vertex_B(0) : mesh.B[0];
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(v[k], static_cast<float>(x[k]));
      EXPECT_EQ(v[6 + k], static_cast<float>(B[k]));
    }
    EXPECT_EQ(v[5], 1.0f);  // normal +z
    // Faces: their counts, and indices in range; smooth faces list the boundary in order.
    size_t at = ply.vertices * vertex_bytes;
    for (size_t l = 0; l < mesh.size(); ++l) {
      const std::vector<int> boundary = rec.boundary(static_cast<int>(l));
      const int n = static_cast<uint8_t>(ply.body[at]);
      ASSERT_EQ(n, shading == Shading::smooth ? static_cast<int>(boundary.size()) : mesh.poly[l].n);
      for (int k = 0; k < n; ++k) {
        int32_t i;
        std::memcpy(&i, ply.body.data() + at + 1 + 4 * k, 4);
        EXPECT_GE(i, 0);
        EXPECT_LT(static_cast<size_t>(i), ply.vertices);
        if (shading == Shading::smooth) {
          EXPECT_EQ(i, boundary[k]);
        }
      }
      at += 1 + 4 * n;
    }
  }
}

}  // namespace
}  // namespace hrad
