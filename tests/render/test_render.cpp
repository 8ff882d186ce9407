#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <fstream>

#include "kernels/visibility.h"
#include "render/camera.h"
#include "render/compare.h"
#include "render/image.h"
#include "render/reconstruction.h"
#include "render/renderer.h"
#include "solvers/flat.h"
#include "solvers/hierarchical.h"
#include "tests/render/helpers.h"

namespace hrad {
namespace {

using test::file_exists;
using test::run_hrad;
using test::temp_dir;

struct Cornell {
  Scene scene = load_scene("cornell");
  Solution solution;
  Cornell() {
    FlatOptions o;
    o.subdiv = 3;
    o.rays = 4;
    o.ff_tol = 1e-2;
    solution = solve_flat(scene, o);
  }
};

const Cornell& cornell() {
  static const Cornell c;
  return c;
}

// The leaf of `patch` holding x, by brute force over all leaves in 3D (independent of the
// reconstruction's grid): the one x is deepest inside.
int brute_leaf(const LeafMesh& m, int patch, const Vec3& x) {
  int best = -1;
  double best_margin = -1e300;
  for (size_t l = 0; l < m.size(); ++l) {
    if (m.patch[l] != patch) continue;
    const Polygon& P = m.poly[l];
    double margin = 1e300;
    for (int k = 0; k < P.n; ++k) {
      const Vec3 e = P.v[(k + 1) % P.n] - P.v[k];
      margin = std::min(margin, e.cross(x - P.v[k]).dot(P.normal) / e.norm());
    }
    if (margin > best_margin) best_margin = margin, best = static_cast<int>(l);
  }
  return best;
}

TEST(Render, MeanRadianceIsTheMeanOfBOverPiAtTheSeenPoints) {
  const Cornell& c = cornell();
  const Visibility vis(c.scene);
  const Reconstruction rec(c.scene, c.solution.leaves);
  Camera cam = *c.scene.camera;
  cam.width = 40;
  cam.height = 32;
  const PinholeCamera camera(cam);
  for (Shading shading : {Shading::flat, Shading::smooth}) {
    RenderOptions o;
    o.spp = 4;
    o.shading = shading;
    const std::string path = temp_dir() + "mean.exr";
    write_exr(path, render(vis, rec, camera, o));
    const Image img = read_exr(path);
    RGB image_mean = RGB::Zero(), seen_mean = RGB::Zero();
    for (size_t i = 0; i < img.pixels(); ++i) {
      image_mean += RGB(img.rgb[3 * i], img.rgb[3 * i + 1], img.rgb[3 * i + 2]);
    }
    image_mean /= img.pixels();
    int seen = 0;
    for (int y = 0; y < cam.height; ++y) {
      for (int x = 0; x < cam.width; ++x) {
        for (const auto& p : pixel_samples(o.seed, x, y, o.spp)) {
          const Ray ray = camera.ray(p[0], p[1]);
          const auto hit = vis.intersect(ray.origin, ray.dir);
          if (!hit || ray.dir.dot(c.scene.patches[hit->patch].poly.normal) >= 0) continue;
          const int leaf = brute_leaf(c.solution.leaves, hit->patch, hit->point);
          const RGB B = shading == Shading::flat ? c.solution.leaves.B[leaf]
                                                 : rec.radiosity(leaf, hit->point, shading);
          seen_mean += B / kPi;
          ++seen;
        }
      }
    }
    seen_mean /= static_cast<double>(img.pixels()) * o.spp;
    // The data page's view, widened to 40 x 32, shows the box's black surroundings beside it
    // (a quarter of the samples); most still see the box.
    EXPECT_GT(seen, 0.6 * img.pixels() * o.spp);
    // The image stores float radiance (relative error 6e-8 a pixel); a sample on a leaf edge
    // could be given to either neighbour by the two lookups, which moves the flat mean by at
    // most one sample's share; 1e-5 allows that for a handful of samples and nothing more.
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(image_mean[k], seen_mean[k], 1e-5 * seen_mean[k]) << "channel " << k;
    }
  }
}

TEST(Render, FlatAgainstHierarchicalRmseIsTheirRadiosityDifference) {
  // With one sample a pixel and one seed, both images see the same points; so the image RMSE
  // must be the RMS over those points of the difference of the two reconstructions / pi.
  const Cornell& c = cornell();
  HierarchicalOptions ho;
  ho.min_area = 2e-3;
  ho.rays = 4;
  ho.max_refinements = 4;
  const Solution hier = solve_hierarchical(c.scene, ho);
  const Visibility vis(c.scene);
  const Reconstruction rf(c.scene, c.solution.leaves), rh(c.scene, hier.leaves);
  Camera cam = *c.scene.camera;
  cam.width = 40;
  cam.height = 40;
  const PinholeCamera camera(cam);
  RenderOptions o;
  o.spp = 1;
  const ImageDifference d = compare_images(render(vis, rf, camera, o), render(vis, rh, camera, o));
  double se = 0;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const auto p = pixel_samples(o.seed, x, y, 1)[0];
      const Ray ray = camera.ray(p[0], p[1]);
      const auto hit = vis.intersect(ray.origin, ray.dir);
      if (!hit || ray.dir.dot(c.scene.patches[hit->patch].poly.normal) >= 0) continue;
      const RGB bf = rf.radiosity(brute_leaf(c.solution.leaves, hit->patch, hit->point), hit->point,
                                  Shading::smooth);
      const RGB bh = rh.radiosity(brute_leaf(hier.leaves, hit->patch, hit->point), hit->point,
                                  Shading::smooth);
      se += ((bf - bh) / kPi).square().sum();
    }
  }
  const double rmse = std::sqrt(se / (3.0 * cam.width * cam.height));
  EXPECT_GT(rmse, 1e-3);  // two different methods: they do differ
  // Float storage of each pixel (6e-8 relative of values up to ~20, the light) only.
  EXPECT_NEAR(d.rmse, rmse, 1e-5 * rmse + 1e-6);
}

TEST(Render, LayersNameTheElementAndPatchAtPixelCentres) {
  const Cornell& c = cornell();
  const Visibility vis(c.scene);
  const Reconstruction rec(c.scene, c.solution.leaves);
  Camera cam = *c.scene.camera;
  cam.width = 24;
  cam.height = 24;
  const PinholeCamera camera(cam);
  RenderOptions o;
  o.spp = 1;
  o.layers = true;
  const std::string path = temp_dir() + "ids.exr";
  write_exr(path, render(vis, rec, camera, o));
  const Image img = read_exr(path);
  ASSERT_TRUE(img.has_layers);
  int mismatches = 0, none = 0;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const size_t i = static_cast<size_t>(y) * cam.width + x;
      const Ray ray = camera.ray(x + 0.5, y + 0.5);
      const auto hit = vis.intersect(ray.origin, ray.dir);
      if (!hit || ray.dir.dot(c.scene.patches[hit->patch].poly.normal) >= 0) {
        none += img.patch_id[i] == Image::kNone && img.element_id[i] == Image::kNone;
        continue;
      }
      const int leaf = brute_leaf(c.solution.leaves, hit->patch, hit->point);
      mismatches += img.patch_id[i] != static_cast<uint32_t>(hit->patch) ||
                    img.element_id[i] != static_cast<uint32_t>(c.solution.leaves.id[leaf]) ||
                    img.element_level[i] != static_cast<uint32_t>(c.solution.leaves.level[leaf]);
    }
  }
  EXPECT_EQ(mismatches, 0);
  (void)none;
}

TEST(Render, BackFacesAreBlack) {
  // The unit cube is closed and seen from outside: every ray meets a back face.
  const Scene scene = load_scene("cube");
  FlatOptions fo;
  fo.subdiv = 2;
  fo.rays = 4;
  fo.ff_tol = 1e-2;
  const Solution sol = solve_flat(scene, fo);
  const Visibility vis(scene);
  const Reconstruction rec(scene, sol.leaves);
  Camera outside;
  outside.from = Vec3(0.5, 0.5, -3);
  outside.at = Vec3(0.5, 0.5, 0.5);
  outside.width = outside.height = 16;
  RenderOptions o;
  o.spp = 2;
  const Image out = render(vis, rec, PinholeCamera(outside), o);
  for (float v : out.rgb) ASSERT_EQ(v, 0.0f);
  // From inside the same walls are lit.
  Camera inside = *scene.camera;
  inside.width = inside.height = 16;
  const Image in = render(vis, rec, PinholeCamera(inside), o);
  size_t lit = 0;
  for (size_t i = 0; i < in.pixels(); ++i) lit += in.rgb[3 * i] > 0;
  EXPECT_EQ(lit, in.pixels());
}

TEST(Render, SameImageWithAnyNumberOfThreads) {
  const Cornell& c = cornell();
  const Visibility vis(c.scene);
  const Reconstruction rec(c.scene, c.solution.leaves);
  Camera cam = *c.scene.camera;
  cam.width = 32;
  cam.height = 20;
  RenderOptions o;
  o.spp = 3;
  const Image all = render(vis, rec, PinholeCamera(cam), o);
  Image one;
  {
    tbb::global_control only(tbb::global_control::max_allowed_parallelism, 1);
    one = render(vis, rec, PinholeCamera(cam), o);
  }
  EXPECT_EQ(all.rgb, one.rgb);
  o.seed = 2;
  EXPECT_NE(render(vis, rec, PinholeCamera(cam), o).rgb, all.rgb);  // the seed matters
}

TEST(Render, CommandWritesExrAndPng) {
  const std::string dir = temp_dir();
  const std::string exr = dir + "cli.exr", png = dir + "cli.png";
  std::remove(exr.c_str());
  std::remove(png.c_str());
  std::string err;
  ASSERT_EQ(run_hrad("render cornell --method flat --flat-subdiv 2 --rays 4 --ff-tol 1e-2 "
                     "--size 24x16 --spp 2 --layers --exr " +
                         exr + " --png " + png,
                     &err),
            0)
      << err;
  const Image img = read_exr(exr);
  EXPECT_EQ(img.width, 24);
  EXPECT_EQ(img.height, 16);
  EXPECT_TRUE(img.has_layers);
  std::ifstream f(png, std::ios::binary);
  unsigned char head[24] = {};
  f.read(reinterpret_cast<char*>(head), 24);
  EXPECT_EQ(head[1], 'P');
  EXPECT_EQ(head[2], 'N');
  EXPECT_EQ(head[19], 24);  // IHDR width, big-endian
  EXPECT_EQ(head[23], 16);  // IHDR height

  for (const std::string bad : {"--shading phong", "--size 24by16", "--camera-from 1,2",
                                "--camera-at 278,273,-800", "--spp 0"}) {
    std::remove(exr.c_str());
    EXPECT_EQ(
        run_hrad("render cornell --method flat --flat-subdiv 1 --exr " + exr + " " + bad, &err), 2)
        << bad;
    EXPECT_FALSE(file_exists(exr)) << bad;
  }
}

}  // namespace
}  // namespace hrad
