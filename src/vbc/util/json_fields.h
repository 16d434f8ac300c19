// Reading a JSON object into existing fields: each key read replaces that field, absent keys keep
// theirs, and keys nobody asked for are errors (a misspelt option must not be ignored). Errors
// name the file, the key's path (e.g. "warp.mls.alpha") and what was expected.
#pragma once

#include <functional>
#include <set>
#include <string>

#include "vbc/util/json_io.h"

namespace vbc {

class JsonFieldReader {
 public:
  // `object` must be a JSON object; `path` is its own key path ("" at the top).
  JsonFieldReader(const Json& object, std::string path, std::string source);

  void Read(const char* key, int* value);     // an integral number within int's range
  void Read(const char* key, double* value);  // a finite number
  void Read(const char* key, bool* value);
  void Read(const char* key, std::string* value);
  // An array of exactly `n` finite numbers.
  void ReadNumbers(const char* key, int n, double* values);
  // A nested object, read by `read` with its own reader (which Finish()es it).
  void Object(const char* key, const std::function<void(JsonFieldReader&)>& read);

  // Marks `key` as read without reading it (a key the caller handles itself, or ignores).
  void Skip(const char* key) { read_.insert(key); }
  // InputError naming the keys of the object that no Read asked for.
  void Finish() const;

  // "path.key": what errors call a key.
  std::string KeyPath(const char* key) const;
  const std::string& source() const { return source_; }
  const Json& object() const { return object_; }

 private:
  // The value of `key`, or null when absent (marked as read).
  const Json* Find(const char* key);

  const Json& object_;
  std::string path_;
  std::string source_;
  std::set<std::string> read_;
};

}  // namespace vbc
