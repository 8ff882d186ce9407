#include "reference/error_metrics.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "reference/monte_carlo.h"
#include "util/check.h"

namespace hrad {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Sums of one group of points (the scene, or one face).
struct Sums {
  std::array<double, 4> abs_err{}, abs_ref{}, sq_err{}, sq_ref{}, max_err{}, max_ref{};
  std::array<double, 4> noise_abs{}, noise_sq{};

  void add(double w, const std::array<double, 4>& B, const std::array<double, 4>& ref,
           const std::array<double, 4>* se) {
    for (int c = 0; c < 4; ++c) {
      const double e = std::abs(B[c] - ref[c]);
      abs_err[c] += w * e;
      abs_ref[c] += w * std::abs(ref[c]);
      sq_err[c] += w * e * e;
      sq_ref[c] += w * ref[c] * ref[c];
      max_err[c] = std::max(max_err[c], e);
      max_ref[c] = std::max(max_ref[c], std::abs(ref[c]));
      if (se) {
        noise_abs[c] += w * std::sqrt(2 / kPi) * (*se)[c];
        noise_sq[c] += w * (*se)[c] * (*se)[c];
      }
    }
  }
  static double ratio(double a, double b) { return b > 0 ? a / b : kNaN; }
  ErrorFigures figures() const {
    ErrorFigures f;
    for (int c = 0; c < 4; ++c) {
      f.L1[c] = ratio(abs_err[c], abs_ref[c]);
      f.L2[c] = ratio(std::sqrt(sq_err[c]), std::sqrt(sq_ref[c]));
      f.Linf[c] = ratio(max_err[c], max_ref[c]);
    }
    return f;
  }
  NoiseFigures noise() const {
    NoiseFigures f;
    for (int c = 0; c < 4; ++c) {
      f.L1[c] = ratio(noise_abs[c], abs_ref[c]);
      f.L2[c] = ratio(std::sqrt(noise_sq[c]), std::sqrt(sq_ref[c]));
    }
    return f;
  }
};

std::array<double, 4> with_luminance(const RGB& c) { return {c[0], c[1], c[2], luminance(c)}; }

nlohmann::json figure_json(const std::array<double, 4>& v) {
  // NaN (no reference signal) becomes null in JSON.
  nlohmann::json rgb = nlohmann::json::array();
  for (int c = 0; c < 3; ++c)
    rgb.push_back(std::isfinite(v[c]) ? nlohmann::json(v[c]) : nlohmann::json());
  return {{"rgb", rgb},
          {"luminance", std::isfinite(v[3]) ? nlohmann::json(v[3]) : nlohmann::json()}};
}

nlohmann::json figures_json(const ErrorFigures& f) {
  return {{"L1", figure_json(f.L1)}, {"L2", figure_json(f.L2)}, {"Linf", figure_json(f.Linf)}};
}

nlohmann::json noise_json(const NoiseFigures& f) {
  return {{"L1", figure_json(f.L1)}, {"L2", figure_json(f.L2)}};
}

}  // namespace

LeafLocator::LeafLocator(const Scene& scene, const LeafMesh& leaves)
    : scene_(scene), leaves_(leaves), grids_(scene.patches.size()) {
  for (size_t k = 0; k < leaves.size(); ++k) {
    const int p = leaves.patch[k];
    HRAD_CHECK(p >= 0 && static_cast<size_t>(p) < scene.patches.size());
    grids_[static_cast<size_t>(p)].leaves.push_back(static_cast<int>(k));
  }
  for (size_t p = 0; p < scene.patches.size(); ++p) {
    PatchGrid& g = grids_[p];
    const Polygon& poly = scene.patches[p].poly;
    g.tolerance = 1e-9 * polygon_size(poly);
    if (g.leaves.empty()) continue;
    g.origin = poly.v[0];
    g.e1 = (poly.v[1] - poly.v[0]).normalized();
    g.e2 = poly.normal.cross(g.e1);
    // Leaf bounding boxes in the patch's plane.
    double min_u = 1e300, min_v = 1e300, max_u = -1e300, max_v = -1e300;
    std::vector<std::array<double, 4>> box(g.leaves.size());
    for (size_t i = 0; i < g.leaves.size(); ++i) {
      const Polygon& leaf = leaves.poly[static_cast<size_t>(g.leaves[i])];
      std::array<double, 4> b = {1e300, 1e300, -1e300, -1e300};
      for (int c = 0; c < leaf.n; ++c) {
        const Vec3 d = leaf.v[c] - g.origin;
        const double u = d.dot(g.e1), v = d.dot(g.e2);
        b = {std::min(b[0], u), std::min(b[1], v), std::max(b[2], u), std::max(b[3], v)};
      }
      box[i] = b;
      min_u = std::min(min_u, b[0]);
      min_v = std::min(min_v, b[1]);
      max_u = std::max(max_u, b[2]);
      max_v = std::max(max_v, b[3]);
    }
    // About one leaf a cell.
    const int side = std::max(1, static_cast<int>(std::ceil(std::sqrt(double(g.leaves.size())))));
    const double pad = 1e-9 * std::max(max_u - min_u, max_v - min_v) + 1e-300;
    g.min_u = min_u - pad;
    g.min_v = min_v - pad;
    g.nu = g.nv = side;
    g.cell_u = (max_u - min_u + 2 * pad) / side;
    g.cell_v = (max_v - min_v + 2 * pad) / side;
    auto cell_range = [&](double lo, double hi, double min, double size, int n) {
      const int a = std::clamp(static_cast<int>(std::floor((lo - min) / size)), 0, n - 1);
      const int b = std::clamp(static_cast<int>(std::floor((hi - min) / size)), 0, n - 1);
      return std::pair<int, int>(a, b);
    };
    std::vector<int> count(static_cast<size_t>(side * side) + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
      for (size_t i = 0; i < g.leaves.size(); ++i) {
        const auto [u0, u1] = cell_range(box[i][0], box[i][2], g.min_u, g.cell_u, side);
        const auto [v0, v1] = cell_range(box[i][1], box[i][3], g.min_v, g.cell_v, side);
        for (int v = v0; v <= v1; ++v) {
          for (int u = u0; u <= u1; ++u) {
            const size_t c = static_cast<size_t>(v * side + u);
            if (pass == 0) {
              ++count[c + 1];
            } else {
              g.cell_leaves[static_cast<size_t>(count[c]++)] = g.leaves[i];
            }
          }
        }
      }
      if (pass == 0) {
        for (size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
        g.cell_start = count;
        g.cell_leaves.assign(static_cast<size_t>(count.back()), -1);
      }
    }
  }
}

int LeafLocator::find(int patch, const Vec3& x, bool* outside) const {
  const PatchGrid& g = grids_[static_cast<size_t>(patch)];
  HRAD_CHECK(!g.leaves.empty());
  const Vec3& normal = scene_.patches[static_cast<size_t>(patch)].poly.normal;
  const Vec3 d = x - g.origin;
  const int u =
      std::clamp(static_cast<int>(std::floor((d.dot(g.e1) - g.min_u) / g.cell_u)), 0, g.nu - 1);
  const int v =
      std::clamp(static_cast<int>(std::floor((d.dot(g.e2) - g.min_v) / g.cell_v)), 0, g.nv - 1);
  const size_t c = static_cast<size_t>(v * g.nu + u);
  for (int k = g.cell_start[c]; k < g.cell_start[c + 1]; ++k) {
    const int leaf = g.cell_leaves[static_cast<size_t>(k)];
    if (inside_distance(leaves_.poly[static_cast<size_t>(leaf)], x, normal) >= -g.tolerance) {
      if (outside) *outside = false;
      return leaf;
    }
  }
  // No leaf of the cell holds x: the nearest leaf of the patch.
  int best = g.leaves.front();
  double best_score = -1e300;
  for (const int leaf : g.leaves) {
    const double s = inside_distance(leaves_.poly[static_cast<size_t>(leaf)], x, normal);
    if (s > best_score) {
      best_score = s;
      best = leaf;
    }
  }
  if (outside) *outside = best_score < -g.tolerance;
  return best;
}

std::vector<RGB> evaluate_at_points(const Scene& scene, const LeafMesh& leaves,
                                    const EvaluationPoints& points, size_t* points_outside) {
  const LeafLocator locator(scene, leaves);
  std::vector<RGB> B(points.size(), RGB::Zero());
  std::vector<char> outside(points.size(), 0);
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, points.size()), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
          bool out = false;
          B[i] =
              leaves
                  .B[static_cast<size_t>(locator.find(points.patch[i], points.position[i], &out))];
          outside[i] = out ? 1 : 0;
        }
      });
  if (points_outside) {
    *points_outside = static_cast<size_t>(std::count(outside.begin(), outside.end(), 1));
  }
  return B;
}

ErrorReport compare_to_reference(const Scene& scene, const std::vector<RGB>& B,
                                 const Reference& ref) {
  HRAD_CHECK_EQ(B.size(), ref.points.size());
  ErrorReport report;
  report.points = B.size();
  report.has_noise = ref.has_standard_error();
  Sums total[2];
  std::vector<Sums> face[2] = {std::vector<Sums>(scene.faces.size()),
                               std::vector<Sums>(scene.faces.size())};
  for (size_t i = 0; i < B.size(); ++i) {
    const Patch& patch = scene.patches[static_cast<size_t>(ref.points.patch[i])];
    std::array<double, 4> se{};
    if (report.has_noise) {
      se = {ref.standard_error[i][0], ref.standard_error[i][1], ref.standard_error[i][2],
            ref.standard_error_luminance[i]};
    }
    const double w = ref.points.weight[i];
    for (int g = 0; g < 2; ++g) {
      const RGB E = g == 0 ? RGB::Zero() : patch.E;
      const auto b = with_luminance(B[i] - E), r = with_luminance(ref.B[i] - E);
      total[g].add(w, b, r, report.has_noise ? &se : nullptr);
      face[g][static_cast<size_t>(patch.face)].add(w, b, r, report.has_noise ? &se : nullptr);
    }
  }
  for (int g = 0; g < 2; ++g) {
    ErrorGroup& group = g == 0 ? report.B : report.reflected;
    group.total = total[g].figures();
    if (report.has_noise) group.noise_total = total[g].noise();
    for (const Sums& s : face[g]) {
      group.per_face.push_back(s.figures());
      if (report.has_noise) group.noise_per_face.push_back(s.noise());
    }
  }
  return report;
}

ErrorReport solution_error(const Scene& scene, const Solution& solution, const Reference& ref) {
  size_t outside = 0;
  const std::vector<RGB> leaf_B = evaluate_at_points(scene, solution.leaves, ref.points, &outside);
  if (solution.point_B.empty() || !(solution.point_at == surface_points(ref.points))) {
    ErrorReport report = compare_to_reference(scene, leaf_B, ref);
    report.points_outside = outside;
    return report;
  }
  ErrorReport report = compare_to_reference(scene, solution.point_B, ref);
  report.final_gather = true;
  report.leaves = std::make_shared<ErrorReport>(compare_to_reference(scene, leaf_B, ref));
  report.points_outside = outside;
  return report;
}

SurfacePoints surface_points(const EvaluationPoints& points) {
  return SurfacePoints{points.patch, points.position};
}

nlohmann::json error_json(const ErrorReport& report, const Reference& ref) {
  const auto group_json = [&](const ErrorGroup& g, size_t f, bool whole) {
    nlohmann::json j = figures_json(whole ? g.total : g.per_face[f]);
    if (report.has_noise) j["noise"] = noise_json(whole ? g.noise_total : g.noise_per_face[f]);
    return j;
  };
  nlohmann::json j = group_json(report.B, 0, true);
  j["reflected"] = group_json(report.reflected, 0, true);
  j["reference"] = {{"kind", ref.kind},
                    {"scene_hash", ref.scene_hash},
                    {"evaluation", ref.evaluation},
                    {"settings", ref.settings}};
  j["definition"] =
      std::string("area-weighted over the reference's points, ") +
      (report.final_gather ? "B at each point by the final gather over its leaf's links "
                             "(solvers/final_gather.h; \"leaves\": the same of the leaves' "
                             "constants): "
                           : "B piecewise constant on the leaves: ") +
      "L1 = sum w|B-Bref| / sum w|Bref|, L2 = sqrt(sum w (B-Bref)^2) / sqrt(sum w Bref^2), "
      "Linf = max|B-Bref| / max|Bref|; luminance with Rec. 709 weights; \"reflected\": the "
      "same of B - E";
  if (report.has_noise) {
    j["noise_definition"] =
        "what the reference's own noise alone gives: L1 = sum w sqrt(2/pi) se / sum w|Bref|, "
        "L2 = sqrt(sum w se^2) / sqrt(sum w Bref^2)";
  }
  j["points"] = report.points;
  j["points_outside"] = report.points_outside;
  nlohmann::json faces = nlohmann::json::array();
  for (size_t f = 0; f < report.B.per_face.size(); ++f) {
    nlohmann::json e = group_json(report.B, f, false);
    e["reflected"] = group_json(report.reflected, f, false);
    e["index"] = f;
    faces.push_back(e);
  }
  j["faces"] = faces;
  if (report.leaves) {
    const ErrorReport& l = *report.leaves;
    nlohmann::json leaves = figures_json(l.B.total);
    leaves["reflected"] = figures_json(l.reflected.total);
    nlohmann::json leaf_faces = nlohmann::json::array();
    for (size_t f = 0; f < l.B.per_face.size(); ++f) {
      nlohmann::json e = figures_json(l.B.per_face[f]);
      e["index"] = f;
      leaf_faces.push_back(e);
    }
    leaves["faces"] = leaf_faces;
    j["leaves"] = leaves;
  }
  return j;
}

std::vector<RGB> reconstruction_at(const Reconstruction& rec, const EvaluationPoints& points) {
  std::vector<RGB> B(points.patch.size(), RGB::Zero());
  for (size_t k = 0; k < B.size(); ++k) {
    const int leaf = rec.find_leaf(points.patch[k], points.position[k]);
    if (leaf >= 0) B[k] = rec.radiosity(leaf, points.position[k], Shading::smooth);
  }
  return B;
}

nlohmann::json view_error_json(const Scene& scene, const Reconstruction& reconstruction,
                               ViewGather view_gather, const Reference& reference) {
  const ErrorReport view =
      compare_to_reference(scene, reconstruction_at(reconstruction, reference.points), reference);
  const nlohmann::json all = error_json(view, reference);
  nlohmann::json j;
  for (const char* key : {"L1", "L2", "Linf", "noise", "reflected", "faces"}) {
    if (all.contains(key)) j[key] = all[key];
  }
  j["definition"] =
      std::string("the same figures of the smooth reconstruction (what hrad render shows), ") +
      (view_gather == ViewGather::none ? "its vertex values the leaves' nodal averages"
                                       : "its vertex values by the final gather (--view-gather)") +
      ", interpolated at each point";
  return j;
}

}  // namespace hrad
