// Both directions of the TaskResult, the message that brings one attempt's starts back: the worker
// encodes its run (EncodeResult, FillStartOutcome), the coordinator decodes the starts into the
// protocol's own StartRecord (StartRecordsOf) after dds::ValidateTaskResult, and converts those into
// storage's rows (coordinator/task_rows.h).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "planner/model/scenario.h"
#include "planner/problem/approach_problem.h"
#include "planner/search/global_search.h"
#include "proto/messages.h"
#include "protocol/assignment_codec.h"

namespace spingrasp::protocol {

// On the wire, worst_violation < 0 means "not available": the solver's last iterate could not be
// evaluated, so its violation is +inf, which the protocol (every double finite) cannot carry.
inline constexpr double kViolationUnavailable = -1.0;

// p1's length in every start of a table's results and in every stored entry: the approach spline's
// parameters (a freed mating point travels in fields of its own), from the scenario's joints and the
// options' interior points, without building the problem.
int P1Size(const Scenario& scenario, const ApproachOptions& options = ApproachOptions());

// ---- worker: encode -------------------------------------------------------------------------

// Fills `out` (a zeroed or previously filled element of TaskResult.starts) from a planner outcome.
// gamma_energy and gamma_margin are sent as computed; the coordinator stores them only for starts
// whose approach converged (the others were never validated, and their 0 would read as a best margin).
// has_mating_point is set with the outcome's mating point (the search freed it); else x and z are 0.
void FillStartOutcome(const StartOutcome& outcome, spingrasp_msg_StartOutcome* out);

// The result of `task`'s attempt from worker `worker_id`: its starts when `error` is empty, else
// none and the error. A run that cannot be encoded or does not pass dds::ValidateTaskResult (a
// worker bug) is sent as an error result instead, whose text *error then holds; the rows are never
// sent half right.
dds::Owned<spingrasp_msg_TaskResult> EncodeResult(const TaskSpec& task, const std::string& worker_id,
                                                  const std::vector<StartOutcome>& starts, double elapsed_s,
                                                  std::string* error);

// ---- coordinator: decode --------------------------------------------------------------------

// One start of a TaskResult as the coordinator receives it.
struct StartRecord {
  int start_index{};
  std::uint64_t seed{};
  SolveStatus approach_status = SolveStatus::kSolved;
  std::optional<SolveStatus> stabilisation_status;  // nullopt: not planned (the approach did not validate)
  bool feasible{};
  // Set for the starts the validator saw (converged, or feasible); nullopt for the others, whose
  // wire values are placeholders.
  std::optional<double> gamma_energy;
  std::optional<double> gamma_margin;
  std::vector<double> p1;
  std::optional<std::vector<double>> p3;  // nullopt: not computed (empty on the wire)
  int iterations_approach{};
  int iterations_stabilisation{};
  double time_s{};
  std::optional<double> worst_violation;  // nullopt: not available (kViolationUnavailable on the wire)
  std::optional<Vector2d> mating_point;   // (x, z) in O [m], exactly when the start's search freed it
  int found_order{};                      // the start's position in the message
};

// A TaskResult's starts. `mode`: the table's (TableOptions), `starts_per_pass` its
// starts per grid point. A start carries a mating point exactly when its search freed it: never in
// an off table, always in a free one, and in a fallback table exactly the second pass's starts
// (start_index >= starts_per_pass). Throws std::invalid_argument naming the field and the value for a
// status outside the enum or an unplanned approach, a feasible start that did not converge, or a
// mating point where the start's search has none (or none where it has). (Which indices a result
// holds: dds::ValidateTaskResult, and storage's CommitResult.)
std::vector<StartRecord> StartRecordsOf(const spingrasp_msg_TaskResult& result, MatingPointMode mode,
                                        int starts_per_pass);

}  // namespace spingrasp::protocol
