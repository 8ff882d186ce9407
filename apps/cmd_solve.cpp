// hrad solve: one radiosity solution, as JSON (patches, power, stats: docs/design.md, "Solvers").
#include "apps/commands.h"
#include "apps/solve_options.h"

namespace hrad::app {

void add_solve(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "solve", "solve a scene: per-patch radiosity, power and cost as JSON (stdout without --json)");
  auto s = std::make_shared<SolveSettings>();
  add_solve_options(cmd, *s);
  cmd->callback([&action, s] {
    action = [s] {
      const std::unique_ptr<SolveRun> run = run_solve(*s);
      write_solve_outputs(*s, *run, /*to_stdout=*/true);
      return solve_exit_status(*run);
    };
  });
}

}  // namespace hrad::app
