// Database: folding a shard's staged database into this one (catalog.h, "Shards").
#include <fmt/format.h>

#include <algorithm>
#include <optional>
#include <system_error>

#include "vbc/database/catalog.h"
#include "vbc/database/catalog_impl.h"
#include "vbc/database/shard.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/output_folder.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

// The columns of `table`, in order.
std::vector<std::string> Columns(SqliteConnection& sql, const std::string& table) {
  std::vector<std::string> columns;
  SqliteStatement& s = sql.Prepare(fmt::format("PRAGMA table_info(\"{}\")", table));
  while (s.Step()) columns.push_back(s.Text(1));
  return columns;
}

// Tables of `sql` with a sequence_id column, but `sequences` itself.
std::vector<std::string> PerSequenceTables(SqliteConnection& sql) {
  std::vector<std::string> tables;
  {
    SqliteStatement& s = sql.Prepare("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name");
    while (s.Step()) tables.push_back(s.Text(0));
  }
  std::vector<std::string> out;
  for (const std::string& t : tables) {
    const std::vector<std::string> c = Columns(sql, t);
    if (t != "sequences" && std::find(c.begin(), c.end(), "sequence_id") != c.end()) out.push_back(t);
  }
  return out;
}

// Creates `table` in `to` as `from` has it, when `to` lacks it.
void EnsureTable(SqliteConnection& from, SqliteConnection& to, const std::string& table) {
  if (to.TableExists(table)) return;
  SqliteStatement& s = from.Prepare("SELECT sql FROM sqlite_master WHERE type = 'table' AND name = ?");
  s.Bind(1, table);
  if (!s.Step()) throw InputError(from.path(), "", "no table " + table);
  const std::string create = s.Text(0);
  s.Reset();
  to.Exec(create);
}

// Copies the rows of sequence `from_id` in `table` of `from` into `table` of `to` (replacing rows
// of the same key), their sequence_id set to `to_id`; InputError when the tables' columns differ.
void CopyRows(SqliteConnection& from, SqliteConnection& to, const std::string& table, int from_id, int to_id) {
  const std::vector<std::string> columns = Columns(from, table);
  if (Columns(to, table) != columns)
    throw InputError(from.path(), table, fmt::format("columns differ from {}'s: a catalog of another vbc version", to.path()));
  std::string names, params;
  for (size_t i = 0; i < columns.size(); ++i) {
    names += (i ? ", \"" : "\"") + columns[i] + "\"";
    params += i ? ", ?" : "?";
  }
  SqliteStatement& insert = to.Prepare(fmt::format("INSERT OR REPLACE INTO \"{}\" ({}) VALUES ({})", table, names, params));
  SqliteStatement& select = from.Prepare(fmt::format("SELECT {} FROM \"{}\" WHERE sequence_id = ?", names, table));
  select.Bind(1, from_id);
  while (select.Step()) {
    insert.Reset();
    for (size_t i = 0; i < columns.size(); ++i) {
      const int p = static_cast<int>(i) + 1;
      if (columns[i] == "sequence_id") {
        insert.Bind(p, to_id);
      } else {
        insert.BindColumn(p, select, static_cast<int>(i));
      }
    }
    insert.Run();
  }
}

std::optional<int> SequenceId(SqliteConnection& sql, const std::string& name) {
  SqliteStatement& s = sql.Prepare("SELECT sequence_id FROM sequences WHERE name = ?");
  s.Bind(1, name);
  std::optional<int> id;
  if (s.Step()) id = static_cast<int>(s.Int(0));
  s.Reset();
  return id;
}

// Files of a shard's folder that are its own bookkeeping, not the database's content.
bool IsShardBookkeeping(const fs::path& relative) {
  const std::string name = relative.filename().string();
  return relative == kShardManifestFileName || name.starts_with(kCatalogFileName) ||
         name.starts_with(".catalog.sqlite.tmp") || relative.begin()->string() == kShardsFolderName;
}

}  // namespace

void Database::FoldShardFiles(const fs::path& shard_folder) {
  impl_->RequireWritable();
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(shard_folder, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it->is_symlink() || !it->is_regular_file()) continue;  // a track shard links DB's files
    const fs::path relative = fs::relative(it->path(), shard_folder);
    if (IsShardBookkeeping(relative) || IsAtomicTemporaryName(relative.filename().string())) continue;
    LinkOrCopyAtomically(it->path(), impl_->folder / relative);
  }
  if (ec) throw InputError(shard_folder.string(), "", "cannot list: " + ec.message());
}

void Database::FoldShardSequence(const fs::path& shard_folder, const std::string& name) {
  std::lock_guard lock(impl_->mutex);
  impl_->RequireWritable();
  SqliteConnection shard((shard_folder / kCatalogFileName).string(), /*read_only=*/true);
  SqliteConnection& sql = *impl_->sql;
  const std::optional<int> from_id = SequenceId(shard, name);
  if (!from_id) throw InputError(shard.path(), "", fmt::format("has no sequence '{}'", name));
  // The sequences row: added when absent (the next id), else replaced under its id.
  std::optional<int> to_id = SequenceId(sql, name);
  if (!to_id) {
    sql.Prepare("INSERT INTO sequences (name, motion_source, direction_deg, num_frames, fps, provenance) VALUES (?, '', 0, 1, 1, '{}')")
        .Bind(1, name)
        .Run();
    to_id = SequenceId(sql, name);
  }
  CopyRows(shard, sql, "sequences", *from_id, *to_id);
  for (const std::string& table : PerSequenceTables(shard)) {
    EnsureTable(shard, sql, table);
    sql.Prepare(fmt::format("DELETE FROM \"{}\" WHERE sequence_id = ?", table)).Bind(1, *to_id).Run();
    CopyRows(shard, sql, table, *from_id, *to_id);
  }
}

void Database::FoldShardMeta(const fs::path& shard_folder) {
  std::lock_guard lock(impl_->mutex);
  impl_->RequireWritable();
  SqliteConnection shard((shard_folder / kCatalogFileName).string(), /*read_only=*/true);
  SqliteConnection& sql = *impl_->sql;
  SqliteStatement& s = shard.Prepare("SELECT key, value FROM meta WHERE key != 'tracked'");
  while (s.Step())
    sql.Prepare("INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)").Bind(1, s.Text(0)).Bind(2, s.Text(1)).Run();
  const bool tracked = impl_->AllFramesTracked();
  sql.Prepare("INSERT OR REPLACE INTO meta (key, value) VALUES ('tracked', ?)").Bind(1, Json(tracked).dump()).Run();
  impl_->LoadMeta();
}

}  // namespace vbc
