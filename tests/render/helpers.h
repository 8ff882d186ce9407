// Shared by the render tests: hand-made scenes and leaf meshes, a brute-force edge finder, and
// running the hrad executable.
#pragma once

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "kernels/random.h"
#include "render/reconstruction.h"
#include "scene/scene.h"
#include "solvers/solution.h"

namespace hrad::test {

inline Patch make_patch(const Polygon& poly, const RGB& rho, const RGB& E = RGB::Zero()) {
  Patch p;
  p.poly = poly;
  p.rho = rho;
  p.E = E;
  return p;
}

inline Scene scene_of(std::vector<Patch> patches) {
  Scene s;
  s.name = "hand-made";
  s.materials.push_back({"m", RGB::Constant(0.5), RGB::Zero()});
  for (size_t i = 0; i < patches.size(); ++i) {
    patches[i].face = static_cast<int>(i);
    patches[i].material = 0;
    Face f;
    f.first_patch = static_cast<int>(i);
    f.num_patches = 1;
    f.material = 0;
    f.area = patches[i].poly.area;
    s.faces.push_back(f);
  }
  s.patches = std::move(patches);
  return s;
}

// Adds the leaves of `poly` split where split(level, path) says, with B from the rng.
template <class Split>
void add_leaves(LeafMesh& mesh, const Polygon& poly, int patch, int level, uint64_t path, Rng& rng,
                const Split& split) {
  if (split(level, path)) {
    const auto children = split4(poly);
    for (int k = 0; k < 4; ++k) {
      add_leaves(mesh, children[k], patch, level + 1, path * 4 + k, rng, split);
    }
    return;
  }
  const RGB B(rng.uniform(), rng.uniform(), rng.uniform());
  mesh.add(poly, B, patch, level, static_cast<int64_t>(mesh.size()));
}

// A stretch of edge shared by two leaves of one surface (not merely touching at a point).
struct SharedEdge {
  int a = -1, b = -1;
  Vec3 p, q;  // the overlap
};

// All shared edges, by brute force over leaf pairs and edge pairs (an independent check of
// the reconstruction's own vertex and T-vertex finding).
inline std::vector<SharedEdge> shared_edges(const Reconstruction& rec, double tol) {
  const LeafMesh& m = rec.leaves();
  std::vector<SharedEdge> out;
  for (size_t i = 0; i < m.size(); ++i) {
    for (size_t j = i + 1; j < m.size(); ++j) {
      if (rec.surface_of_patch(m.patch[i]) != rec.surface_of_patch(m.patch[j])) continue;
      const Polygon &P = m.poly[i], &Q = m.poly[j];
      if ((P.centroid - Q.centroid).norm() > 0.5 * (polygon_size(P) + polygon_size(Q)) + tol)
        continue;
      for (int e = 0; e < P.n; ++e) {
        const Vec3 a = P.v[e], b = P.v[(e + 1) % P.n];
        const Vec3 d = b - a;
        const double len2 = d.squaredNorm();
        for (int f = 0; f < Q.n; ++f) {
          const Vec3 c = Q.v[f], g = Q.v[(f + 1) % Q.n];
          auto off = [&](const Vec3& x) { return (x - a - d * ((x - a).dot(d) / len2)).norm(); };
          if (off(c) > tol || off(g) > tol) continue;
          double t0 = (c - a).dot(d) / len2, t1 = (g - a).dot(d) / len2;
          if (t0 > t1) std::swap(t0, t1);
          const double lo = std::max(0.0, t0), hi = std::min(1.0, t1);
          if ((hi - lo) * std::sqrt(len2) <= tol) continue;
          out.push_back({static_cast<int>(i), static_cast<int>(j), a + lo * d, a + hi * d});
        }
      }
    }
  }
  return out;
}

// The largest jump of the interpolated B across the shared edges, relative to the largest B,
// sampled at 9 points along each overlap (its ends included).
inline double largest_jump(const Reconstruction& rec, const std::vector<SharedEdge>& edges,
                           Shading shading) {
  double bmax = 0, jump = 0;
  for (const RGB& b : rec.leaves().B) bmax = std::max(bmax, b.maxCoeff());
  for (const SharedEdge& e : edges) {
    for (int k = 0; k <= 8; ++k) {
      const Vec3 x = e.p + (e.q - e.p) * (k / 8.0);
      const RGB d = rec.radiosity(e.a, x, shading) - rec.radiosity(e.b, x, shading);
      jump = std::max(jump, d.abs().maxCoeff());
    }
  }
  return jump / bmax;
}

// A folder of this test process's own under the test temp folder: ctest runs tests in
// parallel processes, and a file name shared between two of them (the captured stderr of
// run_hrad above all) made one read the other's output.
inline std::string temp_dir() {
  static const std::string dir = [] {
    std::string t = ::testing::TempDir();
    if (!t.empty() && t.back() != '/') t += '/';
    t += "hrad_render_" + std::to_string(getpid()) + "/";
    mkdir(t.c_str(), 0700);
    return t;
  }();
  return dir;
}

inline bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

// Runs the hrad executable with arguments; returns its exit status.
inline int run_hrad(const std::string& args, std::string* err = nullptr) {
  const std::string err_path = temp_dir() + "hrad_render_stderr.txt";
  const std::string cmd = std::string(HRAD_BINARY) + " " + args + " >/dev/null 2>" + err_path;
  const int status = std::system(cmd.c_str());
  if (err) {
    std::ifstream f(err_path);
    *err = std::string(std::istreambuf_iterator<char>(f), {});
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace hrad::test
