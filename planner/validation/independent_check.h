// A second, independent verdict on a manoeuvre: every re-check of a plan (`spingrasp-plan --recheck`,
// `spingrasp-evaluate --recheck`, the tests) runs this, not the dense validator that declared the
// plan feasible. It has its own re-simulation and its own constraint evaluation, and shares with
// SimulateManeuver + ValidateTrajectory only the definitions of the plan (the spline layouts' map
// from parameters to control points, the tracking law, the Target's motion, the compound model's
// inertia and its start state) and the multibody primitives (kinematics, RNEA, composite inertia).
//
// Different from the dense validator's route:
//  - joint splines: de Boor's recursion on the control points (de_boor.h) instead of basis-function
//    values times control points;
//  - base motion: second-order forward dynamics (state: base pose and twist, base acceleration from the
//    floating-base inverse dynamics; momentum only enters through the initial twist) in the approach and
//    the stabilisation, where the validator integrates the first-order momentum equation; the drift
//    of the momentum this route does not impose is checked;
//  - integrator: fixed-step classical RK4 (default 1 ms, quaternion renormalised each step) instead of
//    adaptive Dormand-Prince with dense output, for all three phases;
//  - signed distances: projections and support functions (support_distance.h) instead of closed-form
//    segment distances and separating axes, on the same boxes and capsules, every pair of the
//    scenario and every held-Target pair of the stabilisation;
//  - joint torques: from this route's own base twist and joint accelerations (the tracking law's by
//    central differences of its rates along this route's integration), the held Target's load in the
//    stabilisation, against the URDF's effort limits;
//  - phase 0 (the Servicer manoeuvre to a mating point, or an online plan's wait at the Observation
//    Point, ManeuverParameters::wait_s): the box, the peak speed measured from the sampled positions,
//    and every (robot body, Target body) distance at the validator's sampling bound;
//  - gripper wrench: the held Target's rate of momentum from differences of its pose along this route
//    (1 ms apart), where the validator takes it from the compound's inverse dynamics;
//  - constraints evaluated here from the re-simulated states (limits as ranges from the URDF bounds,
//    angles by acos and rotation-matrix traces).
// The compound model's twist at the grasp (from the conserved momentum) is the one start value taken
// from the shared compound dynamics.
#pragma once

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "planner/validation/maneuver.h"

namespace spingrasp {

struct IndependentCheckOptions {
  double rate_hz = 100.0;     ///< constraint samples (the validator's rate: the same sampled bounds)
  double step = 1e-3;         ///< RK4 step upper bound [s]; sample spacings are split evenly
  TrackingOptions tracking;   ///< the tracking law's gains (those the plan was made with)
  ValidationTolerances tolerances;
  StabilisationTolerances stabilisation_tolerances;
  bool record_joints = false; ///< keep (t, theta) of every sample in IndependentReport::joints
  bool IsValid(std::string* why) const;
};

struct IndependentReport {
  bool feasible = false;
  bool approach_ok = false, tracking_ok = false;
  bool stabilisation_checked = false, stabilisation_ok = false;
  bool servicer_maneuver_planned = false, servicer_maneuver_ok = true;
  double servicer_peak_speed = 0.0;         ///< from the sampled positions [m/s]
  double servicer_least_margin = 0.0;       ///< least (distance - required) over phase 0 [m]
  double pregrasp_position_error = 0.0, pregrasp_closing_deg = 0.0, pregrasp_cone_deg = 0.0;
  double grasp_position_error = 0.0, grasp_closing_deg = 0.0;
  double max_joint_speed = 0.0, max_joint_acceleration = 0.0, max_boundary_rate_jump = 0.0;
  Eigen::VectorXd max_abs_torque;           ///< per joint over every phase [N m]
  double max_torque_ratio = 0.0;            ///< largest |tau_j| / effort_limit_j
  double least_slack = 0.0;                 ///< least (distance - margin) over every checked pair [m]
  std::string least_slack_pair;
  double max_base_rotation_deg = 0.0;       ///< over approach and tracking
  double max_force = 0.0, max_torque = 0.0; ///< gripper wrench in the stabilisation
  double end_speed = 0.0, end_position_error = 0.0;
  /// This route's momentum drift (it does not impose momentum): max |h(t) - h(t_start)| over
  /// |h(t_start)| + max |H_bm theta_dot|, in the approach and in the stabilisation.
  double momentum_drift_approach = 0.0, momentum_drift_stabilisation = 0.0;
  double gamma_margin = 0.0;
  int samples = 0;
  /// Exact distances computed (pairs that cannot matter are culled by bounding spheres), those whose
  /// bounds did not meet (their lower bound is used), and the largest such gap between the bounds [m].
  int distance_queries = 0, distances_unconverged = 0;
  double worst_distance_bound_gap = 0.0;
  /// Every violation's phase ("approach", "tracking", "stabilisation") and text; first 8 kept per check kind.
  std::vector<std::string> violations;
  std::set<FiredCheck> fired;               ///< every check that failed, with its phase
  std::vector<std::pair<double, Eigen::VectorXd>> joints;  ///< (t, theta) when record_joints
  std::string BriefReport() const;
};

/// Re-simulates the manoeuvre of `params` and checks it. Throws std::invalid_argument on parameter
/// sizes that do not fit the scenario or invalid options.
IndependentReport IndependentCheck(const Scenario& scenario, const ManeuverParameters& params,
                                   const IndependentCheckOptions& options = IndependentCheckOptions());

}  // namespace spingrasp
