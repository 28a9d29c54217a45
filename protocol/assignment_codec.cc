// Both directions of the TaskAssignment (assignment_codec.h).
#include "protocol/assignment_codec.h"

#include <sstream>
#include <stdexcept>

#include "protocol/build_version.h"
#include "protocol/json_fields.h"
#include "protocol/solver_options.h"

namespace spingrasp::protocol {

using json_fields::Bad;

std::string TaskSpec::Name() const {
  std::ostringstream o;
  o << "table " << table_id << " task " << task_id << " attempt " << attempt << " (" << phi1_deg << ", " << phi2_deg
    << ", " << phi3_deg << ", " << spin_deg_s << ")";
  return o.str();
}

std::string AssignmentOptionsText(const nlohmann::json& table_solver_options, double attempt_timeout_s) {
  if (!table_solver_options.is_object()) {
    throw std::invalid_argument("solver_options: must be a JSON object, got " + table_solver_options.dump());
  }
  if (table_solver_options.contains("attempt_timeout_s")) {
    throw std::invalid_argument("solver_options: the table's options already hold attempt_timeout_s");
  }
  CheckAttemptTimeout(attempt_timeout_s, "attempt_timeout_s");
  nlohmann::json json = table_solver_options;
  json["attempt_timeout_s"] = attempt_timeout_s;
  return json.dump();
}

AssignmentOptions ParseAssignmentOptions(const std::string& text) {
  AssignmentOptions out;
  try {
    out.solver_options = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("solver_options: not JSON: ") + e.what());
  }
  if (!out.solver_options.is_object()) {
    throw std::invalid_argument("solver_options: must be a JSON object, got " + out.solver_options.dump());
  }
  auto it = out.solver_options.find("attempt_timeout_s");
  if (it != out.solver_options.end()) {
    if (!it->is_number()) Bad("attempt_timeout_s", "must be a number, got " + it->dump());
    const double seconds = it->get<double>();
    CheckAttemptTimeout(seconds, "solver_options.attempt_timeout_s");
    out.attempt_timeout_s = seconds;
    out.solver_options.erase(it);
  }
  return out;
}

dds::Owned<spingrasp_msg_TaskAssignment> EncodeAssignment(const storage::Lease& lease, const storage::TableSpec& spec,
                                                          double attempt_timeout_s) {
  dds::Owned<spingrasp_msg_TaskAssignment> owned;
  spingrasp_msg_TaskAssignment& m = *owned;
  dds::SetString(m.worker_id, lease.worker, "worker_id");
  m.table_id = lease.table_id;
  m.task_id = lease.point.task_id;
  m.attempt = lease.attempt;
  m.phi1_deg = lease.point.phi1_deg;
  m.phi2_deg = lease.point.phi2_deg;
  m.phi3_deg = lease.point.phi3_deg;
  m.spin_deg_s = lease.point.spin_deg_s;
  m.n_starts = spec.starts_per_task;
  m.seed = spec.seed;
  dds::SetString(m.scenario_hash, spec.scenario_hash, "scenario_hash");
  dds::SetString(m.solver_options, AssignmentOptionsText(spec.solver_options, attempt_timeout_s), "solver_options");
  m.lease_deadline_unix_s = lease.lease_deadline;
  dds::SetString(m.build_version, BuildVersion(), "build_version");
  return owned;
}

TaskSpec TaskOf(const spingrasp_msg_TaskAssignment& a) {
  TaskSpec spec;
  spec.table_id = a.table_id;
  spec.task_id = a.task_id;
  spec.attempt = a.attempt;
  spec.phi1_deg = a.phi1_deg;
  spec.phi2_deg = a.phi2_deg;
  spec.phi3_deg = a.phi3_deg;
  spec.spin_deg_s = a.spin_deg_s;
  spec.n_starts = a.n_starts;
  spec.seed = a.seed;
  spec.scenario_hash = dds::GetString(a.scenario_hash);
  return spec;
}

double DecodeBudget(const spingrasp_msg_TaskAssignment& a, TaskSpec* task) {
  AssignmentOptions parsed = ParseAssignmentOptions(std::string(dds::GetString(a.solver_options)));
  task->solver_options = std::move(parsed.solver_options);
  const SearchOptions search = MakeSearchOptions(task->n_starts, task->seed, task->solver_options);
  return parsed.attempt_timeout_s ? *parsed.attempt_timeout_s : DefaultAttemptTimeoutS(MaxStartsRun(search), search.solver);
}

}  // namespace spingrasp::protocol
