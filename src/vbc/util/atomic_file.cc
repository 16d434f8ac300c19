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

void SyncFile(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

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
    SyncFile(tmp);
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
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw InputError(tmp.string(), "", std::string("cannot open for writing: ") +
                                                    std::strerror(errno));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw InputError(path.string(), "", "write failed (disk full?)");
  });
}

}  // namespace vbc
