// Error of a solution against a reference at the reference's evaluation points.
//
// A solution's B at a point is its own evaluation there when it has one (Solution::point_B: the
// hierarchical method's final gather, solvers/final_gather.h), else that of the leaf of the
// point's patch containing it (leaves are constant elements: piecewise constant). With w the
// points' area weights, for each channel and for the Rec. 709 luminance:
//   L1   = sum w |B - Bref| / sum w |Bref|
//   L2   = sqrt(sum w (B - Bref)^2) / sqrt(sum w Bref^2)
//   Linf = max |B - Bref| / max |Bref|
// (Linf relative to the reference's largest value, not point by point, so that a dark point
// does not dominate.) The same figures per OBJ face, over the points of its patches.
// With a Monte Carlo reference of standard errors se, its own noise alone would give, if the
// solution were exact and the noise Gaussian: E|noise| = sqrt(2/pi) se, so
//   noise L1 = sum w sqrt(2/pi) se / sum w |Bref|,   noise L2 = sqrt(sum w se^2) / sqrt(sum w
//   Bref^2).
// A measured figure near its noise figure says the reference cannot resolve the error.
// The same figures of the reflected radiosity B - E ("reflected"): emission is exact in every
// method, and a bright emitter otherwise dominates the denominators (the Cornell Box's lamp
// holds about half of sum w |B|, and nearly all of max |B|).
#pragma once

#include <array>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "reference/evaluation_points.h"
#include "reference/reference.h"
#include "render/reconstruction.h"
#include "render/view_gather.h"
#include "scene/scene.h"
#include "solvers/solution.h"

namespace hrad {

// Index 0..2: R, G, B; 3: luminance. NaN where the reference is zero (relative undefined).
struct ErrorFigures {
  std::array<double, 4> L1{}, L2{}, Linf{};
};
struct NoiseFigures {
  std::array<double, 4> L1{}, L2{};
};

struct ErrorGroup {
  ErrorFigures total;
  std::vector<ErrorFigures> per_face;
  NoiseFigures noise_total;  // with a Monte Carlo reference
  std::vector<NoiseFigures> noise_per_face;
};

struct ErrorReport {
  ErrorGroup B;            // of B
  ErrorGroup reflected;    // of B - E
  bool has_noise = false;  // the reference has standard errors
  size_t points = 0;
  size_t points_outside = 0;  // points no leaf contained (taken from the nearest leaf)
  // B at the points was the solution's own (Solution::point_B, the final gather); leaves then
  // holds the same figures of the leaves' constants, for comparison.
  bool final_gather = false;
  std::shared_ptr<const ErrorReport> leaves;
};

// Finds, for a point on a patch, the leaf of that patch that contains it: a uniform grid over
// each patch's leaves in the patch's plane.
class LeafLocator {
 public:
  LeafLocator(const Scene& scene, const LeafMesh& leaves);
  // The containing leaf; if none contains x (a mesh that does not tile its patch, or x on no
  // leaf within rounding), the nearest by edge distance, with *outside set.
  int find(int patch, const Vec3& x, bool* outside = nullptr) const;

 private:
  struct PatchGrid {
    Vec3 origin = Vec3::Zero(), e1 = Vec3::Zero(), e2 = Vec3::Zero();
    double min_u = 0, min_v = 0, cell_u = 1, cell_v = 1;
    int nu = 0, nv = 0;
    std::vector<int> leaves;      // all leaves of the patch
    std::vector<int> cell_start;  // CSR: cell c holds cell_leaves[cell_start[c] .. c+1)
    std::vector<int> cell_leaves;
    double tolerance = 0;
  };
  const Scene& scene_;
  const LeafMesh& leaves_;
  std::vector<PatchGrid> grids_;
};

// The solution's B at every point (piecewise constant over its leaves). Parallel.
std::vector<RGB> evaluate_at_points(const Scene& scene, const LeafMesh& leaves,
                                    const EvaluationPoints& points,
                                    size_t* points_outside = nullptr);

// The figures of B (one value per reference point) against the reference.
ErrorReport compare_to_reference(const Scene& scene, const std::vector<RGB>& B,
                                 const Reference& reference);

// The solution's error at the reference's points: by its own B there (Solution::point_B)
// when it has one, with the leaves' figures beside it, else by its leaves' constants.
ErrorReport solution_error(const Scene& scene, const Solution& solution,
                           const Reference& reference);

// A reference's points as a solve takes them (solve's points, for Solution::point_B).
SurfacePoints surface_points(const EvaluationPoints& points);

// {"reference": {kind, file...}, "L1": {"rgb": [..], "luminance": x}, "L2", "Linf",
//  "noise": {...} (Monte Carlo), "faces": [{"index", "L1", ...}], "points", "points_outside"}.
nlohmann::json error_json(const ErrorReport& report, const Reference& reference);

// The smooth reconstruction at the points (Reconstruction::find_leaf: a point on a patch
// without leaves takes 0).
std::vector<RGB> reconstruction_at(const Reconstruction& reconstruction,
                                   const EvaluationPoints& points);

// "error.view": error_json's L1, L2, Linf, noise, reflected and faces of what hrad render shows
// and the PLY holds, the smooth reconstruction, at the reference's points, and a "definition"
// saying whether its vertex values are the leaves' nodal averages (view_gather none) or by the
// final gather.
nlohmann::json view_error_json(const Scene& scene, const Reconstruction& reconstruction,
                               ViewGather view_gather, const Reference& reference);

}  // namespace hrad
