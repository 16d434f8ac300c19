#include "vbc/util/paths.h"

#include <cstdlib>

namespace vbc {

std::filesystem::path VbcDataDir() {
  if (const char* env = std::getenv("VBC_DATA_DIR"); env != nullptr && *env) return env;
  return VBC_DATA_DIR;
}

}  // namespace vbc
