// A second, independent verdict on a manoeuvre, for re-checks (tests, `spingrasp-plan --recheck`):
// its own re-simulation and its own constraint evaluation, sharing with SimulateManeuver +
// ValidateTrajectory only the definitions of the plan (spline layouts, the tracking law, the Target's
// motion, the compound model) and the primitives (kinematics, RNEA, closed-form signed distances).
//
// Different from the dense validator's route:
//  - base motion: second-order forward dynamics (state: base pose and twist, base acceleration from the
//    floating-base inverse dynamics; momentum only enters through the initial twist) in the approach and
//    the stabilisation, where the validator integrates the first-order momentum equation;
//  - integrator: fixed-step classical RK4 (default 1 ms, quaternion renormalised each step) instead of
//    adaptive Dormand-Prince with dense output, for all three phases;
//  - constraints: evaluated here from the re-simulated states (limits as ranges from the URDF bounds,
//    angles by acos and rotation-matrix traces, every pair against its margin, phase attribution by
//    sample), not from ManeuverSample records.
// Not re-checked here: phase 0 (the Servicer manoeuvre to a mating point; the approach does start at
// the mating point) and the momentum cross-checks that are specific to the validator's route.
#pragma once

#include <string>
#include <vector>

#include "planner/validation/maneuver.h"

namespace spingrasp {

struct IndependentCheckOptions {
  double rate_hz = 100.0;     ///< constraint samples (the validator's rate: the same sampled bounds)
  double step = 1e-3;         ///< RK4 step upper bound [s]; sample spacings are split evenly
  TrackingOptions tracking;   ///< the tracking law's gains (those the plan was made with)
  ValidationTolerances tolerances;
  StabilisationTolerances stabilisation_tolerances;
  bool IsValid(std::string* why) const;
};

struct IndependentReport {
  bool feasible = false;
  bool approach_ok = false, tracking_ok = false;
  bool stabilisation_checked = false, stabilisation_ok = false;
  double pregrasp_position_error = 0.0, pregrasp_closing_deg = 0.0, pregrasp_cone_deg = 0.0;
  double grasp_position_error = 0.0, grasp_closing_deg = 0.0;
  double max_joint_speed = 0.0, max_joint_acceleration = 0.0, max_boundary_rate_jump = 0.0;
  double least_slack = 0.0;                 ///< least (distance - margin) over every checked pair [m]
  std::string least_slack_pair;
  double max_base_rotation_deg = 0.0;       ///< over approach and tracking
  double max_force = 0.0, max_torque = 0.0; ///< gripper wrench in the stabilisation
  double end_speed = 0.0, end_position_error = 0.0;
  double gamma_margin = 0.0;
  int samples = 0;
  /// Every violation's phase ("approach", "tracking", "stabilisation") and text; first 8 kept per check kind.
  std::vector<std::string> violations;
  std::string BriefReport() const;
};

/// Re-simulates the manoeuvre of `params` and checks it. Throws std::invalid_argument on parameter
/// sizes that do not fit the scenario or invalid options.
IndependentReport IndependentCheck(const Scenario& scenario, const ManeuverParameters& params,
                                   const IndependentCheckOptions& options = IndependentCheckOptions());

}  // namespace spingrasp
