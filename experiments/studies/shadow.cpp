// Stability study (c): the shadow of a thin occluder, against the number of visibility rays and
// the refinement oracle.
//
// The scene (scenes/studies/thin_occluder.obj): a floor, one emitter, and one thin convex
// occluder between them; light and occluder are black, so the floor's radiosity is exactly
//   B(x) = rho E F_x(L minus the occluder's shadow)
// (only the floor reflects, and what it reflects reaches only black surfaces or escapes). The
// part of the light the occluder hides from x is the light clipped by the occluder's central
// projection from x onto the light's plane; the exact point factor (Lambert's formula,
// kernels/form_factor.h) of the light minus that of the hidden part is the reference. Every
// (oracle, rays, seed) is solved by solve_hierarchical, as `hrad solve` does, and its leaves
// are read at a grid of floor points (piecewise constant, as the error metrics read them).
//
// Per run, the shadow is measured by the power it takes from the floor:
//   recovered = (P_free - P_hrad) / (P_free - P_exact),
// P the floor's power (B A integrated over it), P_free that of the floor without the occluder:
// 0 when the solution misses the shadow, 1 when it holds all of it (above 1: too much shadow).
// Power is insensitive to where on the floor a coarse link puts the shadow; the L1 error of B
// in the band under the strip says how sharp it is.
//
// Usage: study_shadow SCENE.obj OUT_DIR [SEEDS]
// Writes OUT_DIR/shadow_runs.csv and OUT_DIR/shadow_profile.csv (the floor along z = 0.5).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "reference/error_metrics.h"
#include "hierarchy/oracle.h"
#include "kernels/form_factor.h"
#include "solvers/hierarchical.h"
#include "util/check.h"
#include "util/timer.h"

namespace {

using hrad::Polygon;
using hrad::Vec3;

// Each oracle at its default threshold and at coarser ones (cheaper runs, larger links): the
// coarser a link, the thinner the occluder is compared with the area its rays must cover.
constexpr double kEpsScales[] = {1, 4, 16};

struct Layout {
  int floor = -1, light = -1, occluder = -1;
};

// The floor is the largest non-emitting patch, the light the emitter, the occluder the rest.
Layout find_layout(const hrad::Scene& scene, const std::string& file) {
  Layout l;
  if (scene.patches.size() != 3) {
    throw hrad::input_error(file, 0,
                            "the shadow study needs exactly three patches: floor, "
                            "light and occluder");
  }
  for (int p = 0; p < 3; ++p) {
    if (scene.patches[p].E.maxCoeff() > 0) l.light = p;
  }
  if (l.light < 0) throw hrad::input_error(file, 0, "no emitter");
  for (int p = 0; p < 3; ++p) {
    if (p == l.light) continue;
    if (l.floor < 0 || scene.patches[p].poly.area > scene.patches[l.floor].poly.area) l.floor = p;
  }
  l.occluder = 3 - l.floor - l.light;
  if (scene.patches[l.light].rho.maxCoeff() > 0 || scene.patches[l.occluder].rho.maxCoeff() > 0) {
    throw hrad::input_error(file, 0,
                            "light and occluder must be black (Kd 0) for the exact "
                            "reference");
  }
  return l;
}

// Sutherland-Hodgman: the convex polygon a clipped by the convex polygon b, both in the plane
// with normal n (b counter-clockwise about n).
std::vector<Vec3> clip_convex(std::vector<Vec3> a, const std::vector<Vec3>& b, const Vec3& n) {
  for (size_t i = 0; i < b.size() && !a.empty(); ++i) {
    const Vec3& p = b[i];
    const Vec3 inward = n.cross(b[(i + 1) % b.size()] - p);
    std::vector<Vec3> out;
    for (size_t k = 0; k < a.size(); ++k) {
      const Vec3& u = a[k];
      const Vec3& w = a[(k + 1) % a.size()];
      const double du = (u - p).dot(inward), dw = (w - p).dot(inward);
      if (du >= 0) out.push_back(u);
      if ((du >= 0) != (dw >= 0)) out.push_back(u + du / (du - dw) * (w - u));
    }
    a.swap(out);
  }
  return a;
}

// Exact point factor from floor point x (normal nx) to the part of the light the occluder
// leaves visible.
double visible_light_ff(const Vec3& x, const Vec3& nx, const Polygon& light,
                        const Polygon& occluder) {
  const double free = hrad::point_polygon_ff(x, nx, light);
  // Central projection of the occluder's corners from x onto the light's plane.
  std::vector<Vec3> shadow;
  for (int i = 0; i < occluder.n; ++i) {
    const Vec3 d = occluder.v[i] - x;
    const double t = (light.centroid - x).dot(light.normal) / d.dot(light.normal);
    HRAD_CHECK_GT(t, 1.0);  // the occluder lies between x and the light
    shadow.push_back(x + t * d);
  }
  // Orient the projection counter-clockwise about the light's normal for the clip.
  const Vec3 turn = (shadow[1] - shadow[0]).cross(shadow[2] - shadow[1]);
  if (turn.dot(light.normal) < 0) std::reverse(shadow.begin(), shadow.end());
  const std::vector<Vec3> hidden =
      clip_convex({light.v.begin(), light.v.begin() + light.n}, shadow, light.normal);
  double blocked = 0;
  for (size_t k = 1; k + 1 < hidden.size(); ++k) {
    const Polygon t = hrad::make_triangle(hidden[0], hidden[k], hidden[k + 1]);
    if (t.area > 0) blocked += hrad::point_polygon_ff(x, nx, t);
  }
  return free - blocked;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: %s SCENE.obj OUT_DIR [SEEDS]\n", argv[0]);
    return 2;
  }
  try {
    const std::string dir = argv[2];
    const int seeds = argc == 4 ? std::stoi(argv[3]) : 5;
    const hrad::Scene scene = hrad::load_scene(argv[1]);
    const Layout l = find_layout(scene, argv[1]);
    const hrad::Patch& floor = scene.patches[l.floor];
    const Polygon& light = scene.patches[l.light].poly;
    const Polygon& occluder = scene.patches[l.occluder].poly;
    const double rhoE = floor.rho[0] * scene.patches[l.light].E[0];

    // Grid of floor points at cell centres (the floor's parameter square), and the profile
    // across the strip through the floor's middle.
    constexpr int kGrid = 160;
    std::vector<Vec3> points;
    std::vector<double> B_exact, B_free;
    std::vector<bool> in_band;
    // The band under the strip: points whose view of the light the occluder's plane cuts, i.e.
    // within the occluder's projection onto the floor widened by the penumbra.
    const double band_half_width = 0.15;
    const Vec3 mid = occluder.centroid;
    for (int j = 0; j < kGrid; ++j) {
      for (int i = 0; i < kGrid; ++i) {
        const Vec3 x = floor.poly.point((i + 0.5) / kGrid, (j + 0.5) / kGrid);
        points.push_back(x);
        B_exact.push_back(rhoE * visible_light_ff(x, floor.poly.normal, light, occluder));
        B_free.push_back(rhoE * hrad::point_polygon_ff(x, floor.poly.normal, light));
        in_band.push_back(std::abs(x.x() - mid.x()) < band_half_width);
      }
    }
    std::vector<Vec3> profile;
    std::vector<double> profile_exact;
    constexpr int kProfile = 800;
    for (int i = 0; i < kProfile; ++i) {
      const Vec3 x(0.3 + 0.4 * (i + 0.5) / kProfile, 0, mid.z());
      profile.push_back(x);
      profile_exact.push_back(rhoE * visible_light_ff(x, floor.poly.normal, light, occluder));
    }
    double shadow_exact = 0, total_exact = 0;
    for (size_t k = 0; k < points.size(); ++k) {
      shadow_exact += B_free[k] - B_exact[k];
      total_exact += B_exact[k];
    }

    std::ofstream runs(dir + "/shadow_runs.csv"), prof(dir + "/shadow_profile.csv");
    if (!runs || !prof) throw hrad::input_error(dir, 0, "cannot write the study's CSV files");
    runs.precision(10);
    prof.precision(10);
    runs
        << "oracle,eps_scale,eps,rays,seed,links,elements,leaves,visibility_rays,seconds,recovered,"
           "floor_L1,band_L1,converged\n";
    prof << "oracle,eps_scale,rays,seed,x,B,B_exact\n";
    for (size_t i = 0; i < profile.size(); ++i) {
      prof << "exact,0,0,0," << profile[i].x() << ',' << profile_exact[i] << ',' << profile_exact[i]
           << '\n';
    }
    for (const std::string oracle : {"f", "bf", "error"}) {
      const double eps0 = hrad::make_oracle(oracle)->default_eps();
      for (double eps_scale : kEpsScales) {
        for (int rays : {1, 4, 16, 64, 256}) {
          for (int seed = 1; seed <= seeds; ++seed) {
            hrad::HierarchicalOptions o;
            o.oracle = oracle;
            o.eps = eps0 * eps_scale;
            o.rays = rays;
            o.seed = static_cast<uint64_t>(seed);
            hrad::Stopwatch watch;
            const hrad::Solution sol = hrad::solve_hierarchical(scene, o);
            const double seconds = watch.seconds();
            const hrad::LeafLocator locate(scene, sol.leaves);
            double err = 0, band_err = 0, band_exact = 0;
            // The grid's cells have equal area, so sums over it are power up to one factor.
            double power_free = 0;
            for (double b : B_free) power_free += b;
            const double cell = floor.poly.area / static_cast<double>(points.size());
            const double shadow = power_free - sol.face_B[floor.face][0] * floor.poly.area / cell;
            for (size_t k = 0; k < points.size(); ++k) {
              const double B = sol.leaves.B[locate.find(l.floor, points[k])][0];
              err += std::abs(B - B_exact[k]);
              if (in_band[k]) {
                band_err += std::abs(B - B_exact[k]);
                band_exact += B_exact[k];
              }
            }
            const hrad::HierarchicalStats& st = sol.hierarchical_stats();
            runs << oracle << ',' << eps_scale << ',' << o.eps << ',' << rays << ',' << seed << ','
                 << st.links << ',' << st.elements << ',' << st.leaves << ',' << st.rays << ','
                 << seconds << ',' << shadow / shadow_exact << ',' << err / total_exact << ','
                 << band_err / band_exact << ',' << (st.converged ? "true" : "false") << '\n';
            if (seed == 1) {
              for (const Vec3& x : profile) {
                prof << oracle << ',' << eps_scale << ',' << rays << ',' << seed << ',' << x.x()
                     << ',' << sol.leaves.B[locate.find(l.floor, x)][0] << ",\n";
              }
            }
          }
        }
      }
      std::fprintf(stderr, "study_shadow: oracle %s done\n", oracle.c_str());
    }
    if (!runs.flush() || !prof.flush()) {
      throw hrad::input_error(dir, 0, "could not write the study's CSV files");
    }
  } catch (const hrad::InputError& e) {
    std::fprintf(stderr, "study_shadow: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
