// hrad solve: one radiosity solution, as JSON (DESIGN.md's patches, power, stats).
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
      write_solve_outputs(*s, run_solve(*s), /*to_stdout=*/true);
      return 0;
    };
  });
}

}  // namespace hrad::app
