// The options shared by every subcommand that solves (solve, render): method, its settings,
// threads and seed.
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <memory>
#include <string>

#include "apps/table_flags.h"
#include "render/reconstruction.h"
#include "render/view_gather.h"
#include "scene/scene.h"
#include "solvers/flat.h"
#include "solvers/hierarchical.h"
#include "solvers/options.h"
#include "solvers/solution.h"

namespace hrad::app {

struct SolveSettings {
  std::string scene;
  ImportOptions import;
  bool no_conform = false;  // the faces as given (kernels/conditioning.h)
  // The solve options as the command line gave them, one per row of the library's table
  // (solvers/options.h).
  TableFlags flags;
  SolveOptions options;  // filled from the above by apply_solve_options
  // Outputs of the solve (both `solve` and `render` take them).
  std::string json;       // solve JSON; `solve` prints it to stdout when empty
  std::string reference;  // reference file: adds "error" to the JSON
  std::string ply;        // leaf mesh with vertex radiosity
  // --view-gather as given (render/view_gather.h); empty: the default, none in `hrad solve`,
  // kRenderViewGather in `hrad render` where the solve has a final gather (hierarchical,
  // --gather-rays > 0), else none.
  std::string view_gather;
  bool renders = false;  // the command renders an image (hrad render): "pixels" applies
};

// Adds SCENE, a flag per row of the options table and the outputs to a subcommand.
void add_solve_options(CLI::App* cmd, SolveSettings& s);

// Sets s.options from what the command line gave, through the library's checks (InputError
// naming the flag).
void apply_solve_options(SolveSettings& s);

// Loads the scene (warnings to stderr), checks it can be solved (check_solvable) and that the
// reference (if any) is of this scene, runs the method (solve, solvers/options.h), and with a
// view gather gathers the reconstruction's vertices (view_solution). The thread limit
// stays in force for the rest of the process (so rendering obeys it too). Held by pointer:
// the solver and the reconstruction refer to the scene and the solution where they are.
struct SolveRun {
  Scene scene;
  Solution solution;
  std::unique_ptr<HierarchicalSolver> solver;  // hierarchical: its hierarchy, for the gather
  // The smooth reconstruction (vertex values gathered with a view gather), when a view gather,
  // a reference or --ply asked for it, and the view gather's mode and PointGather.
  SolutionView view;
  nlohmann::json json;  // solution_json, with "error" when a reference was given
};
std::unique_ptr<SolveRun> run_solve(SolveSettings& s);

// Writes the --json and --ply outputs of a run (the JSON to stdout if to_stdout and no --json)
// and prints a short summary to stderr.
void write_solve_outputs(const SolveSettings& s, const SolveRun& run, bool to_stdout);

// The exit status of a command that solved: 0, or 3 for an answer that cannot be trusted
// (Solution::untrusted_reasons), whose reasons it prints as the last line on stderr.
int solve_exit_status(const SolveRun& run);

// Progress on stderr as one updated line, when stderr is a terminal; the line ends (a newline)
// when the TerminalProgress goes out of scope.
class TerminalProgress {
 public:
  TerminalProgress();
  ~TerminalProgress();
  ProgressCallback callback();

 private:
  bool tty_;
  std::shared_ptr<bool> shown_ = std::make_shared<bool>(false);
};

// Limits TBB to n threads (n <= 0: no limit) for the rest of the process.
void limit_threads(int n);

// Prints every scene warning to stderr as "hrad: warning: ...".
void print_warnings(const Scene& scene);

}  // namespace hrad::app
