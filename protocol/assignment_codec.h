// Both directions of the TaskAssignment, the message that hands one grid point of a table to one
// worker, and the protocol's own type of it (TaskSpec): the coordinator fills a TaskSpec from its
// lease (coordinator/task_rows.h converts storage's rows) and encodes it (EncodeAssignment); the
// worker decodes the task's fields (TaskOf) and, once it has decided to run it, its budget
// (DecodeBudget). The table's options cross the wire as the JSON text tables.solver_options holds
// (solver_options.h) and are typed at each end; the attempt's deadline is a field of its own,
// attempt_timeout_s, since a deadline does not change results and so must not stop a table from
// being resumed with another one.
#pragma once

#include <cstdint>
#include <string>

#include "proto/messages.h"
#include "protocol/solver_options.h"

namespace spingrasp::protocol {

// A task as the coordinator sends it and the worker runs it.
struct TaskSpec {
  std::string worker_id;  // the addressee
  std::int64_t table_id{};
  std::int64_t task_id{};
  int attempt{};
  double phi1_deg{}, phi2_deg{}, phi3_deg{}, spin_deg_s{};
  int n_starts{};  // per pass
  std::uint64_t seed{};
  std::string scenario_hash;
  double lease_deadline_unix_s{};
  TableOptions options;          // the table's solver budget, mating-point mode and stall rule
  double attempt_timeout_s{};    // this attempt's deadline [s] from its dispatch, in [1, 1e7]
  std::string Name() const;      // "table 1 task 3 attempt 1 (30, 0, 45, -4)"
};

// ---- coordinator: encode --------------------------------------------------------------------

// The assignment of `task` with the sender's build version. Throws std::invalid_argument for an
// attempt_timeout_s that CheckAttemptTimeout refuses, dds field errors for ids past their bounds.
dds::Owned<spingrasp_msg_TaskAssignment> EncodeAssignment(const TaskSpec& task);

// ---- worker: decode -------------------------------------------------------------------------

// The fields of an assignment that passed dds::ValidateTaskAssignment that cannot be refused (ids,
// grid point, starts, seed, scenario, lease): enough to name the task in a refusal. `options` and
// `attempt_timeout_s` are left at their defaults: DecodeBudget reads them.
TaskSpec TaskOf(const spingrasp_msg_TaskAssignment& message);

// What an assignment allows its task to spend: the table's options and the attempt's deadline.
struct TaskBudget {
  TableOptions options;
  double attempt_timeout_s{};
};
// The budget of an assignment: its solver_options text typed once (TableOptionsFromText, and
// checked as the search will use it, MakeSearchOptions), and its attempt_timeout_s, or, when the
// sender set none (0), the deadline the coordinator would have chosen by default
// (DefaultAttemptTimeoutS). Throws std::invalid_argument naming the field ("solver_options.<field>:
// ...", "TaskAssignment.attempt_timeout_s ...") for options the worker cannot run or a deadline
// outside [1, 1e7] s (negative, NaN, infinite).
TaskBudget DecodeBudget(const spingrasp_msg_TaskAssignment& message);

}  // namespace spingrasp::protocol
