// The view gather (render/view_gather.h): the smooth reconstruction's vertex values and the
// camera samples by the final gather of a solved hierarchy.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "kernels/random.h"
#include "render/camera.h"
#include "render/image.h"
#include "render/renderer.h"
#include "render/view_gather.h"
#include "solvers/hierarchical.h"
#include "tests/render/helpers.h"

namespace hrad {
namespace {

using test::add_leaves;
using test::largest_jump;
using test::make_patch;
using test::scene_of;
using test::shared_edges;

struct Solved {
  Scene scene;
  std::unique_ptr<HierarchicalSolver> solver;
  Solution solution;
  explicit Solved(const std::string& name, const HierarchicalOptions& o = {})
      : scene(load_scene(name)) {
    solution = solve_hierarchical(scene, o, {}, nullptr, &solver);
  }
};

// In the furnace every point sees the closed cube: B = E / (1 - rho) = 2 at rho 0.5. A vertex's
// gather is E + rho sum_m F(x, m) B_m with exact point factors that sum to 1 over the cube
// (every pair is exactly visible inside a convex enclosure), so it is off by rho times the
// leaves' own error at most, plus rounding: the bound below is that, not a tuned number. The
// cube's edges and corners are vertices too, where half or three quarters of the view is the
// neighbouring faces, seen from kGatherInset inside.
TEST(ViewGather, ChoiceDefaultsAndRefusals) {
  const auto choose = [](Method m, int rays, ViewUse use, std::optional<ViewGather> v) {
    return choose_view_gather(m, rays, use, v);
  };
  const Method hier = Method::hierarchical;
  EXPECT_EQ(choose(hier, 8, ViewUse::render, std::nullopt), kRenderViewGather);
  EXPECT_EQ(choose(hier, 8, ViewUse::solve, std::nullopt), ViewGather::none);
  EXPECT_EQ(choose(hier, 0, ViewUse::render, std::nullopt), ViewGather::none);
  EXPECT_EQ(choose(Method::flat, 8, ViewUse::render, std::nullopt), ViewGather::none);
  EXPECT_EQ(choose(Method::flat, 0, ViewUse::solve, ViewGather::none), ViewGather::none);
  EXPECT_EQ(choose(hier, 8, ViewUse::render, ViewGather::pixels), ViewGather::pixels);
  EXPECT_EQ(choose(hier, 8, ViewUse::solve, ViewGather::vertices), ViewGather::vertices);
  const auto refusal = [&](Method m, int rays, ViewUse use, ViewGather v) {
    try {
      choose(m, rays, use, v);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(refusal(hier, 8, ViewUse::solve, ViewGather::pixels).find("only hrad render has"),
            std::string::npos);
  EXPECT_NE(refusal(Method::flat, 8, ViewUse::render, ViewGather::vertices)
                .find("the flat method has no final gather to take 'vertices'"),
            std::string::npos);
  EXPECT_NE(refusal(hier, 0, ViewUse::render, ViewGather::pixels)
                .find("'pixels' needs the final gather, which --gather-rays 0 turns off"),
            std::string::npos);
}

TEST(ViewGather, FurnaceVerticesAreTheExactAnswer) {
  for (const double rho : {0.5, 0.9}) {
    const std::string name = "furnace:" + std::to_string(rho).substr(0, 3);
    const Solved s(name);
    const double exact = 1 / (1 - rho);
    double leaf_error = 0;
    for (const RGB& B : s.solution.leaves.B) {
      leaf_error = std::max(leaf_error, (B - exact).abs().maxCoeff());
    }
    Reconstruction rec(s.scene, s.solution.leaves);
    const auto gather = s.solver->point_gather();
    ASSERT_NE(gather, nullptr);
    const FinalGatherStats st = gather_vertices(*gather, rec);
    EXPECT_EQ(st.points, rec.num_vertices());
    EXPECT_GT(rec.num_vertices(), 8u);
    double worst = 0, at_corner = 0;
    for (size_t v = 0; v < rec.num_vertices(); ++v) {
      const double e = (rec.vertex_B(static_cast<int>(v)) - exact).abs().maxCoeff();
      worst = std::max(worst, e);
      const Vec3& x = rec.vertex_position(static_cast<int>(v));
      const bool corner = (x.array().abs() < 1e-9 || (x.array() - 1).abs() < 1e-9).all();
      if (corner) at_corner = std::max(at_corner, e);
    }
    EXPECT_LE(worst, rho * leaf_error + 1e-9 * exact) << name << ": leaves off by " << leaf_error;
    EXPECT_LE(at_corner, rho * leaf_error + 1e-9 * exact) << name;
    EXPECT_LT(worst, 1e-2 * exact) << name;
  }
}

// Between the vertices the reconstruction interpolates: at points that are no vertex (random
// on each leaf), the reconstruction from gathered vertices is closer to the final gather there
// than nodal averaging's is. On the Cornell Box nodal averaging smears the contact shadows
// and the corners; the bound is half of nodal averaging's figure, which the gather beats
// (measured: 1.4% against 3.3%, 183 points).
TEST(ViewGather, CornellInterpolationIsCloserToTheGatherThanNodalAveraging) {
  HierarchicalOptions o;
  o.min_area = 1e-3;
  const Solved s("cornell", o);
  Reconstruction nodal(s.scene, s.solution.leaves), gathered(s.scene, s.solution.leaves);
  const auto gather = s.solver->point_gather();
  gather_vertices(*gather, gathered);
  SurfacePoints points;
  Rng rng(11);
  for (size_t l = 0; l < s.solution.leaves.size(); l += 3) {
    points.patch.push_back(s.solution.leaves.patch[l]);
    points.position.push_back(s.solution.leaves.poly[l].point(rng.uniform(), rng.uniform()));
  }
  const PointRadiosity at = s.solver->radiosity_at(points);
  double sum_nodal = 0, sum_gathered = 0, sum_B = 0;
  for (size_t k = 0; k < points.size(); ++k) {
    const int leaf = nodal.find_leaf(points.patch[k], points.position[k]);
    ASSERT_GE(leaf, 0);
    const double area = s.solution.leaves.poly[leaf].area;
    const RGB a = nodal.radiosity(leaf, points.position[k], Shading::smooth);
    const RGB b = gathered.radiosity(leaf, points.position[k], Shading::smooth);
    sum_nodal += area * (a - at.B[k]).abs().sum();
    sum_gathered += area * (b - at.B[k]).abs().sum();
    sum_B += area * at.B[k].abs().sum();
  }
  const double L1_nodal = sum_nodal / sum_B, L1_gathered = sum_gathered / sum_B;
  EXPECT_GT(L1_nodal, 0.005) << "nodal averaging is visibly off the gather";
  EXPECT_LT(L1_gathered, 0.5 * L1_nodal) << "nodal " << L1_nodal;
}

// Gathered T-vertices (values the larger leaf's edge does not interpolate) keep the surface
// continuous: the larger leaf's boundary runs through them (set_vertex_B's edge offsets).
TEST(ViewGather, SetVertexValuesKeepTheSurfaceContinuous) {
  const Scene scene = scene_of(
      {make_patch(make_quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}), RGB::Constant(0.5)),
       make_patch(make_quad({1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}), RGB::Constant(0.5))});
  LeafMesh mesh;
  Rng rng(3);
  add_leaves(mesh, scene.patches[0].poly, 0, 0, 0, rng, [](int level, uint64_t path) {
    return level == 0 || (level == 1 && path == 1);
  });
  add_leaves(mesh, scene.patches[1].poly, 1, 0, 0, rng, [](int, uint64_t) { return false; });
  Reconstruction rec(scene, mesh);
  ASSERT_GT(rec.num_t_vertices(), 0u);
  std::vector<RGB> B(rec.num_vertices());
  for (RGB& b : B) b = RGB(rng.uniform(), rng.uniform(), rng.uniform());
  rec.set_vertex_B(B);
  for (size_t v = 0; v < B.size(); ++v) EXPECT_EQ(rec.vertex_B(static_cast<int>(v)).matrix(), B[v].matrix());
  const auto edges = shared_edges(rec, 1e-9);
  EXPECT_LT(largest_jump(rec, edges, Shading::smooth), 1e-12);
  // Every vertex is interpolated through: the value at a vertex of any leaf holding it is its own.
  for (size_t l = 0; l < mesh.size(); ++l) {
    for (int v : rec.boundary(static_cast<int>(l))) {
      const RGB at = rec.radiosity(static_cast<int>(l), rec.vertex_position(v), Shading::smooth);
      EXPECT_LT((at - B[v]).abs().maxCoeff(), 1e-12) << "leaf " << l << " vertex " << v;
    }
  }
}

// The faces' average of the reconstruction integrates it: a linear B set at the vertices of a
// quad-and-triangle mesh (triangle leaves included) is integrated exactly, to its value at
// each face's centroid.
TEST(ViewGather, FaceAveragesIntegrateTheReconstruction) {
  const Scene scene = scene_of(
      {make_patch(make_quad({0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}), RGB::Constant(0.5)),
       make_patch(make_triangle({2, 0, 0}, {3, 0.5, 0}, {2, 1, 0}), RGB::Constant(0.5))});
  LeafMesh mesh;
  Rng rng(5);
  for (int p = 0; p < 2; ++p) {
    add_leaves(mesh, scene.patches[p].poly, p, 0, 0, rng,
               [](int level, uint64_t) { return level < 2; });
  }
  Reconstruction rec(scene, mesh);
  const auto linear = [](const Vec3& x) { return RGB(1 + x.x(), 2 - 0.5 * x.y(), 0.3 * x.x() + x.y()); };
  std::vector<RGB> B(rec.num_vertices());
  for (size_t v = 0; v < B.size(); ++v) B[v] = linear(rec.vertex_position(static_cast<int>(v)));
  rec.set_vertex_B(B);
  const std::vector<RGB> avg = reconstructed_face_averages(rec);
  ASSERT_EQ(avg.size(), 2u);
  for (int f = 0; f < 2; ++f) {
    const RGB expected = linear(scene.patches[f].poly.centroid);
    EXPECT_LT((avg[f] - expected).abs().maxCoeff(), 1e-12) << f;
  }
  // The leaves' average is another thing: their random constants.
  EXPECT_GT((face_averages(scene, mesh)[0] - avg[0]).abs().maxCoeff(), 1e-3);
}

// Seeds from the vertex's index and the camera sample's: any thread count, the same values.
TEST(ViewGather, SameVerticesAndPixelsWithAnyNumberOfThreads) {
  HierarchicalOptions o;
  o.min_area = 2e-3;
  const Solved s("cornell", o);
  Camera c = default_camera(s.scene);
  c.width = 24;
  c.height = 16;
  const PinholeCamera camera(c);
  const Visibility visibility(s.scene);
  std::vector<RGB> vertices[2];
  Image images[2];
  FinalGatherStats pixel_stats[2];
  for (int t = 0; t < 2; ++t) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, t == 0 ? 1 : 2);
    Reconstruction rec(s.scene, s.solution.leaves);
    const auto gather = s.solver->point_gather();
    gather_vertices(*gather, rec);
    for (size_t v = 0; v < rec.num_vertices(); ++v) {
      vertices[t].push_back(rec.vertex_B(static_cast<int>(v)));
    }
    RenderOptions ro;
    ro.spp = 2;
    ro.gather = gather.get();
    images[t] = render(visibility, rec, camera, ro, &pixel_stats[t]);
  }
  ASSERT_EQ(vertices[0].size(), vertices[1].size());
  for (size_t v = 0; v < vertices[0].size(); ++v) {
    EXPECT_EQ(vertices[0][v].matrix(), vertices[1][v].matrix()) << v;
  }
  EXPECT_EQ(images[0].rgb, images[1].rgb);
  EXPECT_EQ(pixel_stats[0].rays, pixel_stats[1].rays);
  EXPECT_GT(pixel_stats[0].points, 0u);
  EXPECT_LE(pixel_stats[0].points, 24u * 16u * 2u);
}

// A gathered pixel shows the gather at its samples' hit points: the image's mean radiance is
// the mean of B/pi there, and it is not the interpolation's image (which the gather corrects).
TEST(ViewGather, GatheredPixelsAreTheGatherAtTheHitPoints) {
  HierarchicalOptions o;
  o.min_area = 2e-3;
  const Solved s("cornell", o);
  Camera c = default_camera(s.scene);
  c.width = c.height = 8;
  const PinholeCamera camera(c);
  const Visibility visibility(s.scene);
  const Reconstruction rec(s.scene, s.solution.leaves);
  const auto gather = s.solver->point_gather();
  RenderOptions ro;
  ro.spp = 1;
  ro.gather = gather.get();
  const Image gathered = render(visibility, rec, camera, ro);
  ro.gather = nullptr;
  const Image smooth = render(visibility, rec, camera, ro);
  double largest = 0;
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 8; ++x) {
      const auto p = pixel_samples(ro.seed, x, y, 1)[0];
      const Sample hit = trace(visibility, rec, camera.ray(p[0], p[1]), Shading::flat);
      RGB expected = RGB::Zero();
      if (hit.patch >= 0) {
        const Polygon& poly = s.scene.patches[hit.patch].poly;
        const Vec3 xp = hit.point - poly.normal * poly.normal.dot(hit.point - poly.centroid);
        GatherCounts count;
        expected = gather->at(kPixelKeyBit | static_cast<uint64_t>(y * 8 + x), hit.patch, xp,
                              count) / kPi;
      }
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(gathered.at(x, y)[k], expected[k], 1e-6 * (1 + expected[k])) << x << "," << y;
        largest = std::max(largest, std::abs(double(gathered.at(x, y)[k]) - smooth.at(x, y)[k]));
      }
    }
  }
  EXPECT_GT(largest, 0) << "the gathered image is not the interpolation's";
}

// hrad render --view-gather pixels: the samples' gather in the JSON's stats beside the
// vertices', and an image; by default the vertices only; the flat method refuses it (exit
// status 2, no image left).
TEST(ViewGather, RenderCommandReportsThePixelsGather) {
  const std::string dir = test::temp_dir();
  const std::string exr = dir + "gathered.exr", json = dir + "gathered.json";
  std::string err;
  ASSERT_EQ(test::run_hrad("render cornell --min-area 2e-3 --view-gather pixels --size 12x8 "
                           "--spp 1 --exr " + exr + " --json " + json,
                           &err),
            0)
      << err;
  std::ifstream f(json);
  const nlohmann::json j = nlohmann::json::parse(f);
  const nlohmann::json& v = j["stats"]["view_gather"];
  EXPECT_EQ(v["mode"], "pixels");
  EXPECT_GT(v["vertices"]["points"].get<double>(), 0);
  EXPECT_GT(v["pixels"]["points"].get<double>(), 0);
  EXPECT_LE(v["pixels"]["points"].get<double>(), 12 * 8);
  EXPECT_GT(v["pixels"]["rays"].get<double>(), 0);
  EXPECT_EQ(v["rays"].get<double>(),
            v["vertices"]["rays"].get<double>() + v["pixels"]["rays"].get<double>());
  EXPECT_EQ(read_exr(exr).width, 12);
  // render's default gathers the vertices.
  ASSERT_EQ(test::run_hrad("render cornell --min-area 2e-3 --size 12x8 --spp 1 --exr " + exr +
                               " --json " + json,
                           &err),
            0)
      << err;
  std::ifstream g(json);
  const nlohmann::json d = nlohmann::json::parse(g);
  EXPECT_EQ(d["stats"]["view_gather"]["mode"], "vertices");
  EXPECT_FALSE(d["stats"]["view_gather"].contains("pixels"));
  EXPECT_TRUE(d["patches"][0].contains("radiosity_gathered"));
  std::remove(exr.c_str());
  EXPECT_EQ(test::run_hrad("render cornell --method flat --flat-subdiv 1 --view-gather pixels "
                           "--exr " + exr, &err),
            2);
  EXPECT_NE(err.find("--view-gather"), std::string::npos) << err;
  EXPECT_FALSE(test::file_exists(exr));
}

}  // namespace
}  // namespace hrad
