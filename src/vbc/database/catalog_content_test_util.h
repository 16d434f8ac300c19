// Tests of sharded runs: a database's whole content as text, to compare two databases exactly.
#pragma once

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "vbc/database/catalog.h"
#include "vbc/database/sqlite.h"
#include "vbc/util/json_io.h"
#include "vbc/util/sha256.h"

namespace vbc::testing {

// Every row of every table of DB's catalog (sorted, columns as SQLite quotes them, blobs in hex),
// and the SHA-256 of every file of the folder but the catalog and its lock, by relative path.
// Tables in `skip` are left out.
inline std::map<std::string, std::vector<std::string>> DatabaseContent(const std::filesystem::path& folder,
                                                                       const std::vector<std::string>& skip = {}) {
  namespace fs = std::filesystem;
  std::map<std::string, std::vector<std::string>> content;
  SqliteConnection sql((folder / kCatalogFileName).string(), /*read_only=*/true);
  std::vector<std::string> tables;
  {
    SqliteStatement& s = sql.Prepare("SELECT name FROM sqlite_master WHERE type = 'table'");
    while (s.Step()) tables.push_back(s.Text(0));
  }
  for (const std::string& t : tables) {
    if (std::find(skip.begin(), skip.end(), t) != skip.end()) continue;
    SqliteStatement& s = sql.Prepare("SELECT * FROM \"" + t + "\"");
    while (s.Step()) {
      std::string row;
      for (int c = 0; c < s.ColumnCount(); ++c) row += (s.IsNull(c) ? "NULL" : Sha256Hex(s.Blob(c))) + "|";
      content["table " + t].push_back(row);
    }
    std::sort(content["table " + t].begin(), content["table " + t].end());
  }
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    if (name.starts_with(kCatalogFileName)) continue;
    content["files"].push_back(entry.path().lexically_relative(folder).string() + " " + FileSha256Hex(entry.path()));
  }
  std::sort(content["files"].begin(), content["files"].end());
  return content;
}

// Per-sequence records (Database::TrackedSequences, Segmentations) as [id, record], each without
// the field at JSON pointer `timing` (e.g. "/seconds_per_frame"), which differs between runs.
inline std::vector<Json> UntimedRecords(std::vector<std::pair<int, Json>> records, const std::string& timing) {
  const Json::json_pointer pointer(timing);
  std::vector<Json> out;
  for (auto& [id, record] : records) {
    record[pointer.parent_pointer()].erase(pointer.back());
    out.push_back({id, record});
  }
  return out;
}

}  // namespace vbc::testing
