#include "vbc/util/paths.h"

#include <cstdlib>

namespace vbc {

std::filesystem::path VbcDataDir() {
  if (const char* env = std::getenv("VBC_DATA_DIR"); env != nullptr && *env) return env;
  return VBC_DATA_DIR;
}

std::filesystem::path PathFromFile(const std::filesystem::path& file, const std::filesystem::path& path) {
  if (path.empty() || path.is_absolute()) return path;
  return (file.parent_path() / path).lexically_normal();
}

}  // namespace vbc
