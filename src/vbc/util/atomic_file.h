// Atomic file output: everything is written to a temporary file beside the target and renamed
// over it only when complete, so an interrupted run never leaves a half-written file behind.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace vbc {

// Calls write(tmp_path) and then renames tmp_path onto `path`. If write throws, the temporary file
// is removed and the exception propagates; `path` is untouched. Creates missing parent folders.
void WriteFileAtomically(const std::filesystem::path& path,
                         const std::function<void(const std::filesystem::path& tmp_path)>& write);

// Writes bytes (text or binary) atomically.
void WriteBytesAtomically(const std::filesystem::path& path, std::string_view bytes);

// Creates `folder` and its missing parents; InputError naming it when that fails (a file of that
// name, no permission).
void CreateFolder(const std::filesystem::path& folder);

}  // namespace vbc
