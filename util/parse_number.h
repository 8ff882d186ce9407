// Numbers typed on a command line, checked: the study programs' arguments (the options table,
// solvers/options.h, has its own typed parser for the solve options).
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "util/check.h"

namespace hrad {

// A whole decimal number in [lo, hi], or an InputError naming the argument `what`.
inline uint64_t parse_whole(const char* text, const char* what, uint64_t lo, uint64_t hi) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(text, &end, 10);
  if (*text == '\0' || *text == '-' || *text == '+' || *end != '\0' || errno == ERANGE || v < lo ||
      v > hi) {
    throw InputError(std::string(what) + " '" + text + "': give a whole number from " +
                     std::to_string(lo) + " to " + std::to_string(hi));
  }
  return v;
}

// A finite decimal number, or an InputError naming the argument `what`.
inline double parse_real(const char* text, const char* what) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (*text == '\0' || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
    throw InputError(std::string(what) + " '" + text + "': give a number");
  }
  return v;
}

}  // namespace hrad
