// The coordinator's task state machine over storage::Database, without DDS: which task a worker
// gets, lease renewal and expiry, lost workers, and what becomes of each result (commit, duplicate,
// failed attempt, rejection). The DDS service (service.h) turns messages into these calls and the
// decisions back into messages; the unit tests drive it directly on an in-memory database.
//
// States are those of storage (pending -> leased -> done | pending again | failed); this class adds
// what only a live coordinator knows: which lease it last handed each worker (to re-send an
// assignment the volatile topic lost) and when each lease was last renewed (so a heartbeat renews
// it only once half of the lease has passed, instead of one fsync per heartbeat).
//
// Attempts lost with a coordinator do not count against max_attempts: a lease that a previous
// coordinator handed out (kept at startup by KeepLeasedOnStartup) and that runs out before its worker
// reports it was lost with that coordinator (both died together, or the worker died while no
// coordinator watched), not shown to be the task's doing; it is requeued and the task may have one
// more attempt. A worker this instance saw alive and then lost, an error result, a timeout or a lease
// of this instance running out counts as before. The allowance is kept in memory: a further
// coordinator death forgets it (the attempt is then counted, as before this rule), so a poison task
// still fails after max_attempts plus at most one attempt per coordinator restart.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "storage/database.h"

namespace spingrasp::coordinator {

struct DispatchOptions {
  int max_attempts = 3;  // >= 1; attempts (crashes, lost leases, timeouts, failed runs) before a task fails
  double lease_s = 20.0;  // > 0; a lease's length, renewed by heartbeats
  // How long one attempt may run from its lease (protocol/solver_options.h: "Attempt deadline"), whatever the
  // heartbeats say; nullopt: no deadline. The service always sets one.
  std::optional<double> attempt_timeout_s;
  bool IsValid(std::string* why) const;
};

// An attempt that ran past its deadline, as ExpireDeadlines counted it.
struct TimedOutAttempt {
  std::int64_t task_id{};
  int attempt{};
  std::string worker;
  double ran_s{};                   // from its lease to the sweep
  storage::AttemptOutcome outcome;  // kRequeued or kFailed (attempt limit reached)
  std::string reason;               // as given to FailAttempt
};

// A task result as received (the DDS message's fields, rows already converted).
struct ResultSubmission {
  std::int64_t table_id{};
  std::int64_t task_id{};
  int attempt{};
  std::string worker;
  std::string scenario_hash;
  std::string build_version;
  double elapsed_s{};
  std::string error;  // non-empty: the attempt failed (or was refused) with this reason
  std::vector<storage::StartRow> rows;
};

enum class Verdict {
  kCommitted,        // rows stored, task done
  kResent,           // the same attempt's result was already committed (its ack was lost): nothing stored
  kDuplicate,        // the task was already done by another attempt: dropped, counted in tasks.duplicates
  kFailureRecorded,  // an error result: the attempt is counted as failed (requeued or failed for good)
  kRejected,         // not accepted (wrong table, build or scenario; malformed; unknown attempt)
};
const char* ToString(Verdict verdict);

struct ResultDecision {
  Verdict verdict = Verdict::kRejected;
  std::string message;  // one line for logs and the ResultAck
};

// What a worker should be sent in answer to a work request.
struct WorkDecision {
  std::optional<storage::Lease> lease;  // nullopt: nothing for this worker (see reason)
  bool resend = false;                  // the worker's current lease, sent again
  std::string reason;                   // why nothing, for logs ("no pending task", "build ...")
};

class Dispatcher {
 public:
  // `table` must exist in `db`; `build_version` is what workers and results must carry.
  // Throws std::invalid_argument for invalid options.
  Dispatcher(storage::Database& db, storage::TableInfo table, DispatchOptions options, std::string build_version);

  const storage::TableInfo& table() const { return table_; }
  const DispatchOptions& options() const { return options_; }

  // A worker with `build_version` holding `scenario_hashes` asks for work at `now` (unix seconds).
  // Its current lease again when it still holds one, else the next pending task, else nothing.
  WorkDecision OnWorkRequest(const std::string& worker, const std::string& build_version,
                             const std::vector<std::string>& scenario_hashes, double now);

  // A heartbeat of `worker` busy with (table_id, task_id, attempt): renews the lease when it still
  // holds it and half of it has passed. Returns whether the worker holds that lease.
  bool OnHeartbeat(const std::string& worker, std::int64_t table_id, std::int64_t task_id, int attempt,
                   double now);

  // The worker's DDS liveliness is lost (killed, stopped or cut off): its tasks go back to pending,
  // or fail once they have had max_attempts.
  storage::LeaseSweep OnWorkerLost(const std::string& worker);

  // The worker says it is stopping cleanly (SIGTERM): it sends no result for what it was running,
  // so every lease it holds in this table goes back to pending without spending an attempt (a
  // routine restart is not the task's fault). The allowance lives in this instance's memory, like
  // that of an attempt lost with a coordinator.
  storage::LeaseSweep OnWorkerStopping(const std::string& worker);

  // Sweeps expired leases.
  storage::LeaseSweep Tick(double now);

  // Counts every leased attempt whose deadline (started_at + attempt_timeout_s) is <= now as
  // failed, "timed out", like a crash (requeued, or failed at max_attempts with that reason). The
  // worker may still be heartbeating: its solver is stuck, not dead. A late result of such an
  // attempt is treated as any late result (storage/database.h): taken while the task is not
  // done, a duplicate otherwise. Nothing when attempt_timeout_s is unset.
  std::vector<TimedOutAttempt> ExpireDeadlines(double now);

  ResultDecision OnResult(const ResultSubmission& result, double now);

  // A result that could not even be converted (malformed message): rejected, and counted as a
  // failed attempt when `worker` holds that attempt (so the task does not wait for its lease).
  ResultDecision OnMalformedResult(std::int64_t table_id, std::int64_t task_id, int attempt,
                                   const std::string& worker, const std::string& problem);

  storage::TableProgress Progress() { return db_.Progress(table_.table_id); }
  // Every task is done or failed.
  bool Finished();

  std::int64_t commits() const { return commits_; }        // results committed by this instance
  std::int64_t duplicates() const { return duplicates_; }  // duplicates dropped by this instance
  std::int64_t resends() const { return resends_; }        // same-attempt re-sends re-acknowledged
  // Attempts of inherited leases that ran out unreported and were not counted (see the header
  // comment), since the last call; each ref's attempts is the attempt number lost.
  std::vector<storage::TaskRef> TakeNotCounted();

 private:
  struct Held {
    storage::Lease lease;
    double renewed_at{};  // when its deadline was last set
  };
  // Forgets the leases that a sweep took away from their holders.
  void Forget(const storage::LeaseSweep& sweep);
  void ForgetIfHeld(const std::string& worker, std::int64_t task_id, int attempt);
  ResultDecision RecordFailure(const std::string& worker, std::int64_t task_id, int attempt, const std::string& reason,
                               bool rejected);
  // max_attempts plus the task's attempts lost with a coordinator or given back by a stopping worker.
  int AttemptLimit(std::int64_t task_id) const;
  // Fails (requeues) `attempt` of `worker` against the task's own limit; the outcome goes to `sweep`.
  void FailAgainstOwnLimit(std::int64_t task_id, int attempt, const std::string& worker, const std::string& reason,
                           storage::LeaseSweep& sweep);
  // The expired leases of inherited attempts and of tasks with attempts not counted, which the
  // table-wide sweep (one max_attempts for all) would judge against the wrong limit.
  storage::LeaseSweep SweepOwnLimits(double now);

  storage::Database& db_;
  storage::TableInfo table_;
  DispatchOptions options_;
  std::string build_version_;
  std::map<std::string, Held> held_;  // worker -> the lease this instance handed it, while it holds it
  struct Inherited {
    int attempt{};
    std::string worker;
  };
  // task -> the attempt a previous coordinator left leased, until its worker reports it or it runs out.
  std::map<std::int64_t, Inherited> inherited_;
  std::map<std::int64_t, int> not_counted_;  // task -> attempts lost with a coordinator or given back
  std::vector<storage::TaskRef> not_counted_since_;
  std::int64_t commits_ = 0, duplicates_ = 0, resends_ = 0;
};

}  // namespace spingrasp::coordinator
