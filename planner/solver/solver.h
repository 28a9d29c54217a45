// Solving an NlpProblem with Ipopt: an options struct in, a result struct out. The Ipopt TNLP adapter is an
// implementation detail (ipopt_adapter.cc); nothing else includes Ipopt headers.
//
// Ipopt 3.11 with MUMPS is not thread-safe: at most one MUMPS solve per process at a time (parallel
// table starts run in separate processes); SolveNlp enforces this with a process-wide mutex. Solves
// with KktLdl (the default) keep no shared state (its scratch is per thread, its registration with
// Ipopt happens once) and run concurrently: the online planner solves its candidates on threads.
#pragma once

#include <atomic>
#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "planner/solver/nlp.h"

namespace spingrasp {

/// A solve that is still infeasible and no longer getting less so is stopped early, as if it had
/// reached its iteration limit (SolveStatus::kIterationLimit; the message says "stalled"). At iteration
/// k >= `iterations` (W), outside Ipopt's restoration phase, it stops when the least primal
/// infeasibility of the last W iterations is above `infeasibility` and above `reduction` times the
/// least before them: W iterations without a reduction by that factor. Measured on table starts in
/// docs/history/2026-12-21-solve-time.md ("a stall rule for stage 1").
struct StallRule {
  int iterations = 0;           ///< W; 0 = off
  double reduction = 0.9;
  double infeasibility = 0.1;   ///< Ipopt's inf_pr (its scaled NLP, max-norm)
  bool enabled() const { return iterations > 0; }
  /// Returns false and says why (naming the field) when a value is out of range.
  bool IsValid(std::string* why) const;
};
/// A stall rule as a command line gives it: "off", or "W,REDUCTION,INFEASIBILITY" (W >= 1). Throws
/// std::invalid_argument saying what is wrong.
StallRule StallRuleFromText(const std::string& text);
/// For messages and --help: "off" or "W,REDUCTION,INFEASIBILITY" (6 significant digits).
std::string StallRuleText(const StallRule& rule);

struct SolverOptions {
  double tolerance = 1e-6;              ///< Ipopt tol (scaled NLP error)
  double constraint_tolerance = 1e-6;   ///< constr_viol_tol (absolute)
  double acceptable_tolerance = 1e-4;
  int acceptable_iterations = 10;
  int max_iterations = 300;
  double max_cpu_time_s = 120.0;
  /// Hessian of the Lagrangian: Ipopt's limited-memory BFGS, or our dense damped BFGS handed to Ipopt
  /// as an exact Hessian (n is small here; see ipopt_adapter.cc and docs/numerics.md).
  enum class Hessian { kLimitedMemory, kDenseBfgs };
  Hessian hessian = Hessian::kLimitedMemory;
  int lbfgs_memory = 8;                 ///< limited_memory_max_history (kLimitedMemory only)
  /// The KKT systems' linear solver: KktLdl (planner/solver/kkt_ldl.h: sparse 1x1 and 2x2 pivots
  /// for the short rows, dense Bunch-Kaufman for the rest), which Ipopt drives through its MA27
  /// interface, or MUMPS (Ipopt's, as Debian builds it). Both give Ipopt the inertia it checks; their
  /// round-off differs, so iterates part after some iterations. KktLdl costs 20-26% less CPU per
  /// table start at the same feasible counts (docs/history/2026-12-21-solve-time.md).
  enum class LinearSolver { kMumps, kKktLdl };
  LinearSolver linear_solver = LinearSolver::kKktLdl;
  int print_level = 0;                  ///< Ipopt's print_level (0 = silent)
  bool derivative_test = false;         ///< Ipopt's first-order derivative checker
  bool warm_start = false;              ///< use the multipliers given to SolveNlp
  std::string mu_strategy = "adaptive";
  /// Ipopt's mu_init: the first barrier parameter (it matters with mu_strategy monotone; the adaptive
  /// strategy chooses its own after the first iteration). Ipopt's default.
  double mu_init = 0.1;
  /// Ipopt's bound_push and bound_frac (and their slack twins): how far the start is moved into the
  /// interior of its bounds and inequalities. Ipopt's default; a warm start from a nearby solution
  /// keeps more of itself with a smaller value. Neither is in the task JSON: table tasks use
  /// Ipopt's defaults.
  double bound_push = 1e-2;
  /// Wall-clock stop: an absolute steady-clock time point, checked once per Ipopt iteration
  /// (intermediate_callback); once it has passed, the solve ends with SolveStatus::kTimeLimit and the
  /// last iterate, so it may overrun by one iteration's evaluations. Absolute rather than a duration
  /// from the solve's start because PlanOnline has one time budget across look-up, several solves and
  /// validation: every solve of a request gets the same point. Unlike max_cpu_time_s (Ipopt 3.11
  /// counts CPU time, which on a loaded machine runs behind the wall clock) this is wall time. A
  /// point already past is valid (the solve stops at its first iteration); none: no stop. Not in the
  /// task JSON (protocol/solver_options.cc): a deadline is not part of a deterministic table task.
  std::optional<std::chrono::steady_clock::time_point> deadline;
  /// A stop request from the caller, checked once per Ipopt iteration as the deadline is: once the
  /// flag is true the solve ends with SolveStatus::kTimeLimit and the last iterate (the message says
  /// "stopped by its caller"). The online planner sets it when another candidate has won. Not owned;
  /// null: none. Not in the task JSON.
  const std::atomic<bool>* stop = nullptr;
  /// Stops a solve that has stopped getting less infeasible (StallRule); off by default.
  StallRule stall;
  /// Stops a solve at the end of the first iteration by which it has evaluated a feasible point
  /// (SolveResult::best_feasible), with that point as its solution and SolveStatus::kAcceptable (the
  /// message says "stopped at a feasible point"): for callers whose acceptance test is feasibility
  /// checked elsewhere (the online planner's dense validator), not optimality. Off by default.
  bool stop_at_feasible = false;

  /// Offline table generation: tight tolerances.
  static SolverOptions TableGeneration();
  /// Online planning: reduced accuracy, short budget (the paper used 1e-2 optimizer accuracy).
  static SolverOptions Online();
  /// Returns false and says why when a value is out of range.
  bool IsValid(std::string* why) const;
};

enum class SolveStatus {
  kSolved,            ///< converged to the tolerances
  kAcceptable,        ///< converged to the acceptable tolerances
  kInfeasible,        ///< Ipopt reports local infeasibility
  kIterationLimit,
  kTimeLimit,
  kEvaluationError,   ///< the problem could not be evaluated (e.g. integration failed)
  kSolverError,       ///< anything else Ipopt reports
};
const char* ToString(SolveStatus status);
inline bool Converged(SolveStatus s) { return s == SolveStatus::kSolved || s == SolveStatus::kAcceptable; }

/// Primal-dual point, for warm starts.
struct PrimalDual {
  Eigen::VectorXd x, z_lower, z_upper, lambda;
};

/// "mumps", "kkt-ldl": the one spelling of every interface (CLI options, task JSON).
const char* ToString(SolverOptions::LinearSolver solver);
std::optional<SolverOptions::LinearSolver> LinearSolverFromString(std::string_view text);
/// Every solver's spelling, for the CLI options' choices.
std::vector<std::string> LinearSolverNames();

/// The violation Ipopt is told to accept (acceptable_constr_viol_tol): 10 x options.constraint_tolerance.
double AcceptableConstraintViolation(const SolverOptions& options);

/// A point a solve evaluated at which every constraint row and variable bound holds within
/// AcceptableConstraintViolation: see SolveResult::best_feasible.
struct FeasibleIterate {
  Eigen::VectorXd x;
  double f = 0.0;
  double max_violation = 0.0;
  int evaluation = 0;  ///< 1-based index among the solve's value evaluations
};

struct SolveResult {
  SolveStatus status = SolveStatus::kSolverError;
  std::string message;              ///< Ipopt's return status name (and, at the deadline, that it passed)
  PrimalDual solution;
  double f = 0.0;
  double max_violation = 0.0;       ///< at the returned x
  std::string worst_constraint;     ///< name of the most violated constraint (empty if none)
  int iterations = 0;
  int evaluations = 0;              ///< value evaluations
  int derivative_evaluations = 0;
  double time_s = 0.0;
  /// Wall time inside NlpProblem::Evaluate: value-only calls, and calls with derivatives (the rest of
  /// time_s is Ipopt's own work: linear algebra, quasi-Newton update).
  double value_time_s = 0.0, derivative_time_s = 0.0;
  /// Ipopt's primal infeasibility (inf_pr, its scaled NLP's max-norm) at each iteration, 0 first:
  /// how the solve approached feasibility (benchmarks study stall rules on it).
  std::vector<double> infeasibility_history;
  /// Of all the points the solve evaluated (iterates, line-search trials), the feasible one with the
  /// least cost, if any. Ipopt can pass through a feasible point and leave it while it pursues
  /// optimality; a solve stopped at its limit then returns an infeasible last iterate although it held
  /// a feasible one (measured on table starts: docs/history/2026-12-21-solve-time.md). Callers
  /// that accept a feasible but not optimal point (the dense validator being the gate) use it when
  /// the solve did not converge.
  std::optional<FeasibleIterate> best_feasible;
  std::string BriefReport() const;  ///< one line, deterministic (no times: results must compare equal)
};

/// Solves from start.x (and, with options.warm_start, its multipliers). Throws std::invalid_argument
/// on invalid options or a start of the wrong size.
SolveResult SolveNlp(NlpProblem& problem, const PrimalDual& start, const SolverOptions& options);

}  // namespace spingrasp
