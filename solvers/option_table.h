// A table of options: name, type, range, typed default, help, and the methods (or kinds) each
// applies to, with how to set it on an options struct and read it back. The solve options
// (solvers/options.h) and the reference options (reference/reference.h) are each one table;
// the command line and the Python module set options only through them, and the method
// structs are checked against them, so a range or a default is written once.
//
// A value of the wrong type or out of range, or an option given for a method it does not apply
// to, is an InputError naming the option as the caller spelled it ("--min-area", "min_area").
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "util/check.h"

namespace hrad {

enum class OptionType { integer, real, text, flag };

// A value as the caller has it: the command line gives text (OptionTable::parse makes it
// typed), the Python module its objects' types. An integer is accepted for a real.
using OptionValue = std::variant<bool, int64_t, double, std::string>;

// A checked value as its row's type holds it: an integer, or a number (an integer is accepted
// for a real).
inline int64_t option_int(const OptionValue& v) { return std::get<int64_t>(v); }
inline double option_real(const OptionValue& v) {
  return std::holds_alternative<int64_t>(v) ? static_cast<double>(std::get<int64_t>(v))
                                            : std::get<double>(v);
}

// The largest count an integer option takes (--seed, --max-links): it fits int64 and uint64.
constexpr double kMaxOptionCount = 9.0e18;

// The options a struct was given, canonical name and the caller's spelling, in order.
using GivenOptions = std::vector<std::pair<std::string, std::string>>;

// A row without its struct: what the checks, the help and the generated tables read.
struct OptionRow {
  std::string name;  // canonical: lower case with '-' ("min-area"); CLI "--min-area",
                     // Python "min_area"
  OptionType type = OptionType::integer;
  double min = 0, max = 0;           // integer and real: the inclusive range
  std::vector<std::string> choices;  // text: the allowed values (empty: any)
  // The default as a value, where one value is every method's default (empty: it depends on
  // the method, or it is not a value: "the oracle's"); default_text is made from it unless
  // words say more ("0 (none)").
  std::optional<OptionValue> default_value;
  std::string default_text;  // for help and the README
  std::string help;
  unsigned methods = ~0u;  // bits of the methods (kinds) it applies to
};

// A row of the table of Options: set writes a checked value; get reads the struct's value, or
// nothing where the struct holds "unset" (eps < 0: the oracle's).
template <class Options>
struct OptionSpec : OptionRow {
  void (*set)(Options&, const OptionValue&) = nullptr;
  std::optional<OptionValue> (*get)(const Options&) = nullptr;
};

// The option that chooses among a table's methods ("method", or "kind" for a reference), the
// word for them, and their names, bit k of OptionRow::methods naming names[k].
struct OptionSelector {
  std::string option;
  std::string word;
  std::vector<std::string> names;
};

// "--min-area", "min_area" and "min-area" are all "min-area".
std::string canonical_option_name(const std::string& spelled);
// A range's bound as the tables print it (15 digits, "inf").
std::string option_number_text(double x);
// A default as the tables print it: the shortest that reads back ("1e-6", "65536", "0.5").
std::string default_number_text(double x);
std::string default_value_text(const OptionValue& v);

// A row, its default text made from its typed default unless words are given (def_text).
template <class Options>
OptionSpec<Options> option_row(std::string name, OptionType type, double lo, double hi,
                               std::vector<std::string> choices, std::optional<OptionValue> def,
                               std::string def_text, unsigned methods, std::string help,
                               void (*set)(Options&, const OptionValue&),
                               std::optional<OptionValue> (*get)(const Options&)) {
  OptionSpec<Options> s;
  s.name = std::move(name);
  s.type = type;
  s.min = lo;
  s.max = hi;
  s.choices = std::move(choices);
  s.default_text = def_text.empty() && def ? default_value_text(*def) : std::move(def_text);
  s.default_value = std::move(def);
  s.help = std::move(help);
  s.methods = methods;
  s.set = set;
  s.get = get;
  return s;
}

// Throws InputError naming `spelled` unless the value has the row's type, lies in its range
// and is one of its choices.
void check_option_value(const OptionRow& row, const std::string& spelled, const OptionValue& v);
// A command-line value, typed by the row. Throws InputError naming `spelled`.
OptionValue parse_option_text(const OptionRow& row, const std::string& spelled,
                              const std::string& text);

// The rows of a table without their structs, for the functions below.
std::string options_markdown(const std::vector<const OptionRow*>& rows,
                             const OptionSelector& selector);
nlohmann::json options_json(const std::vector<const OptionRow*>& rows,
                            const OptionSelector& selector);
// "all", or the names of the bits set.
std::string methods_text(unsigned methods, const OptionSelector& selector);
// Throws InputError unless the row applies to the method `method` (an index into the
// selector's names): "applies to the flat method only, not to hierarchical: add --method flat
// or leave it out".
void check_option_applies(const OptionRow& row, const std::string& spelled, size_t method,
                          const OptionSelector& selector);

template <class Options>
class OptionTable {
 public:
  OptionTable(OptionSelector selector, std::vector<OptionSpec<Options>> rows)
      : selector_(std::move(selector)), rows_(std::move(rows)) {
    for (const auto& r : rows_) {
      HRAD_CHECK(r.set != nullptr && r.get != nullptr);
      plain_.push_back(&r);
    }
  }
  OptionTable(const OptionTable&) = delete;
  OptionTable& operator=(const OptionTable&) = delete;

  const std::vector<OptionSpec<Options>>& rows() const { return rows_; }
  const OptionSelector& selector() const { return selector_; }

  // The row of a name as the caller spelled it, or null.
  const OptionSpec<Options>* find(const std::string& spelled) const {
    const std::string name = canonical_option_name(spelled);
    for (const auto& r : rows_) {
      if (r.name == name) return &r;
    }
    return nullptr;
  }

  // Checks type, range and choices, sets the option and records it in o.given.
  void set(Options& o, const std::string& spelled, const OptionValue& value) const {
    const OptionSpec<Options>& row = at(spelled);
    check_option_value(row, spelled, value);
    row.set(o, value);
    o.given.emplace_back(row.name, spelled);
  }

  OptionValue parse(const std::string& spelled, const std::string& text) const {
    return parse_option_text(at(spelled), spelled, text);
  }

  // Every option given applies to the method `method` (index into the selector's names), and
  // every value the struct holds lies in its row's range: the same checks for a struct filled
  // through set() as for one a library caller filled itself.
  void check(const Options& o, size_t method) const {
    for (const auto& [name, spelled] : o.given) {
      const OptionSpec<Options>* row = find(name);
      HRAD_CHECK(row != nullptr);
      check_option_applies(*row, spelled, method, selector_);
    }
    check_values(o, method);
  }
  // The values alone: each row that applies to `method` and holds a value.
  void check_values(const Options& o, size_t method) const {
    for (const auto& r : rows_) {
      if (!(r.methods & (1u << method))) continue;
      if (const std::optional<OptionValue> v = r.get(o)) check_option_value(r, "--" + r.name, *v);
    }
  }

  std::string markdown() const { return options_markdown(plain_, selector_); }
  nlohmann::json json() const { return options_json(plain_, selector_); }

 private:
  const OptionSpec<Options>& at(const std::string& spelled) const {
    const OptionSpec<Options>* row = find(spelled);
    if (row == nullptr) throw input_error(spelled, 0, "unknown option");
    return *row;
  }

  OptionSelector selector_;
  std::vector<OptionSpec<Options>> rows_;
  std::vector<const OptionRow*> plain_;
};

}  // namespace hrad
