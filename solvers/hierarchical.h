// Hierarchical radiosity (Hanrahan, Salzman and Aupperle 1991, "A Rapid Hierarchical
// Radiosity Algorithm"): element quadtrees over the patches, links between element pairs,
// oracle-driven refinement, gather or shoot over the links with push-pull, multigridding.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hierarchy/hierarchy.h"
#include "hierarchy/oracle.h"
#include "scene/cutting.h"
#include "scene/scene.h"
#include "solvers/final_gather.h"
#include "solvers/hier_iterate.h"
#include "solvers/solution.h"
#include "util/progress.h"

namespace hrad {

// The hierarchical method's defaults (the options table, solvers/options.h, takes them from
// here; refinement's own are RefineSettings', hierarchy/hierarchy.h).
constexpr double kHierTol = 1e-6;    // --tol
constexpr int kMaxRefinements = 12;  // --max-refinements
constexpr double kRefineTol = 1e-4;  // --refine-tol
constexpr HierSolver kHierSolver = HierSolver::gather_gs;
constexpr Clustering kClustering = Clustering::oriented;
constexpr const char* kOracle = "bf";

// Besides refinement's settings (RefineSettings: quadrature, rays, seed, cluster separation and
// rays, dark and exposure rays, leaf shares), which it hands on whole.
struct HierarchicalOptions : RefineSettings {
  std::string oracle = kOracle;       // registered oracle name: f, bf, error
  double eps = -1;                    // oracle threshold; < 0: the oracle's default
  double min_area = kMinAreaFraction;  // minimum element area, fraction of the scene's area
  double min_area_abs = -1;           // minimum element area in scene units; >= 0 overrides
  HierSolver solver = kHierSolver;
  bool visibility = true;  // false: all pairs unoccluded (as rays 0 for refinement)
  double tol = kHierTol;   // relative change of B that stops an iteration
  int max_iterations = kHierMaxIterations;  // per solve
  int max_refinements = kMaxRefinements;    // multigridding rounds
  double refine_tol = kRefineTol;           // a round refining fewer than this fraction of its
                                            // links is the last (its solve still runs)
  Clustering clustering = kClustering;      // hierarchy/cluster.h
  int gather_rays = kGatherRays;  // final gather at points (solvers/final_gather.h); 0: none
  // HierarchicalSolver::check_factor_sums and the contraction guard (off without visibility).
  bool factor_check = true;
  std::string dump_links;             // OBJ of link segments, if not empty
  // Budgets (0: none; max_memory 0: the default, half the physical memory and at most 8 GiB).
  // Reaching one stops refinement; the solve finishes on the hierarchy built so far and
  // stats.refinement_stopped_by names the budget.
  uint64_t max_links = 0;
  uint64_t max_elements = 0;
  uint64_t max_memory = 0;            // bytes, estimated (hierarchy/hierarchy.h)
  double time_limit = 0;              // seconds for the whole solve, checked in refinement
                                      // and between iterations
  // Library only (the geometry fuzzer, whose near pairs must stay cheap under the
  // sanitizers): the near pairs' adaptive form factor tolerance and evaluation limit.
  double near_tol = kNearFormFactorTolerance;
  long near_max_evaluations = kMaxFFEvaluations;
};

// The default memory budget: half the physical memory, at most 8 GiB.
uint64_t default_memory_budget();

// A leaf's gathering factor sum (stats.leaf_factor_sums) is 1 in a closed scene with exact
// factors and below 1 in an open one; the constant elements' coarse links spread it by a few
// percent (the Cornell Box's leaves within 0.9 .. 1.03 at the defaults, the furnaces' within
// 5e-3 with the leaf shares). Past this it is a factor or a visible fraction computed wrong
// for that leaf, which rho near 1 turns into created light and a diverging iteration.
constexpr double kFactorSumTolerance = 0.05;
constexpr int kFactorSumPasses = 1;
// Rays a leaf still above the tolerance after those passes is integrated again with, by first
// hits (Hierarchy::reintegrate_by_first_hits): a standard error of at most 0.8% on a factor.
constexpr int kFirstHitRays = 4096;

// The hierarchical method as steps, so that experiments and studies run exactly what
// `hrad solve` runs and look inside between the steps:
//
//   HierarchicalSolver s(scene, options);
//   s.build();                        // prepare, link, visibility, refine at B = E, shares
//   for (;;) {
//     s.iterate();                    // one solve over the links with push-pull
//     if (s.done()) break;
//     s.refine();                     // one multigridding round with the new radiosity
//     if (s.done()) break;
//   }
//   Solution result = s.solution();   // leaves, per-face B, power, stats
//   s.add_point_radiosity(points, result);  // the final gather at the points, if any
//
// build() is steps too, each of them callable:
//
//   s.prepare();            // a new hierarchy: the dark patches, the clusters, the exposure
//   s.link();               // the initial links
//   s.trace_visibility();   // their visible fractions
//   s.refine_initial();     // the oracle's refinement at B = E
//   s.compute_shares();     // the leaves' shares of the links
//   s.check_factor_sums(before_last_solve);
//
// (build() runs the first four again at a closer cluster separation where a budget could not
// hold the cluster links: build_again_closer.)
//
// done() says why refinement stopped (refinement_stopped_by), by the rules of
// Hanrahan et al. 1991, section 5 (no link refined, or max_refinements rounds), the budgets,
// and refine_tol: after a round that refined fewer than refine_tol times its links, its solve
// is the last ("refine_tol").
class HierarchicalSolver {
 public:
  HierarchicalSolver(const Scene& scene, const HierarchicalOptions& options,
                     ProgressCallback progress = {});
  ~HierarchicalSolver();

  // The steps above, in order; build() runs them all.
  void build();
  // A new hierarchy of the scene (Hierarchy::find_dark_patches, build_clusters,
  // measure_exposure), with B = E.
  void prepare();
  void link();              // Hierarchy::link
  void trace_visibility();  // Hierarchy::trace_visibility
  // Hierarchy::refine_initial; counts a refinement round if it refined anything.
  uint64_t refine_initial();
  // Where a budget left cluster links unresolved at this cluster separation, drops the
  // hierarchy, warns, and sets the separation kSeparationStep times closer (down to 1):
  // whether build() must prepare, link, trace and refine again.
  bool build_again_closer();
  void compute_shares();  // Hierarchy::compute_shares

  // One solve over the links as they stand (solvers/hier_iterate.h), with push-pull.
  const IterationResult& iterate();
  // One multigridding round: every link judged again by the solved radiosity
  // (Hierarchy::refine_again), the leaves' shares, the factor-sum check.
  uint64_t refine();
  bool done() const { return !refinement_stopped_by_.empty(); }
  // build() and refine() end with it: a leaf whose gathering factor sum exceeds
  // 1 + kFactorSumTolerance marks the links above it for refinement (Hierarchy::refine_into),
  // which the next round's pass takes with the oracle's; before the last solve, up to
  // kFactorSumPasses passes of their own, and then the leaves still above have their own links
  // integrated again by first hits. The sums still above the tolerance are reported
  // (stats.leaf_factor_sums.above, a warning), and the contraction guard is set from the sums
  // (GatherState::leaf_scale).
  void check_factor_sums(bool before_last_solve);
  // The sequence above, and the --dump-links file if asked for.
  void run();

  // Leaves, face averages, power balance and stats of the hierarchy as it stands.
  Solution solution() const;
  // B at points by the final gather over the links as they stand (solvers/final_gather.h),
  // gather_rays rays a point and surface link (unoccluded with rays 0); with gather_rays 0,
  // each point's leaf's constant B.
  PointRadiosity radiosity_at(const SurfacePoints& points) const;
  // radiosity_at into a solution of this solver: Solution::point_B and point_at, the cost in
  // stats.final_gather, rays and seconds; nothing with gather_rays 0.
  void add_point_radiosity(const SurfacePoints& points, Solution& sol) const;
  // The final gather of radiosity_at, point by point (PointGather), for points a caller finds
  // as it goes (the renderer's, render/view_gather.h): the same rays a point and seed; null
  // with gather_rays 0, where no point gathers.
  std::unique_ptr<PointGather> point_gather() const;
  const HierarchicalOptions& options() const { return options_; }

  const Hierarchy& hierarchy() const { return *hierarchy_; }
  const RefineParams& params() const { return params_; }
  const Oracle& oracle() const { return *oracle_; }
  const GatherState& state() const { return state_; }
  const std::string& refinement_stopped_by() const { return refinement_stopped_by_; }
  int refinement_rounds() const { return rounds_; }

 private:
  const Scene& scene_;
  HierarchicalOptions options_;
  ProgressCallback progress_;
  std::chrono::steady_clock::time_point start_;
  std::unique_ptr<Oracle> oracle_;
  RefineParams params_;
  std::unique_ptr<Hierarchy> hierarchy_;
  IterationParams iteration_;
  GatherState state_;
  IterationResult last_;
  std::vector<double> history_;
  std::vector<std::string> warnings_;
  // The builds a budget could not hold at a cluster separation (build): that separation and
  // the cluster links it left unresolved; each next build at kSeparationStep times it, down
  // to 1 (spheres apart).
  struct SeparationTry {
    double separation;
    uint64_t unresolved;
  };
  std::vector<SeparationTry> separation_tries_;
  // Rays a point's final gather traces to a surface link: gather_rays, or 0 (every link
  // unoccluded) with rays 0.
  int point_rays() const { return options_.rays > 0 ? options_.gather_rays : 0; }
  nlohmann::json separation_tries_json() const;
  int iterations_ = 0;
  int solves_ = 0;   // iterate() calls so far
  int rounds_ = 0;   // refinement rounds that refined something
  bool last_round_ = false;         // the last refine() refined below refine_tol: one more solve
  bool oracle_done_ = false;        // the last refine() refined nothing: one more solve, to tol
  double seconds_solve_ = 0, seconds_push_pull_ = 0;
  std::string refinement_stopped_by_;
  FactorSumCheck factor_sum_check_;  // what check_factor_sums did, over all rounds
  std::vector<uint8_t> marked_;      // its marks for the next round (per element; empty: none)
};

// The whole method: HierarchicalSolver::run, then its solution; with points given, also B at
// them (Solution::point_B, HierarchicalSolver::radiosity_at) and the cost in stats.final_gather.
// With keep given, the solver is left there (its hierarchy, for a caller that looks inside).
Solution solve_hierarchical(const Scene& scene, const HierarchicalOptions& options,
                            ProgressCallback progress = {}, const SurfacePoints* points = nullptr,
                            std::unique_ptr<HierarchicalSolver>* keep = nullptr);

}  // namespace hrad
