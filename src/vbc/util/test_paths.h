// Paths to test data. Shared data (../shared/data) may be absent: tests then GTEST_SKIP saying why.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>

#include "vbc/util/exception.h"

namespace vbc::testing {

inline std::filesystem::path SharedDataDir() {
  if (const char* env = std::getenv("VBC_SHARED_DATA_DIR")) return env;
  return VBC_SHARED_DATA_DIR;
}

// Debian's assimp-testmodels files (always installed by scripts/setup).
inline std::filesystem::path AssimpModelsDir() { return "/usr/share/assimp/models"; }

inline std::filesystem::path TempDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("vbc_test_" + name);
  std::filesystem::create_directories(dir);
  return dir;
}

// The message of the InputError `f` throws, or "" when it throws none.
inline std::string InputErrorMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace vbc::testing

// Skips the test when a data file is absent, naming it.
#define VBC_REQUIRE_FILE(path)                                                      \
  do {                                                                              \
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "data file absent: " << (path); \
  } while (0)
