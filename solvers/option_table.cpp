#include "solvers/option_table.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace hrad {

namespace {

const char* type_name(OptionType t) {
  switch (t) {
    case OptionType::integer:
      return "an integer";
    case OptionType::real:
      return "a number";
    case OptionType::text:
      return "text";
    case OptionType::flag:
      return "a flag (true or false)";
  }
  return "?";
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + v[i];
  return out;
}

}  // namespace

std::string canonical_option_name(const std::string& spelled) {
  std::string s = spelled;
  while (!s.empty() && s.front() == '-') s.erase(s.begin());
  std::replace(s.begin(), s.end(), '_', '-');
  return s;
}

std::string option_number_text(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s.precision(15);
  s << x;
  return s.str();
}

namespace {

// The fewest digits of x in printf's `conversion` ('g' or 'e') that read back as x, the
// exponent without its padding (1e-6, not 1e-06; 6.5536e4, not 6.5536e+04).
std::string shortest(double x, char conversion) {
  char text[40];
  for (int digits = 1; digits <= 17; ++digits) {
    if (conversion == 'e') {
      std::snprintf(text, sizeof text, "%.*e", digits - 1, x);
    } else {
      std::snprintf(text, sizeof text, "%.*g", digits, x);
    }
    if (std::strtod(text, nullptr) == x) break;
  }
  std::string s = text;
  const size_t e = s.find('e');
  if (e != std::string::npos) {
    if (e + 1 < s.size() && s[e + 1] == '+') s.erase(e + 1, 1);
    size_t digit = e + 1;
    if (digit < s.size() && s[digit] == '-') ++digit;
    while (digit + 1 < s.size() && s[digit] == '0') s.erase(digit, 1);
  }
  return s;
}

}  // namespace

std::string default_number_text(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  // The shorter of the plain and the scientific form, the plain one where they tie: 65536,
  // 0.5, 1e-4.
  const std::string plain = shortest(x, 'g'), scientific = shortest(x, 'e');
  return scientific.size() < plain.size() ? scientific : plain;
}

std::string default_value_text(const OptionValue& v) {
  if (std::holds_alternative<bool>(v)) return std::get<bool>(v) ? "on" : "off";
  if (std::holds_alternative<int64_t>(v)) return std::to_string(std::get<int64_t>(v));
  if (std::holds_alternative<double>(v)) return default_number_text(std::get<double>(v));
  return std::get<std::string>(v);
}

void check_option_value(const OptionRow& row, const std::string& spelled, const OptionValue& v) {
  const bool type_ok = (row.type == OptionType::integer && std::holds_alternative<int64_t>(v)) ||
                       (row.type == OptionType::real && (std::holds_alternative<int64_t>(v) ||
                                                         std::holds_alternative<double>(v))) ||
                       (row.type == OptionType::text && std::holds_alternative<std::string>(v)) ||
                       (row.type == OptionType::flag && std::holds_alternative<bool>(v));
  if (!type_ok) throw input_error(spelled, 0, std::string("takes ") + type_name(row.type));
  if (row.type == OptionType::integer || row.type == OptionType::real) {
    const double x = option_real(v);
    // Integers compare as integers: near 9e18 a double cannot tell n from n + 1.
    const bool inside =
        row.type == OptionType::integer
            ? option_int(v) >= static_cast<int64_t>(row.min) &&
                  (std::isinf(row.max) || option_int(v) <= static_cast<int64_t>(row.max))
            : x >= row.min && x <= row.max;
    if (!inside) {
      throw input_error(
          spelled, 0,
          (std::holds_alternative<int64_t>(v) ? std::to_string(option_int(v)) : option_number_text(x)) +
              " is out of range [" + option_number_text(row.min) + ", " +
              option_number_text(row.max) + "]");
    }
  }
  if (row.type == OptionType::text && !row.choices.empty()) {
    const std::string& text = std::get<std::string>(v);
    if (std::find(row.choices.begin(), row.choices.end(), text) == row.choices.end()) {
      throw input_error(spelled, 0, "'" + text + "' is not one of " + join(row.choices, ", "));
    }
  }
}

OptionValue parse_option_text(const OptionRow& row, const std::string& spelled,
                              const std::string& text) {
  const auto bad = [&] {
    return input_error(spelled, 0, "'" + text + "' is not " + type_name(row.type));
  };
  switch (row.type) {
    case OptionType::integer: {
      char* end = nullptr;
      errno = 0;
      const long long x = std::strtoll(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || errno == ERANGE) throw bad();
      return int64_t(x);
    }
    case OptionType::real: {
      char* end = nullptr;
      const double x = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !std::isfinite(x)) throw bad();
      return x;
    }
    case OptionType::flag:
      if (text == "true" || text == "1" || text.empty()) return true;
      if (text == "false" || text == "0") return false;
      throw bad();
    case OptionType::text:
      return text;
  }
  throw bad();
}

std::string methods_text(unsigned methods, const OptionSelector& selector) {
  std::vector<std::string> names;
  for (size_t k = 0; k < selector.names.size(); ++k) {
    if (methods & (1u << k)) names.push_back(selector.names[k]);
  }
  return names.size() == selector.names.size() ? std::string("all") : join(names, ", ");
}

void check_option_applies(const OptionRow& row, const std::string& spelled, size_t method,
                          const OptionSelector& selector) {
  if (row.methods & (1u << method)) return;
  const std::string methods = methods_text(row.methods, selector);
  throw input_error(spelled, 0,
                    "applies to the " + methods + " " + selector.word + " only, not to " +
                        selector.names.at(method) + ": add --" + selector.option + " " + methods +
                        " or leave it out");
}

std::string options_markdown(const std::vector<const OptionRow*>& rows,
                             const OptionSelector& selector) {
  std::ostringstream out;
  out << "| option | type | range | default | " << selector.word << "s | meaning |\n";
  out << "|---|---|---|---|---|---|\n";
  for (const OptionRow* o : rows) {
    std::string range;
    if (o->type == OptionType::integer || o->type == OptionType::real) {
      range = option_number_text(o->min) + " … " + option_number_text(o->max);
    } else if (o->type == OptionType::text && !o->choices.empty()) {
      range = join(o->choices, ", ");
    }
    const char* type = o->type == OptionType::integer ? "integer"
                       : o->type == OptionType::real  ? "number"
                       : o->type == OptionType::text  ? "text"
                                                      : "flag";
    out << "| `--" << o->name << "` | " << type << " | " << range << " | " << o->default_text
        << " | " << methods_text(o->methods, selector) << " | " << o->help << " |\n";
  }
  return out.str();
}

nlohmann::json options_json(const std::vector<const OptionRow*>& rows,
                            const OptionSelector& selector) {
  nlohmann::json out = nlohmann::json::array();
  for (const OptionRow* o : rows) {
    nlohmann::json methods = nlohmann::json::array();
    for (size_t k = 0; k < selector.names.size(); ++k) {
      if (o->methods & (1u << k)) methods.push_back(selector.names[k]);
    }
    const char* type = o->type == OptionType::integer ? "integer"
                       : o->type == OptionType::real  ? "real"
                       : o->type == OptionType::text  ? "text"
                                                      : "flag";
    nlohmann::json row = {{"name", o->name},
                          {"type", type},
                          {"default", o->default_text},
                          {"help", o->help},
                          {selector.word + "s", methods}};
    if (o->type == OptionType::integer || o->type == OptionType::real) {
      row["min"] = o->min;
      row["max"] = std::isinf(o->max) ? nlohmann::json(nullptr) : nlohmann::json(o->max);
    }
    if (!o->choices.empty()) row["choices"] = o->choices;
    out.push_back(row);
  }
  return out;
}

}  // namespace hrad
