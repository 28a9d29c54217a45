// Joint trajectories from a JointSplineLayout and its parameters, as the integrator and the problems
// consume them: double samples, or AdScalar samples whose derivatives are d(theta^(k))/dp.
#pragma once

#include "planner/dynamics/autodiff.h"
#include "planner/integration/base_motion.h"
#include "planner/spline/joint_spline_layout.h"

namespace spingrasp {

/// A spline phase that starts at absolute time t_start.
class SplineTrajectory {
 public:
  SplineTrajectory(const JointSplineLayout& layout, const Eigen::VectorXd& p, double t_start)
      : layout_(layout), p_(p), t_start_(t_start), derivs_(layout.num_joints(), 4),
        rows_(4, layout.num_params_per_joint()) {
    if (p.size() != layout.num_params())
      throw std::invalid_argument("SplineTrajectory: parameter vector has size " + std::to_string(p.size()) +
                                  ", layout needs " + std::to_string(layout.num_params()));
  }
  double t_start() const { return t_start_; }
  double t_end() const { return t_start_ + layout_.spline().duration(); }
  const JointSplineLayout& layout() const { return layout_; }
  const Eigen::VectorXd& parameters() const { return p_; }

  /// theta, theta_dot, theta_ddot at absolute time t.
  void Sample(double t, JointSample<double>& s) {
    layout_.Evaluate(p_, Local(t), derivs_);
    s.q = derivs_.col(0);
    s.qd = derivs_.col(1);
    s.qdd = derivs_.col(2);
  }
  /// Jerk (third derivative) at t.
  Eigen::VectorXd Jerk(double t) {
    layout_.Evaluate(p_, Local(t), derivs_);
    return derivs_.col(3);
  }
  /// The same, with derivatives with respect to p (n_dirs >= num_params directions; parameter j is
  /// direction offset + j).
  void Sample(double t, JointSample<AdScalar>& s, int n_dirs, int offset = 0) {
    const double tl = Local(t);
    layout_.Evaluate(p_, tl, derivs_);
    layout_.ParameterRows(tl, rows_);
    const int nj = layout_.num_joints(), npj = layout_.num_params_per_joint();
    s.q.resize(nj);
    s.qd.resize(nj);
    s.qdd.resize(nj);
    for (int j = 0; j < nj; ++j) {
      for (int k = 0; k < 3; ++k) {
        CheckAdDirections(n_dirs);
        AdDerivatives d = AdZeroDerivatives();
        d.segment(offset + layout_.ParameterOffset(j), npj) = rows_.row(k).transpose();
        AdScalar v(derivs_(j, k), d);
        (k == 0 ? s.q : k == 1 ? s.qd : s.qdd)(j) = v;
      }
    }
  }
  JointTrajectoryFn<double> AsFunction() {
    return [this](double t, JointSample<double>& s) { Sample(t, s); };
  }
  JointTrajectoryFn<AdScalar> AsAdFunction(int n_dirs, int offset = 0) {
    return [this, n_dirs, offset](double t, JointSample<AdScalar>& s) { Sample(t, s, n_dirs, offset); };
  }

 private:
  double Local(double t) const {
    const double T = layout_.spline().duration();
    return std::min(std::max(t - t_start_, 0.0), T);
  }
  const JointSplineLayout& layout_;
  Eigen::VectorXd p_;
  double t_start_;
  Eigen::MatrixXd derivs_, rows_;
};

}  // namespace spingrasp
