// Where vbc finds the data it ships (the sample actor's joints file, ...).
#pragma once

#include <filesystem>

namespace vbc {

// $VBC_DATA_DIR when set, else the repository's data/ folder compiled in at build time.
std::filesystem::path VbcDataDir();

}  // namespace vbc
