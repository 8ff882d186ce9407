// The options of a solve, in one table: name, type, range, default, help and the methods each
// applies to. The command line (apps/), the Python module (python/) and experiments/sweep.py
// (through `hrad options --json`) are driven by it, and the README's options table is generated
// from it (`hrad options --markdown`). Validation lives here: a value of the wrong type or out
// of range, or an option given for a method it does not apply to, is an InputError naming the
// option as the caller spelled it.
//
// Adding an option is one row of the table in options.cpp (and the field it sets).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "scene/scene.h"
#include "solvers/flat.h"
#include "solvers/hierarchical.h"
#include "solvers/energy_balance.h"
#include "solvers/solution.h"

namespace hrad {

// Bits of OptionSpec::methods.
enum MethodBit : unsigned { kFlat = 1u, kHierarchical = 2u, kAllMethods = 3u };

enum class OptionType { integer, real, text, flag };

// A value as the caller has it: the command line gives text (parse_option_text makes it
// typed), the Python module its objects' types. An integer is accepted for a real.
using OptionValue = std::variant<bool, int64_t, double, std::string>;

struct SolveOptions {
  std::string method = "hierarchical";
  std::string solver;          // empty: the method's default
  int threads = 0;             // 0: all cores; applied by the caller (a process-wide limit)
  uint64_t seed = 1;
  int rays = 16;
  bool no_visibility = false;
  double tol = -1;             // < 0: the method's default
  int max_iterations = -1;     // < 0: the method's default
  long balance_rays = 1 << 16; // the energy-balance check's rays (0: no check)
  FlatOptions flat;
  HierarchicalOptions hier;
  // The options set through set_option, canonical name and the caller's spelling, in order.
  std::vector<std::pair<std::string, std::string>> given;
};

struct OptionSpec {
  std::string name;            // canonical: lower case with '-' ("min-area"); CLI "--min-area",
                               // Python "min_area"
  OptionType type;
  double min = 0, max = 0;     // integer and real: the inclusive range
  std::vector<std::string> choices;  // text: the allowed values (empty: any)
  std::string default_text;    // for help and the README
  std::string help;
  unsigned methods = kAllMethods;
  void (*set)(SolveOptions&, const OptionValue&) = nullptr;
};

const std::vector<OptionSpec>& solve_option_table();

// The row of a name as the caller spelled it ("--min-area", "min_area", "min-area"), or null.
const OptionSpec* find_option(const std::string& spelled);

// Checks type and range and sets the option. Throws InputError naming `spelled`.
void set_option(SolveOptions& options, const std::string& spelled, const OptionValue& value);

// A command-line value, typed by the option's row. Throws InputError naming `spelled`.
OptionValue parse_option_text(const std::string& spelled, const std::string& text);

// Checks the options against each other: every given option applies to the method, the solver
// is one of the method's. Throws InputError.
void check_solve_options(const SolveOptions& options);

// The options of each method's solver, the shared ones (solver, rays, seed, tol, ...) filled in.
FlatOptions flat_options(const SolveOptions& options);
HierarchicalOptions hierarchical_options(const SolveOptions& options);
// The energy-balance check's (solvers/energy_balance.h), which solve() runs after the method.
EnergyBalanceOptions energy_balance_options(const SolveOptions& options);

// What solve() does after the method, for every caller that runs a method itself (the Python
// module keeps the solver for its links): the energy-balance check, what conditioning did to
// the scene (Scene::conform) into the stats, and whether the answer can be trusted
// (Solution::untrusted_reasons, solvers/trust.h).
void finish_solution(const Scene& scene, const SolveOptions& options, Solution& solution);

// Solves by the chosen method (check_solve_options first). progress gets the long phases'
// state, in words; the library itself never prints.
// With points given, the hierarchical method also evaluates B at them (Solution::point_B, by
// the final gather unless --gather-rays is 0); the flat method leaves point_B empty.
Solution solve(const Scene& scene, const SolveOptions& options, ProgressCallback progress = {},
               const SurfacePoints* points = nullptr);

// The README's options table (Markdown), and the table as JSON for scripts (sweep.py).
std::string options_markdown();
nlohmann::json options_json();

}  // namespace hrad
