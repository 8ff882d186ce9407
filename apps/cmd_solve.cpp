// hrad solve: one radiosity solution, as JSON (DESIGN.md's patches, power, stats).
#include <cstdio>

#include "apps/commands.h"
#include "apps/solve_options.h"
#include "scene/output_file.h"

namespace hrad::app {

void add_solve(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("solve", "solve a scene; per-patch radiosity, power and cost as JSON");
  auto s = std::make_shared<SolveSettings>();
  auto json_path = std::make_shared<std::string>();
  add_solve_options(cmd, *s);
  cmd->add_option("--json", *json_path, "write the result here (default: standard output)");
  cmd->callback([&action, s, json_path] {
    action = [s, json_path] {
      const SolveRun run = run_solve(*s);
      const nlohmann::json j = solution_json(run.scene, run.solution);
      if (j["stats"].contains("warning")) {
        std::fprintf(stderr, "hrad: warning: %s\n", j["stats"]["warning"].get<std::string>().c_str());
      }
      if (json_path->empty()) {
        std::printf("%s\n", j.dump(1).c_str());
      } else {
        write_text_file(*json_path, j.dump(1) + "\n");
      }
      return 0;
    };
  });
}

}  // namespace hrad::app
