// hrad reference: a reference solution at the evaluation points, as a JSON file that
// `hrad solve --reference FILE` measures against. Its options are the library's reference
// table (reference/reference.h), the entry point make_reference.
#include <cstdio>

#include "apps/commands.h"
#include "apps/scene_option.h"
#include "apps/solve_options.h"
#include "apps/table_flags.h"
#include "reference/reference.h"
#include "util/check.h"
#include "util/output_file.h"

namespace hrad::app {

void add_reference(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "reference", "a reference B at fixed evaluation points (fine flat or Monte Carlo), as JSON");
  struct Settings {
    std::string scene, out;
    ImportOptions import;
    bool no_conform = false;
    TableFlags flags;
  };
  auto s = std::make_shared<Settings>();
  add_scene_argument(cmd, s->scene, s->import, &s->no_conform);
  cmd->add_option("--out", s->out, "the reference file to write (JSON)")->required();
  add_table_flags(cmd, reference_option_table(), s->flags);
  cmd->callback([&action, s] {
    action = [s] {
      ReferenceOptions o;
      apply_table_flags(reference_option_table(), s->flags, o);
      check_reference_options(o);  // before the scene, which may take long to load
      const Scene scene = load_input_scene(s->scene, s->import, s->no_conform);
      print_warnings(scene);
      const Reference ref = make_reference(scene, o);
      write_text_file(s->out, reference_json(ref).dump() + "\n");
      std::fprintf(stderr, "hrad: %s reference of %zu points in %.3g s\n", ref.kind.c_str(),
                   ref.points.size(), ref.cost.value("seconds", 0.0));
      return 0;
    };
  });
}

}  // namespace hrad::app
