// Dense re-simulation of a whole manoeuvre (approach, tracking, and stabilisation once it exists) and
// the validator that checks every constraint on it, independently of the optimizer's via points
// (docs/validation.md). "Feasible" anywhere in SpinGrasp means ValidateManeuver passed.
//
// The re-simulation uses Odeint's dense output at the sample rate (not the optimizer's frozen-step
// replay), FCL on the true shapes, and joint torques from the floating-base inverse dynamics.
#pragma once

#include <algorithm>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "planner/model/scenario.h"
#include "planner/problem/check_kind.h"
#include "planner/problem/grasp_task.h"
#include "planner/problem/servicer_maneuver.h"
#include "planner/problem/stabilisation_phase.h"
#include "planner/problem/tracking.h"

namespace spingrasp {

enum class Phase { kApproach = 1, kTracking = 2, kStabilisation = 3 };

/// One row of a trajectory file (docs/trajectory-format.md).
struct ManeuverSample {
  double t = 0.0;
  Phase phase = Phase::kApproach;
  BaseStated base;                   ///< p_OB, q_OB (w, x, y, z)
  Eigen::VectorXd q, qd, tau;        ///< joints [rad], [rad/s], torques [N m] (empty: not torque-checked)
  Posed X_OE;                        ///< tool frame
  Posed X_OG;                        ///< grasp frame
  double least_distance = 0.0;       ///< least signed distance over the checked pairs [m]
  int least_pair = -1;               ///< index into Scenario::pairs
  /// Signed distance of every Scenario::pairs entry (+infinity where not evaluated) [m]. The
  /// validator checks each against its own margin: with per-pair margins the least distance need not
  /// be the tightest pair. Empty (samples from elsewhere): only least_pair is checked.
  std::vector<double> pair_distances;
};

struct ManeuverParameters {
  GraspTask task;
  Eigen::VectorXd p1;                ///< approach spline parameters
  Eigen::VectorXd p3;                ///< stabilisation parameters (empty: not planned)
  /// Where the approach starts (x, z in O): the end of the Servicer manoeuvre (phase 0). Unset: the
  /// scenario's Observation Point, the Servicer does not move before t0.
  std::optional<Vector2d> mating_point;
  /// An online plan that starts this long after its request's epoch waits that long at the
  /// Observation Point, the arm at theta_in, before t0: its phase 0 (checked as the Servicer
  /// manoeuvre's is; CheckWaitAtStart). Only without a mating point; 0: no wait (the table's plans).
  double wait_s = 0.0;
  int interior_points = 1, degree = 4;
};

/// How long a plan that grasps grasp_time_s after its request's epoch waits before its approach
/// starts (the manoeuvre runs on the scenario's clock, shifted to grasp then) [s].
inline double WaitBeforeApproach(const Scenario& scenario, double grasp_time_s) {
  return std::max(0.0, grasp_time_s - scenario.phases.approach - scenario.phases.tracking);
}

struct SimulationOptions {
  double rate_hz = 100.0;            ///< sample rate of the dense check and of trajectory files
  bool include_tracking = true;
  /// Every pair's signed distance in ManeuverSample::pair_distances. False: a pair whose bounding
  /// spheres put it beyond its margin and beyond the sample's least distance is left at +infinity
  /// (SignedDistanceRequest::cull_above_least): the validator's verdicts and figures are the same
  /// for the scenario simulated, at a fraction of the cost. True for a caller that reads each pair's
  /// distance, or validates the record against other margins.
  bool every_pair_distance = false;
  BaseMotionOptions integrator;
  TrackingOptions tracking;
};

struct ManeuverTrajectory {
  std::vector<ManeuverSample> samples;
  Eigen::VectorXd theta_grasp, theta_dot_grasp, theta_2plus;
  BaseStated base_grasp = BaseStated::Zero();   ///< base state at the grasp (end of tracking)
  /// The stabilisation phase's own record (held-Target pairs, gripper wrench, momentum cross-check);
  /// no samples unless ManeuverParameters::p3 was given.
  StabilisationTrajectory stabilisation;
  int approach_steps = 0;            ///< integrator steps of the approach
  /// Phase 0, checked densely (its samples are not in `samples`: they span minutes at rest).
  ServicerManeuverCheck servicer_maneuver;
};

/// The most samples one simulation may hold (about 2.3 kB each, so some 600 MB): the scenario's
/// phase bounds hold one at a time, and their sum at a high --rate would not fit in memory.
constexpr double kMaxManeuverSamples = 250000;

/// Throws std::invalid_argument naming the phases and the rate when a simulation of `scenario` at
/// `rate_hz` (its stabilisation included when `with_stabilisation`) would hold more than
/// kMaxManeuverSamples samples; checked before anything is allocated.
void CheckManeuverSampleCount(const Scenario& scenario, double rate_hz, bool with_stabilisation);

/// Simulates the manoeuvre; throws std::invalid_argument on wrong parameter sizes or, before any
/// work, on too many samples (CheckManeuverSampleCount).
ManeuverTrajectory SimulateManeuver(const Scenario& scenario, const ManeuverParameters& params,
                                    const SimulationOptions& options = SimulationOptions());
/// The stabilisation phase of params.p3 appended to a trajectory SimulateManeuver made without p3 (the
/// same task, p1 and options, tracking included): the same samples SimulateManeuver with p3 gives,
/// without re-simulating the approach and tracking (the online planner validates those first). Throws
/// std::invalid_argument if the trajectory does not end with its tracking phase.
void AppendStabilisation(const Scenario& scenario, const ManeuverParameters& params, const SimulationOptions& options,
                         ManeuverTrajectory* approach_and_tracking);

/// Tolerances of the dense check (documented in docs/validation.md).
struct ValidationTolerances {
  double distance = 1e-5;        ///< signed distance may fall this far below the margin [m]
  double speed = 1e-3;           ///< joint speed may exceed its limit by this [rad/s]
  double position_limit = 1e-6;  ///< joint position may exceed its (reduced) limit by this [rad]
  /// Joint acceleration (rate change between consecutive samples over their spacing) may exceed
  /// Tolerances::joint_acceleration_limit by this [rad/s^2].
  double acceleration = 1e-3;
  double base_rotation_deg = 1e-3;  ///< the base may turn this far past Tolerances::max_base_rotation_deg
  double torque = 1e-6;          ///< a joint torque may exceed the URDF's effort limit by this [N m]
};

struct ValidationReport {
  bool feasible = false;
  bool approach_ok = false, tracking_ok = false;
  bool stabilisation_checked = false, stabilisation_ok = false;
  /// Phase 0: planned when the mating point is not the Observation Point; ok when its speed, box and
  /// collision checks pass (always ok when not planned).
  bool servicer_maneuver_planned = false, servicer_maneuver_ok = true;
  double servicer_maneuver_delta_v = 0.0;      ///< [m/s]
  double servicer_maneuver_least_margin = 0.0; ///< least distance beyond what the sampling needs [m]
  double pregrasp_position_error = 0.0;        ///< [m]
  double pregrasp_orientation_error_deg = 0.0; ///< closing axis vs ring tangent
  double pregrasp_cone_angle_deg = 0.0;        ///< approach axis vs the grasp frame's
  double grasp_position_error = 0.0;           ///< at the grasp time [m]
  double grasp_orientation_error_deg = 0.0;
  double least_distance = 0.0;
  std::string least_distance_pair;
  double max_joint_speed = 0.0;
  /// Largest joint acceleration between consecutive samples, over the whole manoeuvre [rad/s^2].
  double max_joint_acceleration = 0.0;
  /// Largest joint-rate change across a phase boundary (approach/tracking, tracking/stabilisation),
  /// between the last sample of one phase and the first of the next [rad/s].
  double max_boundary_rate_jump = 0.0;
  /// Largest |tau_j| per joint over every sample of every phase (the held Target's load in the
  /// stabilisation) [N m], and the largest |tau_j| / effort_limit_j (joints with a limit only).
  Eigen::VectorXd max_abs_torque;
  double max_torque_ratio = 0.0;
  /// The Servicer base's attitude change from the start of the approach [deg]: at its end, and the
  /// largest over approach and tracking (the free-floating base's reaction to the arm).
  double base_rotation_approach_deg = 0.0;
  double max_base_rotation_deg = 0.0;
  double gamma_margin = 0.0;                   ///< eq. 14 over the checked phases
  double worst_violation = 0.0;                ///< largest violation, in its own unit (0 if none)
  std::vector<std::string> violations;         ///< first few, human-readable, with times
  std::set<FiredCheck> fired;                  ///< every check that failed, with its phase
  std::string BriefReport() const;
};

ValidationReport ValidateTrajectory(const Scenario& scenario, const ManeuverTrajectory& trajectory,
                                    const ValidationTolerances& tol = ValidationTolerances());

/// Gamma_margin (eq. 14): sum over joints of max_t (|theta_i - mid_i| - k half_i), clipped at zero.
double GammaMargin(const Scenario& scenario, const std::vector<ManeuverSample>& samples);

}  // namespace spingrasp
