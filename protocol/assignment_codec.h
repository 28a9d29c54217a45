// Both directions of the TaskAssignment, the message that hands one grid point of a table to one
// worker: the coordinator encodes it from its lease (EncodeAssignment), the worker decodes it
// (TaskOf, then DecodeBudget once it has decided to run it). Its solver_options text is the table's
// solver options (tables.solver_options, solver_options.h) plus "attempt_timeout_s", the deadline
// of this attempt, kept apart because a deadline does not change results and so must not stop a
// table from being resumed with another one.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "proto/messages.h"
#include "storage/types.h"

namespace spingrasp::protocol {

// A task as the worker runs it (from a TaskAssignment).
struct TaskSpec {
  std::int64_t table_id{};
  std::int64_t task_id{};
  int attempt{};
  double phi1_deg{}, phi2_deg{}, phi3_deg{}, spin_deg_s{};
  int n_starts{};
  std::uint64_t seed{};
  std::string scenario_hash;
  nlohmann::json solver_options;  // the table's, without attempt_timeout_s; set by DecodeBudget
  std::string Name() const;       // "table 1 task 3 attempt 1 (30, 0, 45, -4)"
};

// ---- the solver_options text ----------------------------------------------------------------

// The table's options plus attempt_timeout_s, as JSON text. Throws std::invalid_argument when the
// options are not an object, already hold attempt_timeout_s, or the timeout is out of range.
std::string AssignmentOptionsText(const nlohmann::json& table_solver_options, double attempt_timeout_s);
struct AssignmentOptions {
  nlohmann::json solver_options;            // without attempt_timeout_s
  std::optional<double> attempt_timeout_s;  // nullopt when the sender did not set one
};
// Inverse of AssignmentOptionsText: throws std::invalid_argument for text that is not a JSON object
// or an attempt_timeout_s that is not a number accepted by CheckAttemptTimeout. The solver options
// themselves are checked by MakeSearchOptions (DecodeBudget does both).
AssignmentOptions ParseAssignmentOptions(const std::string& text);

// ---- coordinator: encode --------------------------------------------------------------------

// The assignment of `lease` (its worker, task, attempt and deadline) of the table `spec`, with this
// attempt's deadline and the sender's build version. Throws std::invalid_argument for options or a
// timeout AssignmentOptionsText refuses, dds field errors for ids past their bounds.
dds::Owned<spingrasp_msg_TaskAssignment> EncodeAssignment(const storage::Lease& lease, const storage::TableSpec& spec,
                                                          double attempt_timeout_s);

// ---- worker: decode -------------------------------------------------------------------------

// The task fields of an assignment that passed dds::ValidateTaskAssignment; solver_options empty.
TaskSpec TaskOf(const spingrasp_msg_TaskAssignment& message);

// What the worker needs beyond the task's fields to run it: the table's solver options (stored into
// task->solver_options) and the attempt's deadline [s], the one the coordinator would have chosen
// by default (DefaultAttemptTimeoutS) when the message sets none. Throws std::invalid_argument,
// naming the field, for options the worker cannot run (ParseAssignmentOptions, MakeSearchOptions).
double DecodeBudget(const spingrasp_msg_TaskAssignment& message, TaskSpec* task);

}  // namespace spingrasp::protocol
