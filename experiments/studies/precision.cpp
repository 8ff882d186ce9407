// Stability study (e): float against double storage of link form factors.
//
// The hierarchy stores per-link data as float (hierarchy/link.h; docs/design.md, "Coordinates
// and precision"); the kernels and the gather's accumulation are double. Rounding a factor to
// float moves it by up to 2^-24 relative, so the row sums sum_j F_ij of a closed scene stop
// being 1 by ~1e-8, and in a closed scene of reflectance rho the radiosity moves by
// rho / (1 - rho) times that (Neumann series of the row-sum error): harmless at rho = 0.5,
// visible as rho -> 1. This program measures it on one hierarchy at a time:
//
//  hierarchical: build the hierarchy exactly as `hrad solve --method hierarchical` does
//   (link, refine, gather-gs, refine again until the oracle is satisfied); then recompute every
//   final link's factor in double with the same kernel, quadrature and visibility rays
//   (link_form_factor x link_visibility, keyed as the hierarchy keys them), check that rounding
//   it reproduces the stored float, and run the same Gauss-Seidel gather with push-pull to a
//   tight tolerance twice: with the float factors and with the double ones.
//  flat: the same uniform mesh and matrix as `hrad solve --method flat`, solved by the direct
//   LU once with the double matrix and once with every entry rounded to float.
//
// For the furnace the exact answer is E / (1 - rho) on every element, so both variants are also
// measured against it; for other scenes only the float-double difference is known.
//
// Usage: study_precision OUT_JSON MAX_REFINEMENTS SCENE [SCENE ...]
// (SCENE as `hrad solve` takes it; MAX_REFINEMENTS as its --max-refinements, 12 by default:
// 0 keeps the hierarchy refined at B = E, which is cheap where rho -> 1 makes bf refine
// everything.)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "hierarchy/hierarchy.h"
#include "hierarchy/push_pull.h"
#include "kernels/random.h"
#include "solvers/flat.h"
#include "solvers/flat_system.h"
#include "solvers/form_factor_matrix.h"
#include "solvers/hierarchical.h"
#include "util/check.h"
#include "util/timer.h"

namespace {

using hrad::RGB;
using nlohmann::json;

// Relative change of B per sweep that ends the study's gathers: far below the float effect
// (~1e-7) even after the 1 / (1 - rho) between change and error at rho = 0.999.
constexpr double kGatherTol = 1e-14;
constexpr int kGatherMaxSweeps = 200000;

struct GatherRun {
  int sweeps = 0;
  double change = 0;
  bool converged = false;
  bool diverged = false;  // the change grew far above its best: rho times a row sum above 1
};

// Gauss-Seidel over patches with push-pull, as solvers/hier_gather.cpp, but over a factor
// array the study owns (F[i] belongs to link i of h.links()).
GatherRun gather_gs(const hrad::Hierarchy& h, const std::vector<double>& F, std::vector<RGB>& B) {
  const hrad::Elements& el = h.elements();
  const hrad::Links& links = h.links();
  const hrad::PatchRanges& ranges = h.ranges();
  const hrad::Scene& scene = h.scene();
  std::vector<RGB> H(el.size(), RGB::Zero()), H_total(el.size(), RGB::Zero());
  GatherRun run;
  double first_area_B = 0;
  for (run.sweeps = 1; run.sweeps <= kGatherMaxSweeps; ++run.sweeps) {
    hrad::LeafSums sums;
    for (uint32_t p = 0; p < ranges.patches(); ++p) {
      for (uint32_t r = ranges.root(p); r < ranges.end(p); ++r) {
        RGB g = RGB::Zero();
        for (uint32_t i = links.receiver_begin[r]; i < links.receiver_begin[r + 1]; ++i) {
          g += F[i] * B[links.source[i]];
        }
        H[r] = g;
      }
      const hrad::LeafSums s =
          hrad::push_pull(el, ranges, p, scene.patches[p].E, scene.patches[p].rho, H, H_total, B);
      sums.area_B += s.area_B;
      sums.area_change += s.area_change;
    }
    run.change = sums.area_B > 0 ? sums.area_change / sums.area_B : 0;
    if (run.change <= kGatherTol) {
      run.converged = true;
      return run;
    }
    // A fixed point of a closed scene is at most E / (1 - rho) <= 1e3 E here; growth far past
    // it with a steady relative change is the divergence of rho times a row sum above 1, which
    // the change alone does not show.
    if (run.sweeps == 1) first_area_B = sums.area_B;
    if (!std::isfinite(run.change) || sums.area_B > 1e6 * first_area_B) {
      run.diverged = true;
      return run;
    }
  }
  run.sweeps = kGatherMaxSweeps;
  return run;
}

// Per leaf: the sum of the factors of its links and its ancestors' links (1 in a closed scene).
std::vector<double> leaf_row_sums(const hrad::Hierarchy& h, const std::vector<double>& F) {
  const hrad::Elements& el = h.elements();
  const hrad::Links& links = h.links();
  std::vector<double> own(el.size(), 0.0);
  for (uint32_t r = 0; r < el.size(); ++r) {
    for (uint32_t i = links.receiver_begin[r]; i < links.receiver_begin[r + 1]; ++i) own[r] += F[i];
  }
  std::vector<double> sums;
  for (uint32_t e = 0; e < el.size(); ++e) {
    if (!el.is_leaf(e)) continue;
    double s = 0;
    for (uint32_t a = e; a != hrad::kNoElement; a = el.parent[a]) s += own[a];
    sums.push_back(s);
  }
  return sums;
}

struct Compare {
  double max_rel = 0;   // max over leaves and channels of |a - b| / |b|
  double mean_rel = 0;  // area-weighted mean of the same
};

Compare compare(const std::vector<RGB>& a, const std::vector<RGB>& b,
                const std::vector<double>& area) {
  Compare c;
  double wsum = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (b[i][k] == 0) continue;
      const double rel = std::abs(a[i][k] - b[i][k]) / std::abs(b[i][k]);
      c.max_rel = std::max(c.max_rel, rel);
      c.mean_rel += area[i] * rel;
      wsum += area[i];
    }
  }
  if (wsum > 0) c.mean_rel /= wsum;
  return c;
}

json compare_json(const Compare& c) { return {{"max_rel", c.max_rel}, {"mean_rel", c.mean_rel}}; }

// The exact furnace answer E / (1 - rho) per leaf, or empty if the scene is not a furnace.
std::vector<RGB> furnace_exact(const hrad::Scene& scene, const std::vector<int>& leaf_patch) {
  if (scene.name.rfind("furnace", 0) != 0) return {};
  std::vector<RGB> exact;
  for (int p : leaf_patch) {
    const hrad::Patch& patch = scene.patches[p];
    exact.push_back(patch.E / (1 - patch.rho));
  }
  return exact;
}

json study_hierarchical(const hrad::Scene& scene, int max_refinements) {
  // `hrad solve --method hierarchical` at its defaults, but for the multigridding rounds: the
  // same solver, step by step.
  hrad::HierarchicalOptions o;
  o.max_refinements = max_refinements;
  // Surface links only: the study recomputes every factor by the surface kernel (the furnace's
  // six faces are too close for any cluster link anyway).
  o.clustering = hrad::Clustering::none;
  hrad::Stopwatch build;
  hrad::HierarchicalSolver solver(scene, o);
  solver.build();
  for (;;) {
    solver.iterate();
    if (solver.done()) break;
    solver.refine();
    if (solver.done()) break;
  }
  const hrad::Hierarchy& h = solver.hierarchy();
  const hrad::RefineParams& params = solver.params();
  const int rounds = solver.refinement_rounds();
  const double build_seconds = build.seconds();

  // The factors again, in double: the same kernel and the same rays (the key as refinement
  // forms it, hierarchy/refine_pass.h), so the two arrays differ only by the float rounding of
  // F and V.
  const hrad::Elements& el = h.elements();
  const hrad::Links& links = h.links();
  const size_t n = links.size();
  std::vector<double> F_double(n), F_float(n);
  long mismatched = 0;
  double max_rounding = 0;
  // Refinement integrates one direction of a pair kept both ways in one pass (the one with
  // r < s) and takes the other by reciprocity: so does this recomputation (a pair whose two
  // directions were kept in different passes has two integrals, and counts as not reproduced:
  // 1856 of 1.2 million links on furnace:0.9).
  std::map<std::pair<uint32_t, uint32_t>, size_t> index;
  for (size_t i = 0; i < n; ++i) index[{links.receiver[i], links.source[i]}] = i;
  for (size_t i = 0; i < n; ++i) {
    const uint32_t r = links.receiver[i], s = links.source[i];
    const bool reverse = r > s && index.count({s, r}) > 0;
    hrad::LinkFF ff = hrad::link_form_factor(el.poly[reverse ? s : r], el.poly[reverse ? r : s],
                                             params.quadrature, params.near);
    if (reverse) ff.F *= el.area(s) / el.area(r);
    const double V = params.rays == 0 ? 1.0
                                      : hrad::link_visibility(
                                            h.visibility(), el.poly[r], el.poly[s], params.rays,
                                            hrad::pair_key(params.seed, el.key(r), el.key(s)));
    // The hierarchy rounds V first and then F = ff.F * V; the stored float must be that.
    const float stored = static_cast<float>(ff.F * static_cast<double>(static_cast<float>(V)));
    // Up to the rounding of the product's order (reciprocal factors are scaled before V).
    if (std::abs(stored - links.F[i]) > 1e-6f * std::abs(stored)) ++mismatched;
    F_double[i] = ff.F * V;
    F_float[i] = static_cast<double>(links.F[i]);
    if (F_double[i] > 0) {
      max_rounding = std::max(max_rounding, std::abs(F_float[i] - F_double[i]) / F_double[i]);
    }
  }

  std::vector<RGB> B_float(el.size()), B_double(el.size());
  for (uint32_t e = 0; e < el.size(); ++e) B_float[e] = B_double[e] = scene.patches[el.patch[e]].E;
  hrad::Stopwatch solve;
  const GatherRun run_float = gather_gs(h, F_float, B_float);
  const GatherRun run_double = gather_gs(h, F_double, B_double);
  const double solve_seconds = solve.seconds();

  std::vector<RGB> leaf_float, leaf_double;
  std::vector<double> leaf_area;
  std::vector<int> leaf_patch;
  for (uint32_t e = 0; e < el.size(); ++e) {
    if (!el.is_leaf(e)) continue;
    leaf_float.push_back(B_float[e]);
    leaf_double.push_back(B_double[e]);
    leaf_area.push_back(el.area(e));
    leaf_patch.push_back(static_cast<int>(el.patch[e]));
  }
  const std::vector<double> rows_float = leaf_row_sums(h, F_float);
  const std::vector<double> rows_double = leaf_row_sums(h, F_double);
  double row_diff = 0, row_dev_float = 0, row_dev_double = 0;
  size_t worst = 0;
  for (size_t k = 0; k < rows_float.size(); ++k) {
    row_diff = std::max(row_diff, std::abs(rows_float[k] - rows_double[k]));
    row_dev_float = std::max(row_dev_float, std::abs(rows_float[k] - 1));
    if (std::abs(rows_double[k] - 1) > row_dev_double) {
      row_dev_double = std::abs(rows_double[k] - 1);
      worst = k;
    }
  }
  // Where the worst leaf is, for the report: its level, centroid and row sum.
  json worst_leaf;
  for (uint32_t e = 0, k = 0; e < el.size(); ++e) {
    if (!el.is_leaf(e)) continue;
    if (k++ != worst) continue;
    const hrad::Vec3& c = el.centroid(e);
    worst_leaf = {{"patch", el.patch[e]},
                  {"level", el.level[e]},
                  {"centroid", {c.x(), c.y(), c.z()}},
                  {"row_sum", rows_double[worst]}};
  }

  json out = {{"method", "hierarchical"},
              {"elements", el.size()},
              {"leaves", leaf_float.size()},
              {"links", n},
              {"refinement_rounds", rounds},
              {"links_not_reproduced", mismatched},
              {"max_link_rounding_rel", max_rounding},
              {"max_row_sum_float_minus_double", row_diff},
              {"max_row_sum_deviation_float", row_dev_float},
              {"max_row_sum_deviation_double", row_dev_double},
              {"worst_row_sum_leaf", worst_leaf},
              {"leaf_row_sums_double", rows_double},
              {"gather_float",
               {{"sweeps", run_float.sweeps},
                {"change", run_float.change},
                {"converged", run_float.converged},
                {"diverged", run_float.diverged}}},
              {"gather_double",
               {{"sweeps", run_double.sweeps},
                {"change", run_double.change},
                {"converged", run_double.converged},
                {"diverged", run_double.diverged}}},
              {"float_vs_double", compare_json(compare(leaf_float, leaf_double, leaf_area))},
              {"seconds", {{"build", build_seconds}, {"two_gathers", solve_seconds}}}};
  const std::vector<RGB> exact = furnace_exact(scene, leaf_patch);
  if (!exact.empty()) {
    out["float_vs_exact"] = compare_json(compare(leaf_float, exact, leaf_area));
    out["double_vs_exact"] = compare_json(compare(leaf_double, exact, leaf_area));
  }
  return out;
}

json study_flat(const hrad::Scene& scene) {
  // The defaults of `hrad solve --method flat`.
  const hrad::FlatOptions o;
  const std::vector<hrad::FFElement> elements = hrad::flat_elements(scene, o.subdiv);
  const long n = static_cast<long>(elements.size());
  hrad::Channels rho(n, 3), E(n, 3);
  Eigen::VectorXd area(n);
  for (long i = 0; i < n; ++i) {
    const hrad::Patch& patch = scene.patches[elements[i].patch];
    rho.row(i) = patch.rho.matrix().transpose();
    E.row(i) = patch.E.matrix().transpose();
    area[i] = elements[i].poly.area;
  }
  const hrad::Visibility visibility(scene);
  hrad::FFMatrixOptions fo;
  fo.rel_tol = o.ff_tol;
  fo.rays = o.rays;
  fo.seed = o.seed;
  const hrad::FFMatrix M = hrad::assemble_form_factors(elements, &visibility, fo);
  const hrad::RowMatrix F_float = M.F.cast<float>().cast<double>();

  const hrad::FlatSystem system_double(M.F, rho, area);
  const hrad::FlatSystem system_float(F_float, rho, area);
  hrad::Channels B_double = E, B_float = E;
  system_double.direct(E, B_double);
  system_float.direct(E, B_float);

  std::vector<RGB> b_double(n), b_float(n);
  std::vector<double> a(n);
  std::vector<int> patch(n);
  for (long i = 0; i < n; ++i) {
    b_double[i] = B_double.row(i).transpose().array();
    b_float[i] = B_float.row(i).transpose().array();
    a[i] = area[i];
    patch[i] = elements[i].patch;
  }
  const Eigen::VectorXd rows_double = M.F.rowwise().sum();
  const Eigen::VectorXd rows_float = F_float.rowwise().sum();
  json out = {{"method", "flat"},
              {"elements", n},
              {"subdiv", o.subdiv},
              {"ff_tol", o.ff_tol},
              {"max_row_sum_float_minus_double", (rows_float - rows_double).cwiseAbs().maxCoeff()},
              {"max_row_sum_deviation_float", (rows_float.array() - 1).abs().maxCoeff()},
              {"max_row_sum_deviation_double", (rows_double.array() - 1).abs().maxCoeff()},
              {"float_vs_double", compare_json(compare(b_float, b_double, a))}};
  const std::vector<RGB> exact = furnace_exact(scene, patch);
  if (!exact.empty()) {
    out["float_vs_exact"] = compare_json(compare(b_float, exact, a));
    out["double_vs_exact"] = compare_json(compare(b_double, exact, a));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s OUT_JSON MAX_REFINEMENTS SCENE [SCENE ...]\n", argv[0]);
    return 2;
  }
  try {
    const int max_refinements = std::stoi(argv[2]);
    json results = json::array();
    for (int k = 3; k < argc; ++k) {
      const hrad::Scene scene = hrad::load_scene(argv[k]);
      double rho = -1;
      if (scene.name.rfind("furnace", 0) == 0) rho = scene.patches[0].rho[0];
      json entry = {{"scene", argv[k]}, {"rho", rho}, {"max_refinements", max_refinements}};
      entry["hierarchical"] = study_hierarchical(scene, max_refinements);
      entry["flat"] = study_flat(scene);
      std::fprintf(stderr, "study_precision: %s done\n", argv[k]);
      results.push_back(entry);
    }
    std::ofstream out(argv[1]);
    if (!out) throw hrad::input_error(argv[1], 0, "cannot write the output JSON");
    out << results.dump(1) << '\n';
    if (!out.flush()) throw hrad::input_error(argv[1], 0, "could not write the output JSON");
  } catch (const hrad::InputError& e) {
    std::fprintf(stderr, "study_precision: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
