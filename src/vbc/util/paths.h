// Where vbc finds the data it ships (the sample actor's joints file, ...).
#pragma once

#include <filesystem>

namespace vbc {

// $VBC_DATA_DIR when set, else the repository's data/ folder compiled in at build time.
std::filesystem::path VbcDataDir();

// A path written inside `file` (a query, plan, eval summary): relative ones resolve against the
// file's folder, so that the file works from any working directory; absolute and empty ones are
// returned as they are.
std::filesystem::path PathFromFile(const std::filesystem::path& file, const std::filesystem::path& path);

}  // namespace vbc
