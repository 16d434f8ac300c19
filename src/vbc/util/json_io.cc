#include "vbc/util/json_io.h"

#include "vbc/util/atomic_file.h"

namespace vbc {

Json ReadJsonFile(const std::filesystem::path& path) {
  const std::string text = ReadFileToString(path);
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path.string(), fmt::format("byte {}", e.byte),
                     "invalid JSON: " + std::string(e.what()));
  }
}

void WriteJsonFile(const std::filesystem::path& path, const Json& json) {
  WriteBytesAtomically(path, json.dump(2) + "\n");
}

}  // namespace vbc
