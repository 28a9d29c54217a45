// The one owner of the sqlite3 connection: the table-building service's durable state (scenarios,
// tables, the task queue with leases, every start's result) and the look-up views the daemon reads.
// Each operation is done by the part of storage that owns its concern (the catalog, the task queue,
// the results, the look-up reads; database.cc says where), on this one connection.
//
// Guarantees (docs/reliability.md):
// - Every public operation is one transaction; writers take BEGIN IMMEDIATE, so concurrent writers
//   serialise on the lock (waiting up to busy_timeout, then SqliteError with code SQLITE_BUSY).
// - A result is committed exactly once per task: CommitResult inserts a task's start rows and marks it
//   done in one transaction, or, if it is already done, stores nothing and counts a duplicate.
// - A late result from an expired (or reset) lease is ACCEPTED while the task is not done, whatever
//   its current state or holder: results are deterministic, so the first to arrive is as good as any.
//   Every later result for that task, including the re-run's, is then a duplicate.
// - With synchronous=FULL, a committed result survives a crash of the process or the machine; a
//   process that dies inside a transaction leaves no trace of it.
// - Invalid values throw std::invalid_argument naming the field before anything is written.
//
// Not thread-safe: use one Database per thread (or process). Never use one across fork().
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "storage/errors.h"
#include "storage/types.h"

namespace spingrasp::storage {
namespace internal {
class Connection;  // sqlite3 handle, statement cache and open-transaction state (connection.h).
}  // namespace internal

// PRAGMA application_id of every SpinGrasp database: 'SPGR'.
inline constexpr std::int32_t kApplicationId = 0x53504752;
// PRAGMA user_version this build creates and understands (the number of migrations it knows).
int SchemaVersion();

enum class OpenMode {
  kReadWriteCreate,  // Coordinator: creates the file if needed and migrates it to SchemaVersion().
  kReadOnly,         // Daemon: the file must exist, at any version up to SchemaVersion(); an older
                     // one is read as it is, never migrated (what it lacks reads as absent, e.g. no
                     // mating point before version 2); writes throw.
};

struct DatabaseOptions {
  OpenMode mode = OpenMode::kReadWriteCreate;
  int busy_timeout_ms = 5000;  // >= 0; how long a writer waits for another writer's lock.
};

class Database {
 public:
  // Opens (":memory:" for a private in-memory database) and checks application_id and user_version
  // before touching the file: a file of another application, or a newer schema, throws SchemaError
  // and is left unchanged. Sets journal_mode=WAL, synchronous=FULL, foreign_keys=ON.
  explicit Database(const std::string& path, DatabaseOptions options = {});
  ~Database();
  // A moved-from Database may only be destroyed or assigned to.
  Database(Database&&) noexcept;
  Database& operator=(Database&&) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  const std::string& path() const;
  bool read_only() const;
  // A read-only open of a WAL database whose folder this process cannot write, with no writer
  // active (no -wal file), is immutable (SQLite's immutable=1): read as the file is, without locks.
  // Each read checks for a -wal file first and, once a writer has started, reopens normally.
  bool immutable() const;

  // --- Scenarios --------------------------------------------------------------------------------

  // Stores a scenario bundle under its content hash. Idempotent for the same content; the same hash
  // with different content throws ConflictError (the name of an existing entry is kept).
  void PutScenario(const std::string& hash, const std::string& name, const std::string& content);
  std::optional<Scenario> GetScenario(const std::string& hash);

  // --- Tables -----------------------------------------------------------------------------------

  // Creates a table in state building with one pending task per grid point, in one transaction (a
  // crash never leaves a table without its tasks). Throws ConflictError if the name exists,
  // std::invalid_argument for an unknown scenario hash, an empty grid, a duplicate task id or key,
  // or an invalid field. Returns the table_id.
  std::int64_t CreateTable(const TableSpec& spec, const std::vector<GridPoint>& points);

  // Returns the existing table named spec.name after checking that it was built with the same
  // scenario_hash, grid_name, grid_spec, starts_per_task, search_passes, seed and solver_options; a mismatch throws
  // ConflictError listing every differing field. Throws std::invalid_argument if no such table.
  TableInfo ResumeTable(const TableSpec& spec);

  std::optional<TableInfo> FindTable(const std::string& name);
  std::vector<TableInfo> ListTables();  // Ordered by table_id.
  void SetTableStatus(std::int64_t table_id, TableStatus status);

  // --- Task queue -------------------------------------------------------------------------------
  // Times are unix seconds on the caller's clock (the coordinator's). A lease with
  // lease_deadline <= now is expired.

  // Atomically leases the pending task with the lowest task_id: state leased, attempts + 1, holder
  // worker, started_at = now. nullopt when nothing is pending.
  std::optional<Lease> LeaseNextPending(std::int64_t table_id, const std::string& worker,
                                        double lease_deadline, double now);

  // Moves the deadline of a lease, only if worker still holds that attempt. False otherwise (the lease
  // expired and was swept, or the task went to another attempt): the worker's result may still be
  // accepted (see the header comment), but it no longer holds the task.
  bool RenewLease(std::int64_t table_id, std::int64_t task_id, const std::string& worker, int attempt,
                  double new_deadline);

  // Sweeps leases with lease_deadline <= now: tasks with attempts < max_attempts go back to pending;
  // the others become failed with a reason naming the attempts and the last worker.
  LeaseSweep ExpireLeases(std::int64_t table_id, double now, int max_attempts);

  // The worker is gone (lost DDS liveliness): every task it holds, in any table, is swept as in
  // ExpireLeases.
  LeaseSweep ReleaseWorkerTasks(const std::string& worker, int max_attempts);

  // The worker reports that its attempt failed (e.g. the solver threw): requeued, or failed with
  // reason once attempts reached max_attempts. kNotHeld if worker does not hold that attempt.
  AttemptOutcome FailAttempt(std::int64_t table_id, std::int64_t task_id, const std::string& worker,
                             int attempt, const std::string& reason, int max_attempts);

  // Marks a task failed with reason, whatever its state except done (then false: done is final).
  // Throws std::invalid_argument if the task does not exist.
  bool MarkFailed(std::int64_t table_id, std::int64_t task_id, const std::string& reason);

  // Coordinator restart: every leased task of the table goes back to pending. Attempts are not given
  // back (attempt numbers stay unique). Returns the number of tasks reset.
  int ResetLeasedOnStartup(std::int64_t table_id);

  // Coordinator restart that adopts running work: every leased task of the table keeps its holder
  // and attempt, its deadline set to `lease_deadline` (one lease from now). A live worker's heartbeat
  // then renews it (RenewLease) and its result commits as usual; the lease of a worker that is gone
  // runs out and ExpireLeases sweeps it. Returns the number of tasks kept.
  int KeepLeasedOnStartup(std::int64_t table_id, double lease_deadline);

  // Stores a task's result exactly once; see the header comment. rows must hold every start index
  // 0 .. starts_per_task-1 exactly once, and in a table of search_passes 2, where none of those is
  // feasible, may also hold the second pass, starts_per_task .. 2 x starts_per_task-1. Invalid values throw std::invalid_argument naming the
  // field (e.g. "starts[3].p1[2]"), with nothing written.
  CommitOutcome CommitResult(std::int64_t table_id, std::int64_t task_id, const std::string& worker,
                             int attempt, const std::vector<StartRow>& rows,
                             const CommitTimings& timings);

  // --- Reads (each one short read transaction) --------------------------------------------------

  TableProgress Progress(std::int64_t table_id);
  std::optional<TaskRecord> Task(std::int64_t table_id, std::int64_t task_id);
  std::vector<TaskRecord> TasksInState(std::int64_t table_id, TaskState state);  // By task_id.
  std::vector<StartRow> StartsOf(std::int64_t table_id, std::int64_t task_id);  // By start_index.
  // One entry per done grid point with a feasible start, ordered by task_id. A row that does not
  // decode (a value of the wrong type, p1 or p3 not a JSON list of numbers) is left out, and named
  // with its problem in *skipped when given.
  std::vector<LookupEntry> LookupEntries(std::int64_t table_id,
                                         LookupRule rule = LookupRule::kBestMargin,
                                         std::vector<std::string>* skipped = nullptr);

  // PRAGMA integrity_check: "ok", or the problems it lists, one per line.
  std::string IntegrityCheck();

  // Test seam: called with a point name inside write transactions ("CommitResult/after-start" after
  // each start row, "<Operation>/before-commit" just before COMMIT), so a test can kill the process
  // or read through another connection at that moment. Empty function to clear.
  void SetCrashPointForTesting(std::function<void(std::string_view point)> hook);

 private:
  std::unique_ptr<internal::Connection> connection_;
};

}  // namespace spingrasp::storage
