// The SQLite layer below Database (database.h), internal to storage/: the connection (the one
// place that turns a sqlite3 result code into an exception, and the statement cache), one use of a
// cached statement, and the RAII transaction. Every sqlite3 call of the project is here or in the
// parts of Database (database.cc, catalog.cc, task_queue.cc, results.cc, lookup_reads.cc,
// queries.cc), which build the operations on them.
#pragma once

#include <sqlite3.h>

#include <cassert>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

#include "storage/errors.h"

namespace spingrasp::storage::internal {

struct StatementDeleter {
  void operator()(sqlite3_stmt* statement) const noexcept { sqlite3_finalize(statement); }
};

class Connection {
 public:
  Connection() = default;
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  ~Connection() {
    statements_.clear();  // Finalize before closing, or sqlite3_close_v2 defers the close.
    if (db != nullptr) sqlite3_close_v2(db);
  }

  // The one translation of a sqlite3 result code into an exception.
  [[noreturn]] void Fail(int rc, const char* sql) const {
    const int extended = db != nullptr ? sqlite3_extended_errcode(db) : rc;
    // sqlite3_errmsg describes the connection's last error, which is rc's unless rc came from a call
    // that does not set it; fall back to the code's generic text then.
    std::string message = db != nullptr && (extended & 0xff) == (rc & 0xff)
                              ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    const int code = rc & 0xff;
    throw SqliteError(code, (extended & 0xff) == code ? extended : rc, std::move(message),
                      sql != nullptr ? sql : "", std::string(operation) + " on '" + path + "'");
  }
  void Check(int rc, const char* sql) const {
    if (rc != SQLITE_OK) Fail(rc, sql);
  }

  // Prepared once per connection (keyed by the SQL constant's address), then reused.
  sqlite3_stmt* Prepare(const char* sql) {
    auto found = statements_.find(sql);
    if (found != statements_.end()) return found->second.get();
    sqlite3_stmt* statement = nullptr;
    const int rc = sqlite3_prepare_v3(db, sql, -1, SQLITE_PREPARE_PERSISTENT, &statement, nullptr);
    if (rc != SQLITE_OK) {
      sqlite3_finalize(statement);
      Fail(rc, sql);
    }
    statements_.emplace(sql, std::unique_ptr<sqlite3_stmt, StatementDeleter>(statement));
    return statement;
  }

  // Multi-statement SQL with no parameters (migrations, PRAGMAs of our own constants).
  void Exec(const char* sql) {
    char* message = nullptr;
    const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &message);
    sqlite3_free(message);  // The same text is available from sqlite3_errmsg in Fail.
    Check(rc, sql);
  }

  void CrashPoint(std::string_view point) const {
    if (crash_hook) crash_hook(point);
  }

  // Opens `path` (read-only connections: as a URI, immutable=1 when `immutable`), replacing any
  // handle held; the caller applies the PRAGMAs.
  void OpenHandle(bool immutable_open) {
    statements_.clear();
    if (db != nullptr) sqlite3_close_v2(db);
    db = nullptr;
    immutable = immutable_open;
    int flags = (read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) | SQLITE_OPEN_EXRESCODE;
    std::string name = path;
    if (immutable_open) {
      flags |= SQLITE_OPEN_URI;
      name = "file:" + UriPath(path) + "?mode=ro&immutable=1";
    }
    const int rc = sqlite3_open_v2(name.c_str(), &db, flags, nullptr);
    if (rc != SQLITE_OK) Fail(rc, nullptr);  // ~Connection closes the handle sqlite returned.
    Check(sqlite3_busy_timeout(db, busy_timeout_ms), nullptr);
  }

  // A path as the path part of a file: URI (RFC 3986 percent-encoding of what a URI gives meaning).
  static std::string UriPath(const std::string& raw) {
    std::string out;
    for (const unsigned char ch : raw) {
      if (ch == '%' || ch == '?' || ch == '#' || ch <= 0x20 || ch >= 0x7f) {
        static const char kHex[] = "0123456789ABCDEF";
        out += '%';
        out += kHex[ch >> 4];
        out += kHex[ch & 0xf];
      } else {
        out += static_cast<char>(ch);
      }
    }
    return out;
  }

  sqlite3* db = nullptr;
  std::string path;
  bool read_only = false;
  // Read-only connection opened with immutable=1 (no locks, no WAL): its folder took no -shm/-wal
  // file and no writer was active. Read transactions reopen it normally once a -wal file appears.
  bool immutable = false;
  int busy_timeout_ms = 5000;
  const char* operation = "open";  // Public operation in progress, for error messages.
  std::function<void(std::string_view)> crash_hook;

 private:
  std::unordered_map<const char*, std::unique_ptr<sqlite3_stmt, StatementDeleter>> statements_;
};

bool FileExists(const std::string& path);

// An immutable connection reads the main file as it was; once a writer has started (its -wal file
// exists, and with it the -shm), a normal read-only connection can and must be used instead.
void LeaveImmutableIfWritten(Connection& connection);

// One use of a cached statement: bind, step, read columns; reset and unbound on scope exit, so no
// statement keeps a read snapshot open after its operation.
class Statement {
 public:
  Statement(Connection& connection, const char* sql)
      : connection_(connection), sql_(sql), statement_(connection.Prepare(sql)) {
    assert(!sqlite3_stmt_busy(statement_) && "statement already in use");
  }
  ~Statement() {
    sqlite3_reset(statement_);  // Its code repeats the failed step's, which was already reported.
    sqlite3_clear_bindings(statement_);
  }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& BindInt(int index, std::int64_t value) {
    connection_.Check(sqlite3_bind_int64(statement_, index, value), sql_);
    return *this;
  }
  Statement& BindReal(int index, double value) {
    assert(std::isfinite(value) && "validate before binding: sqlite stores NaN as NULL");
    connection_.Check(sqlite3_bind_double(statement_, index, value), sql_);
    return *this;
  }
  Statement& BindText(int index, std::string_view value) {
    connection_.Check(sqlite3_bind_text64(statement_, index, value.data(), value.size(),
                                          SQLITE_TRANSIENT, SQLITE_UTF8),
                      sql_);
    return *this;
  }
  Statement& BindNull(int index) {
    connection_.Check(sqlite3_bind_null(statement_, index), sql_);
    return *this;
  }
  Statement& BindOptionalReal(int index, const std::optional<double>& value) {
    return value ? BindReal(index, *value) : BindNull(index);
  }
  Statement& BindOptionalText(int index, const std::optional<std::string>& value) {
    return value ? BindText(index, *value) : BindNull(index);
  }

  // True when a row is available, false when the statement is done.
  bool Step() {
    const int rc = sqlite3_step(statement_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    connection_.Fail(rc, sql_);
  }
  // Runs a statement that returns no rows.
  void Run() {
    if (Step()) {
      throw StorageError(std::string(connection_.operation) + ": statement returned a row: " + sql_);
    }
  }

  bool IsNull(int column) const { return sqlite3_column_type(statement_, column) == SQLITE_NULL; }
  std::int64_t Int(int column) const { return sqlite3_column_int64(statement_, column); }
  double Real(int column) const { return sqlite3_column_double(statement_, column); }
  sqlite3_stmt* statement() const { return statement_; }
  std::string Text(int column) const {
    const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(statement_, column));
    const int bytes = sqlite3_column_bytes(statement_, column);
    return text != nullptr ? std::string(text, static_cast<std::size_t>(bytes)) : std::string();
  }
  std::optional<double> OptionalReal(int column) const {
    return IsNull(column) ? std::nullopt : std::optional<double>(Real(column));
  }
  std::optional<std::string> OptionalText(int column) const {
    return IsNull(column) ? std::nullopt : std::optional<std::string>(Text(column));
  }

 private:
  Connection& connection_;
  const char* sql_;
  sqlite3_stmt* statement_;
};

inline constexpr char kSqlBeginRead[] = "BEGIN DEFERRED";
inline constexpr char kSqlBeginWrite[] = "BEGIN IMMEDIATE";
inline constexpr char kSqlCommit[] = "COMMIT";

// RAII transaction: BEGIN IMMEDIATE for writers (takes the write lock up front, so a writer never
// fails half-way with SQLITE_BUSY on lock upgrade), BEGIN DEFERRED for readers. Rolls back unless
// committed. Also names the public operation for error messages.
class Transaction {
 public:
  enum class Kind { kRead, kWrite };

  Transaction(Connection& connection, Kind kind, const char* operation)
      : connection_(connection), kind_(kind), outer_operation_(connection.operation) {
    if (kind == Kind::kWrite && connection.read_only) {
      throw ReadOnlyError(std::string(operation) + ": database '" + connection.path +
                          "' is open read-only");
    }
    assert(sqlite3_get_autocommit(connection.db) && "operations do not nest");
    if (connection.immutable) LeaveImmutableIfWritten(connection);
    connection_.operation = operation;
    try {
      Statement(connection_, kind == Kind::kWrite ? kSqlBeginWrite : kSqlBeginRead).Run();
    } catch (...) {
      connection_.operation = outer_operation_;
      throw;
    }
    active_ = true;
  }

  ~Transaction() {
    // COMMIT may have failed, or sqlite may have rolled back already (e.g. SQLITE_FULL).
    if (active_ && !sqlite3_get_autocommit(connection_.db)) {
      sqlite3_exec(connection_.db, "ROLLBACK", nullptr, nullptr, nullptr);
    }
    connection_.operation = outer_operation_;
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

  void Commit() {
    assert(active_);
    if (kind_ == Kind::kWrite && connection_.crash_hook) {
      connection_.CrashPoint(std::string(connection_.operation) + "/before-commit");
    }
    Statement(connection_, kSqlCommit).Run();
    active_ = false;
  }

 private:
  Connection& connection_;
  Kind kind_;
  const char* outer_operation_;
  bool active_ = false;
};

}  // namespace spingrasp::storage::internal
