#include "vbc/database/sqlite.h"

#include <sqlite3.h>

#include "vbc/util/exception.h"
#include "vbc/util/logging.h"

namespace vbc {

namespace {

[[noreturn]] void ThrowSqlite(sqlite3* db, const std::string& source, const std::string& what) {
  throw InputError(source, "", fmt::format("SQLite: {}: {}", what, db ? sqlite3_errmsg(db) : "?"));
}

}  // namespace

// ---- SqliteStatement ---------------------------------------------------------------------------

SqliteStatement::SqliteStatement(sqlite3* db, const std::string& sql, const std::string& source)
    : db_(db), sql_(sql), source_(source) {
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
    ThrowSqlite(db_, source_, "cannot prepare '" + sql + "'");
  }
}

SqliteStatement::~SqliteStatement() { sqlite3_finalize(stmt_); }

SqliteStatement& SqliteStatement::Reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  return *this;
}

SqliteStatement& SqliteStatement::Bind(int index, int64_t value) {
  if (sqlite3_bind_int64(stmt_, index, value) != SQLITE_OK) ThrowSqlite(db_, source_, "bind");
  return *this;
}

SqliteStatement& SqliteStatement::Bind(int index, double value) {
  if (sqlite3_bind_double(stmt_, index, value) != SQLITE_OK) ThrowSqlite(db_, source_, "bind");
  return *this;
}

SqliteStatement& SqliteStatement::Bind(int index, const std::string& text) {
  if (sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()),
                        SQLITE_TRANSIENT) != SQLITE_OK) {
    ThrowSqlite(db_, source_, "bind");
  }
  return *this;
}

SqliteStatement& SqliteStatement::BindBlob(int index, std::string_view bytes) {
  const int rc = bytes.empty() ? sqlite3_bind_zeroblob(stmt_, index, 0)
                               : sqlite3_bind_blob(stmt_, index, bytes.data(),
                                                   static_cast<int>(bytes.size()), SQLITE_TRANSIENT);
  if (rc != SQLITE_OK) ThrowSqlite(db_, source_, "bind");
  return *this;
}

SqliteStatement& SqliteStatement::BindNull(int index) {
  if (sqlite3_bind_null(stmt_, index) != SQLITE_OK) ThrowSqlite(db_, source_, "bind");
  return *this;
}

bool SqliteStatement::Step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  const std::string message = fmt::format("cannot run '{}'", sql_);
  sqlite3_reset(stmt_);
  ThrowSqlite(db_, source_, message);
}

void SqliteStatement::Run() {
  while (Step()) {
  }
}

bool SqliteStatement::IsNull(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}
int64_t SqliteStatement::Int(int column) const { return sqlite3_column_int64(stmt_, column); }
double SqliteStatement::Double(int column) const { return sqlite3_column_double(stmt_, column); }
std::string SqliteStatement::Text(int column) const {
  const auto* text = sqlite3_column_text(stmt_, column);
  return text ? std::string(reinterpret_cast<const char*>(text),
                            static_cast<size_t>(sqlite3_column_bytes(stmt_, column)))
              : std::string();
}
std::string SqliteStatement::Blob(int column) const {
  const void* data = sqlite3_column_blob(stmt_, column);
  const int size = sqlite3_column_bytes(stmt_, column);
  return data ? std::string(static_cast<const char*>(data), static_cast<size_t>(size))
              : std::string();
}

int SqliteStatement::ColumnCount() const { return sqlite3_column_count(stmt_); }

SqliteStatement& SqliteStatement::BindColumn(int index, const SqliteStatement& from, int column) {
  switch (sqlite3_column_type(from.stmt_, column)) {
    case SQLITE_INTEGER: return Bind(index, from.Int(column));
    case SQLITE_FLOAT: return Bind(index, from.Double(column));
    case SQLITE_TEXT: return Bind(index, from.Text(column));
    case SQLITE_BLOB: return BindBlob(index, from.Blob(column));
    default: return BindNull(index);
  }
}

// ---- SqliteConnection --------------------------------------------------------------------------

SqliteConnection::SqliteConnection(const std::string& path, bool read_only) : path_(path) {
  const int flags = read_only ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  if (sqlite3_open_v2(path.c_str(), &db_, flags | SQLITE_OPEN_FULLMUTEX, nullptr) != SQLITE_OK) {
    std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError(path, "", "SQLite: cannot open: " + message);
  }
  sqlite3_busy_timeout(db_, 10000);
}

SqliteConnection::~SqliteConnection() {
  statements_.clear();
  if (db_) sqlite3_close(db_);
}

void SqliteConnection::Exec(const std::string& sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error ? error : "?";
    sqlite3_free(error);
    throw InputError(path_, "", fmt::format("SQLite: cannot run '{}': {}", sql, message));
  }
}

SqliteStatement& SqliteConnection::Prepare(const std::string& sql) {
  auto it = statements_.find(sql);
  if (it == statements_.end()) {
    it = statements_.emplace(sql, std::make_unique<SqliteStatement>(db_, sql, path_)).first;
  }
  return it->second->Reset();
}

bool SqliteConnection::TableExists(const std::string& table) {
  SqliteStatement& s = Prepare("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?");
  s.Bind(1, table);
  const bool exists = s.Step();
  s.Reset();
  return exists;
}

bool SqliteConnection::InTransaction() const { return sqlite3_get_autocommit(db_) == 0; }

// ---- SqliteTransaction -------------------------------------------------------------------------

SqliteTransaction::SqliteTransaction(SqliteConnection* connection) : connection_(connection) {
  connection_->Exec("BEGIN IMMEDIATE");
}

SqliteTransaction::~SqliteTransaction() {
  if (done_) return;
  try {
    connection_->Exec("ROLLBACK");
  } catch (const std::exception& e) {
    VBC_LOG_ERROR("{}", e.what());
  }
}

void SqliteTransaction::Commit() {
  connection_->Exec("COMMIT");
  done_ = true;
}

}  // namespace vbc
