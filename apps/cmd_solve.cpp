// hrad solve: one radiosity solution, as JSON (DESIGN.md's patches, power, stats).
#include <cstdio>

#include "apps/commands.h"
#include "apps/solve_options.h"
#include "experiments/error_metrics.h"
#include "scene/output_file.h"

namespace hrad::app {

void add_solve(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("solve", "solve a scene; per-patch radiosity, power and cost as JSON");
  auto s = std::make_shared<SolveSettings>();
  auto json_path = std::make_shared<std::string>();
  auto reference_path = std::make_shared<std::string>();
  add_solve_options(cmd, *s);
  cmd->add_option("--json", *json_path, "write the result here (default: standard output)");
  cmd->add_option("--reference", *reference_path,
                  "add the error against this reference file (hrad reference) as \"error\"");
  cmd->callback([&action, s, json_path, reference_path] {
    action = [s, json_path, reference_path] {
      // The reference is checked against the scene before the solve, which may be long.
      Reference reference;
      if (!reference_path->empty()) {
        reference = read_reference_file(*reference_path);
        check_reference_scene(reference, load_scene(s->scene), *reference_path);
      }
      const SolveRun run = run_solve(*s);
      nlohmann::json j = solution_json(run.scene, run.solution);
      if (!reference_path->empty()) {
        j["error"] = error_json(solution_error(run.scene, run.solution, reference), reference);
        j["error"]["reference"]["file"] = *reference_path;
      }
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
