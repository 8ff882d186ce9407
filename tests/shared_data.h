// Files the project does not ship: ../shared beside a checkout holds RenderPark's scenes and the
// peers' figures for developers and CI. A test that reads one skips, naming it, when it is absent,
// so a clone alone passes its suite.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace hrad::testing {

inline std::string shared_path(const std::string& relative) {
  return (std::filesystem::path(HRAD_SOURCE_DIR) / ".." / "shared" / relative).lexically_normal();
}

}  // namespace hrad::testing

// Skips the running test unless the file exists.
#define HRAD_SKIP_UNLESS_PRESENT(path)                                                        \
  do {                                                                                       \
    if (!std::filesystem::exists(path)) {                                                    \
      GTEST_SKIP() << "skipped: " << (path) << " is absent (it is outside the repository)"; \
    }                                                                                        \
  } while (0)
