// Base-motion integration of the free-floating Servicer: for a given joint trajectory, the base pose
// follows from conservation of spatial momentum (zero before the grasp, the Target's after it). The
// base attitude obeys a non-holonomic constraint, so the pose is integrated with Dormand-Prince 4(5)
// at tight tolerance (docs/numerics.md).
//
// Two routes, deliberately separate:
//  * IntegrateBaseMotion: Boost.Odeint's controlled/dense-output dopri5, double precision. The dense
//    validator and `spingrasp simulate` use it, and the optimizer uses it to choose the step sequence.
//  * ReplayBaseMotion<T>: the same Dormand-Prince tableau written out here, on a given (frozen) step
//    sequence, templated on the scalar. With T = AdScalar it yields the exact derivative of the
//    discrete map, so value and gradient belong to one discretisation (what Ipopt's line search and
//    finite-difference checks need). With T = double it reproduces the Odeint run to round-off,
//    which a test checks.
#pragma once

#include <functional>
#include <vector>

#include "planner/dynamics/algorithms.h"
#include "planner/dynamics/autodiff.h"

namespace spingrasp {

/// Base pose state: [p_OB (3); q_OB (w, x, y, z)].
template <typename T> using BaseState = Eigen::Matrix<T, 7, 1>;
using BaseStated = BaseState<double>;

/// Joint angles, rates and accelerations at one instant (size n each).
template <typename T>
struct JointSample {
  VecX<T> q, qd, qdd;
};

/// A joint trajectory: fills the sample at time t (absolute time of the manoeuvre).
template <typename T> using JointTrajectoryFn = std::function<void(double t, JointSample<T>& out)>;

template <typename T>
Pose<T> PoseOfState(const BaseState<T>& x) {
  Vec4<T> q = x.template tail<4>();
  q /= q.norm();
  return Pose<T>(QuatToRotation<T>(q), x.template head<3>());
}

inline BaseStated StateOfPose(const Posed& X) {
  BaseStated x;
  x.head<3>() = X.p;
  x.tail<4>() = RotationToQuat(X.R);
  return x;
}

/// Right-hand side of the base-pose ODE at one instant: base twist from momentum, then pose rates.
/// h_O: system momentum about O's origin in O axes (constant). Also returns V_B if asked.
template <typename T>
BaseState<T> BasePoseRate(const MultibodyModel& model, MultibodyData<T>& data, const JointSample<T>& joints,
                          const BaseState<T>& x, const Vec6<T>& h_O, Vec6<T>* V_B_out = nullptr) {
  CompositeInertia(model, data, joints.q);
  const Pose<T> X_OB = PoseOfState(x);
  const Vec6<T> h_B = X_OB.ApplyInverseForce(h_O);
  const Vec6<T> V_B = BaseTwistFromMomentum(data, joints.qd, h_B);
  if (V_B_out) *V_B_out = V_B;
  BaseState<T> dx;
  dx.template head<3>() = X_OB.R * V_B.template tail<3>();
  // The quaternion is used unnormalised in its own rate so that its norm is an ODE invariant.
  dx.template tail<4>() = QuatDerivative<T>(Vec4<T>(x.template tail<4>()), Vec3<T>(V_B.template head<3>()));
  return dx;
}

/// AdScalar specialisation: the base twist depends on the parameters only through theta, theta_dot and
/// h_B; its derivatives with respect to theta come in closed form (planner/dynamics/
/// base_twist_sensitivity.h), chained with d(theta)/dp, d(theta_dot)/dp and d(h_B)/dp, instead of
/// running the CRBA in AD. Same values and derivatives as the generic template, to round-off.
template <>
BaseState<AdScalar> BasePoseRate<AdScalar>(const MultibodyModel& model, MultibodyData<AdScalar>& data,
                                           const JointSample<AdScalar>& joints, const BaseState<AdScalar>& x,
                                           const Vec6<AdScalar>& h_O, Vec6<AdScalar>* V_B_out);

struct BaseMotionOptions {
  double abs_tolerance = 1e-9;
  double rel_tolerance = 1e-9;
  double initial_step = 1e-2;   ///< [s]
  /// Checks tolerances and step; returns false with a reason.
  bool IsValid(std::string* why) const;
};

/// Result of an Odeint integration.
struct BaseMotionResult {
  std::vector<double> sample_times;     ///< as requested
  std::vector<BaseStated> samples;      ///< base state at each sample time
  std::vector<double> step_times;       ///< accepted step end points, starting with t0
  int rhs_evaluations = 0;
};

enum class SampleMode {
  /// Every sample time is a step end point (segment-wise integration). The optimizer replays this
  /// step sequence.
  kStepToSamples,
  /// Samples come from the dense output between free adaptive steps (validator, simulate).
  kDenseOutput,
};

/// Integrates the base pose from t0 (state x0) while the joints follow `joints`, with constant system
/// momentum h_O (about O's origin, in O axes). sample_times must be sorted and inside [t0, t_end];
/// the integration runs to t_end. Throws std::invalid_argument on bad options or times, and
/// NumericalFailure (planner/dynamics/numerical_failure.h) when the step limit is reached.
BaseMotionResult IntegrateBaseMotion(const MultibodyModel& model, const JointTrajectoryFn<double>& joints,
                                     const BaseStated& x0, const Vector6d& h_O, double t0, double t_end,
                                     const std::vector<double>& sample_times, SampleMode mode,
                                     const BaseMotionOptions& options);

/// Replays Dormand-Prince 5(4) on the given step end points (step_times[0] = start) from x0 and
/// returns the state at every step end point (size = step_times.size()). T = double or AdScalar;
/// x0 and h_O may carry derivatives (non-zero momentum after the grasp depends on the approach).
template <typename T>
std::vector<BaseState<T>> ReplayBaseMotion(const MultibodyModel& model, MultibodyData<T>& data,
                                           const JointTrajectoryFn<T>& joints, const BaseState<T>& x0,
                                           const Vec6<T>& h_O, const std::vector<double>& step_times);

}  // namespace spingrasp
