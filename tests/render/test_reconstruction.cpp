#include <gtest/gtest.h>

#include "render/reconstruction.h"
#include "solvers/flat.h"
#include "solvers/hierarchical.h"
#include "tests/render/helpers.h"

namespace hrad {
namespace {

using test::add_leaves;
using test::largest_jump;
using test::make_patch;
using test::scene_of;
using test::shared_edges;

// Two coplanar patches of one material (a square and a triangle sharing the edge x = 1) and a
// third of another material along y = 1, split unevenly so T-vertices appear inside a patch
// and across the patch boundary, in both directions.
struct HandMade {
  Scene scene;
  LeafMesh mesh;
  HandMade() {
    const RGB white(0.7, 0.7, 0.7), red(0.6, 0.1, 0.1);
    scene = scene_of({make_patch(make_quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}), white),
                      make_patch(make_triangle({1, 0, 0}, {2, 0.5, 0}, {1, 1, 0}), white),
                      make_patch(make_quad({0, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}), red)});
    Rng rng(7);
    // Square: split; then child 0 and child 2; then child 0's child 2.
    add_leaves(mesh, scene.patches[0].poly, 0, 0, 0, rng, [](int level, uint64_t path) {
      return level == 0 || (level == 1 && (path == 0 || path == 2)) || (level == 2 && path == 2);
    });
    // Triangle: split; then the child at (1, 0); then its child at (1, 0) again.
    add_leaves(mesh, scene.patches[1].poly, 1, 0, 0, rng, [](int level, uint64_t path) {
      return level == 0 || (level == 1 && path == 0) || (level == 2 && path == 0);
    });
    add_leaves(mesh, scene.patches[2].poly, 2, 0, 0, rng, [](int, uint64_t) { return false; });
  }
};

TEST(Reconstruction, SmoothIsContinuousAcrossTVerticesOfAHandMadeMesh) {
  const HandMade h;
  const Reconstruction rec(h.scene, h.mesh);
  const auto edges = shared_edges(rec, 1e-9);
  int across_levels = 0;
  for (const auto& e : edges) across_levels += h.mesh.level[e.a] != h.mesh.level[e.b];
  EXPECT_GT(across_levels, 6);
  EXPECT_GE(rec.num_t_vertices(), 8u);
  // B <= 1, values combine in a few double operations and the squares invert exactly: any
  // jump above round-off is a crack.
  EXPECT_LT(largest_jump(rec, edges, Shading::smooth), 1e-12);
  // The same check sees the jumps of constant leaves, so it is not blind.
  EXPECT_GT(largest_jump(rec, edges, Shading::flat), 0.05);
}

TEST(Reconstruction, TVertexTakesTheLargerLeafsValue) {
  // Nested edges (one quadtree per patch, and the triangle's splits along the square's edge):
  // every vertex inside a leaf's edge has that edge's linear interpolation as its value.
  const HandMade h;
  const Reconstruction rec(h.scene, h.mesh);
  int checked = 0;
  for (size_t l = 0; l < h.mesh.size(); ++l) {
    const Polygon& P = h.mesh.poly[l];
    for (int k = 0; k < P.n; ++k) {
      const Vec3 a = P.v[k], b = P.v[(k + 1) % P.n];
      for (size_t v = 0; v < rec.num_vertices(); ++v) {
        if (rec.vertex_surface(static_cast<int>(v)) != rec.surface_of_patch(h.mesh.patch[l]))
          continue;
        const Vec3& x = rec.vertex_position(static_cast<int>(v));
        const double u = (x - a).dot(b - a) / (b - a).squaredNorm();
        if (u < 1e-9 || u > 1 - 1e-9 || (a + u * (b - a) - x).norm() > 1e-12) continue;
        const RGB expected = (1 - u) * rec.vertex_B(rec.corner(static_cast<int>(l), k)) +
                             u * rec.vertex_B(rec.corner(static_cast<int>(l), (k + 1) % P.n));
        EXPECT_LT((rec.vertex_B(static_cast<int>(v)) - expected).abs().maxCoeff(), 1e-14);
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, static_cast<int>(rec.num_t_vertices()));
  EXPECT_GT(checked, 8);
}

TEST(Reconstruction, SmoothIsContinuousWhereSubdivisionsDoNotNest) {
  // Two coplanar squares of one material, cut 3 x 3 and 2 x 2: along x = 1 the corners at
  // y = 1/3, 2/3 and y = 1/2 each lie inside the other side's edges, so no choice of vertex
  // values makes both sides linear; the boundary blend must still join them.
  const RGB white(0.7, 0.7, 0.7);
  const Scene scene =
      scene_of({make_patch(make_quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}), white),
                make_patch(make_quad({1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}), white)});
  LeafMesh mesh;
  Rng rng(9);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double x0 = i / 3.0, x1 = (i + 1) / 3.0, y0 = j / 3.0, y1 = (j + 1) / 3.0;
      mesh.add(make_quad({x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}),
               RGB(rng.uniform(), rng.uniform(), rng.uniform()), 0, 0, i * 3 + j);
    }
  }
  add_leaves(mesh, scene.patches[1].poly, 1, 0, 0, rng,
             [](int level, uint64_t) { return level == 0; });
  const Reconstruction rec(scene, mesh);
  const auto edges = shared_edges(rec, 1e-9);
  EXPECT_LT(largest_jump(rec, edges, Shading::smooth), 1e-12);
  EXPECT_GT(largest_jump(rec, edges, Shading::flat), 0.05);
  // The blend stays inside the range of the data (no overshoot from the offsets).
  double lo = 1e300, hi = -1e300;
  for (const RGB& b : mesh.B) lo = std::min(lo, b.minCoeff()), hi = std::max(hi, b.maxCoeff());
  for (size_t l = 0; l < mesh.size(); ++l) {
    for (int i = 0; i <= 10; ++i) {
      for (int j = 0; j <= 10; ++j) {
        const RGB b = rec.radiosity(static_cast<int>(l), mesh.poly[l].point(i / 10.0, j / 10.0),
                                    Shading::smooth);
        EXPECT_GE(b.minCoeff(), lo - 1e-12);
        EXPECT_LE(b.maxCoeff(), hi + 1e-12);
      }
    }
  }
}

TEST(Reconstruction, VertexIsTheAreaWeightedAverageOfItsLeaves) {
  const HandMade h;
  const Reconstruction rec(h.scene, h.mesh);
  const Vec3 centre(0.5, 0.5, 0);
  RGB sum = RGB::Zero();
  double area = 0;
  int any = -1, corners = 0;
  for (size_t l = 0; l < h.mesh.size(); ++l) {
    for (int k = 0; k < h.mesh.poly[l].n; ++k) {
      if ((h.mesh.poly[l].v[k] - centre).norm() < 1e-12) {
        sum += h.mesh.poly[l].area * h.mesh.B[l];
        area += h.mesh.poly[l].area;
        any = static_cast<int>(l);
        ++corners;
      }
    }
  }
  ASSERT_EQ(corners, 4);  // levels 1, 1, 2 and 3 meet there
  const RGB got = rec.radiosity(any, centre, Shading::smooth);
  EXPECT_LT((got - sum / area).abs().maxCoeff(), 1e-14);
}

TEST(Reconstruction, MaterialEdgesStaySharp) {
  const HandMade h;
  const Reconstruction rec(h.scene, h.mesh);
  const int red_leaf = static_cast<int>(h.mesh.size()) - 1;
  EXPECT_NE(rec.surface_of_patch(2), rec.surface_of_patch(0));
  EXPECT_EQ(rec.surface_of_patch(1), rec.surface_of_patch(0));
  // One leaf alone on its surface: its vertices are its own value, also on the shared edge.
  for (const Vec3& x : {Vec3(0, 1, 0), Vec3(0.5, 1, 0), Vec3(1, 1, 0), Vec3(0.3, 1.7, 0)}) {
    EXPECT_LT((rec.radiosity(red_leaf, x, Shading::smooth) - h.mesh.B[red_leaf]).abs().maxCoeff(),
              1e-15);
  }
}

TEST(Reconstruction, FindLeafReturnsTheLeafHoldingThePoint) {
  const HandMade h;
  const Reconstruction rec(h.scene, h.mesh);
  Rng rng(3);
  for (size_t l = 0; l < h.mesh.size(); ++l) {
    for (int k = 0; k < 20; ++k) {
      // Interior points (parameters kept off the boundary), a little off the plane as ray
      // hits are.
      const double s = 0.05 + 0.9 * rng.uniform(), t = 0.05 + 0.9 * rng.uniform();
      Vec3 x = h.mesh.poly[l].point(s, t);
      if (h.mesh.poly[l].n == 3 && s + t > 0.95 && s + t < 1.05) continue;
      x.z() += 1e-6 * (rng.uniform() - 0.5);
      EXPECT_EQ(rec.find_leaf(h.mesh.patch[l], x), static_cast<int>(l));
    }
  }
  // Just outside the patch (single-precision hit): the nearest leaf of that patch.
  EXPECT_EQ(h.mesh.patch[rec.find_leaf(1, Vec3(2.0 + 1e-5, 0.5, 0))], 1);
}

TEST(Reconstruction, BilinearInsideQuadsLinearInsideTriangles) {
  // An irregular convex quad and a triangle, each split once: no T-vertices, so every vertex
  // is the area-weighted average of the leaves that have it as a corner (computed here by
  // brute force), and inside a leaf B must be the bilinear (quad) or linear (triangle)
  // interpolation of its corners in the leaf's own parameters.
  const Polygon quad = make_quad({0, 0, 0}, {2, 0, 0}, {2.5, 1.5, 0}, {-0.2, 1, 0});
  const Polygon tri = make_triangle({3, 0, 0}, {5, 0, 0}, {3.5, 2, 0});
  const Scene scene =
      scene_of({make_patch(quad, RGB::Constant(0.5)), make_patch(tri, RGB::Constant(0.4))});
  LeafMesh mesh;
  Rng rng(5);
  for (int p = 0; p < 2; ++p) {
    add_leaves(mesh, scene.patches[p].poly, p, 0, 0, rng,
               [](int level, uint64_t) { return level == 0; });
  }
  const Reconstruction rec(scene, mesh);
  auto vertex_value = [&](const Vec3& x) {
    RGB sum = RGB::Zero();
    double area = 0;
    for (size_t l = 0; l < mesh.size(); ++l) {
      for (int k = 0; k < mesh.poly[l].n; ++k) {
        if ((mesh.poly[l].v[k] - x).norm() < 1e-12) {
          sum += mesh.poly[l].area * mesh.B[l];
          area += mesh.poly[l].area;
        }
      }
    }
    return RGB(sum / area);
  };
  for (size_t l = 0; l < mesh.size(); ++l) {
    const Polygon& P = mesh.poly[l];
    for (int i = 0; i < 10; ++i) {
      double s = rng.uniform(), t = rng.uniform();
      RGB expected;
      if (P.n == 4) {
        expected = (1 - s) * (1 - t) * vertex_value(P.v[0]) + s * (1 - t) * vertex_value(P.v[1]) +
                   s * t * vertex_value(P.v[2]) + (1 - s) * t * vertex_value(P.v[3]);
      } else {
        if (s + t > 1) s = 1 - s, t = 1 - t;
        expected = (1 - s - t) * vertex_value(P.v[0]) + s * vertex_value(P.v[1]) +
                   t * vertex_value(P.v[2]);
      }
      const RGB got = rec.radiosity(static_cast<int>(l), P.point(s, t), Shading::smooth);
      // B < 1; Newton's inverse converges to round-off.
      EXPECT_LT((got - expected).abs().maxCoeff(), 1e-12) << "leaf " << l;
    }
  }
}

TEST(Reconstruction, SmoothIsContinuousOnAFlatCornellSolution) {
  const Scene scene = load_scene("cornell");
  FlatOptions o;
  o.subdiv = 3;
  o.rays = 4;
  o.ff_tol = 1e-2;
  const Solution sol = solve_flat(scene, o);
  const Reconstruction rec(scene, sol.leaves);
  const double tol = 1e-9 * 560;  // the box is 560 mm: 1e-9 of it, far below any leaf
  const auto edges = shared_edges(rec, tol);
  // Patches of one plane and material with different subdivisions (the ceiling's four
  // pieces around the light, the two triangles of the red wall) meet at T-junctions.
  int t_junctions = 0;
  for (const auto& e : edges) {
    const double overlap = (e.q - e.p).norm();
    bool full = false;
    for (int k = 0; k < sol.leaves.poly[e.a].n && !full; ++k) {
      const Polygon& P = sol.leaves.poly[e.a];
      full = std::abs((P.v[(k + 1) % P.n] - P.v[k]).norm() - overlap) < tol;
    }
    t_junctions += !full;
  }
  EXPECT_GT(t_junctions, 0);
  EXPECT_GT(rec.num_t_vertices(), 0u);
  // Relative to the brightest leaf (the light): Newton's inverse of the bilinear map of the
  // slightly skewed floor is exact to ~1e-15; 1e-9 leaves room and still sees any crack.
  EXPECT_LT(largest_jump(rec, edges, Shading::smooth), 1e-9);
  EXPECT_GT(largest_jump(rec, edges, Shading::flat), 1e-3);
}

TEST(Reconstruction, SmoothIsContinuousOnAHierarchicalCornellSolution) {
  const Scene scene = load_scene("cornell");
  HierarchicalOptions o;
  o.min_area = 2e-3;
  o.rays = 4;
  o.max_refinements = 4;
  const Solution sol = solve_hierarchical(scene, o);
  const Reconstruction rec(scene, sol.leaves);
  const auto edges = shared_edges(rec, 1e-9 * 560);
  int across_levels = 0;
  for (const auto& e : edges) across_levels += sol.leaves.level[e.a] != sol.leaves.level[e.b];
  EXPECT_GT(across_levels, 10);  // refinement followed the light: levels differ
  EXPECT_LT(largest_jump(rec, edges, Shading::smooth), 1e-9);
  EXPECT_GT(largest_jump(rec, edges, Shading::flat), 1e-3);
}

}  // namespace
}  // namespace hrad
