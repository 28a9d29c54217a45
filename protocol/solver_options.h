// The table's search settings as the protocol carries them: the JSON of a table's solver options
// (tables.solver_options, and every TaskAssignment's), typed once at each end (TableOptions), the
// search options a worker runs a task with, and the attempt deadline both sides derive from them.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "planner/search/global_search.h"

namespace spingrasp::protocol {

// The solver budget of a table: every SolverOptions field that changes a result, by name, plus
// "preset". TableOptionsToJson adds the table's other search settings; that is what
// tables.solver_options holds and every TaskAssignment carries.
nlohmann::json SolverOptionsToJson(const SolverOptions& options, const std::string& preset = "table_generation");
// "linear_solver": "kkt-ldl" when the KKT systems' solver is KktLdl, absent for MUMPS (every table
// built before the field existed).
// Inverse of SolverOptionsToJson. Unknown or missing fields, wrong types and invalid values throw
// std::invalid_argument naming the field ("solver_options.max_iterations: ..."); "linear_solver"
// may be absent (MUMPS) or "kkt-ldl".
SolverOptions SolverOptionsFromJson(const nlohmann::json& json);

// Everything a table fixes about its search beyond starts and seed: the solver budget, and where the
// search starts the Servicer (MatingPointMode, planner/search/global_search.h: off, the paper's
// table, at the Observation Point; free, the mating point an NLP variable at every point; fallback,
// free only where the Observation Point's starts find nothing).
struct TableOptions {
  SolverOptions solver = SolverOptions::TableGeneration();
  MatingPointMode mating_point = MatingPointMode::kOff;
  /// SearchOptions::stage1_stall: off here (and in every table built before it existed).
  StallRule stage1_stall;
};
// The JSON stored in tables.solver_options and sent in every TaskAssignment: SolverOptionsToJson's
// fields, plus "free_mating_point": true (free) or "fallback" (fallback), absent for off. Off and
// free are written as before the fallback existed (absent, true), so that every existing table
// resumes with the same arguments (ResumeTable compares the JSON text). "stage1_stall":
// {"iterations", "reduction", "infeasibility"} when the table's stage-1 stall rule is on, absent
// when off, for the same reason.
nlohmann::json TableOptionsToJson(const TableOptions& options);
// Inverse of TableOptionsToJson; "free_mating_point" may be absent or false (off), true (free) or
// "fallback"; "stage1_stall" absent (off) or a valid rule with iterations >= 1. Throws
// std::invalid_argument naming the field, as SolverOptionsFromJson does for the others.
TableOptions TableOptionsFromJson(const nlohmann::json& json);
// TableOptionsFromJson of JSON text (a TaskAssignment's solver_options); text that is not JSON
// throws std::invalid_argument ("solver_options: not JSON: ...").
TableOptions TableOptionsFromText(const std::string& text);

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
// budget on a loaded host, at most kMaxAttemptTimeoutS. n_starts: the starts the task may run,
// MaxStartsRun (twice the table's starts with the fallback). Throws std::invalid_argument for
// n_starts < 1 or invalid options.
double DefaultAttemptTimeoutS(int n_starts, const SolverOptions& solver);

// Checks an attempt timeout [s] given by a user or a message: in [kMinAttemptTimeoutS,
// kMaxAttemptTimeoutS] (so not NaN or infinite). Throws
// std::invalid_argument naming `what` and the value.
void CheckAttemptTimeout(double seconds, const std::string& what);

// The search options a worker runs a task with: defaults everywhere but starts, seed and the table's
// options (the solver, the mating-point mode, the stage-1 stall rule). The in-process reference of
// the integration tests builds the same options by hand. A task's result holds
// MaxStartsRun(options) starts at most, and its default deadline allows for that many. Throws
// std::invalid_argument for options the search refuses.
SearchOptions MakeSearchOptions(int starts, std::uint64_t seed, const TableOptions& table);

// DefaultAttemptTimeoutS of a task of `starts` starts per pass run with `table`: the coordinator's
// deadline when no --attempt-timeout-s is given, and the worker's for an assignment that carries
// none. Throws std::invalid_argument as MakeSearchOptions.
double DefaultAttemptTimeoutS(int starts, const TableOptions& table);

}  // namespace spingrasp::protocol
