// What the coordinator and the workers must agree on beyond the IDL: the build version they compare,
// the JSON form of a table's solver budget, the wire codes of solve statuses, and how one start's
// outcome is put into a TaskResult. Both sides link this one library, so they cannot drift apart.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "planner/search/global_search.h"
#include "proto/messages.h"

namespace spingrasp::coordinator {

// The build's version string (CMake SPINGRASP_BUILD_VERSION, default "<project version>+wire<N>").
// Coordinator and worker refuse each other's tasks and results when it differs: start seeds and
// solver behaviour are only reproducible on the same build.
const std::string& BuildVersion();

// The solver budget of a table as stored in tables.solver_options and sent in every
// TaskAssignment: every SolverOptions field that changes a result, by name, plus "preset".
nlohmann::json SolverOptionsToJson(const SolverOptions& options, const std::string& preset = "table_generation");
// Inverse of SolverOptionsToJson. Unknown or missing fields, wrong types and invalid values throw
// std::invalid_argument naming the field ("solver_options.max_iterations: ...").
SolverOptions SolverOptionsFromJson(const nlohmann::json& json);

// The search options a worker runs a task with: defaults everywhere but starts, seed and solver.
// The in-process reference of the integration tests builds the same options by hand.
SearchOptions MakeSearchOptions(int starts, std::uint64_t seed, const nlohmann::json& solver_options);

// Wire codes of StartOutcome.approach_status / stabilisation_status: the SolveStatus value, and
// kNotPlanned (-1) for a stabilisation that was not attempted ("not_planned").
inline constexpr std::int32_t kNotPlannedCode = -1;
std::int32_t StatusCode(SolveStatus status);
// "solved", "iteration_limit", ... (ToString(SolveStatus)); nullopt for a code outside the enum.
std::optional<std::string> ApproachStatusName(std::int32_t code);
// As ApproachStatusName, plus kNotPlannedCode -> "not_planned".
std::optional<std::string> StabilisationStatusName(std::int32_t code);
// Throws std::invalid_argument for a name that is neither "not_planned" nor a SolveStatus name.
std::int32_t StabilisationStatusCode(const std::string& name);

// On the wire, worst_violation < 0 means "not available": the solver's last iterate could not be
// evaluated, so its violation is +inf, which the protocol (every double finite) cannot carry.
inline constexpr double kViolationUnavailable = -1.0;

// Fills `out` (a zeroed or previously filled element of TaskResult.starts) from a planner outcome.
// gamma_energy and gamma_margin are sent as computed; the coordinator stores them only for starts
// whose approach converged (the others were never validated, and their 0 would read as a best margin).
void FillStartOutcome(const StartOutcome& outcome, spingrasp_msg_StartOutcome* out);

}  // namespace spingrasp::coordinator
