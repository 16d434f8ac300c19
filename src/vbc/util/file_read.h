// Reading input files. Every file vbc reads must be a regular file (after following links) of at
// most kMaxInputFileBytes (limits.h), so that a link to /dev/zero, a FIFO or a folder ends in an
// error naming it instead of an endless read.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "vbc/util/limits.h"

namespace vbc {

// Throws InputError naming `path` when it does not exist, is not a regular file, or is larger
// than `max_bytes`. Call it before handing a path to a library that opens the file itself
// (Assimp, tinygltf, OpenCV).
void CheckInputFile(const std::filesystem::path& path,
                    std::uintmax_t max_bytes = kMaxInputFileBytes);

// Reads a whole file (after CheckInputFile); throws InputError naming the file when it cannot be
// read.
std::string ReadFileToString(const std::filesystem::path& path,
                             std::uintmax_t max_bytes = kMaxInputFileBytes);

}  // namespace vbc
