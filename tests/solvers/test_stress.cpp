// Robustness on real-looking geometry: a generated office of a few thousand faces with every
// near-degenerate case real files bring (experiments/stress_scene.h: bent quads, slivers,
// coplanar overlaps, two-sided furniture, vertex contacts, a 1e-9 gap, coordinates 1e5 from
// the origin). Every reflectance is below 1, so the system converges: every solver of both
// methods must converge, with finite non-negative radiosity, no warning from the solver, and
// the hierarchical solvers agreeing with each other.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "experiments/stress_scene.h"
#include "scene/obj_import.h"
#include "solvers/flat.h"
#include "solvers/hierarchical.h"

namespace hrad {
namespace {

Scene stress_scene() {
  StressSceneParams params;
  params.boxes = 150;
  params.partitions = 16;
  const std::string mtl = stress_scene_mtl();
  return import_obj(NamedText{"stress.obj", stress_scene_obj(params)},
                    [&](const std::string&, std::string*) {
                      return std::optional<NamedText>(NamedText{"stress.mtl", mtl});
                    });
}

void expect_sound(const Scene& scene, const Solution& sol, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_TRUE(sol.core_stats().converged) << stats_json(sol).dump();
  EXPECT_EQ(sol.core_stats().warnings.size(), 0u) << stats_json(sol).dump();
  size_t bad = 0;
  for (size_t k = 0; k < sol.leaves.size(); ++k) {
    if (!sol.leaves.B[k].isFinite().all() || !(sol.leaves.B[k] >= 0).all()) ++bad;
  }
  EXPECT_EQ(bad, 0u);
  // B <= max E / (1 - max rho) holds for any convergent system whose factor sums are at most 1.
  double max_E = 0, max_rho = 0;
  for (const Patch& p : scene.patches) {
    max_E = std::max(max_E, p.E.maxCoeff());
    max_rho = std::max(max_rho, p.rho.maxCoeff());
  }
  for (const RGB& b : sol.face_B) EXPECT_LE(b.maxCoeff(), max_E / (1 - max_rho));
}

// Area-weighted L1 difference of the per-face radiosity, relative to the mean.
double face_l1(const Scene& scene, const Solution& a, const Solution& b) {
  double diff = 0, norm = 0;
  for (size_t f = 0; f < scene.faces.size(); ++f) {
    diff += scene.faces[f].area * (a.face_B[f] - b.face_B[f]).abs().sum();
    norm += scene.faces[f].area * b.face_B[f].abs().sum();
  }
  return diff / norm;
}

TEST(Stress, EverySolverConvergesOnAGeneratedOffice) {
  const Scene scene = stress_scene();
  ASSERT_GE(scene.faces.size(), 2000u);
  std::vector<Solution> hier;
  for (const std::string solver : {"gather-gs", "gather-jacobi", "shoot"}) {
    HierarchicalOptions o;
    o.solver = parse_name<HierSolver>(solver, "solver");
    hier.push_back(solve_hierarchical(scene, o));
    expect_sound(scene, hier.back(), solver);
  }
  // The iterations stop at a relative change of 1e-6 on hierarchies refined by the same
  // oracle from nearly the same radiosity: their answers agree far below the method's error.
  EXPECT_LT(face_l1(scene, hier[1], hier[0]), 1e-3);
  EXPECT_LT(face_l1(scene, hier[2], hier[0]), 1e-3);
  for (const std::string solver : {"direct", "gauss-seidel"}) {
    FlatOptions o;
    o.subdiv = 1;
    o.solver = parse_name<FlatSolver>(solver, "solver");
    o.ff_tol = 1e-3;
    expect_sound(scene, solve_flat(scene, o), "flat " + solver);
  }
}

}  // namespace
}  // namespace hrad
