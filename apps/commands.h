// The subcommands of `hrad`; each file of apps/ adds one to the CLI11 app.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "util/output_file.h"

namespace hrad::app {

// Exit statuses: 0 success; 1 a resource failed (memory, the Embree device); 2 bad input,
// nothing written; 3 an answer written but not to be trusted (solvers/trust.h: diverged, or
// energy off by more than 5% of the emission).
constexpr int kExitInputError = 2;
constexpr int kExitUntrusted = 3;

// Each returns the action to run if its subcommand was chosen; the action returns the exit
// status.
using Action = std::function<int()>;
void add_formfactors(CLI::App& app, Action& action);
void add_solve(CLI::App& app, Action& action);
void add_render(CLI::App& app, Action& action);
void add_compare(CLI::App& app, Action& action);
void add_reference(CLI::App& app, Action& action);
void add_options(CLI::App& app, Action& action);
void add_info(CLI::App& app, Action& action);

// A command's JSON result: to `path` (a temporary renamed into place), or to standard output
// when path is empty.
inline void emit_json(const std::string& path, const nlohmann::json& j) {
  if (path.empty()) {
    std::printf("%s\n", j.dump(1).c_str());
  } else {
    write_text_file(path, j.dump(1) + "\n");
  }
}

}  // namespace hrad::app
