// The stabilisation phase end to end, for the global search and the dense validator: the start state
// from the tracking result, the solve from a straight-line-like guess, the dense re-simulation (Odeint
// dense output, compound model, conserved momentum) with an independent second-order cross-check, and
// the phase's validator (limits, speeds, collisions of the held Target, gripper wrench, rest at the end,
// momentum conservation).
#pragma once

#include <set>
#include <string>
#include <vector>

#include "planner/problem/check_kind.h"

#include "planner/problem/stabilisation_problem.h"
#include "planner/solver/solver.h"
#include "planner/target/target_motion.h"

namespace spingrasp {

/// The start at the grasp time t_g from the tracking phase's grasp state (theta, theta_dot, base at
/// t_g) and theta_2+; the Target's pose and angular velocity at t_g from its motion.
StabilisationStart MakeStabilisationStart(const Scenario& scenario, const TargetMotion& target,
                                          const Eigen::VectorXd& theta_grasp, const Eigen::VectorXd& theta_dot_grasp,
                                          const BaseStated& base_grasp, const Eigen::VectorXd& theta_2plus);

struct StabilisationSolveResult {
  SolveResult solve;              ///< Ipopt's outcome (status, iterations, time, worst constraint)
  Eigen::VectorXd p3;             ///< = solve.solution.x
  StabilisationDiagnostics diagnostics;  ///< at p3
};

/// Solves the stabilisation NLP from StabilisationProblem::InitialGuess (or from `guess` if given,
/// e.g. a table entry's p3). The limited-memory history is raised to at least the number of
/// variables (14: a full quasi-Newton model costs nothing here and halved the iterations). If the
/// fixed data already rule every p3 out (StabilisationProblem::FixedDataIssue: e.g. theta_2+ outside
/// the joint range) Ipopt is not called: status kInfeasible, message says why, p3 = the guess.
/// Throws std::invalid_argument on a bad start or options.
StabilisationSolveResult SolveStabilisation(const Scenario& scenario, const StabilisationStart& start,
                                            const StabilisationOptions& options, const SolverOptions& solver,
                                            const Eigen::VectorXd& guess = Eigen::VectorXd());

struct StabilisationSimulationOptions {
  double rate_hz = 100.0;          ///< samples on [t_g, t_g + t_f3], both ends included
  int interior_points = 2, degree = 4;   ///< the layout p3 belongs to
  BaseMotionOptions integrator;
  /// Re-integrate with second-order forward dynamics (state: pose and base twist; momentum not
  /// imposed) and report the momentum drift and the gap between the two routes.
  bool cross_check = true;
  /// As SimulationOptions::every_pair_distance, for the held-Target pairs.
  bool every_pair_distance = false;
};

struct StabilisationSample {
  double t = 0.0;
  BaseStated base;                 ///< p_OB, q_OB
  Vector6d V_B = Vector6d::Zero(); ///< base twist, base coordinates
  Eigen::VectorXd q, qd, qdd, tau;
  Posed X_OE;                      ///< tool frame
  Posed X_OT;                      ///< the held Target's body frame
  Posed X_OG;                      ///< the held Target's grasp frame (X_OT X_TG)
  Vector3d force_E = Vector3d::Zero(), torque_E = Vector3d::Zero();  ///< gripper wrench on the Target, E axes
  double least_distance = 0.0;     ///< over StabilisationPairs [m]
  int least_pair = -1;             ///< index into StabilisationTrajectory::pairs
  /// Every pair's signed distance [m] (infinity where not evaluated), in StabilisationTrajectory::pairs
  /// order: pairs have margins of their own, so the nearest is not the only one that can violate its.
  std::vector<double> pair_distances;
};

struct StabilisationTrajectory {
  std::vector<StabilisationSample> samples;
  std::vector<CollisionPair> pairs;        ///< StabilisationPairs(scenario)
  std::vector<std::string> pair_names;     ///< "a/b"
  Vector6d h_O = Vector6d::Zero();         ///< the conserved compound momentum
  Eigen::VectorXd theta_end;               ///< theta_2+
  int steps = 0;                           ///< adaptive steps of the first-order route
  bool cross_checked = false;
  /// Second-order route: max over samples of |h(t) - h_O| / (|h_O| + |H_bm theta_dot(t_g)|).
  double momentum_drift = 0.0;
  double route_gap_position = 0.0;         ///< max base-position gap between the routes [m]
  double route_gap_angle = 0.0;            ///< max base-attitude gap [rad]
};

/// Dense re-simulation of the stabilisation phase. Throws std::invalid_argument on a bad start, a p3
/// of the wrong size or bad options; NumericalFailure when the cross-check run reaches its step limit.
StabilisationTrajectory SimulateStabilisation(const Scenario& scenario, const StabilisationStart& start,
                                              const Eigen::VectorXd& p3,
                                              const StabilisationSimulationOptions& options = StabilisationSimulationOptions());

/// Tolerances of the stabilisation check (on top of the scenario's limits).
struct StabilisationTolerances {
  double distance = 1e-5;          ///< signed distance may fall this far below the margin [m]
  double speed = 1e-3;             ///< joint speed over its limit [rad/s]
  double position_limit = 1e-6;    ///< joint position over its limit [rad]
  double wrench = 1e-6;            ///< relative excess of |f| / max_force or |n| / max_torque
  double end_speed = 1e-9;         ///< |theta_dot(t_end)| [rad/s]
  double end_position = 1e-9;      ///< |theta(t_end) - theta_2+| [rad]
  double momentum_drift = 1e-6;    ///< relative, second-order route
  double route_gap = 1e-6;         ///< [m] and [rad] between the two routes
};

struct StabilisationReport {
  bool ok = false;
  double end_speed = 0.0, end_position_error = 0.0;
  double least_distance = 0.0;
  std::string least_distance_pair;
  double max_force = 0.0, max_torque = 0.0, max_joint_speed = 0.0;
  double momentum_drift = 0.0, route_gap_position = 0.0, route_gap_angle = 0.0;
  double worst_violation = 0.0;            ///< in its own unit (0 if none)
  std::vector<std::string> violations;     ///< first few, with times
  std::set<CheckKind> fired;               ///< every check that failed
  std::string BriefReport() const;
};

StabilisationReport ValidateStabilisation(const Scenario& scenario, const StabilisationTrajectory& trajectory,
                                          const StabilisationTolerances& tol = StabilisationTolerances());

}  // namespace spingrasp
