// The task queue: leases handed out, renewed, expired, released and failed, the restart
// sweeps, and the reads of task rows and of a table's progress.
// Internal to storage/: Database (database.h) forwards to it, and documents each operation. It holds
// no state of its own, only the connection it is given, so Database builds one per call on its one
// connection.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "storage/connection.h"
#include "storage/types.h"

namespace spingrasp::storage::internal {

class TaskQueue {
 public:
  explicit TaskQueue(Connection& connection) : connection_(connection) {}

  std::optional<Lease> LeaseNextPending(std::int64_t table_id, const std::string& worker, double lease_deadline,
                                        double now);
  bool RenewLease(std::int64_t table_id, std::int64_t task_id, const std::string& worker, int attempt,
                  double new_deadline);
  LeaseSweep ExpireLeases(std::int64_t table_id, double now, int max_attempts);
  LeaseSweep ReleaseWorkerTasks(const std::string& worker, int max_attempts);
  AttemptOutcome FailAttempt(std::int64_t table_id, std::int64_t task_id, const std::string& worker, int attempt,
                             const std::string& reason, int max_attempts);
  bool MarkFailed(std::int64_t table_id, std::int64_t task_id, const std::string& reason);
  int ResetLeasedOnStartup(std::int64_t table_id);
  int KeepLeasedOnStartup(std::int64_t table_id, double lease_deadline);
  TableProgress Progress(std::int64_t table_id);
  std::optional<TaskRecord> Task(std::int64_t table_id, std::int64_t task_id);
  std::vector<TaskRecord> TasksInState(std::int64_t table_id, TaskState state);

 private:
  Connection& connection_;
};

}  // namespace spingrasp::storage::internal
