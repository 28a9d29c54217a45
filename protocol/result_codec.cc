// Both directions of the TaskResult (result_codec.h).
#include "protocol/result_codec.h"

#include <cmath>
#include <stdexcept>

#include "planner/spline/parameter_count.h"
#include "proto/validate.h"
#include "protocol/build_version.h"
#include "protocol/solver_options.h"
#include "protocol/status_codes.h"

namespace spingrasp::protocol {

int P1Size(const Scenario& scenario, const ApproachOptions& options) {
  return ApproachSplineParameterCount(scenario.robot.num_joints(), options.interior_points);
}

void FillStartOutcome(const StartOutcome& s, spingrasp_msg_StartOutcome* out) {
  out->start_index = s.start_index;
  out->seed = s.seed;
  out->approach_status = WireStatus(s.approach_status);
  out->stabilisation_status = WireStatus(s.stabilisation_status);
  out->feasible = s.feasible;
  out->gamma_energy = s.gamma_energy;
  out->gamma_margin = s.gamma_margin;
  dds::SetSequence(out->p1, std::vector<double>(s.p1.data(), s.p1.data() + s.p1.size()), "StartOutcome.p1");
  dds::SetSequence(out->p3, std::vector<double>(s.p3.data(), s.p3.data() + s.p3.size()), "StartOutcome.p3");
  out->iterations_approach = s.iterations_approach;
  out->iterations_stabilisation = s.iterations_stabilisation;
  out->time_s = s.time_s;
  out->worst_violation = std::isfinite(s.worst_violation) ? s.worst_violation : kViolationUnavailable;
  out->has_mating_point = s.mating_point.has_value();
  out->mating_point_x = s.mating_point ? (*s.mating_point)(0) : 0.0;
  out->mating_point_z = s.mating_point ? (*s.mating_point)(1) : 0.0;
}

dds::Owned<spingrasp_msg_TaskResult> EncodeResult(const TaskSpec& spec, const std::string& worker_id,
                                                  const std::vector<StartOutcome>& starts, double elapsed_s,
                                                  std::string* error) {
  dds::Owned<spingrasp_msg_TaskResult> owned;
  spingrasp_msg_TaskResult& r = *owned;
  r.table_id = spec.table_id;
  r.task_id = spec.task_id;
  r.attempt = spec.attempt;
  dds::SetString(r.worker_id, worker_id, "worker_id");
  dds::SetString(r.scenario_hash, spec.scenario_hash, "scenario_hash");
  dds::SetString(r.build_version, BuildVersion(), "build_version");
  r.elapsed_s = elapsed_s;
  if (error->empty()) {
    try {
      spingrasp_msg_StartOutcome* out = dds::ResizeSequence(r.starts, starts.size(), "TaskResult.starts");
      for (size_t i = 0; i < starts.size(); ++i) FillStartOutcome(starts[i], &out[i]);
      dds::TaskResultExpectations expect;
      expect.n_starts = static_cast<uint32_t>(spec.n_starts);
      expect.second_pass_allowed = spec.options.mating_point == MatingPointMode::kFallback;
      const std::string problem = dds::ValidateTaskResult(r, expect);
      if (!problem.empty()) *error = "the worker produced an invalid result: " + problem;
    } catch (const std::exception& e) {
      *error = std::string("the worker could not encode its result: ") + e.what();
    }
    if (!error->empty()) dds::ClearSequence(r.starts);
  }
  dds::SetString(r.error, *error, "error");
  return owned;
}

std::vector<StartRecord> StartRecordsOf(const spingrasp_msg_TaskResult& m, MatingPointMode mode,
                                        int starts_per_pass) {
  std::vector<StartRecord> rows;
  rows.reserve(m.starts._length);
  for (uint32_t i = 0; i < m.starts._length; ++i) {
    const spingrasp_msg_StartOutcome& s = m.starts._buffer[i];
    const std::string field = "TaskResult.starts[" + std::to_string(i) + "].";
    StartRecord row;
    row.start_index = s.start_index;
    row.seed = s.seed;
    if (s.approach_status == spingrasp_msg_SOLVE_NOT_PLANNED) {
      throw std::invalid_argument(field + "approach_status: SOLVE_NOT_PLANNED (" +
                                  std::to_string(s.approach_status) + ") is a stabilisation status only");
    }
    row.approach_status = *PlannerStatus(s.approach_status, field + "approach_status");
    row.stabilisation_status = PlannerStatus(s.stabilisation_status, field + "stabilisation_status");
    row.feasible = s.feasible;
    // Costs exist for the starts the validator saw: every converged one, and a feasible one whose
    // approach stopped at its limit after a feasible point (the search's use_best_feasible); the
    // others carry placeholders.
    if (ConvergedStatus(s.approach_status) || s.feasible) {
      row.gamma_energy = s.gamma_energy;
      row.gamma_margin = s.gamma_margin;
    }
    row.p1 = dds::ToVector(s.p1);
    if (s.p3._length > 0) row.p3 = dds::ToVector(s.p3);
    row.iterations_approach = s.iterations_approach;
    row.iterations_stabilisation = s.iterations_stabilisation;
    row.time_s = s.time_s;
    if (s.worst_violation >= 0.0) row.worst_violation = s.worst_violation;
    // Both sides run the same build (checked), so a mismatch is a worker bug: refuse the result
    // rather than store a table whose rows disagree on where the Servicer started.
    const bool second_pass = mode == MatingPointMode::kFallback && s.start_index >= starts_per_pass;
    const bool freed = mode == MatingPointMode::kFree || second_pass;
    if (s.has_mating_point != freed) {
      const std::string search = mode == MatingPointMode::kFallback
                                     ? std::string("the fallback table's ") + (second_pass ? "second" : "first") +
                                           " pass (start_index " + std::to_string(s.start_index) +
                                           (second_pass ? " >= " : " < ") + std::to_string(starts_per_pass) + ")"
                                     : std::string("the table's search");
      throw std::invalid_argument(field + "has_mating_point: " + (s.has_mating_point ? "set" : "not set") + ", but " +
                                  search + (freed ? " frees" : " does not free") + " the mating point");
    }
    if (s.has_mating_point) row.mating_point = Vector2d(s.mating_point_x, s.mating_point_z);
    row.found_order = static_cast<int>(i);
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace spingrasp::protocol
