// An approach solution made a whole manoeuvre, the one pipeline of the global search and the online
// planner: the approach and tracking re-simulated and validated densely; only where they pass, the
// stabilisation start taken at the simulated grasp, its NLP solved, its phase appended and the whole
// manoeuvre validated. The dense validator is the gate, not the optimizer's certificate: a
// stabilisation stopped at its iteration limit on a feasible p3 is a feasible manoeuvre, merely not the
// least-energy one. The result carries Gamma_energy (the approach spline's, eq. 13) and Gamma_margin.
#pragma once

#include <atomic>
#include <functional>
#include <vector>

#include "planner/problem/approach_problem.h"
#include "planner/problem/stabilisation_phase.h"
#include "planner/solver/solver.h"
#include "planner/validation/maneuver.h"

namespace spingrasp {

struct CompletionOptions {
  SimulationOptions simulation;
  ValidationTolerances validation;
  /// false: the approach and tracking alone are the manoeuvre (their validation decides).
  bool plan_stabilisation = true;
  StabilisationOptions stabilisation;
  SolverOptions stabilisation_solver;
  /// The stabilisation's warm start (its layout's size); empty: SolveStabilisation's own guess.
  Eigen::VectorXd p3_start;
  /// In (0, stabilisation_solver.max_iterations): a quick first round stopped after this many
  /// iterations, resumed from its p3 with the full limit only if its manoeuvre fails the dense check.
  /// 0: one solve with the full limit.
  int quick_iterations = 0;
  /// Solve time left for the stabilisation [s], asked before each round; unset: no budget. With
  /// none left before the first round the manoeuvre is left unjudged (CompletedManeuver::validated
  /// false, out_of_time); each round's max_cpu_time_s is capped by it, times cpu_scale (Ipopt counts
  /// the process's CPU, which that many concurrent solves advance together).
  std::function<double()> solve_time_left;
  double cpu_scale = 1.0;
  /// Set (by another thread): no further stabilisation round starts. nullptr: never.
  const std::atomic<bool>* stop = nullptr;
  /// Gamma_energy also of a manoeuvre that failed the check (the search reports every start's).
  bool energy_when_infeasible = false;
};

struct CompletedManeuver {
  ManeuverParameters params;          ///< as given, with p3 of the last stabilisation round
  ManeuverTrajectory trajectory;      ///< the whole manoeuvre (approach and tracking only if it ended there)
  ValidationReport report;            ///< report.feasible: the manoeuvre passed, stabilisation included
  /// The check gave its verdict; false only when no solve time was left for the stabilisation
  /// (trajectory then empty, report the approach and tracking's).
  bool validated = false;
  /// The stabilisation ran out of solve time (solve_time_left or its solver's time limit), not stopped.
  bool out_of_time = false;
  /// The approach and tracking validated and the stabilisation was set up (its rounds may still have
  /// been stopped before the first solve).
  bool stabilisation_ran = false;
  /// Each stabilisation round's solve, in order (empty: the approach and tracking did not validate,
  /// or the stabilisation was not planned).
  std::vector<SolveResult> stabilisation_solves;
  double gamma_energy = 0.0;          ///< [W^2 s], when feasible (or energy_when_infeasible)
  double gamma_margin = 0.0;          ///< eq. 14 [rad], as report.gamma_margin
  double validation_s = 0.0;          ///< wall time of the simulations and dense checks
  double stabilisation_s = 0.0;       ///< wall time of the stabilisation solves
};

/// The manoeuvre of `params` (task, p1, mating point or wait; p3 is ignored), whose approach is the
/// solution `x_approach` of `problem` and whose Target moves as `target_motion` (the problem's, or its
/// shifted one, ApproachProblem::TargetMotionAt). `problem` is evaluated once more for Gamma_energy.
CompletedManeuver CompleteManeuver(const Scenario& scenario, ApproachProblem& problem,
                                   const Eigen::VectorXd& x_approach, const TargetMotion& target_motion,
                                   const ManeuverParameters& params, const CompletionOptions& options);

/// A manoeuvre with its p3 (a stored plan) simulated whole and judged as CompleteManeuver judges one:
/// feasible only if its stabilisation was checked and passed.
ValidationReport ValidateWholeManeuver(const Scenario& scenario, const ManeuverParameters& params,
                                       const SimulationOptions& simulation, const ValidationTolerances& validation,
                                       ManeuverTrajectory* trajectory);

}  // namespace spingrasp
