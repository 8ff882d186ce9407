// Hand-made scenes for the cluster tests: squares, boxes, and a closed room with boxes floating
// inside (tests/hierarchy/test_clusters.cpp, tests/solvers/test_clustering.cpp).
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace hrad::test {

inline Patch patch_of(const Polygon& poly, double rho, double E = 0) {
  Patch p;
  p.poly = poly;
  p.rho = RGB::Constant(rho);
  p.E = RGB::Constant(E);
  return p;
}

inline Scene scene_of(std::vector<Patch> patches, std::vector<int> groups = {}) {
  Scene s;
  s.name = "hand-made";
  s.materials.push_back({"m", RGB::Constant(0.5), RGB::Zero()});
  int max_group = -1;
  for (size_t i = 0; i < patches.size(); ++i) {
    patches[i].face = static_cast<int>(i);
    patches[i].material = 0;
    Face f;
    f.first_patch = static_cast<int>(i);
    f.num_patches = 1;
    f.material = 0;
    f.area = patches[i].poly.area;
    f.group = groups.empty() ? -1 : groups[i];
    max_group = std::max(max_group, f.group);
    s.faces.push_back(f);
  }
  for (int g = 0; g <= max_group; ++g) s.groups.push_back({"g" + std::to_string(g), -1});
  s.patches = std::move(patches);
  finish_scene(s);
  return s;
}

// A unit square in the plane z = z0 facing +z (up) or -z, centred at (x, y).
inline Polygon square(double x, double y, double z0, double side, bool up) {
  const double h = side / 2;
  const Vec3 a(x - h, y - h, z0), b(x + h, y - h, z0), c(x + h, y + h, z0), d(x - h, y + h, z0);
  return up ? make_quad(a, b, c, d) : make_quad(a, d, c, b);
}

// The faces of an axis-aligned box [lo, hi], facing out (or in, for a room).
inline void add_box(std::vector<Patch>& out, const Vec3& lo, const Vec3& hi, bool inward, double rho,
             int tiles = 1, double E_ceiling = 0) {
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int i = 0; i < tiles; ++i) {
        for (int j = 0; j < tiles; ++j) {
          Vec3 q[4];
          const double u0 = lo[u] + (hi[u] - lo[u]) * i / tiles,
                       u1 = lo[u] + (hi[u] - lo[u]) * (i + 1) / tiles;
          const double v0 = lo[v] + (hi[v] - lo[v]) * j / tiles,
                       v1 = lo[v] + (hi[v] - lo[v]) * (j + 1) / tiles;
          const double w = side ? hi[axis] : lo[axis];
          const double uu[4] = {u0, u1, u1, u0}, vv[4] = {v0, v0, v1, v1};
          for (int k = 0; k < 4; ++k) {
            q[k][axis] = w;
            q[k][u] = uu[k];
            q[k][v] = vv[k];
          }
          // (u, v, axis) is right-handed: counter-clockwise in (u, v) faces +axis.
          const bool faces_plus = (side == 1) != inward;
          Polygon p = faces_plus ? make_quad(q[0], q[1], q[2], q[3]) : make_quad(q[0], q[3], q[2], q[1]);
          const bool light = axis == 2 && side == 1 && inward && E_ceiling > 0 && i == tiles / 2 &&
                             j == tiles / 2;
          out.push_back(patch_of(p, rho, light ? E_ceiling : 0));
        }
      }
    }
  }
}

// A closed room (4 x 4 tiles a wall, a light in the ceiling) with closed boxes floating
// inside: every leaf's view is covered, so the light is all absorbed.
inline Scene closed_room(int boxes) {
  std::vector<Patch> p;
  add_box(p, Vec3(0, 0, 0), Vec3(8, 8, 4), true, 0.7, 4, 10);
  for (int b = 0; b < boxes; ++b) {
    const double x = 1 + 2.0 * (b % 3), y = 1 + 2.0 * (b / 3 % 3), z = 0.5 + 1.2 * (b / 9);
    add_box(p, Vec3(x, y, z), Vec3(x + 0.8, y + 0.6, z + 0.7), false, 0.5);
  }
  return scene_of(std::move(p));
}

}  // namespace hrad::test
