#include "fuzz/fuzz_common.h"

#include <unistd.h>

#include <fstream>

namespace vbc::fuzz {

namespace fs = std::filesystem;

const std::filesystem::path& ScratchFolder() {
  static const fs::path folder = [] {
    const fs::path f = fs::temp_directory_path() / ("vbc_fuzz_" + std::to_string(::getpid()));
    fs::create_directories(f);
    return f;
  }();
  return folder;
}

std::filesystem::path WriteInput(const std::string& name, const uint8_t* data, size_t size) {
  fs::create_directories(ScratchFolder());
  const fs::path path = ScratchFolder() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (size > 0) out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace vbc::fuzz
