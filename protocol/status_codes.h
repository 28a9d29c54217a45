// The one mapping of a start's solve statuses between the planner (SolveStatus; an unplanned
// stabilisation is an empty optional), the wire (the IDL enum spingrasp_msg_SolveStatus in
// StartOutcome.approach_status / stabilisation_status) and the database (the names storage's schema
// CHECKs: ToString(SolveStatus), storage::kNotPlannedStatus).
#pragma once

#include <optional>
#include <string>

#include "planner/solver/solve_statuses.h"
#include "proto/messages.h"

namespace spingrasp::protocol {

spingrasp_msg_SolveStatus WireStatus(SolveStatus status);
// SOLVE_NOT_PLANNED for an empty optional (a stabilisation that was not attempted).
spingrasp_msg_SolveStatus WireStatus(const std::optional<SolveStatus>& status);
// The planner's status of a wire value: empty for SOLVE_NOT_PLANNED. Throws std::invalid_argument
// naming `field` and the value for one outside the enum (dds::ValidateTaskResult refuses those).
std::optional<SolveStatus> PlannerStatus(spingrasp_msg_SolveStatus status, const std::string& field);
// The database's name of a wire value ("solved", ..., "not_planned"); throws as PlannerStatus.
std::string StatusName(spingrasp_msg_SolveStatus status, const std::string& field);
// The database's name of a planner status ("not_planned" for an empty optional).
std::string StatusName(const std::optional<SolveStatus>& status);
// True for the statuses of a converged solve (solved, acceptable): only those starts were validated.
bool ConvergedStatus(spingrasp_msg_SolveStatus status);

}  // namespace spingrasp::protocol
