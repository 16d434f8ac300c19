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

// `to` becomes a hard link to `from` (a copy when linking fails, e.g. across filesystems),
// atomically; InputError naming both when neither works.
void LinkOrCopyAtomically(const std::filesystem::path& from, const std::filesystem::path& to);

// Writes bytes (text or binary) atomically.
void WriteBytesAtomically(const std::filesystem::path& path, std::string_view bytes);

// InputError for a failed write of `path` with errno `error_number`: "no space left on device
// writing FILE" (ENOSPC), "disk quota exceeded writing FILE" (EDQUOT), else "cannot write FILE:
// <strerror>".
[[noreturn]] void ThrowWriteError(const std::filesystem::path& path, int error_number);

// Writes all of `bytes` to the open file descriptor `fd` (retrying short writes and EINTR);
// ThrowWriteError naming `path` when a write fails. Does not close `fd`.
void WriteAllToFd(int fd, std::string_view bytes, const std::filesystem::path& path);

// Writes and removes a small probe file beside `path`: ThrowWriteError when that fails. For
// writers that do not report why they failed (OpenCV's video and image writers): call it when one
// fails, or after one has finished, to tell a full disk from a codec problem.
void CheckCanWriteBeside(const std::filesystem::path& path);

// Creates `folder` and its missing parents; InputError naming it when that fails (a file of that
// name, no permission).
void CreateFolder(const std::filesystem::path& folder);

}  // namespace vbc
