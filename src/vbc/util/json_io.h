// JSON files: read with errors naming the file and the JSON problem; write atomically.
#pragma once

#include <cstdint>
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

// Like GetJsonField, with `fallback` when the field is absent (or null).
template <typename T>
T GetJsonFieldOr(const Json& object, const std::string& key, const T& fallback,
                 const std::string& source) {
  if (!object.is_object() || !object.contains(key) || object.at(key).is_null()) return fallback;
  return GetJsonField<T>(object, key, source);
}

// True when `object` is an object whose `key` is the string `expected`; false for a field of
// another type (where json.value(key, "") would throw a JSON type_error), absent, or a non-object.
// For format tags: a tag of another type is another format.
bool JsonStringIs(const Json& object, const char* key, const std::string& expected);

// Checked numbers. nlohmann's get<int>() wraps 4294967456 to 160 and get<double>() takes 1e308 as
// is; these throw InputError(source, "field '<field>'", ...) naming the value and the allowed
// range instead. An integer must be integral (5 or 5.0, not 5.5 or "5").
int64_t JsonToInt(const Json& value, const std::string& source, const std::string& field,
                  int64_t min, int64_t max);
double JsonToNumber(const Json& value, const std::string& source, const std::string& field,
                    double min, double max);

// The checked number in object[key]; a missing field is an InputError.
int64_t GetJsonInt(const Json& object, const std::string& key, const std::string& source,
                   int64_t min, int64_t max);
double GetJsonNumber(const Json& object, const std::string& key, const std::string& source,
                     double min, double max);

}  // namespace vbc
