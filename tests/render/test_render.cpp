#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <fstream>
#include <set>

#include "kernels/conditioning.h"
#include "kernels/visibility.h"
#include "render/camera.h"
#include "render/compare.h"
#include "render/image.h"
#include "render/reconstruction.h"
#include "render/renderer.h"
#include "solvers/flat.h"
#include "solvers/hierarchical.h"
#include "tests/render/helpers.h"
#include "tests/shared_data.h"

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

// ---- the default camera (render/camera.cpp) ----

// A quad facing `facing` (unit), so wound; its corners are given in either order.
Polygon quad_facing(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d,
                    const Vec3& facing) {
  const Polygon p = make_quad(a, b, c, d);
  return p.normal.dot(facing) > 0 ? p : make_quad(d, c, b, a);
}

// The six faces of the box lo..hi, one-sided, facing in (a room) or out (furniture); `skip`
// leaves out the face of axis k on side s (k * 2 + s, s 1 the hi side), -1 none.
void add_box(std::vector<Patch>& out, const Vec3& lo, const Vec3& hi, bool inward, int skip = -1) {
  for (int k = 0; k < 3; ++k) {
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      if (k * 2 + side == skip) continue;
      const double at = side ? hi[k] : lo[k];
      auto corner = [&](double u, double v) {
        Vec3 x;
        x[k] = at;
        x[a] = u;
        x[b] = v;
        return x;
      };
      const Vec3 outward = (side ? 1.0 : -1.0) * Vec3::Unit(k);
      out.push_back(test::make_patch(
          quad_facing(corner(lo[a], lo[b]), corner(hi[a], lo[b]), corner(hi[a], hi[b]),
                      corner(lo[a], hi[b]), inward ? Vec3(-outward) : outward),
          RGB::Constant(0.5)));
    }
  }
}

// A room 8 x 6 x 2.5, z up, seen from inside: what the flags ask for of a ceiling light facing
// down, a table standing on the floor (a closed box), and a ceiling; and cabinets (closed
// boxes standing on the floor, lo..hi each).
struct Room {
  bool light = true, table = true, ceiling = true;
  std::vector<std::array<Vec3, 2>> cabinets;
};
const Vec3 kRoomLo(0, 0, 0), kRoomHi(8, 6, 2.5);

std::vector<Patch> room_patches(const Room& r) {
  std::vector<Patch> p;
  add_box(p, kRoomLo, kRoomHi, /*inward=*/true, r.ceiling ? -1 : 2 * 2 + 1);
  if (r.light) {
    p.push_back(
        test::make_patch(quad_facing(Vec3(3.5, 2.5, 2.49), Vec3(4.5, 2.5, 2.49),
                                     Vec3(4.5, 3.5, 2.49), Vec3(3.5, 3.5, 2.49), -Vec3::UnitZ()),
                         RGB::Constant(0.5), RGB::Constant(10)));
  }
  if (r.table) add_box(p, Vec3(3, 2, 0), Vec3(4.5, 3, 0.75), /*inward=*/false);
  for (const auto& c : r.cabinets) add_box(p, c[0], c[1], /*inward=*/false);
  return p;
}

// The room moved by the rotation R (about the origin) and then by t.
Scene room(const Room& r, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity(),
           const Vec3& t = Vec3::Zero()) {
  std::vector<Patch> patches = room_patches(r);
  for (Patch& p : patches) {
    std::array<Vec3, 4> v;
    for (int k = 0; k < p.poly.n; ++k) v[k] = R * p.poly.v[k] + t;
    p.poly = make_polygon(v.data(), p.poly.n);
  }
  return test::scene_of(std::move(patches));
}

bool inside_box(const Vec3& x, const Vec3& lo, const Vec3& hi) {
  return (x.array() > lo.array()).all() && (x.array() < hi.array()).all();
}

// The share of a 32 x 32 grid of rays over the camera's view that meet a front face.
double front_share(const Scene& scene, const Camera& camera) {
  const Visibility vis(scene);
  Camera c = camera;
  c.width = c.height = 32;
  const PinholeCamera pinhole(c);
  int front = 0;
  for (int y = 0; y < 32; ++y) {
    for (int x = 0; x < 32; ++x) {
      const Ray ray = pinhole.ray(x + 0.5, y + 0.5);
      const auto hit = vis.intersect(ray.origin, ray.dir);
      front += hit && ray.dir.dot(scene.patches[hit->patch].poly.normal) < 0;
    }
  }
  return front / 1024.0;
}

// What every default view of the room must be, in the room's own frame (x = R^T (world - t)):
// up along +z, the eye inside the room above its middle height and outside every cabinet,
// looking across the room and not up, with most of the view on front faces.
void expect_room_view(const Scene& scene, const Room& r, const Camera& c,
                      const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity(),
                      const Vec3& t = Vec3::Zero()) {
  const Vec3 up = R.transpose() * c.up.normalized();
  EXPECT_NEAR(up.dot(Vec3::UnitZ()), 1.0, 1e-9) << "up " << up.transpose();
  const Vec3 eye = R.transpose() * (c.from - t), at = R.transpose() * (c.at - t);
  EXPECT_TRUE(inside_box(eye, kRoomLo, kRoomHi)) << "eye " << eye.transpose();
  EXPECT_GT(eye.z(), 0.5 * kRoomHi.z());
  for (const auto& cabinet : r.cabinets) {
    EXPECT_FALSE(inside_box(eye, cabinet[0], cabinet[1])) << "eye " << eye.transpose();
  }
  const Vec3 view = (at - eye).normalized();
  EXPECT_LE(view.z(), 0);                 // not up at the ceiling
  EXPECT_GT(view.head<2>().norm(), 0.7);  // across the room, not down at the floor
  EXPECT_TRUE(inside_box(at, kRoomLo, kRoomHi)) << "at " << at.transpose();
  EXPECT_GT(front_share(scene, c), 0.9);
}

TEST(Camera, DefaultViewOfAZUpRoomIsZUpFromInside) {
  const Room r;
  const Scene scene = room(r);
  const Camera c = default_camera(scene);
  EXPECT_EQ(c.up, Vec3::UnitZ());  // exactly: snapped to the axis
  expect_room_view(scene, r, c);
  EXPECT_EQ(default_camera(scene).from, c.from);  // deterministic
}

TEST(Camera, DefaultViewFollowsTheRoomRotated) {
  const Room r;
  // z to y: the same room y up (a proper rotation, so faces keep facing in).
  Eigen::Matrix3d to_y;
  to_y << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  const Vec3 t(10, -3, 7);
  const Scene y_up = room(r, to_y, t);
  const Camera cy = default_camera(y_up);
  EXPECT_EQ(cy.up, Vec3::UnitY());
  expect_room_view(y_up, r, cy, to_y, t);
  // Off every axis: up follows the floor's normal.
  const Eigen::Matrix3d tilted = Eigen::AngleAxisd(0.5, Vec3(1, 2, 3).normalized()).matrix();
  const Scene off = room(r, tilted, t);
  expect_room_view(off, r, default_camera(off), tilted, t);
  // Upside down, the sign follows the room, not the axes: up is -z.
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Scene down = room(r, flip);
  const Camera cd = default_camera(down);
  EXPECT_EQ(cd.up, -Vec3::UnitZ());
  expect_room_view(down, r, cd, flip);
}

TEST(Camera, UpSignWithoutLightsFromTheFurnitureThenTheFacingArea) {
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
  // No light: the table stands on the floor. No light, no furniture, no ceiling: the floor
  // faces up and nothing faces down.
  for (const Room& r : {Room{false, true, true, {}}, Room{false, false, false, {}}}) {
    SCOPED_TRACE(r.table ? "table" : "open room");
    const Scene z_up = room(r), z_down = room(r, flip);
    EXPECT_EQ(default_camera(z_up).up, Vec3::UnitZ());
    EXPECT_EQ(default_camera(z_down).up, -Vec3::UnitZ());
  }
}

TEST(Camera, DefaultEyeIsNotInsideFurniture) {
  // A cabinet standing where the eye was, twice: the eye must move out of each.
  Room r;
  for (int k = 0; k < 2; ++k) {
    SCOPED_TRACE(k);
    const Vec3 eye = default_camera(room(r)).from;
    const Vec3 lo(std::max(eye.x() - 0.6, 0.0), std::max(eye.y() - 0.5, 0.0), 0);
    const Vec3 hi(std::min(eye.x() + 0.6, kRoomHi.x()), std::min(eye.y() + 0.5, kRoomHi.y()),
                  0.9 * kRoomHi.z());
    r.cabinets.push_back({lo, hi});
    const Scene scene = room(r);
    const Camera c = default_camera(scene);
    expect_room_view(scene, r, c);
    EXPECT_GT((c.from - eye).norm(), 0.5);
  }
}

TEST(Camera, SceneWithItsOwnCameraKeepsIt) {
  const Scene& scene = cornell().scene;
  ASSERT_TRUE(scene.camera);
  const Camera c = default_camera(scene);
  EXPECT_EQ(c.from, scene.camera->from);
  EXPECT_EQ(c.at, scene.camera->at);
  EXPECT_EQ(c.up, scene.camera->up);
  EXPECT_EQ(c.fov_deg, scene.camera->fov_deg);
}

TEST(Render, DefaultViewOfOffice2ShowsTheRoom) {
  // office2 is z up; a camera that took y for up looked at a close-up of one wall.
  const std::string path = testing::shared_path("scenes/mgf/office2.mgf");
  HRAD_SKIP_UNLESS_PRESENT(path);
  ImportOptions io;
  io.one_sided = true;  // as `hrad render office2.mgf --one-sided`
  Scene scene = load_scene(path, io);
  conform_scene(scene);  // as every command conditions it
  // What the image shows does not depend on the radiosity: one leaf a patch, B = E + rho,
  // instead of a solve.
  LeafMesh leaves;
  for (size_t i = 0; i < scene.patches.size(); ++i) {
    const Patch& p = scene.patches[i];
    leaves.add(p.poly, p.E + p.rho, static_cast<int32_t>(i), 0, static_cast<int64_t>(i));
  }
  const Visibility vis(scene);
  const Reconstruction rec(scene, leaves);
  Camera cam = default_camera(scene);
  cam.width = cam.height = 128;
  RenderOptions o;
  o.spp = 1;
  o.layers = true;
  const Image img = render(vis, rec, PinholeCamera(cam), o);
  ASSERT_TRUE(img.has_layers);
  size_t inputs = 0;
  for (const Face& f : scene.faces) inputs += f.side == 0;
  std::set<int> seen;
  size_t shown = 0;
  for (uint32_t id : img.patch_id) {
    if (id == Image::kNone) continue;
    ++shown;
    ASSERT_LT(id, scene.patches.size());
    const int face = scene.patches[id].face;
    seen.insert(scene.faces[face].input_face >= 0 ? scene.faces[face].input_face : face);
  }
  EXPECT_EQ(inputs, 422u);  // RenderPark's count (tests/scene/test_mgf.cpp)
  EXPECT_GE(seen.size() * 10, inputs) << seen.size() << " of " << inputs << " faces seen";
  EXPECT_GT(shown * 2, img.pixels()) << shown << " of " << img.pixels() << " pixels";
  // Up is +z, the eye inside the room's box.
  EXPECT_EQ(cam.up, Vec3::UnitZ());
  Vec3 lo = Vec3::Constant(1e300), hi = -lo;
  for (const Patch& p : scene.patches) {
    for (int k = 0; k < p.poly.n; ++k) lo = lo.cwiseMin(p.poly.v[k]), hi = hi.cwiseMax(p.poly.v[k]);
  }
  EXPECT_TRUE(inside_box(cam.from, lo, hi)) << cam.from.transpose();
}

}  // namespace
}  // namespace hrad
