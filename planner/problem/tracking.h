// The tracking phase (DESIGN section 1, phase 2): from the end of the approach the end-effector
// follows the moving grasp frame and homes the pre-grasp offset d_pre to zero over t_f2, by
// free-floating inverse kinematics with the generalised Jacobian (zero momentum), damped near
// singularities, redundancy resolved towards mid-range joints. Propagated a further
// tracking_extension past the grasp to give theta_2+, the stabilisation's end configuration.
#pragma once

#include <vector>

#include "planner/integration/base_motion.h"
#include "planner/model/scenario.h"
#include "planner/target/target_motion.h"

namespace spingrasp {

struct TrackingOptions {
  double position_gain = 5.0;       ///< [1/s] feedback on the pose error
  double null_space_gain = 0.2;     ///< [1/s] pull towards mid-range in the null space
  double damping_threshold = 0.05;  ///< smallest singular value below which damping starts
  double max_damping = 0.05;        ///< damping factor at a singularity
  BaseMotionOptions integrator;
};

/// One sample of the tracking phase.
struct TrackingSample {
  double t = 0.0;
  Eigen::VectorXd q, qd;   ///< joints and rates
  BaseStated base;          ///< base pose state
};

struct TrackingResult {
  std::vector<TrackingSample> samples;  ///< at the requested times
  Eigen::VectorXd theta_grasp, theta_dot_grasp;  ///< at the grasp time t_f1 + t_f2
  BaseStated base_grasp;
  Eigen::VectorXd theta_2plus;                    ///< at t_f1 + t_f2 + extension
  double max_singular_damping = 0.0;              ///< largest damping used (0: never near a singularity)
};

/// The desired tool pose relative to the grasp frame during tracking: the orientation at the end of
/// the approach is kept, the offset along z_E shrinks smoothly (quintic) from d_pre to 0 over t_f2.
struct TrackingReference {
  Posed X_GE0;        ///< tool pose in the grasp frame at the start of tracking
  double t_start = 0.0, duration = 0.0, d_pre = 0.0;
  Posed X_GE(double t) const;          ///< desired tool pose in G at time t
  Vector6d V_GE(double t) const;       ///< its rate, [0; d p_GE / dt] in G axes
};

/// Runs the tracking phase from theta1 (joints at rest at the end of the approach) and base state
/// base1 at t_start = t0 + t_f1. sample_times must be sorted inside [t_start, t_start + t_f2 + ext].
TrackingResult SimulateTracking(const Scenario& scenario, const TargetMotion& target, const Eigen::VectorXd& theta1,
                                const BaseStated& base1, const std::vector<double>& sample_times,
                                const TrackingOptions& options = TrackingOptions());

}  // namespace spingrasp
