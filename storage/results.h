// The results: a task's start rows committed exactly once (or counted as a duplicate), and read
// back.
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

class Results {
 public:
  explicit Results(Connection& connection) : connection_(connection) {}

  CommitOutcome CommitResult(std::int64_t table_id, std::int64_t task_id, const std::string& worker, int attempt,
                             const std::vector<StartRow>& rows, const CommitTimings& timings);
  std::vector<StartRow> StartsOf(std::int64_t table_id, std::int64_t task_id);

 private:
  Connection& connection_;
};

}  // namespace spingrasp::storage::internal
