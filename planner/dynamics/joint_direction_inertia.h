// Configuration terms for AdScalar joint angles whose derivatives are taken with respect to many
// parameters (spline coefficients) but which depend on the n joint angles only: body poses relative
// to the base and the composite inertia are computed once with an n-direction AD scalar and then
// chained with dq/dp. That halves the derivative work against running the composite-rigid-body
// algorithm on the full AdScalar, and it is where the tracking law's exact gradients spend their time.
#pragma once

#include "planner/dynamics/algorithms.h"
#include "planner/dynamics/autodiff.h"

namespace spingrasp {

constexpr int kJointDirections = 8;  ///< >= joints of the arm (7); a multiple of the SIMD width
using JointAd = Eigen::AutoDiffScalar<Eigen::Matrix<double, kJointDirections, 1>>;

/// This thread's JointAd workspace for `model` (ThreadWorkspace<JointAd>).
MultibodyData<JointAd>& JointDirectionWorkspace(const MultibodyModel& model);

/// Same outputs as CompositeInertia(model, data, q) for AdScalar (data.X_parent, data.X_base, data.I_C,
/// data.H_bm, data.H_m), equal to round-off. Throws std::invalid_argument for more than 8 joints.
void CompositeInertiaByJointDirections(const MultibodyModel& model, MultibodyData<AdScalar>& data,
                                       const VecX<AdScalar>& q);

/// ForwardKinematics + CompositeInertia at (X_OB, q): the joint-direction route for AdScalar, the
/// plain algorithms for double.
template <typename T>
void ConfigurationTerms(const MultibodyModel& model, MultibodyData<T>& data, const Pose<T>& X_OB, const VecX<T>& q) {
  if constexpr (std::is_same_v<T, AdScalar>) {
    CompositeInertiaByJointDirections(model, data, q);
  } else {
    CompositeInertia(model, data, q);
  }
  BodyPosesInO(model, data, X_OB);
}

}  // namespace spingrasp
