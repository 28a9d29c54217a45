// The queue (task_queue.h): the SQL and the operations, each one transaction.
#include "storage/task_queue.h"

#include <sqlite3.h>

#include <algorithm>
#include <string>
#include <tuple>
#include <utility>

#include "storage/queries.h"
#include "storage/validation.h"

namespace spingrasp::storage::internal {
namespace {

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
#define SPINGRASP_SWEEP_SET(what, max)                \
  "UPDATE tasks SET lease_deadline = NULL, "          \
  "state = CASE WHEN attempts >= " max                \
  " THEN 'failed' ELSE 'pending' END, "               \
  "error = CASE WHEN attempts >= " max " THEN '" what \
  ": no result after ' || attempts || "               \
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
constexpr char kSqlTaskState[] = "SELECT state FROM tasks WHERE table_id = ?1 AND task_id = ?2";
constexpr char kSqlMarkFailed[] =
    "UPDATE tasks SET state = 'failed', error = ?3, lease_deadline = NULL "
    "WHERE table_id = ?1 AND task_id = ?2";
constexpr char kSqlResetLeased[] =
    "UPDATE tasks SET state = 'pending', lease_deadline = NULL "
    "WHERE table_id = ?1 AND state = 'leased'";

constexpr char kSqlKeepLeased[] = "UPDATE tasks SET lease_deadline = ?2 WHERE table_id = ?1 AND state = 'leased'";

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
// Reads the sweep statements' RETURNING rows into a LeaseSweep sorted by (table_id, task_id).
LeaseSweep ReadSweep(Statement& statement) {
  LeaseSweep sweep;
  while (statement.Step()) {
    TaskRef ref{statement.Int(0), statement.Int(1), static_cast<int>(statement.Int(2)), statement.Text(3)};
    (statement.Text(4) == "failed" ? sweep.failed : sweep.requeued).push_back(std::move(ref));
  }
  const auto by_task = [](const TaskRef& a, const TaskRef& b) {
    return std::tie(a.table_id, a.task_id) < std::tie(b.table_id, b.task_id);
  };
  std::sort(sweep.requeued.begin(), sweep.requeued.end(), by_task);
  std::sort(sweep.failed.begin(), sweep.failed.end(), by_task);
  return sweep;
}

}  // namespace

std::optional<Lease> TaskQueue::LeaseNextPending(std::int64_t table_id, const std::string& worker,
                                                 double lease_deadline, double now) {
  constexpr char kOp[] = "LeaseNextPending";
  RequireNonEmpty(kOp, "worker", worker);
  RequireFinite(kOp, "lease_deadline", lease_deadline);
  RequireFinite(kOp, "now", now);
  if (lease_deadline <= now) {
    Invalid(kOp, "lease_deadline " + Number(lease_deadline) + " is not later than now " + Number(now));
  }
  Connection& c = connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, kOp);
  RequireTable(c, table_id);
  std::optional<Lease> lease;
  {
    Statement update(c, kSqlLeaseNext);
    update.BindInt(1, table_id).BindText(2, worker).BindReal(3, lease_deadline).BindReal(4, now);
    if (update.Step()) {
      lease = Lease{table_id, GridPoint{update.Int(0), update.Real(1), update.Real(2), update.Real(3), update.Real(4)},
                    static_cast<int>(update.Int(5)), worker, lease_deadline};
      update.Run();
    }
  }
  transaction.Commit();
  return lease;
}

bool TaskQueue::RenewLease(std::int64_t table_id, std::int64_t task_id, const std::string& worker, int attempt,
                           double new_deadline) {
  constexpr char kOp[] = "RenewLease";
  RequireNonEmpty(kOp, "worker", worker);
  RequireFinite(kOp, "new_deadline", new_deadline);
  Connection& c = connection_;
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

LeaseSweep TaskQueue::ExpireLeases(std::int64_t table_id, double now, int max_attempts) {
  constexpr char kOp[] = "ExpireLeases";
  RequireFinite(kOp, "now", now);
  RequireMaxAttempts(kOp, max_attempts);
  Connection& c = connection_;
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

LeaseSweep TaskQueue::ReleaseWorkerTasks(const std::string& worker, int max_attempts) {
  constexpr char kOp[] = "ReleaseWorkerTasks";
  RequireNonEmpty(kOp, "worker", worker);
  RequireMaxAttempts(kOp, max_attempts);
  Connection& c = connection_;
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

AttemptOutcome TaskQueue::FailAttempt(std::int64_t table_id, std::int64_t task_id, const std::string& worker,
                                      int attempt, const std::string& reason, int max_attempts) {
  constexpr char kOp[] = "FailAttempt";
  RequireNonEmpty(kOp, "worker", worker);
  RequireNonEmpty(kOp, "reason", reason);
  RequireMaxAttempts(kOp, max_attempts);
  Connection& c = connection_;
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

bool TaskQueue::MarkFailed(std::int64_t table_id, std::int64_t task_id, const std::string& reason) {
  constexpr char kOp[] = "MarkFailed";
  RequireNonEmpty(kOp, "reason", reason);
  Connection& c = connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, kOp);
  {
    Statement state(c, kSqlTaskState);
    state.BindInt(1, table_id).BindInt(2, task_id);
    if (!state.Step()) {
      Invalid(kOp, "no task " + std::to_string(task_id) + " in table_id " + std::to_string(table_id) + " of '" +
                       c.path + "'");
    }
    if (state.Text(0) == ToString(TaskState::kDone)) return false;
  }
  Statement(c, kSqlMarkFailed).BindInt(1, table_id).BindInt(2, task_id).BindText(3, reason).Run();
  transaction.Commit();
  return true;
}

int TaskQueue::ResetLeasedOnStartup(std::int64_t table_id) {
  Connection& c = connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, "ResetLeasedOnStartup");
  RequireTable(c, table_id);
  Statement(c, kSqlResetLeased).BindInt(1, table_id).Run();
  const int reset = sqlite3_changes(c.db);
  transaction.Commit();
  return reset;
}

int TaskQueue::KeepLeasedOnStartup(std::int64_t table_id, double lease_deadline) {
  constexpr char kOp[] = "KeepLeasedOnStartup";
  RequireFinite(kOp, "lease_deadline", lease_deadline);
  Connection& c = connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, kOp);
  RequireTable(c, table_id);
  Statement(c, kSqlKeepLeased).BindInt(1, table_id).BindReal(2, lease_deadline).Run();
  const int kept = sqlite3_changes(c.db);
  transaction.Commit();
  return kept;
}

TableProgress TaskQueue::Progress(std::int64_t table_id) {
  Connection& c = connection_;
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

std::optional<TaskRecord> TaskQueue::Task(std::int64_t table_id, std::int64_t task_id) {
  Connection& c = connection_;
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

std::vector<TaskRecord> TaskQueue::TasksInState(std::int64_t table_id, TaskState state) {
  Connection& c = connection_;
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

}  // namespace spingrasp::storage::internal
