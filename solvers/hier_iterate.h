// The iterations over a hierarchy's links (Hanrahan, Salzman and Aupperle 1991, section 5):
// gather (Jacobi or Gauss-Seidel over patches) and shoot (Southwell order over patches),
// each with push-pull. Run through HierarchicalSolver (solvers/hierarchical.h).
#pragma once

#include <string>
#include <vector>

#include "hierarchy/hierarchy.h"
#include "util/names.h"

namespace hrad {

// The hierarchical solvers (--solver with --method hierarchical): gather by Jacobi or
// Gauss-Seidel sweeps over the patches, or shoot in Southwell order.
enum class HierSolver : uint8_t { gather_jacobi, gather_gs, shoot };

template <>
struct Names<HierSolver> {
  static constexpr NameTable<HierSolver, 3> table = {{{HierSolver::gather_jacobi, "gather-jacobi"},
                                                      {HierSolver::gather_gs, "gather-gs"},
                                                      {HierSolver::shoot, "shoot"}}};
};

// Sweeps a solve over the links takes at most, by default (--max-iterations, hierarchical).
constexpr int kHierMaxIterations = 1000;

struct IterationParams {
  double tol = 1e-8;
  int max_iterations = kHierMaxIterations;
  const RefineBudget* budget = nullptr;  // its time limit stops an iteration too
};

struct IterationResult {
  int iterations = 0;
  double residual = 0;
  std::vector<double> history;
  std::string stopped_by;  // tol, max_iterations, stalled, diverged, time_limit
  bool converged = false;
  std::string message;     // why it diverged, when it did
  double seconds_solve = 0;
  double seconds_push_pull = 0;
};

// What a solve that stopped short of tol may still be off by, relative to B: the last change
// r times q / (1 - q), the bound of a contraction of rate q, q measured over the last sweeps
// of the history (at most ten). A change per sweep is no error bound where q is near 1 (rho
// near 1 in a closed room: 1e-4 a sweep at q = 0.999 leaves B 10% short). Infinity where the
// history does not shrink; the last change itself where it is too short to measure q.
double error_estimate(const std::vector<double>& history);

// Radiosity state besides Hierarchy::B: H is the irradiance gathered at each element's own
// level (sum over its links of F B_s), H_total the same summed down from its ancestors,
// clusters included. Oriented clusters hold theirs per lobe (H_lobe, H_lobe_total; one entry
// a cluster); H_in is what the clusters hand down to each patch's root (one entry a patch).
struct GatherState {
  std::vector<RGB> H, H_total;
  std::vector<LobeRGB> H_lobe, H_lobe_total;
  std::vector<RGB> H_in;
  // The contraction guard: per element, 1 / S for a leaf whose gathering factor sum S times
  // its largest reflectance is at least 1 after the factor-sum check
  // (HierarchicalSolver::check_factor_sums), else 1; empty when there is none. A leaf's
  // irradiance is multiplied by it, so that every leaf's rho S is below 1 and each sweep a
  // contraction in the maximum norm.
  std::vector<float> leaf_scale;
  const float* scale() const { return leaf_scale.empty() ? nullptr : leaf_scale.data(); }
};

// The clusters' part of a sweep: every cluster gathers from the radiosity held now (in
// parallel) through g (the sweep's Gatherer over h's links), the clusters push down, and H_in
// gets what reaches each patch's root.
void gather_clusters(const Hierarchy& h, const Gatherer& g, GatherState& state);
// The push and hand-down alone, for H already gathered (or accumulated by shooting).
void hand_down_clusters(const Hierarchy& h, GatherState& state);

// Watches a residual sequence: converged below tol; diverged when not finite or growing well
// above its best, or when a long window brought no decrease while the solution's size grew
// by half or more (geometric growth: the relative change of a solution that grows by a
// factor lambda > 1 a sweep tends to 1 - 1/lambda, a constant, not to growth); stalled when a
// long window brought almost no decrease and the solution stayed bounded.
class ConvergenceMonitor {
 public:
  ConvergenceMonitor(double tol, int max_iterations, const RefineBudget* budget = nullptr)
      : tol_(tol), max_(max_iterations), budget_(budget) {}
  // Returns the reason to stop, or an empty string to go on. size: a norm of the solution
  // (sum of A |B|), or 0 if unknown.
  std::string add(double residual, double size = 0);
  // Why add() said "diverged", in words.
  const std::string& reason() const { return reason_; }

 private:
  double tol_;
  int max_;
  const RefineBudget* budget_;
  std::vector<double> history_;
  std::vector<double> size_;
  std::string reason_;
  double best_ = 1e300;
  int growing_ = 0;
};

// 10 max E / (1 - max rho): no leaf of a contraction (every rho times factor sum below 1) gets
// there; 0 when some rho >= 1 leaves no bound.
double radiosity_bound(const Scene& scene);
// The message of a leaf above that bound, with describe_growth's diagnosis.
std::string above_bound(const Hierarchy& h, double max_B, double bound);

// Gauss-Seidel goes patch by patch, each patch's elements in parallel; at 10^5 faces most
// patches have a few elements each, and one at a time left the second core idle for most of
// the solve. So consecutive patches gather together while none of them links to an element
// of an earlier one in the run: each then reads exactly the radiosity it would read alone
// (a leaf's shares are of its own ancestors' links, clusters gather before the sweep), and
// the sweep is the serial one to the bit. A run ends there, or past kGaussSeidelRun elements.
// Returns the runs' first patches, and the number of patches last.
constexpr size_t kGaussSeidelRun = 1024;
std::vector<uint32_t> gauss_seidel_runs(const Links& links, const PatchRanges& ranges);

IterationResult gather(Hierarchy& h, bool gauss_seidel, const IterationParams& params,
                       GatherState& state);
IterationResult shoot(Hierarchy& h, const IterationParams& params, GatherState& state);

}  // namespace hrad
