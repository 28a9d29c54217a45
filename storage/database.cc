// Database's operations: the SQL, the row readers, opening and migrating, and every public method,
// on the connection, statements and transactions of connection.h and the checks of validation.h.
// Return codes go through Connection::Check / Fail, the one place that turns them into SqliteError;
// statements are prepared once per connection and reused.
#include "storage/database.h"

#include <sqlite3.h>
#include <sys/stat.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <unordered_map>
#include <utility>

#include "runtime/clock.h"
#include "storage/connection.h"
#include "storage/schema.h"
#include "storage/validation.h"

namespace spingrasp::storage {

int SchemaVersion() { return static_cast<int>(internal::Migrations().size()); }

std::string_view ToString(TableStatus status) {
  switch (status) {
    case TableStatus::kBuilding: return "building";
    case TableStatus::kComplete: return "complete";
    case TableStatus::kFailed: return "failed";
  }
  assert(false);
  return "";
}

std::string_view ToString(TaskState state) {
  switch (state) {
    case TaskState::kPending: return "pending";
    case TaskState::kLeased: return "leased";
    case TaskState::kDone: return "done";
    case TaskState::kFailed: return "failed";
  }
  assert(false);
  return "";
}

bool IsApproachStatus(std::string_view name) {
  return std::find(std::begin(kSolveStatusNames), std::end(kSolveStatusNames), name) != std::end(kSolveStatusNames);
}

bool IsStabilisationStatus(std::string_view name) { return name == kNotPlannedStatus || IsApproachStatus(name); }

std::string_view ToString(CommitOutcome outcome) {
  switch (outcome) {
    case CommitOutcome::kCommitted: return "committed";
    case CommitOutcome::kDuplicate: return "duplicate";
    case CommitOutcome::kUnknownTask: return "unknown task";
    case CommitOutcome::kUnknownAttempt: return "unknown attempt";
  }
  assert(false);
  return "";
}

namespace {

using internal::Connection;
using internal::DumpJson;
using internal::DumpVector;
using internal::EncodedStart;
using internal::FileExists;
using internal::Invalid;
using internal::Number;
using internal::ParseJson;
using internal::ParseTableStatus;
using internal::ParseTaskState;
using internal::ParseVector;
using internal::RequireFinite;
using internal::RequireFiniteJson;
using internal::RequireMaxAttempts;
using internal::RequireNonEmpty;
using internal::RequireNonNegative;
using internal::RequireStoredStatus;
using internal::SeedFromSql;
using internal::SeedToSql;
using internal::Statement;
using internal::StatusField;
using internal::Transaction;
using internal::ValidatePoints;
using internal::ValidateResultShape;
using internal::ValidateSpec;
using internal::ValidateStarts;
using runtime::UnixNow;

// ------------------------------------------------------------------------------------------------
// SQL. Every value is a bound parameter; the only text built at run time is PRAGMA user_version /
// application_id from this build's own constants.

constexpr char kSqlApplicationId[] = "PRAGMA application_id";
constexpr char kSqlUserVersion[] = "PRAGMA user_version";
constexpr char kSqlSchemaObjects[] = "SELECT count(*) FROM sqlite_schema";
constexpr char kSqlJournalModeWal[] = "PRAGMA journal_mode = WAL";
constexpr char kSqlSynchronousFull[] = "PRAGMA synchronous = FULL";
constexpr char kSqlSynchronous[] = "PRAGMA synchronous";
constexpr char kSqlForeignKeysOn[] = "PRAGMA foreign_keys = ON";
constexpr char kSqlForeignKeys[] = "PRAGMA foreign_keys";
constexpr char kSqlQueryOnly[] = "PRAGMA query_only = ON";
constexpr char kSqlIntegrityCheck[] = "PRAGMA integrity_check";
constexpr char kSqlForeignKeyCheck[] = "PRAGMA foreign_key_check";

constexpr char kSqlSelectScenario[] =
    "SELECT scenario_hash, name, content, created_at FROM scenarios WHERE scenario_hash = ?1";
constexpr char kSqlInsertScenario[] =
    "INSERT INTO scenarios (scenario_hash, name, content, created_at) VALUES (?1, ?2, ?3, ?4)";
constexpr char kSqlScenarioExists[] = "SELECT 1 FROM scenarios WHERE scenario_hash = ?1";

// The table reads in two forms: with tables.search_passes, or 1 in its place for a file of a
// version before internal::kSearchPassesVersion (read-only connections do not migrate).
#define SPINGRASP_TABLE_COLUMNS(passes)                                                       \
  "table_id, name, scenario_hash, grid_name, grid_spec, starts_per_task, seed, solver_options, " \
  "status, build_version, created_at, updated_at, " passes
constexpr char kSqlSelectTableByName[] =
    "SELECT " SPINGRASP_TABLE_COLUMNS("search_passes") " FROM tables WHERE name = ?1";
constexpr char kSqlSelectTables[] =
    "SELECT " SPINGRASP_TABLE_COLUMNS("search_passes") " FROM tables ORDER BY table_id";
constexpr char kSqlSelectTableByNameV2[] =
    "SELECT " SPINGRASP_TABLE_COLUMNS("1") " FROM tables WHERE name = ?1";
constexpr char kSqlSelectTablesV2[] = "SELECT " SPINGRASP_TABLE_COLUMNS("1") " FROM tables ORDER BY table_id";
#undef SPINGRASP_TABLE_COLUMNS
constexpr char kSqlStartsPerTask[] = "SELECT starts_per_task FROM tables WHERE table_id = ?1";
constexpr char kSqlInsertTable[] =
    "INSERT INTO tables (name, scenario_hash, grid_name, grid_spec, starts_per_task, seed, "
    "solver_options, status, build_version, created_at, updated_at, search_passes) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, 'building', ?8, ?9, ?9, ?10) RETURNING table_id";
constexpr char kSqlSetTableStatus[] =
    "UPDATE tables SET status = ?2, updated_at = ?3 WHERE table_id = ?1";
constexpr char kSqlTouchTable[] = "UPDATE tables SET updated_at = ?2 WHERE table_id = ?1";

constexpr char kSqlInsertTask[] =
    "INSERT INTO tasks (table_id, task_id, phi1_deg, phi2_deg, phi3_deg, spin_deg_s, state, attempts) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, 'pending', 0)";
constexpr char kSqlLeaseNext[] =
    "UPDATE tasks SET state = 'leased', attempts = attempts + 1, worker = ?2, lease_deadline = ?3, "
    "started_at = ?4 "
    "WHERE table_id = ?1 AND task_id = (SELECT task_id FROM tasks "
    "WHERE table_id = ?1 AND state = 'pending' ORDER BY task_id LIMIT 1) "
    "RETURNING task_id, phi1_deg, phi2_deg, phi3_deg, spin_deg_s, attempts";
constexpr char kSqlRenewLease[] =
    "UPDATE tasks SET lease_deadline = ?5 WHERE table_id = ?1 AND task_id = ?2 "
    "AND state = 'leased' AND worker = ?3 AND attempts = ?4";
// The sweeps: requeue, or fail once the attempts are used up (max is the max_attempts parameter).
#define SPINGRASP_SWEEP_SET(what, max)                                                         \
  "UPDATE tasks SET lease_deadline = NULL, "                                                   \
  "state = CASE WHEN attempts >= " max " THEN 'failed' ELSE 'pending' END, "                  \
  "error = CASE WHEN attempts >= " max " THEN '" what ": no result after ' || attempts || "    \
  "' attempts (last worker ' || worker || ')' ELSE NULL END "
constexpr char kSqlExpireLeases[] =
    SPINGRASP_SWEEP_SET("lease expired", "?3")
    "WHERE table_id = ?1 AND state = 'leased' AND lease_deadline <= ?2 "
    "RETURNING table_id, task_id, attempts, worker, state";
constexpr char kSqlReleaseWorker[] =
    SPINGRASP_SWEEP_SET("worker lost", "?2")
    "WHERE worker = ?1 AND state = 'leased' "
    "RETURNING table_id, task_id, attempts, worker, state";
#undef SPINGRASP_SWEEP_SET
constexpr char kSqlFailAttempt[] =
    "UPDATE tasks SET lease_deadline = NULL, "
    "state = CASE WHEN attempts >= ?5 THEN 'failed' ELSE 'pending' END, "
    "error = CASE WHEN attempts >= ?5 THEN 'attempt failed: ' || ?6 || '; no result after ' || "
    "attempts || ' attempts (last worker ' || worker || ')' ELSE NULL END "
    "WHERE table_id = ?1 AND task_id = ?2 AND state = 'leased' AND worker = ?3 AND attempts = ?4 "
    "RETURNING state";
constexpr char kSqlTaskState[] =
    "SELECT state FROM tasks WHERE table_id = ?1 AND task_id = ?2";
constexpr char kSqlMarkFailed[] =
    "UPDATE tasks SET state = 'failed', error = ?3, lease_deadline = NULL "
    "WHERE table_id = ?1 AND task_id = ?2";
constexpr char kSqlResetLeased[] =
    "UPDATE tasks SET state = 'pending', lease_deadline = NULL "
    "WHERE table_id = ?1 AND state = 'leased'";

constexpr char kSqlKeepLeased[] =
    "UPDATE tasks SET lease_deadline = ?2 WHERE table_id = ?1 AND state = 'leased'";

constexpr char kSqlCommitProbe[] =
    "SELECT t.state, t.attempts, tb.starts_per_task, "
    "EXISTS (SELECT 1 FROM starts AS s WHERE s.table_id = t.table_id AND s.task_id = t.task_id), "
    "tb.search_passes "
    "FROM tasks AS t JOIN tables AS tb ON tb.table_id = t.table_id "
    "WHERE t.table_id = ?1 AND t.task_id = ?2";
constexpr char kSqlCountDuplicate[] =
    "UPDATE tasks SET duplicates = duplicates + 1 WHERE table_id = ?1 AND task_id = ?2";
constexpr char kSqlInsertStart[] =
    "INSERT INTO starts (table_id, task_id, start_index, seed, approach_status, "
    "stabilisation_status, feasible, gamma_energy, gamma_margin, p1, p3, iterations_approach, "
    "iterations_stabilisation, time_s, worst_violation, found_order, mating_point_x, mating_point_z) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18)";
constexpr char kSqlMarkDone[] =
    "UPDATE tasks SET state = 'done', worker = ?3, result_attempt = ?4, lease_deadline = NULL, "
    "finished_at = ?5, elapsed_s = ?6, error = NULL WHERE table_id = ?1 AND task_id = ?2";

constexpr char kSqlProgress[] =
    "SELECT count(*), coalesce(sum(state = 'pending'), 0), coalesce(sum(state = 'leased'), 0), "
    "coalesce(sum(state = 'done'), 0), coalesce(sum(state = 'failed'), 0), "
    "coalesce(sum(duplicates), 0), avg(CASE WHEN state = 'done' THEN elapsed_s END) "
    "FROM tasks WHERE table_id = ?1";
constexpr char kSqlFeasiblePoints[] =
    "SELECT count(*) FROM tasks AS t WHERE t.table_id = ?1 AND t.state = 'done' AND EXISTS "
    "(SELECT 1 FROM starts AS s WHERE s.table_id = t.table_id AND s.task_id = t.task_id "
    "AND s.feasible = 1)";
// A second pass stores start_index starts_per_task .. 2 x starts_per_task - 1, so its first row is
// one primary-key lookup per task.
constexpr char kSqlSecondPassPoints[] =
    "SELECT count(*) FROM tasks AS t JOIN tables AS tb ON tb.table_id = t.table_id "
    "WHERE t.table_id = ?1 AND t.state = 'done' AND EXISTS "
    "(SELECT 1 FROM starts AS s WHERE s.table_id = t.table_id AND s.task_id = t.task_id "
    "AND s.start_index = tb.starts_per_task)";
constexpr char kSqlSelectTask[] =
    "SELECT task_id, phi1_deg, phi2_deg, phi3_deg, spin_deg_s, state, attempts, worker, "
    "lease_deadline, started_at, finished_at, elapsed_s, error, duplicates, result_attempt "
    "FROM tasks WHERE table_id = ?1 AND task_id = ?2";
constexpr char kSqlSelectTasksInState[] =
    "SELECT task_id, phi1_deg, phi2_deg, phi3_deg, spin_deg_s, state, attempts, worker, "
    "lease_deadline, started_at, finished_at, elapsed_s, error, duplicates, result_attempt "
    "FROM tasks WHERE table_id = ?1 AND state = ?2 ORDER BY task_id";
// The start and look-up reads, each in two forms: the mating point columns, or NULL in their place
// for a file of a version before internal::kMatingPointVersion (read-only connections do not migrate).
#define SPINGRASP_SELECT_STARTS(mating_point)                                                     \
  "SELECT start_index, seed, approach_status, stabilisation_status, feasible, gamma_energy, "     \
  "gamma_margin, p1, p3, iterations_approach, iterations_stabilisation, time_s, worst_violation, " \
  "found_order, " mating_point " FROM starts WHERE table_id = ?1 AND task_id = ?2 ORDER BY start_index"
constexpr char kSqlSelectStarts[] = SPINGRASP_SELECT_STARTS("mating_point_x, mating_point_z");
constexpr char kSqlSelectStartsV1[] = SPINGRASP_SELECT_STARTS("NULL, NULL");
#undef SPINGRASP_SELECT_STARTS
#define SPINGRASP_LOOKUP_SELECT(view, mating_point)                                              \
  "SELECT task_id, phi1_deg, phi2_deg, phi3_deg, spin_deg_s, start_index, seed, gamma_margin, " \
  "gamma_energy, worst_violation, p1, p3, feasible_starts, " mating_point " FROM " view         \
  " WHERE table_id = ?1 ORDER BY task_id"
constexpr char kSqlLookupBest[] = SPINGRASP_LOOKUP_SELECT("lookup", "mating_point_x, mating_point_z");
constexpr char kSqlLookupFirst[] =
    SPINGRASP_LOOKUP_SELECT("lookup_first_found", "mating_point_x, mating_point_z");
constexpr char kSqlLookupBestV1[] = SPINGRASP_LOOKUP_SELECT("lookup", "NULL, NULL");
constexpr char kSqlLookupFirstV1[] = SPINGRASP_LOOKUP_SELECT("lookup_first_found", "NULL, NULL");
#undef SPINGRASP_LOOKUP_SELECT

// ------------------------------------------------------------------------------------------------
// Row readers.

/// A task row of kSqlSelectTask / kSqlSelectTasksInState (same column order).
TaskRecord ReadTaskRow(const Connection& c, Statement& row, std::int64_t table_id) {
  TaskRecord task;
  task.table_id = table_id;
  task.point = GridPoint{row.Int(0), row.Real(1), row.Real(2), row.Real(3), row.Real(4)};
  task.state = ParseTaskState(c, row.Text(5));
  task.attempts = static_cast<int>(row.Int(6));
  task.worker = row.OptionalText(7);
  task.lease_deadline = row.OptionalReal(8);
  task.started_at = row.OptionalReal(9);
  task.finished_at = row.OptionalReal(10);
  task.elapsed_s = row.OptionalReal(11);
  task.error = row.OptionalText(12);
  task.duplicates = row.Int(13);
  if (!row.IsNull(14)) task.result_attempt = static_cast<int>(row.Int(14));
  return task;
}

TableInfo ReadTable(const Connection& connection, const Statement& row) {
  TableInfo info;
  info.table_id = row.Int(0);
  info.spec.name = row.Text(1);
  info.spec.scenario_hash = row.Text(2);
  info.spec.grid_name = row.Text(3);
  info.spec.grid_spec = ParseJson(connection, "grid_spec", row.Text(4));
  info.spec.starts_per_task = static_cast<int>(row.Int(5));
  info.spec.seed = SeedFromSql(row.Int(6));
  info.spec.solver_options = ParseJson(connection, "solver_options", row.Text(7));
  info.status = ParseTableStatus(connection, row.Text(8));
  info.spec.build_version = row.Text(9);
  info.created_at = row.Real(10);
  info.updated_at = row.Real(11);
  info.spec.search_passes = static_cast<int>(row.Int(12));
  return info;
}

// Reads the sweep statements' RETURNING rows into a LeaseSweep sorted by (table_id, task_id).
LeaseSweep ReadSweep(Statement& statement) {
  LeaseSweep sweep;
  while (statement.Step()) {
    TaskRef ref{statement.Int(0), statement.Int(1), static_cast<int>(statement.Int(2)),
                statement.Text(3)};
    (statement.Text(4) == "failed" ? sweep.failed : sweep.requeued).push_back(std::move(ref));
  }
  const auto by_task = [](const TaskRef& a, const TaskRef& b) {
    return std::tie(a.table_id, a.task_id) < std::tie(b.table_id, b.task_id);
  };
  std::sort(sweep.requeued.begin(), sweep.requeued.end(), by_task);
  std::sort(sweep.failed.begin(), sweep.failed.end(), by_task);
  return sweep;
}

// Throws std::invalid_argument unless the table exists; returns its starts_per_task.
int RequireTable(Connection& connection, std::int64_t table_id) {
  Statement statement(connection, kSqlStartsPerTask);
  statement.BindInt(1, table_id);
  if (!statement.Step()) {
    Invalid(connection.operation, "no table with table_id " + std::to_string(table_id) + " in '" +
                                      connection.path + "'");
  }
  return static_cast<int>(statement.Int(0));
}

std::int64_t QueryInt(Connection& connection, const char* sql) {
  Statement statement(connection, sql);
  if (!statement.Step()) {
    throw StorageError(std::string(connection.operation) + ": no result from " + sql);
  }
  return statement.Int(0);
}

std::string QueryText(Connection& connection, const char* sql) {
  Statement statement(connection, sql);
  if (!statement.Step()) {
    throw StorageError(std::string(connection.operation) + ": no result from " + sql);
  }
  return statement.Text(0);
}

// Whether the file has the mating point columns. Asked inside each read transaction, not once at
// open: a read-only connection to an older file sees a coordinator's migration as soon as it commits.
bool HasMatingPointColumns(Connection& connection) {
  return QueryInt(connection, kSqlUserVersion) >= internal::kMatingPointVersion;
}
bool HasSearchPassesColumn(Connection& connection) {
  return QueryInt(connection, kSqlUserVersion) >= internal::kSearchPassesVersion;
}

// The mating point in columns x_column and x_column + 1: both NULL or both set (a CHECK of the schema).
std::optional<MatingPoint> ReadMatingPoint(const Connection& connection, const Statement& row,
                                           int x_column) {
  const bool has_x = !row.IsNull(x_column), has_z = !row.IsNull(x_column + 1);
  if (has_x != has_z) {
    throw StorageError(std::string(connection.operation) + " on '" + connection.path +
                       "': a stored mating point has only one of its two coordinates");
  }
  if (!has_x) return std::nullopt;
  return MatingPoint{row.Real(x_column), row.Real(x_column + 1)};
}

std::string Hex(std::int64_t value) {
  std::ostringstream out;
  out << "0x" << std::hex << std::setw(8) << std::setfill('0')
      << static_cast<std::uint32_t>(value);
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
      throw SchemaError(where + " is not a SpinGrasp database: its application_id is " +
                        Hex(application_id) + ", expected " + Hex(kApplicationId) + " ('SPGR')");
    }
    if (objects != 0 || user_version != 0) {
      throw SchemaError(where + " is not a SpinGrasp database: application_id is 0 but it holds " +
                        std::to_string(objects) + " schema objects (user_version " +
                        std::to_string(user_version) + ")");
    }
    return true;
  }
  if (user_version > SchemaVersion()) {
    throw SchemaError(where + " has schema version " + std::to_string(user_version) +
                      ", newer than the newest this build knows (" +
                      std::to_string(SchemaVersion()) + "); use a newer build");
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

void RequireAppliedPragma(Connection& connection, const char* sql, std::int64_t expected,
                          const char* what) {
  if (QueryInt(connection, sql) != expected) {
    throw StorageError("open '" + connection.path + "': could not set " + what);
  }
}

}  // namespace

// --------------------------------------------------------------------------------------------------
// Database.

Database::Database(const std::string& path, DatabaseOptions options)
    : connection_(std::make_unique<Connection>()) {
  if (path.empty()) Invalid("Database", "path is empty");
  if (options.busy_timeout_ms < 0) {
    Invalid("Database",
            "busy_timeout_ms is " + std::to_string(options.busy_timeout_ms) + ", must be >= 0");
  }
  // SQLite opens a folder and fails later with "disk I/O error", which reads as a passing fault.
  if (struct stat st {}; stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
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
      throw SchemaError("'" + path + "' is empty, not a SpinGrasp database; the coordinator creates "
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
      throw StorageError("open '" + path + "': journal_mode is '" + journal_mode +
                         "', could not switch to WAL");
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

void Database::PutScenario(const std::string& hash, const std::string& name,
                           const std::string& content) {
  constexpr char kOp[] = "PutScenario";
  RequireNonEmpty(kOp, "hash", hash);
  RequireNonEmpty(kOp, "name", name);
  RequireNonEmpty(kOp, "content", content);
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, kOp);
  {
    Statement existing(c, kSqlSelectScenario);
    existing.BindText(1, hash);
    if (existing.Step()) {
      const std::string stored = existing.Text(2);
      if (stored != content) {
        throw ConflictError(std::string(kOp) + ": scenario hash '" + hash + "' is already stored in '" +
                            c.path + "' with different content (" + std::to_string(stored.size()) +
                            " bytes stored, " + std::to_string(content.size()) + " given)");
      }
      return;  // Same content: nothing to write; the transaction rolls back an empty change set.
    }
  }
  Statement insert(c, kSqlInsertScenario);
  insert.BindText(1, hash).BindText(2, name).BindText(3, content).BindReal(4, UnixNow()).Run();
  transaction.Commit();
}

std::optional<Scenario> Database::GetScenario(const std::string& hash) {
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kRead, "GetScenario");
  std::optional<Scenario> result;
  {
    Statement statement(c, kSqlSelectScenario);
    statement.BindText(1, hash);
    if (statement.Step()) {
      result = Scenario{statement.Text(0), statement.Text(1), statement.Text(2), statement.Real(3)};
    }
  }
  transaction.Commit();
  return result;
}

std::int64_t Database::CreateTable(const TableSpec& spec, const std::vector<GridPoint>& points) {
  constexpr char kOp[] = "CreateTable";
  ValidateSpec(kOp, spec);
  ValidatePoints(kOp, points);
  const std::string grid_spec = DumpJson(kOp, "grid_spec", spec.grid_spec);
  const std::string solver_options = DumpJson(kOp, "solver_options", spec.solver_options);
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, kOp);
  {
    Statement scenario(c, kSqlScenarioExists);
    scenario.BindText(1, spec.scenario_hash);
    if (!scenario.Step()) {
      Invalid(kOp, "scenario_hash '" + spec.scenario_hash + "' is not stored in '" + c.path +
                       "' (PutScenario first)");
    }
  }
  {
    Statement existing(c, kSqlSelectTableByName);
    existing.BindText(1, spec.name);
    if (existing.Step()) {
      throw ConflictError(std::string(kOp) + ": a table named '" + spec.name + "' already exists in '" +
                          c.path + "' (table_id " + std::to_string(existing.Int(0)) +
                          "); resume it with ResumeTable or choose another name");
    }
  }
  std::int64_t table_id = 0;
  {
    Statement insert(c, kSqlInsertTable);
    insert.BindText(1, spec.name)
        .BindText(2, spec.scenario_hash)
        .BindText(3, spec.grid_name)
        .BindText(4, grid_spec)
        .BindInt(5, spec.starts_per_task)
        .BindInt(6, SeedToSql(spec.seed))
        .BindText(7, solver_options)
        .BindText(8, spec.build_version)
        .BindReal(9, UnixNow())
        .BindInt(10, spec.search_passes);
    if (!insert.Step()) throw StorageError(std::string(kOp) + ": INSERT returned no table_id");
    table_id = insert.Int(0);
    insert.Run();
  }
  for (const GridPoint& point : points) {
    Statement insert(c, kSqlInsertTask);
    insert.BindInt(1, table_id)
        .BindInt(2, point.task_id)
        .BindReal(3, point.phi1_deg)
        .BindReal(4, point.phi2_deg)
        .BindReal(5, point.phi3_deg)
        .BindReal(6, point.spin_deg_s)
        .Run();
  }
  transaction.Commit();
  return table_id;
}

TableInfo Database::ResumeTable(const TableSpec& spec) {
  constexpr char kOp[] = "ResumeTable";
  ValidateSpec(kOp, spec);
  const std::optional<TableInfo> stored = FindTable(spec.name);
  if (!stored) {
    Invalid(kOp, "no table named '" + spec.name + "' in '" + connection_->path + "'");
  }
  std::vector<std::string> differences;
  const auto compare = [&](const char* field, const std::string& old_value,
                           const std::string& new_value) {
    if (old_value != new_value) {
      constexpr std::size_t kShown = 120;
      const auto shorten = [](const std::string& text) {
        return text.size() > kShown ? text.substr(0, kShown) + "..." : text;
      };
      differences.push_back(std::string(field) + " (stored " + shorten(old_value) + ", given " +
                            shorten(new_value) + ")");
    }
  };
  const TableSpec& old_spec = stored->spec;
  compare("scenario_hash", old_spec.scenario_hash, spec.scenario_hash);
  compare("grid_name", old_spec.grid_name, spec.grid_name);
  if (old_spec.grid_spec != spec.grid_spec) {
    compare("grid_spec", old_spec.grid_spec.dump(), DumpJson(kOp, "grid_spec", spec.grid_spec));
  }
  compare("starts_per_task", std::to_string(old_spec.starts_per_task),
          std::to_string(spec.starts_per_task));
  compare("seed", std::to_string(old_spec.seed), std::to_string(spec.seed));
  compare("search_passes", std::to_string(old_spec.search_passes), std::to_string(spec.search_passes));
  if (old_spec.solver_options != spec.solver_options) {
    compare("solver_options", old_spec.solver_options.dump(),
            DumpJson(kOp, "solver_options", spec.solver_options));
  }
  if (!differences.empty()) {
    std::string message = std::string(kOp) + ": table '" + spec.name + "' in '" + connection_->path +
                          "' was built with a different spec: ";
    for (std::size_t i = 0; i < differences.size(); ++i) {
      message += (i > 0 ? "; " : "") + differences[i];
    }
    throw ConflictError(message + ". Resume with the original inputs or choose another table name");
  }
  return *stored;
}

std::optional<TableInfo> Database::FindTable(const std::string& name) {
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kRead, "FindTable");
  std::optional<TableInfo> result;
  {
    Statement statement(c, HasSearchPassesColumn(c) ? kSqlSelectTableByName : kSqlSelectTableByNameV2);
    statement.BindText(1, name);
    if (statement.Step()) result = ReadTable(c, statement);
  }
  transaction.Commit();
  return result;
}

std::vector<TableInfo> Database::ListTables() {
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kRead, "ListTables");
  std::vector<TableInfo> result;
  {
    Statement statement(c, HasSearchPassesColumn(c) ? kSqlSelectTables : kSqlSelectTablesV2);
    while (statement.Step()) result.push_back(ReadTable(c, statement));
  }
  transaction.Commit();
  return result;
}

void Database::SetTableStatus(std::int64_t table_id, TableStatus status) {
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, "SetTableStatus");
  RequireTable(c, table_id);
  Statement(c, kSqlSetTableStatus)
      .BindInt(1, table_id)
      .BindText(2, ToString(status))
      .BindReal(3, UnixNow())
      .Run();
  transaction.Commit();
}

std::optional<Lease> Database::LeaseNextPending(std::int64_t table_id, const std::string& worker,
                                                double lease_deadline, double now) {
  constexpr char kOp[] = "LeaseNextPending";
  RequireNonEmpty(kOp, "worker", worker);
  RequireFinite(kOp, "lease_deadline", lease_deadline);
  RequireFinite(kOp, "now", now);
  if (lease_deadline <= now) {
    Invalid(kOp, "lease_deadline " + Number(lease_deadline) + " is not later than now " +
                     Number(now));
  }
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, kOp);
  RequireTable(c, table_id);
  std::optional<Lease> lease;
  {
    Statement update(c, kSqlLeaseNext);
    update.BindInt(1, table_id).BindText(2, worker).BindReal(3, lease_deadline).BindReal(4, now);
    if (update.Step()) {
      lease = Lease{table_id,
                    GridPoint{update.Int(0), update.Real(1), update.Real(2), update.Real(3),
                              update.Real(4)},
                    static_cast<int>(update.Int(5)), worker, lease_deadline};
      update.Run();
    }
  }
  transaction.Commit();
  return lease;
}

bool Database::RenewLease(std::int64_t table_id, std::int64_t task_id, const std::string& worker,
                          int attempt, double new_deadline) {
  constexpr char kOp[] = "RenewLease";
  RequireNonEmpty(kOp, "worker", worker);
  RequireFinite(kOp, "new_deadline", new_deadline);
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, kOp);
  Statement(c, kSqlRenewLease)
      .BindInt(1, table_id)
      .BindInt(2, task_id)
      .BindText(3, worker)
      .BindInt(4, attempt)
      .BindReal(5, new_deadline)
      .Run();
  const bool renewed = sqlite3_changes(c.db) == 1;
  transaction.Commit();
  return renewed;
}

LeaseSweep Database::ExpireLeases(std::int64_t table_id, double now, int max_attempts) {
  constexpr char kOp[] = "ExpireLeases";
  RequireFinite(kOp, "now", now);
  RequireMaxAttempts(kOp, max_attempts);
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, kOp);
  RequireTable(c, table_id);
  LeaseSweep sweep;
  {
    Statement update(c, kSqlExpireLeases);
    update.BindInt(1, table_id).BindReal(2, now).BindInt(3, max_attempts);
    sweep = ReadSweep(update);
  }
  transaction.Commit();
  return sweep;
}

LeaseSweep Database::ReleaseWorkerTasks(const std::string& worker, int max_attempts) {
  constexpr char kOp[] = "ReleaseWorkerTasks";
  RequireNonEmpty(kOp, "worker", worker);
  RequireMaxAttempts(kOp, max_attempts);
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, kOp);
  LeaseSweep sweep;
  {
    Statement update(c, kSqlReleaseWorker);
    update.BindText(1, worker).BindInt(2, max_attempts);
    sweep = ReadSweep(update);
  }
  transaction.Commit();
  return sweep;
}

AttemptOutcome Database::FailAttempt(std::int64_t table_id, std::int64_t task_id,
                                     const std::string& worker, int attempt,
                                     const std::string& reason, int max_attempts) {
  constexpr char kOp[] = "FailAttempt";
  RequireNonEmpty(kOp, "worker", worker);
  RequireNonEmpty(kOp, "reason", reason);
  RequireMaxAttempts(kOp, max_attempts);
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, kOp);
  AttemptOutcome outcome = AttemptOutcome::kNotHeld;
  {
    Statement update(c, kSqlFailAttempt);
    update.BindInt(1, table_id)
        .BindInt(2, task_id)
        .BindText(3, worker)
        .BindInt(4, attempt)
        .BindInt(5, max_attempts)
        .BindText(6, reason);
    if (update.Step()) {
      outcome = update.Text(0) == "failed" ? AttemptOutcome::kFailed : AttemptOutcome::kRequeued;
      update.Run();
    }
  }
  transaction.Commit();
  return outcome;
}

bool Database::MarkFailed(std::int64_t table_id, std::int64_t task_id, const std::string& reason) {
  constexpr char kOp[] = "MarkFailed";
  RequireNonEmpty(kOp, "reason", reason);
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, kOp);
  {
    Statement state(c, kSqlTaskState);
    state.BindInt(1, table_id).BindInt(2, task_id);
    if (!state.Step()) {
      Invalid(kOp, "no task " + std::to_string(task_id) + " in table_id " +
                       std::to_string(table_id) + " of '" + c.path + "'");
    }
    if (state.Text(0) == ToString(TaskState::kDone)) return false;
  }
  Statement(c, kSqlMarkFailed).BindInt(1, table_id).BindInt(2, task_id).BindText(3, reason).Run();
  transaction.Commit();
  return true;
}

int Database::ResetLeasedOnStartup(std::int64_t table_id) {
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, "ResetLeasedOnStartup");
  RequireTable(c, table_id);
  Statement(c, kSqlResetLeased).BindInt(1, table_id).Run();
  const int reset = sqlite3_changes(c.db);
  transaction.Commit();
  return reset;
}

int Database::KeepLeasedOnStartup(std::int64_t table_id, double lease_deadline) {
  constexpr char kOp[] = "KeepLeasedOnStartup";
  RequireFinite(kOp, "lease_deadline", lease_deadline);
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, kOp);
  RequireTable(c, table_id);
  Statement(c, kSqlKeepLeased).BindInt(1, table_id).BindReal(2, lease_deadline).Run();
  const int kept = sqlite3_changes(c.db);
  transaction.Commit();
  return kept;
}

CommitOutcome Database::CommitResult(std::int64_t table_id, std::int64_t task_id,
                                     const std::string& worker, int attempt,
                                     const std::vector<StartRow>& rows,
                                     const CommitTimings& timings) {
  constexpr char kOp[] = "CommitResult";
  const std::string context = std::string(kOp) + " (table_id " + std::to_string(table_id) +
                              ", task_id " + std::to_string(task_id) + ")";
  RequireNonEmpty(context, "worker", worker);
  RequireFinite(context, "timings.finished_at", timings.finished_at);
  RequireNonNegative(context, "timings.elapsed_s", timings.elapsed_s);
  const std::vector<EncodedStart> encoded = ValidateStarts(context, rows);

  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, kOp);
  int starts_per_task = 0, search_passes = 1;
  {
    Statement probe(c, kSqlCommitProbe);
    probe.BindInt(1, table_id).BindInt(2, task_id);
    if (!probe.Step()) return CommitOutcome::kUnknownTask;
    if (attempt < 1 || attempt > probe.Int(1)) return CommitOutcome::kUnknownAttempt;
    const bool done = probe.Text(0) == ToString(TaskState::kDone);
    const bool has_rows = probe.Int(3) != 0;
    if (done || has_rows) {
      probe.Run();
      Statement(c, kSqlCountDuplicate).BindInt(1, table_id).BindInt(2, task_id).Run();
      transaction.Commit();
      return CommitOutcome::kDuplicate;
    }
    starts_per_task = static_cast<int>(probe.Int(2));
    search_passes = static_cast<int>(probe.Int(4));
  }
  ValidateResultShape(context, rows, starts_per_task, search_passes);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const StartRow& row = rows[i];
    Statement insert(c, kSqlInsertStart);
    insert.BindInt(1, table_id)
        .BindInt(2, task_id)
        .BindInt(3, row.start_index)
        .BindInt(4, SeedToSql(row.seed))
        .BindText(5, row.approach_status)
        .BindText(6, row.stabilisation_status)
        .BindInt(7, row.feasible ? 1 : 0)
        .BindOptionalReal(8, row.gamma_energy)
        .BindOptionalReal(9, row.gamma_margin)
        .BindText(10, encoded[i].p1)
        .BindOptionalText(11, encoded[i].p3)
        .BindInt(12, row.iterations_approach)
        .BindInt(13, row.iterations_stabilisation)
        .BindReal(14, row.time_s)
        .BindOptionalReal(15, row.worst_violation)
        .BindInt(16, row.found_order)
        .BindOptionalReal(17, row.mating_point ? std::optional<double>(row.mating_point->x) : std::nullopt)
        .BindOptionalReal(18, row.mating_point ? std::optional<double>(row.mating_point->z) : std::nullopt)
        .Run();
    c.CrashPoint("CommitResult/after-start");
  }
  Statement(c, kSqlMarkDone)
      .BindInt(1, table_id)
      .BindInt(2, task_id)
      .BindText(3, worker)
      .BindInt(4, attempt)
      .BindReal(5, timings.finished_at)
      .BindReal(6, timings.elapsed_s)
      .Run();
  Statement(c, kSqlTouchTable).BindInt(1, table_id).BindReal(2, UnixNow()).Run();
  transaction.Commit();
  return CommitOutcome::kCommitted;
}

TableProgress Database::Progress(std::int64_t table_id) {
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kRead, "Progress");
  RequireTable(c, table_id);
  TableProgress progress;
  {
    Statement counts(c, kSqlProgress);
    counts.BindInt(1, table_id);
    counts.Step();
    progress.total = counts.Int(0);
    progress.pending = counts.Int(1);
    progress.leased = counts.Int(2);
    progress.done = counts.Int(3);
    progress.failed = counts.Int(4);
    progress.duplicates = counts.Int(5);
    progress.mean_elapsed_s = counts.OptionalReal(6);
  }
  {
    Statement feasible(c, kSqlFeasiblePoints);
    feasible.BindInt(1, table_id);
    feasible.Step();
    progress.feasible_points = feasible.Int(0);
  }
  {
    Statement second(c, kSqlSecondPassPoints);
    second.BindInt(1, table_id);
    second.Step();
    progress.second_pass_points = second.Int(0);
  }
  transaction.Commit();
  return progress;
}

std::optional<TaskRecord> Database::Task(std::int64_t table_id, std::int64_t task_id) {
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kRead, "Task");
  std::optional<TaskRecord> result;
  {
    Statement row(c, kSqlSelectTask);
    row.BindInt(1, table_id).BindInt(2, task_id);
    if (row.Step()) {
      result = ReadTaskRow(c, row, table_id);
    }
  }
  transaction.Commit();
  return result;
}

std::vector<TaskRecord> Database::TasksInState(std::int64_t table_id, TaskState state) {
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kRead, "TasksInState");
  std::vector<TaskRecord> result;
  {
    Statement row(c, kSqlSelectTasksInState);
    row.BindInt(1, table_id).BindText(2, std::string(ToString(state)));
    while (row.Step()) {
      result.push_back(ReadTaskRow(c, row, table_id));
    }
  }
  transaction.Commit();
  return result;
}

std::vector<StartRow> Database::StartsOf(std::int64_t table_id, std::int64_t task_id) {
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kRead, "StartsOf");
  std::vector<StartRow> rows;
  {
    Statement row(c, HasMatingPointColumns(c) ? kSqlSelectStarts : kSqlSelectStartsV1);
    row.BindInt(1, table_id).BindInt(2, task_id);
    while (row.Step()) {
      StartRow start;
      start.start_index = static_cast<int>(row.Int(0));
      start.seed = SeedFromSql(row.Int(1));
      start.approach_status = row.Text(2);
      start.stabilisation_status = row.Text(3);
      // Schema v4 refuses other values; a read-only connection may read an older file that has one.
      RequireStoredStatus(c, StatusField::kApproach, start.approach_status, task_id, start.start_index);
      RequireStoredStatus(c, StatusField::kStabilisation, start.stabilisation_status, task_id, start.start_index);
      start.feasible = row.Int(4) != 0;
      start.gamma_energy = row.OptionalReal(5);
      start.gamma_margin = row.OptionalReal(6);
      start.p1 = ParseVector(c, "p1", row.Text(7));
      if (!row.IsNull(8)) start.p3 = ParseVector(c, "p3", row.Text(8));
      start.iterations_approach = static_cast<int>(row.Int(9));
      start.iterations_stabilisation = static_cast<int>(row.Int(10));
      start.time_s = row.Real(11);
      start.worst_violation = row.OptionalReal(12);
      start.found_order = static_cast<int>(row.Int(13));
      start.mating_point = ReadMatingPoint(c, row, 14);
      rows.push_back(std::move(start));
    }
  }
  transaction.Commit();
  return rows;
}

std::vector<LookupEntry> Database::LookupEntries(std::int64_t table_id, LookupRule rule,
                                                std::vector<std::string>* skipped) {
  Connection& c = *connection_;
  Transaction transaction(c, Transaction::Kind::kRead, "LookupEntries");
  RequireTable(c, table_id);
  std::vector<LookupEntry> entries;
  {
    const bool best = rule == LookupRule::kBestMargin;
    Statement row(c, HasMatingPointColumns(c) ? (best ? kSqlLookupBest : kSqlLookupFirst)
                                              : (best ? kSqlLookupBestV1 : kSqlLookupFirstV1));
    row.BindInt(1, table_id);
    // A row that does not decode (a column of the wrong type, p1 that is not a list of numbers) is
    // skipped and reported, not fatal: one bad row must not keep a daemon from serving the others.
    static const char* const kColumns[] = {"task_id", "phi1_deg", "phi2_deg", "phi3_deg", "spin_deg_s",
                                           "start_index", "seed", "gamma_margin", "gamma_energy",
                                           "worst_violation", "p1", "p3", "feasible_starts",
                                           "mating_point_x", "mating_point_z"};
    while (row.Step()) {
      const std::string name = "task " + std::to_string(row.Int(0)) + " start " + std::to_string(row.Int(5));
      std::string problem;
      for (int k : {0, 5, 6, 12}) {
        if (sqlite3_column_type(row.statement(), k) != SQLITE_INTEGER) problem = std::string(kColumns[k]) + " is not an integer";
      }
      for (int k : {1, 2, 3, 4, 7, 8, 9, 13, 14}) {
        const int type = sqlite3_column_type(row.statement(), k);
        const bool nullable = k == 9 || k >= 13;
        if (!(type == SQLITE_INTEGER || type == SQLITE_FLOAT || (nullable && type == SQLITE_NULL)))
          problem = std::string(kColumns[k]) + " is not a number";
      }
      LookupEntry entry;
      if (problem.empty()) {
        try {
          entry.key = GridPoint{row.Int(0), row.Real(1), row.Real(2), row.Real(3), row.Real(4)};
          entry.start_index = static_cast<int>(row.Int(5));
          entry.seed = SeedFromSql(row.Int(6));
          entry.gamma_margin = row.Real(7);
          entry.gamma_energy = row.Real(8);
          entry.worst_violation = row.OptionalReal(9);
          entry.p1 = ParseVector(c, "p1", row.Text(10));
          if (!row.IsNull(11)) entry.p3 = ParseVector(c, "p3", row.Text(11));
          entry.feasible_starts = static_cast<int>(row.Int(12));
          entry.mating_point = ReadMatingPoint(c, row, 13);
        } catch (const StorageError& e) {
          problem = e.what();
        }
      }
      if (!problem.empty()) {
        if (skipped) skipped->push_back(name + ": " + problem);
        continue;
      }
      entries.push_back(std::move(entry));
    }
  }
  transaction.Commit();
  return entries;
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
