// The tracking phase (phase 2): from the end of the approach the end-effector
// follows the moving grasp frame and homes the pre-grasp offset d_pre to zero over t_f2, by
// free-floating inverse kinematics with the generalised Jacobian (zero momentum before the grasp):
//   qd = J*^T (J* J*^T + lambda^2 I)^-1 (V_des + K sat(e)) + (I - J*^+ J*) k_0 (theta_mid - theta) / half^2
// The approach ends at rest (paper eq. 6) while the grasp frame moves, so the desired tool motion
// blends, over phases.tracking_ramp, from the tool's pose at rest to following the grasp frame: a
// quintic sigma(t) carries the desired pose from the start pose to the following one (position
// interpolated, rotation about the Target's fixed spin axis by sigma times the angle the grasp frame
// has turned) and the desired twist is that blend's exact derivative. The rates, accelerations and
// jerks then start at zero, and the tool has no lag to make up by feedback after the blend (fading the
// rates themselves in, as before, left a lag that the saturated feedback closed in a burst of up to
// 1 rad/s and 4 rad/s^2). The null-space pull is faded in by the same sigma.
// Damped least squares with a constant lambda keeps the law smooth, so the approach NLP can
// differentiate through it (TrackingJointRates is templated: double and AdScalar). The approach NLP
// integrates it with fixed-step RK4 at its tracking via points; the validator with adaptive
// Dormand-Prince (SimulateTracking): two integrators, one law.
// Propagated a further tracking_extension past the grasp to give theta_2+, the stabilisation's end
// configuration.
#pragma once

#include <string>

#include <vector>

#include "planner/dynamics/algorithms.h"
#include "planner/integration/base_motion.h"
#include "planner/model/scenario.h"
#include "planner/target/target_motion.h"

namespace spingrasp {

struct TrackingOptions {
  double position_gain = 5.0;     ///< K [1/s] on the pose error
  double null_space_gain = 0.2;   ///< k_0 [1/s], pull towards mid-range in the null space
  double damping = 0.03;          ///< lambda of the damped least squares
  /// The pose error fed back is saturated smoothly at this size (e / (1 + |e| / e_max)), so that a
  /// motion that cannot follow (near a singularity, far from the pre-grasp) keeps bounded rates and
  /// the optimizer sees finite, smooth constraint values to work with.
  double error_saturation = 0.05;
  BaseMotionOptions integrator;   ///< validator's adaptive integration
  /// false with the reason in *why (if given): a negative or non-finite gain or damping, a saturation
  /// that is not positive, an invalid integrator.
  bool IsValid(std::string* why) const;
};

/// Desired tool pose relative to the grasp frame: the orientation at the start of tracking is kept,
/// the offset along z_E shrinks smoothly (quintic) from its start value to 0 over the duration.
template <typename T>
struct TrackingReference {
  Mat3<T> R_GE0;           ///< tool orientation in G at the start of tracking
  Pose<T> X_OE0;           ///< tool pose in O at the start of tracking (at rest): where the blend begins
  double t_start = 0.0, duration = 0.0;
  T d_pre;                 ///< start offset along z_E [m]
  /// false: the tool follows the grasp frame from t_start, without the blend from rest (the law at
  /// full rate; stage 1's rows bound those rates).
  bool fade_in = true;
  Vec3<T> p_GE(double t) const;   ///< desired tool position in G at t
  Vec3<T> v_GE(double t) const;   ///< its rate, in G axes
};

/// Joint rates of the tracking law at joints q and base state xb at time t (also V_B, if asked).
/// t_grasp: after it the offset stays at zero. `target_shift`, when given, is added to t where the
/// Target's motion is read (its grasp frame at t + shift): the online NLP's grasp-time variable, an
/// AD variable there so that the rates carry its derivatives.
template <typename T>
VecX<T> TrackingJointRates(const Scenario& scenario, const TargetMotion& target, const TrackingReference<T>& ref,
                           const TrackingOptions& options, MultibodyData<T>& data, const VecX<T>& q,
                           const BaseState<T>& xb, double t, Vec6<T>* V_B = nullptr, const T* target_shift = nullptr);

/// Reference of a tracking phase that starts at t_start with the tool at X_OE (pose in O); the
/// Target's grasp frame read at t_start + *target_shift when given (as above).
template <typename T>
TrackingReference<T> MakeTrackingReference(const Scenario& scenario, const TargetMotion& target, const Pose<T>& X_OE,
                                           double t_start, const T* target_shift = nullptr);

/// The Target's grasp frame at t, or at t + *shift (an AD variable's derivatives carried through).
template <typename T>
Pose<T> GraspFrameAt(const TargetMotion& target, double t, const T* shift) {
  if (shift == nullptr) return target.GraspFramePose(t).template Cast<T>();
  return target.GraspFramePose(T(T(t) + *shift));
}

struct TrackingSample {
  double t = 0.0;
  Eigen::VectorXd q, qd;   ///< joints and rates
  BaseStated base;          ///< base pose state
};

struct TrackingResult {
  std::vector<TrackingSample> samples;  ///< at the requested times
  Eigen::VectorXd theta_grasp, theta_dot_grasp;  ///< at the grasp time t_f1 + t_f2
  BaseStated base_grasp;
  Eigen::VectorXd theta_2plus;          ///< at t_f1 + t_f2 + extension
};

/// Runs the tracking phase (adaptive Dormand-Prince) from theta1 (joints at rest at the end of the
/// approach) and base state base1 at t0 + t_f1. sample_times: sorted, inside the phase and its extension.
/// Throws NumericalFailure when the integration reaches its step limit.
TrackingResult SimulateTracking(const Scenario& scenario, const TargetMotion& target, const Eigen::VectorXd& theta1,
                                const BaseStated& base1, const std::vector<double>& sample_times,
                                const TrackingOptions& options = TrackingOptions());

}  // namespace spingrasp
