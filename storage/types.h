// Value types exchanged with spingrasp::storage::Database: table specs, grid points, leases, per-start
// results, progress and look-up entries. Plain structs; Database validates them on entry.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace spingrasp::storage {

// Lifecycle of a look-up table (column tables.status).
enum class TableStatus { kBuilding, kComplete, kFailed };

// Lifecycle of one grid point (column tasks.state). kDone is final: once a result is committed the
// task never changes state again. kFailed is final for the dispatcher but still accepts a result.
enum class TaskState { kPending, kLeased, kDone, kFailed };

// The SQL spelling ("building", "pending", ...), as stored in the CHECK-constrained columns.
std::string_view ToString(TableStatus status);
std::string_view ToString(TaskState state);

// The values of starts.approach_status and starts.stabilisation_status, as the schema's CHECKs (v4)
// spell them: how a solve ended, by the planner's names for its SolveStatus (storage sits below the
// planner, so it holds the names as text; tests/protocol checks they are the planner's), and for a
// stabilisation also kNotPlannedStatus, not attempted because the approach did not validate.
inline constexpr std::string_view kSolveStatusNames[] = {
    "solved", "acceptable", "infeasible", "iteration_limit", "time_limit", "evaluation_error", "solver_error"};
inline constexpr std::string_view kNotPlannedStatus = "not_planned";
bool IsApproachStatus(std::string_view name);       // one of kSolveStatusNames
bool IsStabilisationStatus(std::string_view name);  // one of kSolveStatusNames, or kNotPlannedStatus

// One grid point of a table: the 4-D look-up key (angles in degrees, spin rate in deg/s).
struct GridPoint {
  std::int64_t task_id{};  // >= 0, unique within the table.
  double phi1_deg{};
  double phi2_deg{};
  double phi3_deg{};
  double spin_deg_s{};
};

// What defines a table. Two runs with equal specs (build_version aside) compute identical rows, so a
// table is resumed only with an equal spec.
struct TableSpec {
  std::string name;           // Unique, non-empty; how the coordinator and the daemon name the table.
  std::string scenario_hash;  // Must already be stored with Database::PutScenario.
  std::string grid_name;      // e.g. "paper-demo".
  nlohmann::json grid_spec = nlohmann::json::object();       // The grid file's content; finite numbers.
  int starts_per_task{};                                      // > 0; per pass.
  // 1, or 2 for a table whose search runs a second pass (the mating point free) at a grid point where
  // none of its first starts_per_task starts is feasible: that point's result then holds start_index
  // 0 .. 2 x starts_per_task - 1 (the second pass from starts_per_task on). Column tables.search_passes.
  int search_passes = 1;
  std::uint64_t seed{};                                       // Table seed; start seeds derive from it.
  nlohmann::json solver_options = nlohmann::json::object();  // Finite numbers only.
  std::string build_version;  // Build that created the table; informational, not compared on resume.
};

struct TableInfo {
  std::int64_t table_id{};
  TableSpec spec;
  TableStatus status{TableStatus::kBuilding};
  double created_at{};  // Unix seconds.
  double updated_at{};  // Unix seconds: last status change or committed result.
};

struct Scenario {
  std::string hash;
  std::string name;
  std::string content;  // The scenario YAML + URDF bundle, byte for byte as given to PutScenario.
  double created_at{};
};

// A task handed to a worker. (table_id, point.task_id, attempt) identifies the assignment; attempt
// numbers of a task are 1, 2, 3, ... and never reused.
struct Lease {
  std::int64_t table_id{};
  GridPoint point;
  int attempt{};
  std::string worker;
  double lease_deadline{};  // Unix seconds, on the caller's clock.
};

// A task's stored row, for monitoring and tests.
struct TaskRecord {
  std::int64_t table_id{};
  GridPoint point;
  TaskState state{TaskState::kPending};
  int attempts{};                         // Leases handed out so far.
  std::optional<std::string> worker;      // Current holder when leased, else the last holder.
  std::optional<double> lease_deadline;   // Set only while leased.
  std::optional<double> started_at;       // When the latest lease was handed out.
  std::optional<double> finished_at;      // From the committed result.
  std::optional<double> elapsed_s;        // Worker-measured run time of the committed result.
  std::optional<std::string> error;       // Why the task failed.
  std::int64_t duplicates{};              // Results received after the task was done.
  std::optional<int> result_attempt;      // Attempt whose result was committed.
};

// Where the Servicer starts the approach (x, z in the orbital frame O) [m]: the end of its own
// manoeuvre (phase 0), stored only for starts of a table whose search freed it.
struct MatingPoint {
  double x{};
  double z{};
  bool operator==(const MatingPoint& other) const { return x == other.x && z == other.z; }
  bool operator!=(const MatingPoint& other) const { return !(*this == other); }
};

// The outcome of one start of the global search (one row of table starts).
struct StartRow {
  int start_index{};                 // 0 .. starts_per_task-1, each exactly once per result; and
                                     // starts_per_task .. 2 x starts_per_task-1 after a second pass.
  std::uint64_t seed{};              // Stored as the int64 with the same bits.
  std::string approach_status;       // IsApproachStatus, e.g. "solved".
  std::string stabilisation_status;  // IsStabilisationStatus, e.g. "acceptable" or "not_planned".
  bool feasible{};                   // The dense validator passed on the whole maneuver.
  std::optional<double> gamma_energy;  // Required when feasible.
  std::optional<double> gamma_margin;  // Required when feasible; lower is better (paper eq. 14).
  std::vector<double> p1;              // Approach parameters (a JSON array in SQL).
  std::optional<std::vector<double>> p3;  // Stabilisation parameters; nullopt when not computed.
  int iterations_approach{};           // >= 0.
  int iterations_stabilisation{};      // >= 0.
  double time_s{};                     // >= 0, this start's solve time.
  std::optional<double> worst_violation;  // Largest constraint violation found by the dense check.
  int found_order{};  // >= 0, order in which the worker finished this start (informational).
  // Finite when set; nullopt: the search did not free it (the Servicer stayed at the Observation
  // Point), and for every row of a database written before schema version 2.
  std::optional<MatingPoint> mating_point;
};

struct CommitTimings {
  double finished_at{};  // Unix seconds, finite.
  double elapsed_s{};    // >= 0, the worker's run time for the whole task.
};

// Expected outcomes of Database::CommitResult (status values, not errors: they come from the network).
enum class CommitOutcome {
  kCommitted,       // Rows stored and the task marked done, in one transaction.
  kDuplicate,       // The task was already done: nothing stored, tasks.duplicates incremented.
  kUnknownTask,     // No such (table_id, task_id): nothing stored.
  kUnknownAttempt,  // The attempt number was never handed out for this task: nothing stored.
};
std::string_view ToString(CommitOutcome outcome);

// Expected outcomes of Database::FailAttempt.
enum class AttemptOutcome {
  kRequeued,  // Back to pending for another attempt.
  kFailed,    // Attempt limit reached: the task is failed with the reason.
  kNotHeld,   // The worker does not hold that attempt (anymore): nothing changed.
};

// A task moved by a lease sweep.
struct TaskRef {
  std::int64_t table_id{};
  std::int64_t task_id{};
  int attempts{};      // Leases handed out so far.
  std::string worker;  // The holder that lost the lease.
};

// Result of ExpireLeases / ReleaseWorkerTasks, each list sorted by (table_id, task_id).
struct LeaseSweep {
  std::vector<TaskRef> requeued;  // Back to pending.
  std::vector<TaskRef> failed;    // Attempt limit reached, now failed.
};

struct TableProgress {
  std::int64_t total{};
  std::int64_t pending{};
  std::int64_t leased{};
  std::int64_t done{};
  std::int64_t failed{};
  std::int64_t feasible_points{};  // Done grid points with at least one feasible start.
  std::int64_t second_pass_points{};  // Done grid points whose search ran its second pass.
  std::int64_t duplicates{};       // Results dropped as duplicates, over all tasks.
  std::optional<double> mean_elapsed_s;  // Mean worker run time over done tasks; nullopt if none.
};

// Which feasible start represents a grid point in the look-up table.
enum class LookupRule {
  kBestMargin,  // Lowest gamma_margin, ties to the lowest start_index (view `lookup`).
  kFirstFound,  // Lowest start_index (view `lookup_first_found`): the start a sequential search
                // would have found first. Deterministic, unlike the workers' completion order.
};

// One look-up table entry: a grid point and the chosen feasible start.
struct LookupEntry {
  GridPoint key;
  int start_index{};
  std::uint64_t seed{};
  double gamma_margin{};
  double gamma_energy{};
  std::optional<double> worst_violation;
  std::vector<double> p1;
  std::optional<std::vector<double>> p3;
  int feasible_starts{};  // Feasible starts of this grid point.
  std::optional<MatingPoint> mating_point;  // As StartRow::mating_point.
};

}  // namespace spingrasp::storage
