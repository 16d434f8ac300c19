// A thin RAII wrapper of the SQLite C API used by the catalog: one connection, cached prepared
// statements, transactions. Errors throw InputError naming the database file and SQLite's message
// (a broken or foreign catalog is bad input, not a vbc bug).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace vbc {

// One prepared statement. Bind parameters by 1-based index, Step() until it returns false.
class SqliteStatement {
 public:
  SqliteStatement(sqlite3* db, const std::string& sql, const std::string& source);
  ~SqliteStatement();
  SqliteStatement(const SqliteStatement&) = delete;
  SqliteStatement& operator=(const SqliteStatement&) = delete;

  // Resets the statement and clears its bindings (called before each use).
  SqliteStatement& Reset();
  SqliteStatement& Bind(int index, int64_t value);
  SqliteStatement& Bind(int index, int value) { return Bind(index, static_cast<int64_t>(value)); }
  SqliteStatement& Bind(int index, double value);
  SqliteStatement& Bind(int index, const std::string& text);
  SqliteStatement& BindBlob(int index, std::string_view bytes);  // empty -> a zero-length blob
  SqliteStatement& BindNull(int index);

  // Executes one step; true when a row is available.
  bool Step();
  // Steps to completion (for statements that return no rows).
  void Run();

  bool IsNull(int column) const;
  int64_t Int(int column) const;
  double Double(int column) const;
  std::string Text(int column) const;
  std::string Blob(int column) const;  // bytes; empty for NULL
  int ColumnCount() const;
  // Binds column `column` of the current row of `from` to parameter `index`, with its type
  // (integer, real, text, blob or NULL): a row copied between catalogs stays as it was.
  SqliteStatement& BindColumn(int index, const SqliteStatement& from, int column);

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string sql_;
  std::string source_;
};

class SqliteConnection {
 public:
  // Opens (read_only) or opens/creates (!read_only) the file. Throws InputError on failure.
  SqliteConnection(const std::string& path, bool read_only);
  ~SqliteConnection();
  SqliteConnection(const SqliteConnection&) = delete;
  SqliteConnection& operator=(const SqliteConnection&) = delete;

  // Runs one or more statements without parameters.
  void Exec(const std::string& sql);
  // The cached prepared statement for `sql`, reset and ready to bind.
  SqliteStatement& Prepare(const std::string& sql);
  bool TableExists(const std::string& table);
  bool InTransaction() const;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
  std::map<std::string, std::unique_ptr<SqliteStatement>> statements_;
};

// BEGIN IMMEDIATE on construction, ROLLBACK in the destructor unless Commit() was called.
class SqliteTransaction {
 public:
  explicit SqliteTransaction(SqliteConnection* connection);
  ~SqliteTransaction();
  SqliteTransaction(const SqliteTransaction&) = delete;
  SqliteTransaction& operator=(const SqliteTransaction&) = delete;
  void Commit();

 private:
  SqliteConnection* connection_;
  bool done_ = false;
};

}  // namespace vbc
