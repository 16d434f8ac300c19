#include "vbc/util/file_read.h"

#include <fmt/format.h>

#include <fstream>
#include <system_error>

#include "vbc/util/exception.h"

namespace vbc {
namespace fs = std::filesystem;

void CheckInputFile(const fs::path& path, std::uintmax_t max_bytes) {
  std::error_code error;
  const fs::file_status status = fs::status(path, error);  // follows links
  if (status.type() == fs::file_type::not_found)
    throw InputError(path.string(), "", "no such file");
  if (error) throw InputError(path.string(), "", "cannot be read: " + error.message());
  if (status.type() != fs::file_type::regular) {
    throw InputError(
        path.string(), "",
        status.type() == fs::file_type::directory
            ? "is a folder, not a file"
            : "is not a regular file (a device, FIFO or socket); vbc reads only regular files");
  }
  const std::uintmax_t bytes = fs::file_size(path, error);
  if (error) throw InputError(path.string(), "", "cannot be read: " + error.message());
  if (bytes > max_bytes) {
    throw InputError(path.string(), "",
                     fmt::format("is {} bytes, more than the {} bytes vbc reads from one file",
                                 bytes, max_bytes));
  }
}

std::string ReadFileToString(const fs::path& path, std::uintmax_t max_bytes) {
  CheckInputFile(path, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "cannot be read");
  // Read at most max_bytes + 1, so a file that grows while being read is still bounded.
  std::string text;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) {
    text.append(buffer, static_cast<size_t>(in.gcount()));
    if (text.size() > max_bytes) {
      throw InputError(path.string(), "",
                       fmt::format("is more than the {} bytes vbc reads from one file", max_bytes));
    }
  }
  if (in.bad()) throw InputError(path.string(), "", "read failed");
  return text;
}

}  // namespace vbc
