// The subcommands of `hrad`; each file of apps/ adds one to the CLI11 app.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace hrad::app {

// Each returns the action to run if its subcommand was chosen; the action returns the exit
// status.
using Action = std::function<int()>;
void add_formfactors(CLI::App& app, Action& action);
void add_solve(CLI::App& app, Action& action);
void add_render(CLI::App& app, Action& action);
void add_compare(CLI::App& app, Action& action);
void add_reference(CLI::App& app, Action& action);

}  // namespace hrad::app
