#include "vbc/util/json_fields.h"

#include <cmath>
#include <limits>
#include <utility>

namespace vbc {

JsonFieldReader::JsonFieldReader(const Json& object, std::string path, std::string source)
    : object_(object), path_(std::move(path)), source_(std::move(source)) {
  if (!object_.is_object())
    throw InputError(source_, path_.empty() ? "" : "field '" + path_ + "'",
                     std::string("expected an object, got ") + object_.type_name());
}

std::string JsonFieldReader::KeyPath(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

const Json* JsonFieldReader::Find(const char* key) {
  read_.insert(key);
  const auto it = object_.find(key);
  return it == object_.end() ? nullptr : &*it;
}

void JsonFieldReader::Read(const char* key, int* value) {
  if (const Json* v = Find(key))
    *value = static_cast<int>(JsonToInt(*v, source_, KeyPath(key), std::numeric_limits<int>::min(),
                                        std::numeric_limits<int>::max()));
}

void JsonFieldReader::Read(const char* key, double* value) {
  if (const Json* v = Find(key))
    *value = JsonToNumber(*v, source_, KeyPath(key), -std::numeric_limits<double>::max(),
                          std::numeric_limits<double>::max());
}

void JsonFieldReader::Read(const char* key, bool* value) {
  const Json* v = Find(key);
  if (v == nullptr) return;
  if (!v->is_boolean())
    throw InputError(source_, "field '" + KeyPath(key) + "'", std::string("expected true or false, got ") + v->dump());
  *value = v->get<bool>();
}

void JsonFieldReader::Read(const char* key, std::string* value) {
  const Json* v = Find(key);
  if (v == nullptr) return;
  if (!v->is_string())
    throw InputError(source_, "field '" + KeyPath(key) + "'", std::string("expected a string, got ") + v->dump());
  *value = v->get<std::string>();
}

void JsonFieldReader::ReadNumbers(const char* key, int n, double* values) {
  const Json* v = Find(key);
  if (v == nullptr) return;
  if (!v->is_array() || static_cast<int>(v->size()) != n)
    throw InputError(source_, "field '" + KeyPath(key) + "'", "expected an array of " + std::to_string(n) + " numbers, got " + v->dump());
  for (int i = 0; i < n; ++i)
    values[i] = JsonToNumber((*v)[i], source_, KeyPath(key) + "[" + std::to_string(i) + "]",
                             -std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
}

void JsonFieldReader::Object(const char* key, const std::function<void(JsonFieldReader&)>& read) {
  const Json* v = Find(key);
  if (v == nullptr) return;
  JsonFieldReader nested(*v, KeyPath(key), source_);
  read(nested);
  nested.Finish();
}

void JsonFieldReader::Finish() const {
  std::string unknown, known;
  for (const auto& [key, value] : object_.items()) {
    if (!read_.count(key)) unknown += (unknown.empty() ? "'" : ", '") + KeyPath(key.c_str()) + "'";
  }
  if (unknown.empty()) return;
  for (const std::string& key : read_) known += (known.empty() ? "" : ", ") + key;
  throw InputError(source_, "", "unknown option " + unknown + " (known here: " + known + ")");
}

}  // namespace vbc
