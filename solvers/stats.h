// What a solve cost and how it ended: one struct per method over a shared core, and one
// serializer (stats.cpp) that makes them the "stats" object of `hrad solve`'s JSON (docs/formats.md,
// "Solve output"), whose keys scripts and tests read.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "scene/scene.h"

namespace hrad {

// The energy-balance check (solvers/energy_balance.h), as fractions of the emission summed
// over the channels.
struct EnergyBalanceStats {
  double geometric_escape_fraction = 0;  // what the geometry lets escape at the solution's B
  double back_face_fraction = 0;         // what it sends onto the backs of one-sided faces
  double solution_escape_fraction = 0;   // power.escaped
  double departure = 0;                  // solution - geometric - back: > 0 lost, < 0 created
  double departure_standard_error = 0;   // of the Monte Carlo estimate
  uint64_t rays = 0;
  double seconds = 0;
};

// What both methods report, under one name each.
struct CoreStats {
  uint64_t elements = 0;
  uint64_t leaves = 0;
  // Element-pair form factors computed: flat, the facing pairs; hierarchical, link factors.
  uint64_t form_factors = 0;
  // Point-to-polygon kernel calls inside those factors. JSON: "kernel_evaluations" (flat),
  // "ff_point_evaluations" (hierarchical), the names the file format has always had.
  uint64_t kernel_evaluations = 0;
  uint64_t rays = 0;       // visibility rays traced
  int64_t iterations = 0;  // sweeps of the iterative solver, over all solves
  double residual = 0;     // of the last solve (flat: residual; hierarchical: change of B)
  bool converged = false;
  std::map<std::string, double> seconds;  // wall seconds per phase, "total" among them
  uint64_t peak_memory_bytes = 0;         // of the process so far
  // JSON: "warnings" (hierarchical), "warning" (flat, where it is at most the one message of a
  // solve that did not converge, and the key is absent without it).
  std::vector<std::string> warnings;
  std::optional<EnergyBalanceStats> energy_balance;  // absent when the check did not run
  // What conditioning did to the scene solved (Scene::conform; absent for an uncut scene).
  // JSON: "conform", null when absent.
  std::optional<ConformReport> conform;
};

struct FlatStats : CoreStats {
  uint64_t element_pairs = 0;          // unordered pairs facing each other
  std::string ff_rule;                 // "adaptive", or "link rule, N x N far"
  uint64_t partly_occluded_pairs = 0;  // visible fraction strictly between 0 and 1
  std::string solver;                  // jacobi, gauss-seidel, southwell, direct
  std::optional<int64_t> shots;        // southwell only
  int factorizations = 0;              // LU factorizations kept (direct), one per distinct channel
  uint64_t matrix_bytes = 0;           // the dense form-factor matrix
};

// The refinement budgets in force (0: none) and the one that stopped refinement, if any.
struct BudgetStats {
  uint64_t max_links = 0;
  uint64_t max_elements = 0;
  uint64_t max_memory = 0;
  double time_limit = 0;
  uint64_t estimated_memory_bytes = 0;  // refinement_memory_bytes of the final hierarchy
  uint64_t peak_estimated_memory_bytes = 0;  // the largest estimate of any refinement pass
  std::string stopped_by;               // max_links, max_elements, max_memory, time_limit or ""
};

// The leaves' shares of their ancestors' links (hierarchy/leaf_shares.h): entries receiving
// and sending, their bytes, and the point factors they took (in kernel_evaluations too).
struct LeafShareStats {
  uint64_t entries = 0;
  uint64_t bytes = 0;
  uint64_t point_evaluations = 0;
};

// The final gather at points (solvers/final_gather.h): what it gathered and what it cost. Its
// rays are in CoreStats::rays too, its time in seconds["final_gather"] and "total".
struct FinalGatherStats {
  uint64_t points = 0;
  uint64_t surface_links = 0;   // (point, surface link) pairs gathered by the point's own factor
  uint64_t cluster_links = 0;   // (point, cluster link) pairs taken at the hierarchy's factor
  uint64_t sources_opened = 0;  // inner source elements opened to their children at a point
  uint64_t rays = 0;
  double seconds = 0;
};

// The final gather at what users see (render/view_gather.h, --view-gather): at the smooth
// reconstruction's vertices, and in `hrad render` with "pixels" also at every camera sample's
// hit point. Its rays are in CoreStats::rays too, its time in seconds["view_gather"] and
// "total".
struct ViewGatherStats {
  std::string mode;  // "vertices" or "pixels"
  FinalGatherStats vertices;
  std::optional<FinalGatherStats> pixels;  // "pixels" only
};

// A form-factor sum over the leaves (hierarchical.cpp, leaf_factor_sums).
struct FactorSumSummary {
  double min = 0;
  double max = 0;
  double area_mean = 0;
};

// A leaf whose gathering factor sum stayed above 1 + kFactorSumTolerance after the check
// (solvers/hierarchical.h): the leaf, its sum, and the link that gives it the most.
struct FactorSumExcess {
  uint64_t leaf = 0;      // element id (LeafMesh::id)
  int face = -1;          // its OBJ face (Scene::faces index)
  int line = 0;           // and that face's line
  double sum = 0;
  uint64_t source = 0;    // the largest link's source element
  int source_face = -1;   // its face (-1 for a cluster)
  int source_line = 0;
  double factor = 0;      // that link's factor
};

struct LeafFactorSums {
  FactorSumSummary gather;  // links at the leaf and its ancestors
  FactorSumSummary shoot;   // links whose source is the leaf or an ancestor
  // Leaves still above the tolerance, the largest sums first (at most kListedExcesses).
  std::vector<FactorSumExcess> above;
  uint64_t leaves_above = 0;      // all of them
  double area_above_fraction = 0;  // their share of the scene's area
};
constexpr size_t kListedExcesses = 10;

// What the factor-sum check did (HierarchicalSolver::check_factor_sums), over every round.
struct FactorSumCheck {
  int passes = 0;               // Hierarchy::refine_into passes of their own (before the last solve)
  uint64_t leaves_flagged = 0;  // leaves above the tolerance at each check, summed over the checks
  uint64_t links_refined = 0;   // links refined by those passes (a round's marks go in its own pass)
  // Leaves still above after them, before the last solve, whose own links were integrated
  // again by first hits (Hierarchy::reintegrate_by_first_hits), and the links that changed.
  uint64_t leaves_reintegrated = 0;
  uint64_t links_reintegrated = 0;
  // The contraction guard (GatherState::leaf_scale) on the final links: the leaves whose
  // irradiance it scaled by 1 / S (S > 1), their share of the scene's area, the smallest scale.
  uint64_t guarded_leaves = 0;
  double guarded_area_fraction = 0;
  double smallest_scale = 1;
};

struct HierarchicalStats : CoreStats {
  uint64_t links = 0;
  int max_depth = 0;
  uint64_t clusters = 0;
  uint64_t cluster_links = 0;
  uint64_t unresolved_cluster_links = 0;
  // Patches no light reaches (hierarchy/hierarchy.h, RefineParams::dark_rays), left out of the
  // clusters and the links, and their share of the scene's area.
  uint64_t dark_patches = 0;
  double dark_area_fraction = 0;
  LeafShareStats leaf_shares;
  uint64_t reciprocal_factors = 0;
  uint64_t oracle_estimates = 0;
  uint64_t occluded_pairs_dropped = 0;
  // The first round's links found wholly hidden where an end could split, judged again after
  // the first solve, and how many of them were split then (hierarchy/hierarchy.h).
  uint64_t hidden_links_revisited = 0;
  uint64_t hidden_links_split = 0;
  uint64_t bytes_per_link = 0;
  uint64_t link_bytes = 0;
  std::vector<double> residual_history;  // every sweep's, over all solves
  std::string stopped_by;                // the last solve's: tol, max_iterations, stalled, ...
  // What the last solve's B may still be off by, relative (error_estimate, hier_iterate.h):
  // its residual bound, where it stopped short of tol.
  double error_estimate = 0;
  int refinement_rounds = 0;
  std::string refinement_stopped_by;
  BudgetStats budget;
  double power_imbalance = 0;  // |emitted - absorbed - escaped| / emitted, summed over RGB
  LeafFactorSums leaf_factor_sums;
  FactorSumCheck factor_sum_check;
  std::optional<FinalGatherStats> final_gather;  // absent when no points were asked for
  std::optional<ViewGatherStats> view_gather;    // absent with --view-gather none
};

using MethodStats = std::variant<FlatStats, HierarchicalStats>;

const CoreStats& core_stats(const MethodStats& stats);

// The "stats" of `hrad solve`; the only place stats become JSON.
nlohmann::json to_json(const FlatStats& stats);
nlohmann::json to_json(const HierarchicalStats& stats);
nlohmann::json to_json(const MethodStats& stats);
nlohmann::json to_json(const BudgetStats& budget);
nlohmann::json to_json(const LeafFactorSums& sums);
nlohmann::json to_json(const FactorSumCheck& check);
nlohmann::json to_json(const LeafShareStats& shares);
nlohmann::json to_json(const EnergyBalanceStats& balance);
nlohmann::json to_json(const FinalGatherStats& gather);
nlohmann::json to_json(const ViewGatherStats& gather);
// Scene conditioning's report (scene.h), without the per-face list (solution_json puts each
// face's left-out area beside the face).
nlohmann::json to_json(const ConformReport& report);

}  // namespace hrad
