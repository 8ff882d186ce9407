// The options shared by every subcommand that solves (solve, render): method, its settings,
// threads and seed.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "scene/scene.h"
#include "solvers/flat.h"
#include "solvers/hierarchical.h"
#include "solvers/solution.h"

namespace hrad::app {

struct SolveSettings {
  std::string scene;
  std::string method = "hierarchical";
  std::string solver;  // empty: the method's default
  int threads = 0;     // 0: all cores
  uint64_t seed = 1;
  int rays = 16;
  bool no_visibility = false;
  FlatOptions flat;
  HierarchicalOptions hier;
};

// Adds SCENE and the solve flags to a subcommand.
void add_solve_options(CLI::App* cmd, SolveSettings& s);

// Loads the scene (warnings to stderr), checks it can be solved, runs the method. The thread
// limit stays in force for the rest of the process (so rendering obeys it too).
struct SolveRun {
  Scene scene;
  Solution solution;
};
SolveRun run_solve(SolveSettings& s);

// Limits TBB to n threads (n <= 0: no limit) for the rest of the process.
void limit_threads(int n);

// Prints every scene warning to stderr as "hrad: warning: ...".
void print_warnings(const Scene& scene);

}  // namespace hrad::app
