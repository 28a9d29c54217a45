// Both directions of the TaskAssignment (assignment_codec.h).
#include "protocol/assignment_codec.h"

#include <sstream>
#include <stdexcept>

#include "protocol/build_version.h"

namespace spingrasp::protocol {

namespace {
constexpr char kTimeoutField[] = "TaskAssignment.attempt_timeout_s";
}  // namespace

std::string TaskSpec::Name() const {
  std::ostringstream o;
  o << "table " << table_id << " task " << task_id << " attempt " << attempt << " (" << phi1_deg << ", " << phi2_deg
    << ", " << phi3_deg << ", " << spin_deg_s << ")";
  return o.str();
}

dds::Owned<spingrasp_msg_TaskAssignment> EncodeAssignment(const TaskSpec& task) {
  CheckAttemptTimeout(task.attempt_timeout_s, kTimeoutField);
  dds::Owned<spingrasp_msg_TaskAssignment> owned;
  spingrasp_msg_TaskAssignment& m = *owned;
  dds::SetString(m.worker_id, task.worker_id, "worker_id");
  m.table_id = task.table_id;
  m.task_id = task.task_id;
  m.attempt = task.attempt;
  m.phi1_deg = task.phi1_deg;
  m.phi2_deg = task.phi2_deg;
  m.phi3_deg = task.phi3_deg;
  m.spin_deg_s = task.spin_deg_s;
  m.n_starts = task.n_starts;
  m.seed = task.seed;
  dds::SetString(m.scenario_hash, task.scenario_hash, "scenario_hash");
  dds::SetString(m.solver_options, TableOptionsToJson(task.options).dump(), "solver_options");
  m.lease_deadline_unix_s = task.lease_deadline_unix_s;
  dds::SetString(m.build_version, BuildVersion(), "build_version");
  m.attempt_timeout_s = task.attempt_timeout_s;
  return owned;
}

TaskSpec TaskOf(const spingrasp_msg_TaskAssignment& a) {
  TaskSpec task;
  task.worker_id = dds::GetString(a.worker_id);
  task.table_id = a.table_id;
  task.task_id = a.task_id;
  task.attempt = a.attempt;
  task.phi1_deg = a.phi1_deg;
  task.phi2_deg = a.phi2_deg;
  task.phi3_deg = a.phi3_deg;
  task.spin_deg_s = a.spin_deg_s;
  task.n_starts = a.n_starts;
  task.seed = a.seed;
  task.scenario_hash = dds::GetString(a.scenario_hash);
  task.lease_deadline_unix_s = a.lease_deadline_unix_s;
  return task;
}

TaskBudget DecodeBudget(const spingrasp_msg_TaskAssignment& a) {
  TaskBudget budget;
  budget.options = TableOptionsFromText(std::string(dds::GetString(a.solver_options)));
  // 0: a sender that sets no deadline (the field's default); anything else must be a valid one.
  if (a.attempt_timeout_s == 0.0) {
    budget.attempt_timeout_s = DefaultAttemptTimeoutS(a.n_starts, budget.options);
  } else {
    CheckAttemptTimeout(a.attempt_timeout_s, kTimeoutField);
    // The options are checked as the search will use them either way (the default checks them).
    (void)MakeSearchOptions(a.n_starts, a.seed, budget.options);
    budget.attempt_timeout_s = a.attempt_timeout_s;
  }
  return budget;
}

}  // namespace spingrasp::protocol
