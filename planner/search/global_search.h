// The global search of one grid point (paper III-B): N starts, each from a seeded random arm
// configuration inside the approach limits and the straight-line spline to it; the approach NLP is
// solved from there and, where it converged, the manoeuvre is re-simulated and validated. Every
// start's outcome is kept, so both table selections (best by Gamma_margin, first found) can be formed.
//
// Determinism: a start's seed is a hash of (table seed, grid point key, draw), so a start gives
// bit-identical results on the same build, whichever process or order runs it. The draw is the
// start index, except in the fallback's second pass (MatingPointMode::kFallback below).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "planner/problem/approach_problem.h"
#include "planner/solver/row_screening.h"
#include "planner/solver/solver.h"
#include "planner/validation/maneuver.h"

namespace spingrasp {

/// Where the search starts the Servicer's approach (phase 0, the scenario's servicer_maneuver).
/// - kOff: at the Observation Point, the paper's table (approach.free_mating_point false).
/// - kFree: at a mating point the NLP chooses (2 more variables), every start checked through the
///   Servicer's own manoeuvre to it (approach.free_mating_point true).
/// - kFallback: the kOff search first; only if none of its starts is feasible, a second pass of the
///   same draws with the mating point free. The second pass's start of draw i is stored with start
///   index i + starts (so a table of N starts holds 0..N-1, and N..2N-1 where it fell back) and has
///   draw i's seed: the same random arm configuration, its rows those a kFree search gives for
///   draw i. Costs nothing more where the first pass finds a start, twice the starts where not.
enum class MatingPointMode { kOff, kFree, kFallback };
/// "off", "free", "fallback": the one spelling of every interface (CLI options, table JSON).
const char* ToString(MatingPointMode mode);
std::optional<MatingPointMode> MatingPointModeFromString(std::string_view text);
/// The modes as a command line offers them (spingrasp search, spingrasp-coordinator), with their cost.
inline constexpr char kMatingPointModesHelp[] =
    "where the search starts the Servicer's approach (phase 0, the scenario's servicer_maneuver): off "
    "(default), at the Observation Point as in the paper's table; free, at a mating point the NLP "
    "chooses (2 more variables, the Servicer's manoeuvre to it checked for collisions), at every point, "
    "which loses points whose wait at theta_in collides; fallback, off first and, only where none of its "
    "starts is feasible, the same draws again with the mating point free (stored as start indices N..2N-1): "
    "no extra cost where the Observation Point finds a start, twice the CPU where it finds none. "
    "--mating-point alone means free, as the former flag did";

struct SearchOptions {
  int starts = 100;
  int first_start = 0;  ///< start indices [first_start, first_start + starts)
  std::uint64_t seed = 1;
  ApproachOptions approach;
  SolverOptions solver = SolverOptions::TableGeneration();
  /// Constraint generation (planner/solver/row_screening.h) in stage 1 (from the random start: the
  /// iterate travels far, so rows join late and each extra round restarts Ipopt) and in stage 2 (from
  /// stage 1's solution, which already shows the rows that matter).
  RowScreeningOptions stage1_row_screening, row_screening;
  SimulationOptions simulation;
  StabilisationOptions stabilisation;
  /// Move each random configuration onto the pre-grasp pose by inverse kinematics before taking the
  /// straight line to it (initial_guess.h). false = the paper's plain random configuration.
  bool project_start = true;
  /// Passes of base-aware projection after the first: the straight-line approach to the current guess
  /// is simulated (one value evaluation), and the inverse kinematics is redone with the base held at
  /// the pose that approach ends in. 0 = base held at its start pose (the base's drift ignored).
  int base_aware_passes = 2;
  /// Stage 1 only has to hand stage 2 a start on the pre-grasp manifold, not an optimum: its Ipopt
  /// optimality tolerance (tol; acceptable tol at least this; constraint tolerances unchanged). A value
  /// at or below solver.tolerance keeps stage 1 at the table-generation accuracy.
  double stage1_tolerance = 1e-6;
  /// A stage 1 stopped at its iteration limit still hands its point to stage 2 when no constraint is
  /// violated by more than this (it needs a start, not an optimum). 0 = only converged stage-1 solves.
  double stage1_handoff_violation = 1e-4;
  /// An approach solve that did not converge but evaluated a feasible point (SolveResult::best_feasible)
  /// goes on with that point: stage 1 hands it to stage 2, and a stage 2 has it validated (the dense
  /// validator is the gate, as for a stabilisation stopped at its limit). false = only converged
  /// solves (and stage1_handoff_violation) count, as before 2026-12-21.
  bool use_best_feasible = true;
  /// Iteration limit of stage 2 (the approach with the tracking block); 0 = solver.max_iterations, as
  /// stage 1. With use_best_feasible a stage 2 stopped here is still validated at its best feasible point.
  int stage2_max_iterations = 0;
  /// Stops a stage 1 that has stalled (StallRule) instead of letting it run to its iteration limit;
  /// stage 2 and the stabilisation keep solver.stall. Off here; TableOptions (protocol) carries a
  /// table's setting.
  StallRule stage1_stall;
  /// Paper-numerics baseline: derivatives by finite differences instead of exact AD (0 = exact,
  /// 1 = forward, 2 = central differences with delta 1e-5). For benchmarks only.
  int finite_differences = 0;
  /// The fallback of MatingPointMode::kFallback: with approach.free_mating_point false, a search whose
  /// starts are all infeasible runs them again with it free (second pass). Set both through
  /// SetMatingPointMode; both set is invalid.
  bool mating_point_fallback = false;
  /// Added to each start's draw to give its start_index (the second pass's N; 0 otherwise). The seed
  /// derives from the draw, not from the stored index.
  int start_index_offset = 0;
  bool IsValid(std::string* why) const;
};

/// The stage-1 stall rule table generation uses unless told otherwise (spingrasp-coordinator
/// --stage1-stall): W = 30 iterations without a 10% reduction of the least infeasibility, while above
/// 0.1. Chosen on Ipopt's recorded histories of 256 table starts (seed 2) and checked on 256 others
/// (seed 3): about a fifth less CPU per start for 1 in 20-30 feasible starts lost
/// (docs/history/2026-12-21-solve-time.md, "a stall rule for stage 1").
StallRule TableStage1StallRule();

MatingPointMode MatingPointModeOf(const SearchOptions& options);
void SetMatingPointMode(MatingPointMode mode, SearchOptions* options);
/// How many starts a search with these options runs at most: starts, or 2 x starts with the fallback
/// (what a task's result may hold and its deadline must allow for).
int MaxStartsRun(const SearchOptions& options);
/// The options of the fallback's second pass: the mating point free, the same draws, stored at
/// start_index draw + starts.
SearchOptions SecondPassOptions(const SearchOptions& options);

struct StartOutcome {
  int start_index = 0;
  std::uint64_t seed = 0;
  SolveStatus approach_status = SolveStatus::kSolverError;
  /// The stabilisation solve's status; empty if the approach and tracking did not validate (the
  /// stabilisation was not attempted: "not_planned" in the search JSON, StabilisationStatusName).
  std::optional<SolveStatus> stabilisation_status;
  bool feasible = false;            ///< the dense validator passed
  double gamma_energy = 0.0;        ///< [W^2 s]
  double gamma_margin = 0.0;        ///< eq. 14 [rad]
  Eigen::VectorXd p1, p3;           ///< spline parameters of approach and stabilisation
  /// The approach's start (x, z in O) when the search frees the mating point; unset otherwise.
  std::optional<Vector2d> mating_point;
  int iterations_approach = 0, iterations_stabilisation = 0;
  /// Norm of the pre-grasp position and orientation equalities at the initial guess [m, -].
  double initial_guess_residual = 0.0;
  /// Stage 1 (approach without the tracking block): its iterations, and where it handed on to stage 2,
  /// the worst violation of the tracking block at its solution (how far stage 2 starts from feasibility).
  int iterations_stage1 = 0;
  double stage1_tracking_violation = 0.0;
  /// The approach's p1 is its solve's best feasible point, not its last iterate (use_best_feasible):
  /// the solve stopped without converging after passing through a feasible point.
  bool from_best_feasible = false;
  double time_s = 0.0;              ///< wall time of this start (solve + validation)
  double worst_violation = 0.0;     ///< validator's worst violation (0 if feasible)
  std::string validation;           ///< validator's one-line report (empty if not validated)
  std::string solver_report;        ///< the approach solve's one-line report
};

struct SearchResult {
  GraspTask task;
  std::vector<StartOutcome> starts;  ///< in start-index order
  int best_by_margin = -1;           ///< index into starts of the feasible start with least Gamma_margin
  int first_found = -1;              ///< feasible start with the lowest start index
  int feasible_count = 0;
  /// The fallback ran its second pass (MatingPointMode::kFallback and no first-pass start feasible).
  bool second_pass = false;
  /// Stopped between starts by SearchHooks::stop: starts holds what ran.
  bool stopped = false;
  double time_s = 0.0;
  /// Fills best_by_margin, first_found and feasible_count from starts.
  void Summarise();
  std::string SummaryLine() const;
};

/// Seed of start `start_index` of the grid point `task` in a table seeded `table_seed`.
std::uint64_t StartSeed(std::uint64_t table_seed, const GraspTask& task, int start_index);

/// Where one start's time goes (benchmarks: bench/solve_bench prints it). Each solve's wall time splits
/// into value evaluations, derivative evaluations and the rest, Ipopt's own work (linear algebra,
/// barrier and quasi-Newton updates).
struct StartProfile {
  struct Solve {
    double total_s = 0.0, value_s = 0.0, derivative_s = 0.0;
    int iterations = 0, evaluations = 0, derivative_evaluations = 0;
    SolveStatus status = SolveStatus::kSolverError;
    std::vector<double> infeasibility_history;  ///< SolveResult::infeasibility_history
    double ipopt_s() const { return total_s - value_s - derivative_s; }
  };
  double guess_s = 0.0;       ///< initial guess (inverse kinematics, base-aware passes)
  Solve stage1, stage2, stabilisation;
  double validation_s = 0.0;  ///< dense re-simulations and validation (approach and whole manoeuvre)
};

/// Runs one start (independent of every other start): the draw `draw`, stored with start_index
/// draw + options.start_index_offset; fills `profile` when given.
StartOutcome RunStart(const Scenario& scenario, const GraspTask& task, int draw, const SearchOptions& options,
                      StartProfile* profile = nullptr);

struct SearchHooks {
  std::function<void(const StartOutcome&)> on_start;  ///< after each start
  /// Once, when the fallback's first pass found nothing feasible and the second pass begins.
  std::function<void(const std::vector<StartOutcome>& first_pass)> on_second_pass;
  /// Asked before each start: true stops the search there (SearchResult::stopped).
  std::function<bool()> stop;
};

/// One pass's starts: draws [first_start, first_start + starts) with `pass` (its own mating point
/// setting and index offset), in start-index order, or fewer when stopped.
using PassRunner = std::function<std::vector<StartOutcome>(const SearchOptions& pass)>;

/// The search with its mating-point mode: one pass, or with the fallback the first pass and, if none
/// of its starts is feasible, the second (SecondPassOptions). `run_pass` runs a pass (in this process,
/// or spread over processes); the result is summarised over both passes, so its best entry may come
/// from either.
SearchResult RunSearchPasses(const GraspTask& task, const SearchOptions& options, const PassRunner& run_pass,
                             const SearchHooks& hooks = {});

/// Runs the search in this process (RunSearchPasses with RunStart per draw), calling progress after
/// each start.
SearchResult RunSearch(const Scenario& scenario, const GraspTask& task, const SearchOptions& options,
                       const std::function<void(const StartOutcome&)>& progress = nullptr);
SearchResult RunSearch(const Scenario& scenario, const GraspTask& task, const SearchOptions& options,
                       const SearchHooks& hooks);

}  // namespace spingrasp
