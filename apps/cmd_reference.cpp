// hrad reference: a reference solution at the evaluation points, as a JSON file that
// `hrad solve --reference FILE` measures against.
#include <cstdio>

#include "apps/commands.h"
#include "apps/scene_option.h"
#include "apps/solve_options.h"
#include "reference/reference.h"
#include "util/check.h"
#include "util/output_file.h"

namespace hrad::app {

void add_reference(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "reference", "a reference B at fixed evaluation points (fine flat or Monte Carlo), as JSON");
  struct Settings {
    std::string scene, kind, out;
    ImportOptions import;
    bool no_conform = false;
    int threads = 0;
    ReferenceOptions o;
  };
  auto s = std::make_shared<Settings>();
  add_scene_argument(cmd, s->scene, s->import, &s->no_conform);
  cmd->add_option("--kind", s->kind, "flat (a fine flat solution) or montecarlo (path traced)")
      ->required()
      ->check(CLI::IsMember({"flat", "montecarlo"}));
  cmd->add_option("--out", s->out, "the reference file to write (JSON)")->required();
  cmd->add_option("--samples", s->o.montecarlo.samples,
                  "montecarlo: paths per evaluation point (default 256)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--flat-subdiv", s->o.flat_subdiv, "flat: n x n elements per patch (default 16)")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--rays", s->o.flat_rays, "flat: visibility rays per element pair (default 16)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--ff-tol", s->o.flat_ff_tol,
                  "flat: relative tolerance of each element form factor (default 1e-4)")
      ->check(CLI::Range(1e-14, 1.0));
  cmd->add_option("--points", s->o.points.total,
                  "evaluation points over the scene, shared out by area (default 4096)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--min-points", s->o.points.min_per_patch,
                  "evaluation points on a patch at least (default 16)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", s->threads, "worker threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", s->o.seed,
                  "seed of the flat visibility rays and the Monte Carlo paths (default 1)");
  cmd->callback([&action, s] {
    action = [s] {
      limit_threads(s->threads);
      const Scene scene = load_input_scene(s->scene, s->import, s->no_conform);
      print_warnings(scene);
      if (!scene.has_emitter()) {
        throw input_error(s->scene, 0,
                          "the scene has no emitter (no material with a positive Ke), so every "
                          "radiosity is zero; give a light a Ke");
      }
      const Reference ref = s->kind == "flat" ? make_flat_reference(scene, s->o)
                                              : make_montecarlo_reference(scene, s->o);
      write_text_file(s->out, reference_json(ref).dump() + "\n");
      std::fprintf(stderr, "hrad: %s reference of %zu points in %.3g s\n", ref.kind.c_str(),
                   ref.points.size(), ref.cost.value("seconds", 0.0));
      return 0;
    };
  });
}

}  // namespace hrad::app
