// Database (database.h): opening a file (the checks of its header, migration, the PRAGMAs), the
// integrity check, and the public operations, each forwarded to the part that owns it on the one
// connection: the catalog (catalog.h), the task queue (task_queue.h), the results (results.h) and the
// look-up reads (lookup_reads.h). Return codes go through Connection::Check / Fail, the one place that
// turns them into SqliteError; statements are prepared once per connection and reused.
#include "storage/database.h"

#include <sqlite3.h>
#include <sys/stat.h>

#include <iomanip>
#include <sstream>
#include <utility>

#include "storage/catalog.h"
#include "storage/connection.h"
#include "storage/lookup_reads.h"
#include "storage/queries.h"
#include "storage/results.h"
#include "storage/schema.h"
#include "storage/task_queue.h"
#include "storage/validation.h"

namespace spingrasp::storage {

int SchemaVersion() { return static_cast<int>(internal::Migrations().size()); }

namespace {

using internal::Connection;
using internal::FileExists;
using internal::Invalid;
using internal::kSqlUserVersion;
using internal::QueryInt;
using internal::QueryText;
using internal::Statement;
using internal::Transaction;

// ------------------------------------------------------------------------------------------------
// SQL of opening and checking. Every value is a bound parameter; the only text built at run time is
// PRAGMA user_version / application_id from this build's own constants.

constexpr char kSqlApplicationId[] = "PRAGMA application_id";
constexpr char kSqlSchemaObjects[] = "SELECT count(*) FROM sqlite_schema";
constexpr char kSqlJournalModeWal[] = "PRAGMA journal_mode = WAL";
constexpr char kSqlSynchronousFull[] = "PRAGMA synchronous = FULL";
constexpr char kSqlSynchronous[] = "PRAGMA synchronous";
constexpr char kSqlForeignKeysOn[] = "PRAGMA foreign_keys = ON";
constexpr char kSqlForeignKeys[] = "PRAGMA foreign_keys";
constexpr char kSqlQueryOnly[] = "PRAGMA query_only = ON";
constexpr char kSqlIntegrityCheck[] = "PRAGMA integrity_check";
constexpr char kSqlForeignKeyCheck[] = "PRAGMA foreign_key_check";

// ------------------------------------------------------------------------------------------------
// Opening.

std::string Hex(std::int64_t value) {
  std::ostringstream out;
  out << "0x" << std::hex << std::setw(8) << std::setfill('0') << static_cast<std::uint32_t>(value);
  return out.str();
}

// Refuses files this build must not touch; true when the file is empty (a new database).
bool CheckSchemaState(Connection& connection) {
  const std::int64_t application_id = QueryInt(connection, kSqlApplicationId);
  const std::int64_t user_version = QueryInt(connection, kSqlUserVersion);
  const std::int64_t objects = QueryInt(connection, kSqlSchemaObjects);
  const std::string where = "'" + connection.path + "'";
  if (application_id != kApplicationId) {
    if (application_id != 0) {
      throw SchemaError(where + " is not a SpinGrasp database: its application_id is " + Hex(application_id) +
                        ", expected " + Hex(kApplicationId) + " ('SPGR')");
    }
    if (objects != 0 || user_version != 0) {
      throw SchemaError(where + " is not a SpinGrasp database: application_id is 0 but it holds " +
                        std::to_string(objects) + " schema objects (user_version " + std::to_string(user_version) +
                        ")");
    }
    return true;
  }
  if (user_version > SchemaVersion()) {
    throw SchemaError(where + " has schema version " + std::to_string(user_version) +
                      ", newer than the newest this build knows (" + std::to_string(SchemaVersion()) +
                      "); use a newer build");
  }
  if (user_version < 0) {
    throw SchemaError(where + " has an invalid schema version " + std::to_string(user_version));
  }
  return false;
}

void Migrate(Connection& connection) {
  if (QueryInt(connection, kSqlUserVersion) == SchemaVersion()) return;
  Transaction transaction(connection, Transaction::Kind::kWrite, "migrate");
  // Another process may have migrated between the check above and taking the write lock.
  CheckSchemaState(connection);
  const std::int64_t from = QueryInt(connection, kSqlUserVersion);
  for (const internal::Migration& migration : internal::Migrations()) {
    if (migration.version <= from) continue;
    const auto failed = [&](const std::string& why) {
      return SchemaError("'" + connection.path + "': migration to schema version " + std::to_string(migration.version) +
                         " (" + migration.description + ") failed: " + why);
    };
    if (migration.refuse_if != nullptr) {
      Statement refused(connection, migration.refuse_if);
      if (refused.Step()) {
        throw failed(refused.Text(0) + ", which version " + std::to_string(migration.version) + " refuses");
      }
    }
    try {
      connection.Exec(migration.sql);
    } catch (const SqliteError& e) {
      throw failed(e.what());
    }
  }
  const std::string stamp = "PRAGMA application_id = " + std::to_string(kApplicationId) +
                            "; PRAGMA user_version = " + std::to_string(SchemaVersion());
  connection.Exec(stamp.c_str());
  transaction.Commit();
}

void RequireAppliedPragma(Connection& connection, const char* sql, std::int64_t expected, const char* what) {
  if (QueryInt(connection, sql) != expected) {
    throw StorageError("open '" + connection.path + "': could not set " + what);
  }
}

}  // namespace

// --------------------------------------------------------------------------------------------------
// Database.

Database::Database(const std::string& path, DatabaseOptions options) : connection_(std::make_unique<Connection>()) {
  if (path.empty()) Invalid("Database", "path is empty");
  if (options.busy_timeout_ms < 0) {
    Invalid("Database", "busy_timeout_ms is " + std::to_string(options.busy_timeout_ms) + ", must be >= 0");
  }
  // SQLite opens a folder and fails later with "disk I/O error", which reads as a passing fault.
  if (struct stat st{}; stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    throw SchemaError("'" + path + "' is a folder, not a database file");
  }
  Connection& c = *connection_;
  c.path = path;
  c.read_only = options.mode == OpenMode::kReadOnly;
  c.busy_timeout_ms = options.busy_timeout_ms;
  c.OpenHandle(false);

  // Read the header before changing anything, so another application's file is left untouched.
  bool empty = false;
  try {
    empty = CheckSchemaState(c);
  } catch (const SqliteError& e) {
    // A WAL database in a folder this process cannot write, with no writer active (no -wal file):
    // SQLite cannot create the -shm it reads through, and says "attempt to write a readonly
    // database". Nobody can be writing it then, which is what immutable=1 promises SQLite
    // (sqlite.org/uri.html); a writer that starts later is noticed by LeaveImmutableIfWritten.
    const bool cannot_create_shm = e.code() == SQLITE_READONLY || e.code() == SQLITE_CANTOPEN;
    if (!c.read_only || !cannot_create_shm || FileExists(path + "-wal") || !FileExists(path)) throw;
    c.OpenHandle(true);
    empty = CheckSchemaState(c);
  }
  if (c.read_only) {
    if (empty) {
      throw SchemaError("'" + path +
                        "' is empty, not a SpinGrasp database; the coordinator creates "
                        "it (read-write open)");
    }
    // An older version is read as it is (the daemon must serve a table built before a migration
    // without writing to its file): each read names only the columns of the file's version.
    const std::int64_t version = QueryInt(c, kSqlUserVersion);
    if (version < 1) {
      throw SchemaError("'" + path + "' has schema version " + std::to_string(version) +
                        ", it holds no SpinGrasp schema; the coordinator creates it (read-write open)");
    }
    c.Exec(kSqlQueryOnly);
  } else {
    const std::string journal_mode = QueryText(c, kSqlJournalModeWal);
    const char* file = sqlite3_db_filename(c.db, "main");
    const bool in_memory = file == nullptr || *file == '\0';
    if (journal_mode != "wal" && !(in_memory && journal_mode == "memory")) {
      throw StorageError("open '" + path + "': journal_mode is '" + journal_mode + "', could not switch to WAL");
    }
    c.Exec(kSqlSynchronousFull);
    RequireAppliedPragma(c, kSqlSynchronous, 2, "synchronous=FULL");
  }
  c.Exec(kSqlForeignKeysOn);
  RequireAppliedPragma(c, kSqlForeignKeys, 1, "foreign_keys=ON");
  if (!c.read_only) Migrate(c);
}

Database::~Database() = default;
Database::Database(Database&&) noexcept = default;
Database& Database::operator=(Database&&) noexcept = default;

const std::string& Database::path() const { return connection_->path; }
bool Database::read_only() const { return connection_->read_only; }
bool Database::immutable() const { return connection_->immutable; }

void Database::SetCrashPointForTesting(std::function<void(std::string_view point)> hook) {
  connection_->crash_hook = std::move(hook);
}

void Database::PutScenario(const std::string& hash, const std::string& name, const std::string& content) {
  internal::Catalog(*connection_).PutScenario(hash, name, content);
}

std::optional<Scenario> Database::GetScenario(const std::string& hash) {
  return internal::Catalog(*connection_).GetScenario(hash);
}

std::int64_t Database::CreateTable(const TableSpec& spec, const std::vector<GridPoint>& points) {
  return internal::Catalog(*connection_).CreateTable(spec, points);
}

TableInfo Database::ResumeTable(const TableSpec& spec) { return internal::Catalog(*connection_).ResumeTable(spec); }

std::optional<TableInfo> Database::FindTable(const std::string& name) {
  return internal::Catalog(*connection_).FindTable(name);
}

std::vector<TableInfo> Database::ListTables() { return internal::Catalog(*connection_).ListTables(); }

void Database::SetTableStatus(std::int64_t table_id, TableStatus status) {
  internal::Catalog(*connection_).SetTableStatus(table_id, status);
}

std::optional<Lease> Database::LeaseNextPending(std::int64_t table_id, const std::string& worker, double lease_deadline,
                                                double now) {
  return internal::TaskQueue(*connection_).LeaseNextPending(table_id, worker, lease_deadline, now);
}

bool Database::RenewLease(std::int64_t table_id, std::int64_t task_id, const std::string& worker, int attempt,
                          double new_deadline) {
  return internal::TaskQueue(*connection_).RenewLease(table_id, task_id, worker, attempt, new_deadline);
}

LeaseSweep Database::ExpireLeases(std::int64_t table_id, double now, int max_attempts) {
  return internal::TaskQueue(*connection_).ExpireLeases(table_id, now, max_attempts);
}

LeaseSweep Database::ReleaseWorkerTasks(const std::string& worker, int max_attempts) {
  return internal::TaskQueue(*connection_).ReleaseWorkerTasks(worker, max_attempts);
}

AttemptOutcome Database::FailAttempt(std::int64_t table_id, std::int64_t task_id, const std::string& worker,
                                     int attempt, const std::string& reason, int max_attempts) {
  return internal::TaskQueue(*connection_).FailAttempt(table_id, task_id, worker, attempt, reason, max_attempts);
}

bool Database::MarkFailed(std::int64_t table_id, std::int64_t task_id, const std::string& reason) {
  return internal::TaskQueue(*connection_).MarkFailed(table_id, task_id, reason);
}

int Database::ResetLeasedOnStartup(std::int64_t table_id) {
  return internal::TaskQueue(*connection_).ResetLeasedOnStartup(table_id);
}

int Database::KeepLeasedOnStartup(std::int64_t table_id, double lease_deadline) {
  return internal::TaskQueue(*connection_).KeepLeasedOnStartup(table_id, lease_deadline);
}

TableProgress Database::Progress(std::int64_t table_id) { return internal::TaskQueue(*connection_).Progress(table_id); }

std::optional<TaskRecord> Database::Task(std::int64_t table_id, std::int64_t task_id) {
  return internal::TaskQueue(*connection_).Task(table_id, task_id);
}

std::vector<TaskRecord> Database::TasksInState(std::int64_t table_id, TaskState state) {
  return internal::TaskQueue(*connection_).TasksInState(table_id, state);
}

CommitOutcome Database::CommitResult(std::int64_t table_id, std::int64_t task_id, const std::string& worker,
                                     int attempt, const std::vector<StartRow>& rows, const CommitTimings& timings) {
  return internal::Results(*connection_).CommitResult(table_id, task_id, worker, attempt, rows, timings);
}

std::vector<StartRow> Database::StartsOf(std::int64_t table_id, std::int64_t task_id) {
  return internal::Results(*connection_).StartsOf(table_id, task_id);
}

std::vector<LookupEntry> Database::LookupEntries(std::int64_t table_id, LookupRule rule,
                                                 std::vector<std::string>* skipped) {
  return internal::LookupReads(*connection_).LookupEntries(table_id, rule, skipped);
}

std::string Database::IntegrityCheck() {
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kRead, "IntegrityCheck");
  std::vector<std::string> problems;
  {
    Statement check(c, kSqlIntegrityCheck);
    while (check.Step()) {
      std::string line = check.Text(0);
      if (line != "ok") problems.push_back(std::move(line));
    }
  }
  {
    Statement check(c, kSqlForeignKeyCheck);
    while (check.Step()) {
      problems.push_back("foreign key violation: row " + check.Text(1) + " of " + check.Text(0) +
                         " refers to a missing row of " + check.Text(2));
    }
  }
  transaction.Commit();
  if (problems.empty()) return "ok";
  std::string report;
  for (const std::string& problem : problems) report += (report.empty() ? "" : "\n") + problem;
  return report;
}

}  // namespace spingrasp::storage
