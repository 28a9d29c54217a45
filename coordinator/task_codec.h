// What the coordinator and the workers must agree on beyond the IDL: the build version they compare,
// the JSON form of a table's search options (solver budget, free mating point), the wire codes of
// solve statuses, and how one start's outcome is put into a TaskResult. Both sides link this one
// library, so they cannot drift apart.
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

// The solver budget of a table: every SolverOptions field that changes a result, by name, plus
// "preset". TableOptionsToJson adds the table's other search settings; that is what
// tables.solver_options holds and every TaskAssignment carries.
nlohmann::json SolverOptionsToJson(const SolverOptions& options, const std::string& preset = "table_generation");
// Inverse of SolverOptionsToJson. Unknown or missing fields, wrong types and invalid values throw
// std::invalid_argument naming the field ("solver_options.max_iterations: ...").
SolverOptions SolverOptionsFromJson(const nlohmann::json& json);

// Everything a table fixes about its search beyond starts and seed: the solver budget, and whether
// the search frees the Servicer's mating point (SearchOptions::approach.free_mating_point; off, the
// paper's table: the Servicer starts the approach at the Observation Point).
struct TableOptions {
  SolverOptions solver = SolverOptions::TableGeneration();
  bool free_mating_point = false;
};
// The JSON stored in tables.solver_options and sent in every TaskAssignment: SolverOptionsToJson's
// fields, plus "free_mating_point": true only when it is set. Absent means false, so that a table
// built before the field existed resumes with the same arguments (ResumeTable compares the JSON).
nlohmann::json TableOptionsToJson(const TableOptions& options);
// Inverse of TableOptionsToJson; "free_mating_point" may be absent (false) or a boolean. Throws
// std::invalid_argument naming the field, as SolverOptionsFromJson does for the others.
TableOptions TableOptionsFromJson(const nlohmann::json& json);

// --- Attempt deadline -------------------------------------------------------------------------
// Each attempt of a task has a deadline, measured from when it is handed out (coordinator) or
// received (worker). Heartbeats show that a worker is alive, not that its solver makes progress: a
// solver stuck in a loop would otherwise hold its task for ever. Past the deadline the coordinator
// counts the attempt as failed (timed out; bounded retries as for a crash) and the worker abandons
// it (worker/service.h says how it stays usable).

// Ipopt solves per start that max_cpu_time_s caps (approach stage 1, stage 2, stabilisation).
inline constexpr int kSolvesPerStart = 3;
// Wall time per CPU second allowed: the cap is on CPU time, and a loaded host (workers sharing
// cores, as they may) stretches wall time.
inline constexpr double kWallPerCpu = 2.0;
// Added once per attempt: scenario set-up, validation and message exchange.
inline constexpr double kAttemptSlackS = 60.0;
// Bounds of an attempt timeout (about 116 days at most).
inline constexpr double kMinAttemptTimeoutS = 1.0;
inline constexpr double kMaxAttemptTimeoutS = 1e7;

// The default deadline of one attempt [s]: n_starts x kSolvesPerStart x max_cpu_time_s x
// kWallPerCpu + kAttemptSlackS, i.e. what a task may take when every solve uses its whole CPU
// budget on a loaded host, at most kMaxAttemptTimeoutS. Throws std::invalid_argument for
// n_starts < 1 or invalid options.
double DefaultAttemptTimeoutS(int n_starts, const SolverOptions& solver);

// Checks an attempt timeout [s] given by a user or a message: in [kMinAttemptTimeoutS,
// kMaxAttemptTimeoutS] (so not NaN or infinite). Throws
// std::invalid_argument naming `what` and the value.
void CheckAttemptTimeout(double seconds, const std::string& what);

// A TaskAssignment's solver_options text is the table's solver options (tables.solver_options) plus
// "attempt_timeout_s", the deadline of this attempt. Kept apart from the table's options: a deadline
// does not change results, so it must not stop a table from being resumed with another one.
std::string AssignmentOptionsText(const nlohmann::json& table_solver_options, double attempt_timeout_s);
struct AssignmentOptions {
  nlohmann::json solver_options;            // without attempt_timeout_s
  std::optional<double> attempt_timeout_s;  // nullopt when the sender did not set one
};
// Inverse of AssignmentOptionsText: throws std::invalid_argument for text that is not a JSON object
// or an attempt_timeout_s that is not a number accepted by CheckAttemptTimeout. The solver options
// themselves are checked by MakeSearchOptions.
AssignmentOptions ParseAssignmentOptions(const std::string& text);

// The search options a worker runs a task with: defaults everywhere but starts, seed and the table's
// options (TableOptionsFromJson of `solver_options`: the solver and free_mating_point). The in-process
// reference of the integration tests builds the same options by hand.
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
// has_mating_point is set with the outcome's mating point (the search freed it); else x and z are 0.
void FillStartOutcome(const StartOutcome& outcome, spingrasp_msg_StartOutcome* out);

}  // namespace spingrasp::coordinator
