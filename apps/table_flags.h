// A flag per row of one of the library's options tables (solvers/option_table.h: the solve
// options, the reference options). Types, ranges and the method each applies to are checked by
// the library, not by CLI11, so the command line and the Python module refuse the same values
// with the same message.
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <string>

#include "solvers/option_table.h"

namespace hrad::app {

// The values as the command line gave them: one entry per row, text as typed or a flag's count.
struct TableFlags {
  std::map<std::string, std::string> text;
  std::map<std::string, CLI::Option*> given;
};

template <class Options>
void add_table_flags(CLI::App* cmd, const OptionTable<Options>& table, TableFlags& flags) {
  for (const auto& o : table.rows()) {
    const std::string flag = "--" + o.name;
    const std::string methods = methods_text(o.methods, table.selector());
    const std::string help = o.help + " (" + (methods == "all" ? "" : methods + "; ") + "default " +
                             o.default_text + ")";
    // A flag's text is "true", or what followed '=' (--no-visibility=false).
    flags.given[o.name] = o.type == OptionType::flag
                              ? cmd->add_flag(flag, flags.text[o.name], help)
                              : cmd->add_option(flag, flags.text[o.name], help);
  }
}

// Sets what the command line gave, in the table's order, through the table's checks
// (InputError naming the flag).
template <class Options>
void apply_table_flags(const OptionTable<Options>& table, const TableFlags& flags, Options& o) {
  for (const auto& row : table.rows()) {
    if (flags.given.at(row.name)->count() == 0) continue;
    const std::string flag = "--" + row.name;
    table.set(o, flag, table.parse(flag, flags.text.at(row.name)));
  }
}

}  // namespace hrad::app
