#include "vbc/util/json_io.h"

#include <cmath>
#include <limits>

#include "vbc/util/atomic_file.h"
#include "vbc/util/file_read.h"

namespace vbc {

Json ReadJsonFile(const std::filesystem::path& path) {
  const std::string text = ReadFileToString(path);
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path.string(), fmt::format("byte {}", e.byte),
                     "invalid JSON: " + std::string(e.what()));
  } catch (const nlohmann::json::exception& e) {  // e.g. a number too large for a double
    throw InputError(path.string(), "", "invalid JSON: " + std::string(e.what()));
  }
}

void WriteJsonFile(const std::filesystem::path& path, const Json& json) {
  WriteBytesAtomically(path, json.dump(2) + "\n");
}

namespace {

[[noreturn]] void ThrowOutOfRange(const Json& value, const std::string& source,
                                  const std::string& field, const std::string& range) {
  throw InputError(source, "field '" + field + "'",
                   fmt::format("{} is outside the allowed range {}", value.dump(), range));
}

}  // namespace

bool JsonStringIs(const Json& object, const char* key, const std::string& expected) {
  if (!object.is_object()) return false;
  const auto it = object.find(key);
  return it != object.end() && it->is_string() && it->get_ref<const std::string&>() == expected;
}

int64_t JsonToInt(const Json& value, const std::string& source, const std::string& field,
                  int64_t min, int64_t max) {
  const std::string range = fmt::format("[{}, {}]", min, max);
  if (value.is_number_unsigned()) {
    const uint64_t v = value.get<uint64_t>();
    if (v > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()) ||
        static_cast<int64_t>(v) > max || static_cast<int64_t>(v) < min)
      ThrowOutOfRange(value, source, field, range);
    return static_cast<int64_t>(v);
  }
  if (value.is_number_integer()) {
    const int64_t v = value.get<int64_t>();
    if (v < min || v > max) ThrowOutOfRange(value, source, field, range);
    return v;
  }
  if (value.is_number_float()) {
    const double v = value.get<double>();
    if (std::isfinite(v) && v != std::floor(v))
      throw InputError(source, "field '" + field + "'",
                       fmt::format("{} is not an integer", value.dump()));
    if (!(v >= static_cast<double>(min) && v <= static_cast<double>(max)))
      ThrowOutOfRange(value, source, field, range);
    return static_cast<int64_t>(v);
  }
  throw InputError(source, "field '" + field + "'",
                   fmt::format("an integer in {} expected, found {} ({})", range, value.dump(),
                               value.type_name()));
}

double JsonToNumber(const Json& value, const std::string& source, const std::string& field,
                    double min, double max) {
  const std::string range = fmt::format("[{:g}, {:g}]", min, max);
  if (!value.is_number()) {
    throw InputError(source, "field '" + field + "'",
                     fmt::format("a number in {} expected, found {} ({})", range, value.dump(),
                                 value.type_name()));
  }
  const double v = value.get<double>();
  if (!(v >= min && v <= max)) ThrowOutOfRange(value, source, field, range);
  return v;
}

int64_t GetJsonInt(const Json& object, const std::string& key, const std::string& source,
                   int64_t min, int64_t max) {
  return JsonToInt(GetJsonField<Json>(object, key, source), source, key, min, max);
}

double GetJsonNumber(const Json& object, const std::string& key, const std::string& source,
                     double min, double max) {
  return JsonToNumber(GetJsonField<Json>(object, key, source), source, key, min, max);
}

}  // namespace vbc
