#include "solvers/flat.h"

#include <algorithm>
#include <cmath>

#include "kernels/random.h"
#include "kernels/visibility.h"
#include "solvers/flat_system.h"
#include "solvers/form_factor_matrix.h"
#include "solvers/options.h"
#include "util/check.h"
#include "util/timer.h"

namespace hrad {
namespace {

// Uniform n x n subdivision of a patch: a quad into n^2 quads at its parametric grid, a
// triangle into n^2 triangles on its barycentric grid, orientation kept. A piece that scene
// conditioning cut out of an input patch gets elements of about that patch's n x n size
// instead (Patch::cut_from_area): a quad ns x nt of them, each count its midline over the
// element side sqrt(A / n^2) rounded, a triangle n sqrt(a / A) per side, at least 1; n x n
// every piece would give the Cornell Box's floor, cut along the two blocks into 20 pieces,
// 20 times the elements of the floor.
void subdivide(const Patch& patch, int patch_id, int n, std::vector<FFElement>& out) {
  const Polygon& p = patch.poly;
  const uint64_t base = hash_combine(hash_combine(0x666c6174ull, patch_id), n);
  uint64_t index = 0;
  auto add = [&](const Polygon& e) { out.push_back({e, patch_id, hash_combine(base, index++)}); };
  const bool piece = patch.cut_from_area > 0;
  const auto count = [](double x) { return std::max(1, static_cast<int>(std::lround(x))); };
  if (p.n == 4) {
    int ns = n, nt = n;
    if (piece) {
      const double side = std::sqrt(patch.cut_from_area) / n;
      ns = count(0.5 * ((p.v[1] - p.v[0]).norm() + (p.v[2] - p.v[3]).norm()) / side);
      nt = count(0.5 * ((p.v[3] - p.v[0]).norm() + (p.v[2] - p.v[1]).norm()) / side);
    }
    for (int j = 0; j < nt; ++j) {
      for (int i = 0; i < ns; ++i) {
        const double s0 = double(i) / ns, s1 = double(i + 1) / ns;
        const double t0 = double(j) / nt, t1 = double(j + 1) / nt;
        add(make_quad(p.point(s0, t0), p.point(s1, t0), p.point(s1, t1), p.point(s0, t1)));
      }
    }
    return;
  }
  if (piece) n = count(n * std::sqrt(p.area / patch.cut_from_area));
  auto at = [&](int a, int b) {
    return Vec3(p.v[0] + (double(a) / n) * (p.v[1] - p.v[0]) + (double(b) / n) * (p.v[2] - p.v[0]));
  };
  for (int b = 0; b < n; ++b) {
    for (int a = 0; a + b < n; ++a) {
      add(make_triangle(at(a, b), at(a + 1, b), at(a, b + 1)));
      if (a + b + 1 < n) add(make_triangle(at(a + 1, b), at(a + 1, b + 1), at(a, b + 1)));
    }
  }
}

nlohmann::json report_json(const IterationReport& r) {
  return {{"iterations", r.iterations}, {"residual", r.residual}, {"converged", r.converged}};
}

}  // namespace

std::vector<FFElement> flat_elements(const Scene& scene, int subdiv) {
  std::vector<FFElement> elements;
  for (size_t p = 0; p < scene.patches.size(); ++p) {
    subdivide(scene.patches[p], static_cast<int>(p), subdiv, elements);
  }
  return elements;
}

void check_flat_options(const FlatOptions& o) { check_method_options(o); }

Solution solve_flat(const Scene& scene, const FlatOptions& o) {
  check_flat_options(o);
  Solution sol;
  sol.method = Method::flat;
  FlatStats st;
  std::map<std::string, double>& seconds = st.seconds;
  Stopwatch total;

  Stopwatch phase;
  const std::vector<FFElement> elements = flat_elements(scene, o.subdiv);
  const long n = static_cast<long>(elements.size());
  Channels rho(n, 3), E(n, 3);
  Eigen::VectorXd area(n);
  for (long i = 0; i < n; ++i) {
    const Patch& patch = scene.patches[elements[i].patch];
    rho.row(i) = patch.rho.matrix().transpose();
    E.row(i) = patch.E.matrix().transpose();
    area[i] = elements[i].poly.area;
  }
  seconds["mesh"] = phase.seconds();

  phase = Stopwatch();
  std::unique_ptr<Visibility> vis;
  if (o.visibility) vis = std::make_unique<Visibility>(scene);
  seconds["visibility_setup"] = phase.seconds();
  phase = Stopwatch();
  FFMatrixOptions fo;
  fo.rel_tol = o.ff_tol;
  fo.abs_tol = o.ff_abs;
  fo.max_evaluations = o.ff_max_evaluations;
  fo.quadrature = o.quadrature;
  fo.rays = o.rays;
  fo.seed = o.seed;
  fo.progress = o.progress;
  const FFMatrix M = assemble_form_factors(elements, vis.get(), fo);
  seconds["assembly"] = phase.seconds();

  phase = Stopwatch();
  const FlatSystem system(M.F, rho, area);
  Channels B = E;
  const IterationReport rep = system.solve(o.solver, E, B, o.tol, o.max_iterations);
  seconds["solve"] = phase.seconds();
  if (!rep.converged) {
    st.warnings.push_back(std::string(name_of(o.solver)) + " did not converge within " +
                          std::to_string(o.max_iterations) + " iterations (residual " +
                          std::to_string(rep.residual) + ")");
  }

  // Power balance: emitted = absorbed + escaped when B solves the system and F is reciprocal.
  const Channels H = system.irradiance(B);
  const Eigen::VectorXd row_sum = M.F.rowwise().sum();
  sol.face_escaped.assign(scene.faces.size(), RGB::Zero());
  for (long i = 0; i < n; ++i) {
    const RGB Bi = B.row(i).transpose().array(), Hi = H.row(i).transpose().array();
    const RGB rhoi = rho.row(i).transpose().array(), Ei = E.row(i).transpose().array();
    sol.power.emitted += Ei * area[i];
    sol.power.absorbed += (1 - rhoi) * Hi * area[i];
    const RGB escaped = Bi * area[i] * (1 - row_sum[i]);
    sol.power.escaped += escaped;
    sol.face_escaped[static_cast<size_t>(scene.patches[elements[i].patch].face)] += escaped;
  }

  for (long i = 0; i < n; ++i) {
    sol.leaves.add(elements[i].poly, B.row(i).transpose().array(), elements[i].patch, 0, i);
  }
  sol.face_B = face_averages(scene, sol.leaves);

  if (o.per_emitter) {
    phase = Stopwatch();
    nlohmann::json lights = nlohmann::json::array();
    for (size_t f = 0; f < scene.faces.size(); ++f) {
      Channels Ek = Channels::Zero(n, 3);
      bool emits = false;
      for (long i = 0; i < n; ++i) {
        if (scene.patches[elements[i].patch].face == static_cast<int>(f)) {
          Ek.row(i) = E.row(i);
          emits = emits || E.row(i).maxCoeff() > 0;
        }
      }
      if (!emits) continue;
      Channels Bk = Ek;
      const IterationReport rk = system.solve(o.solver, Ek, Bk, o.tol, o.max_iterations);
      LeafMesh part;
      for (long i = 0; i < n; ++i) {
        part.add(elements[i].poly, Bk.row(i).transpose().array(), elements[i].patch, 0, i);
      }
      const std::vector<RGB> faceB = face_averages(scene, part);
      nlohmann::json radiosity = nlohmann::json::array();
      for (size_t g = 0; g < faceB.size(); ++g) radiosity.push_back(to_json(faceB[g]));
      lights.push_back({{"emitter", f}, {"radiosity", radiosity}, {"solve", report_json(rk)}});
    }
    sol.extra["per_emitter"] = lights;
    seconds["per_emitter"] = phase.seconds();
  }

  seconds["total"] = total.seconds();
  st.elements = n;
  st.leaves = n;
  st.element_pairs = M.pairs;
  st.form_factors = M.pairs;
  st.kernel_evaluations = M.evaluations;
  st.ff_rule = o.quadrature > 0 ? "link rule, " + std::to_string(o.quadrature) + " x " +
                                      std::to_string(o.quadrature) + " far"
                                : std::string("adaptive");
  st.partly_occluded_pairs = M.partial.size();
  st.rays = vis ? vis->rays() : 0;
  st.solver = name_of(o.solver);
  st.iterations = rep.iterations;
  if (o.solver == FlatSolver::southwell) st.shots = rep.shots;
  st.residual = rep.residual;
  st.converged = rep.converged;
  st.factorizations = system.factorizations();
  st.matrix_bytes = static_cast<uint64_t>(n) * n * sizeof(double);
  st.peak_memory_bytes = peak_memory_bytes();
  sol.stats = std::move(st);
  return sol;
}

}  // namespace hrad
