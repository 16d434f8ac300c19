// JSON files: read with errors naming the file and the JSON problem; write atomically.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "vbc/util/exception.h"

namespace vbc {

using Json = nlohmann::json;

// Parses a JSON file; InputError names the file and the parse error position.
Json ReadJsonFile(const std::filesystem::path& path);

// Writes `json` pretty-printed (indent 2) atomically.
void WriteJsonFile(const std::filesystem::path& path, const Json& json);

// Typed field access; InputError names the file (`source`), the key and the expected type.
template <typename T>
T GetJsonField(const Json& object, const std::string& key, const std::string& source) {
  if (!object.is_object() || !object.contains(key)) {
    throw InputError(source, "", "missing field '" + key + "'");
  }
  try {
    return object.at(key).get<T>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source, "field '" + key + "'", std::string("wrong type: ") + e.what());
  }
}

}  // namespace vbc
