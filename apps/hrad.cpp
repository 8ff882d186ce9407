// hrad: the command line. Thin: parses options, calls the library, writes what it returns.
// Input errors (hrad::InputError) exit with status 2 and leave no output file.
#include <cstdio>
#include <exception>

#include "apps/commands.h"
#include "scene/check.h"
#include "scene/output_file.h"

int main(int argc, char** argv) {
  CLI::App app{"hrad: hierarchical radiosity with flat and analytic references"};
  app.require_subcommand(1);
  hrad::app::Action action;
  hrad::app::add_formfactors(app, action);
  hrad::app::add_solve(app, action);
  hrad::app::add_render(app, action);
  hrad::app::add_compare(app, action);
  hrad::app::add_reference(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  hrad::install_interrupt_cleanup();
  try {
    return action ? action() : 2;
  } catch (const hrad::InputError& e) {
    std::fprintf(stderr, "hrad: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    // Not the user's input: a resource (memory, Embree device) failed.
    std::fprintf(stderr, "hrad: failed: %s\n", e.what());
    return 1;
  }
}
