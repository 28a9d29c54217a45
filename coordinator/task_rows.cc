// Storage rows <-> protocol messages (task_rows.h).
#include "coordinator/task_rows.h"

#include <stdexcept>
#include <string>

#include "planner/search/search_json.h"
#include "protocol/status_codes.h"

namespace spingrasp::coordinator {

protocol::TaskSpec AssignmentOf(const storage::Lease& lease, const storage::TableSpec& spec,
                                const protocol::TableOptions& options, double attempt_timeout_s) {
  protocol::TaskSpec task;
  task.worker_id = lease.worker;
  task.table_id = lease.table_id;
  task.task_id = lease.point.task_id;
  task.attempt = lease.attempt;
  task.phi1_deg = lease.point.phi1_deg;
  task.phi2_deg = lease.point.phi2_deg;
  task.phi3_deg = lease.point.phi3_deg;
  task.spin_deg_s = lease.point.spin_deg_s;
  task.lease_deadline_unix_s = lease.lease_deadline;
  task.n_starts = spec.starts_per_task;
  task.seed = spec.seed;
  task.scenario_hash = spec.scenario_hash;
  task.options = options;
  task.attempt_timeout_s = attempt_timeout_s;
  return task;
}

storage::Lease LeaseOf(const protocol::TaskSpec& task) {
  storage::Lease lease;
  lease.table_id = task.table_id;
  lease.point = storage::GridPoint{task.task_id, task.phi1_deg, task.phi2_deg, task.phi3_deg, task.spin_deg_s};
  lease.attempt = task.attempt;
  lease.worker = task.worker_id;
  lease.lease_deadline = task.lease_deadline_unix_s;
  return lease;
}

storage::StartRow RowOf(const protocol::StartRecord& r) {
  storage::StartRow row;
  row.start_index = r.start_index;
  row.seed = r.seed;
  row.approach_status = protocol::StatusName(std::optional<SolveStatus>(r.approach_status));
  row.stabilisation_status = protocol::StatusName(r.stabilisation_status);
  row.feasible = r.feasible;
  row.gamma_energy = r.gamma_energy;
  row.gamma_margin = r.gamma_margin;
  row.p1 = r.p1;
  row.p3 = r.p3;
  row.iterations_approach = r.iterations_approach;
  row.iterations_stabilisation = r.iterations_stabilisation;
  row.time_s = r.time_s;
  row.worst_violation = r.worst_violation;
  if (r.mating_point) row.mating_point = storage::MatingPoint{(*r.mating_point)(0), (*r.mating_point)(1)};
  row.found_order = r.found_order;
  return row;
}

std::vector<storage::StartRow> RowsOf(const std::vector<protocol::StartRecord>& records) {
  std::vector<storage::StartRow> rows;
  rows.reserve(records.size());
  for (const protocol::StartRecord& r : records) rows.push_back(RowOf(r));
  return rows;
}

protocol::StartRecord RecordOf(const storage::StartRow& row) {
  const auto status = [&](const std::string& name, const char* field) {
    try {
      return StabilisationStatusFromString(name);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("StartRow.") + field + ": " + e.what());
    }
  };
  protocol::StartRecord r;
  r.start_index = row.start_index;
  r.seed = row.seed;
  const std::optional<SolveStatus> approach = status(row.approach_status, "approach_status");
  if (!approach) throw std::invalid_argument("StartRow.approach_status: 'not_planned' is a stabilisation status only");
  r.approach_status = *approach;
  r.stabilisation_status = status(row.stabilisation_status, "stabilisation_status");
  r.feasible = row.feasible;
  r.gamma_energy = row.gamma_energy;
  r.gamma_margin = row.gamma_margin;
  r.p1 = row.p1;
  r.p3 = row.p3;
  r.iterations_approach = row.iterations_approach;
  r.iterations_stabilisation = row.iterations_stabilisation;
  r.time_s = row.time_s;
  r.worst_violation = row.worst_violation;
  if (row.mating_point) r.mating_point = Vector2d(row.mating_point->x, row.mating_point->z);
  r.found_order = row.found_order;
  return r;
}

}  // namespace spingrasp::coordinator
