// The options of a solve, in one table (solvers/option_table.h): name, type, range, default,
// help and the methods each applies to. The command line (apps/), the Python module (python/)
// and experiments/sweep.py (through `hrad options --json`) are driven by it, and the README's
// options table is generated from it (`hrad options --markdown`). The defaults are the named
// constants of the stages that use them (kFlatSubdiv, kQuadrature, kMinAreaFraction, ...),
// which the method structs take too; the table is the only place that knows the ranges, and
// the methods check their structs against it (check_method_options).
//
// Adding an option is one row of the table in options.cpp (and the field it sets).
//
// solve() is the library's entry point for a whole solve, the one the command line and the
// Python module call: the options' cross checks, check_solvable, the thread limit, the method,
// the energy-balance check and the trust verdict.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "scene/scene.h"
#include "solvers/energy_balance.h"
#include "solvers/flat.h"
#include "solvers/hierarchical.h"
#include "solvers/option_table.h"
#include "solvers/solution.h"

namespace hrad {

// Bits of OptionRow::methods in the solve table: bit k is Names<Method>'s k-th method.
enum MethodBit : unsigned { kFlat = 1u, kHierarchical = 2u, kAllMethods = 3u };

// Worker threads an option may ask for at most (--threads, here and for `hrad reference`).
constexpr int kMaxThreads = 4096;

// Each method's struct held whole: a row sets the fields it names, and an option both methods
// take (seed, rays, tol, ...) sets both, so nothing is copied from one struct to another.
struct SolveOptions {
  Method method = Method::hierarchical;
  int threads = 0;  // 0: all cores; solve() limits TBB to this many while it runs
  FlatOptions flat;
  HierarchicalOptions hier;
  EnergyBalanceOptions balance;  // the check solve() runs after the method
  // The method whose solver --solver named (check_solve_options refuses the other's).
  std::optional<Method> solver_of;
  // The options set through the table, canonical name and the caller's spelling, in order.
  GivenOptions given;

  // The seed of the method's random numbers (--seed), for what a caller samples after the
  // solve (the renderer's pixels).
  uint64_t seed() const { return method == Method::flat ? flat.seed : hier.seed; }
};

const OptionTable<SolveOptions>& solve_option_table();

// The row of a name as the caller spelled it ("--min-area", "min_area", "min-area"), or null.
const OptionSpec<SolveOptions>* find_option(const std::string& spelled);

// Checks type and range and sets the option. Throws InputError naming `spelled`.
void set_option(SolveOptions& options, const std::string& spelled, const OptionValue& value);

// A command-line value, typed by the option's row. Throws InputError naming `spelled`.
OptionValue parse_option_text(const std::string& spelled, const std::string& text);

// Checks the options against each other: every given option applies to the method, the solver
// is one of the method's, and every value the method's struct holds is in its row's range (so a
// struct filled by hand is checked as one filled through set_option). Throws InputError.
void check_solve_options(const SolveOptions& options);

// A method's own struct against the table's ranges, for the methods' own entry points
// (solve_flat, HierarchicalSolver) that library callers reach without SolveOptions. Throws
// InputError naming the option ("--quadrature: 17 is out of range [1, 16]").
void check_method_options(const FlatOptions& options);
void check_method_options(const HierarchicalOptions& options);

// Solves by the chosen method: check_solve_options, check_solvable (scene/scene.h), the thread
// limit, the method, then the energy-balance check, what conditioning did to the scene
// (Scene::conform) into the stats, and whether the answer can be trusted
// (Solution::untrusted_reasons, solvers/trust.h). progress gets the long phases' state, in
// words; the library itself never prints.
// With points given, the hierarchical method also evaluates B at them (Solution::point_B, by
// the final gather unless --gather-rays is 0); the flat method leaves point_B empty.
// With keep given, a hierarchical solve leaves its solver there (its hierarchy: links, tree),
// a flat one leaves it empty.
Solution solve(const Scene& scene, const SolveOptions& options, ProgressCallback progress = {},
               const SurfacePoints* points = nullptr,
               std::unique_ptr<HierarchicalSolver>* keep = nullptr);

// The README's options table (Markdown), and the table as JSON for scripts (sweep.py).
std::string options_markdown();
nlohmann::json options_json();

}  // namespace hrad
