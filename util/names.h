// Names of enumerations, one table each: the options tables' choices, the parsers and the JSON
// all read the same table, so a value has one spelling everywhere.
//
// An enumeration E gets its table by a specialisation next to its definition:
//
//   template <> struct Names<Clustering> {
//     static constexpr NameTable<Clustering, 3> table = {{{Clustering::none, "none"}, ...}};
//   };
//
// and then name_of(e), from_name<E>(text) and names_of<E>() work for it.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "util/check.h"

namespace hrad {

template <class E>
struct Names;  // specialised for each named enumeration

template <class E, size_t N>
using NameTable = std::array<std::pair<E, const char*>, N>;

template <class E>
const char* name_of(E value) {
  for (const auto& [e, name] : Names<E>::table) {
    if (e == value) return name;
  }
  return "?";
}

template <class E>
std::optional<E> from_name(std::string_view name) {
  for (const auto& [e, n] : Names<E>::table) {
    if (name == n) return e;
  }
  return std::nullopt;
}

template <class E>
std::vector<std::string> names_of() {
  std::vector<std::string> out;
  for (const auto& entry : Names<E>::table) out.emplace_back(entry.second);
  return out;
}

// "a, b or c" (last_word "or") or "a, b and c".
inline std::string names_text(const std::vector<std::string>& names, const char* last_word = "or") {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? std::string(" ") + last_word + " " : ", ";
    out += names[i];
  }
  return out;
}

// The value of a name, or an InputError naming `option` and the names it takes.
template <class E>
E parse_name(std::string_view name, const std::string& option) {
  if (const std::optional<E> e = from_name<E>(name)) return *e;
  throw input_error(option, 0,
                    "'" + std::string(name) + "' is not one of " + names_text(names_of<E>()));
}

}  // namespace hrad
