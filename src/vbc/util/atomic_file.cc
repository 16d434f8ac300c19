#include "vbc/util/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "vbc/util/exception.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

fs::path TempPathFor(const fs::path& path) {
  static std::atomic<int> counter{0};
  // Keep the extension last so libraries that pick a format by extension (OpenCV) still work.
  return path.parent_path() / fmt::format(".{}.tmp{}-{}{}", path.stem().string(), getpid(),
                                          counter.fetch_add(1), path.extension().string());
}

// fsync; the errno of a failed sync that means the data is not on disk (0 otherwise).
int SyncFile(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return 0;
  const int error_number = ::fsync(fd) == 0 ? 0 : errno;
  ::close(fd);
  return error_number == ENOSPC || error_number == EDQUOT || error_number == EIO ? error_number : 0;
}

}  // namespace

void ThrowWriteError(const fs::path& path, int error_number) {
  if (error_number == ENOSPC) throw InputError(fmt::format("no space left on device writing {}", path.string()));
  if (error_number == EDQUOT) throw InputError(fmt::format("disk quota exceeded writing {}", path.string()));
  throw InputError(fmt::format("cannot write {}: {}", path.string(), std::strerror(error_number)));
}

void WriteAllToFd(int fd, std::string_view bytes, const fs::path& path) {
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) ThrowWriteError(path, n < 0 ? errno : ENOSPC);
    written += static_cast<size_t>(n);
  }
}

void CheckCanWriteBeside(const fs::path& path) {
  static std::atomic<int> counter{0};
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  const fs::path probe =
      folder / fmt::format(".{}.tmp{}-{}.probe", path.filename().string(), getpid(), counter.fetch_add(1));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) ThrowWriteError(path, errno);
  // 64 KiB, synced: a full disk fails here even when a few blocks are still free.
  const std::string block(64 * 1024, '\0');
  int error_number = 0;
  errno = 0;
  if (::write(fd, block.data(), block.size()) != static_cast<ssize_t>(block.size()) || ::fsync(fd) != 0)
    error_number = errno != 0 ? errno : ENOSPC;
  ::close(fd);
  std::error_code ignored;
  fs::remove(probe, ignored);
  if (error_number != 0) ThrowWriteError(path, error_number);
}

void CreateFolder(const fs::path& folder) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw InputError(folder.string(), "", "cannot create folder: " + ec.message());
}

void WriteFileAtomically(const fs::path& path,
                         const std::function<void(const fs::path& tmp_path)>& write) {
  if (path.empty()) throw InputError("output path is empty");
  if (path.has_parent_path()) CreateFolder(path.parent_path());
  const fs::path tmp = TempPathFor(path);
  try {
    write(tmp);
    if (!fs::exists(tmp)) throw InputError(path.string(), "", "nothing was written");
    if (const int error_number = SyncFile(tmp)) ThrowWriteError(path, error_number);
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throw InputError(path.string(), "", "cannot rename temporary file: " + ec.message());
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
}

void WriteBytesAtomically(const fs::path& path, std::string_view bytes) {
  WriteFileAtomically(path, [&](const fs::path& tmp) {
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) ThrowWriteError(path, errno);
    try {
      WriteAllToFd(fd, bytes, path);
    } catch (...) {
      ::close(fd);
      throw;
    }
    if (::close(fd) != 0) ThrowWriteError(path, errno);
  });
}

void LinkOrCopyAtomically(const std::filesystem::path& from, const std::filesystem::path& to) {
  WriteFileAtomically(to, [&](const std::filesystem::path& tmp) {
    std::error_code ec;
    std::filesystem::create_hard_link(from, tmp, ec);
    if (ec) std::filesystem::copy_file(from, tmp, std::filesystem::copy_options::overwrite_existing, ec);
    if (ec) throw InputError(from.string(), "", "cannot link or copy to " + to.string() + ": " + ec.message());
  });
}

}  // namespace vbc
