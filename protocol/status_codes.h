// The wire codes of solve statuses in StartOutcome.approach_status / stabilisation_status, and their
// names as the database stores them (ToString(SolveStatus), "not_planned").
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "planner/solver/solve_statuses.h"

namespace spingrasp::protocol {

// The SolveStatus value, and kNotPlanned (-1) for a stabilisation that was not attempted ("not_planned").
inline constexpr std::int32_t kNotPlannedCode = -1;
std::int32_t StatusCode(SolveStatus status);
// "solved", "iteration_limit", ... (ToString(SolveStatus)); nullopt for a code outside the enum.
std::optional<std::string> ApproachStatusName(std::int32_t code);
// As ApproachStatusName, plus kNotPlannedCode -> "not_planned".
std::optional<std::string> StabilisationStatusName(std::int32_t code);
// Throws std::invalid_argument for a name that is neither "not_planned" nor a SolveStatus name.
std::int32_t StabilisationStatusCode(const std::string& name);
// True for the codes of a converged solve (solved, acceptable): only those starts were validated.
bool ConvergedCode(std::int32_t code);

}  // namespace spingrasp::protocol
