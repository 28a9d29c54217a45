// Composite inertia in joint directions, chained to the parameter directions (see the header).
#include "planner/dynamics/joint_direction_inertia.h"

#include <stdexcept>

namespace spingrasp {

MultibodyData<JointAd>& JointDirectionWorkspace(const MultibodyModel& model) {
  return ThreadWorkspace<JointAd>(model);
}

namespace {

/// dq/dp as columns: D(:, i) = derivatives of q(i).
struct Chain {
  Eigen::Matrix<double, kMaxAdDirections, kJointDirections> D = Eigen::Matrix<double, kMaxAdDirections, kJointDirections>::Zero();
  AdScalar operator()(const JointAd& v) const { return AdScalar(v.value(), D * v.derivatives()); }
  template <typename In, typename Out>
  void Lift(const In& in, Out& out) const {
    out.resize(in.rows(), in.cols());  // a no-op for fixed sizes
    for (int c = 0; c < in.cols(); ++c)
      for (int r = 0; r < in.rows(); ++r) out(r, c) = (*this)(in(r, c));
  }
  void Lift(const Pose<JointAd>& in, Pose<AdScalar>& out) const {
    Lift(in.R, out.R);
    Lift(in.p, out.p);
  }
};
}  // namespace

void CompositeInertiaByJointDirections(const MultibodyModel& model, MultibodyData<AdScalar>& data,
                                       const VecX<AdScalar>& q) {
  const int n = model.num_joints();
  if (n > kJointDirections)
    throw std::invalid_argument("CompositeInertiaByJointDirections: " + std::to_string(n) + " joints, at most " +
                                std::to_string(kJointDirections));
  CheckJointVector(model, q.size(), "joint angles q");
  MultibodyData<JointAd>& joint_data = JointDirectionWorkspace(model);
  Chain chain;
  VecX<JointAd> qj(n);
  for (int i = 0; i < n; ++i) {
    qj(i) = JointAd(q(i).value(), Eigen::Matrix<double, kJointDirections, 1>::Unit(i));
    chain.D.col(i) = q(i).derivatives();
  }
  CompositeInertia(model, joint_data, qj);
  for (int b = 0; b < model.num_bodies(); ++b) {
    chain.Lift(joint_data.X_parent[b], data.X_parent[b]);
    chain.Lift(joint_data.X_base[b], data.X_base[b]);
  }
  chain.Lift(joint_data.I_C, data.I_C);
  chain.Lift(joint_data.H_bm, data.H_bm);
  chain.Lift(joint_data.H_m, data.H_m);
}

}  // namespace spingrasp
