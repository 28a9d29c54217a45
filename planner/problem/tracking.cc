// Tracking-phase inverse kinematics, integrated with Odeint's dopri5 on [theta; base pose].
#include "planner/problem/tracking.h"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include <Eigen/SVD>
#include <boost/numeric/odeint.hpp>
#include <boost/numeric/odeint/external/eigen/eigen.hpp>

#include "planner/dynamics/algorithms.h"

namespace spingrasp {

namespace {
double Quintic(double s) { return s <= 0 ? 0 : s >= 1 ? 1 : s * s * s * (10 - 15 * s + 6 * s * s); }
double QuinticRate(double s) { return s <= 0 || s >= 1 ? 0 : 30 * s * s * (1 - s) * (1 - s); }
}  // namespace

Posed TrackingReference::X_GE(double t) const {
  const double s = Quintic((t - t_start) / duration);
  const Vector3d z_E_in_G = X_GE0.R.col(2);
  return Posed(X_GE0.R, -d_pre * (1.0 - s) * z_E_in_G);
}

Vector6d TrackingReference::V_GE(double t) const {
  const double rate = QuinticRate((t - t_start) / duration) / duration;
  Vector6d V = Vector6d::Zero();
  V.tail<3>() = d_pre * rate * X_GE0.R.col(2);
  return V;
}

TrackingResult SimulateTracking(const Scenario& scenario, const TargetMotion& target, const Eigen::VectorXd& theta1,
                                const BaseStated& base1, const std::vector<double>& sample_times,
                                const TrackingOptions& options) {
  namespace odeint = boost::numeric::odeint;
  const MultibodyModel& robot = scenario.robot;
  const int n = robot.num_joints();
  if (theta1.size() != n) throw std::invalid_argument("SimulateTracking: theta1 has wrong size");
  const double t_start = scenario.phases.t0 + scenario.phases.approach;
  const double t_grasp = t_start + scenario.phases.tracking;
  const double t_end = t_grasp + scenario.phases.tracking_extension;
  const int tool = scenario.gripper.tool_frame;

  MultibodyData<double> data(robot);
  ForwardKinematics(robot, data, PoseOfState<double>(base1), theta1);
  TrackingReference ref;
  ref.X_GE0 = target.GraspFramePose(t_start).Inverse() * FramePose(robot, data, tool);
  ref.t_start = t_start;
  ref.duration = scenario.phases.tracking;
  ref.d_pre = scenario.gripper.d_pre;
  const Eigen::VectorXd lo = robot.LowerLimits(), hi = robot.UpperLimits();
  const Eigen::VectorXd mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);

  TrackingResult result;
  using State = Eigen::Matrix<double, Eigen::Dynamic, 1>;
  // Joint rates of the IK law at state y = [theta; base state].
  auto joint_rates = [&](const State& y, double t, Vector6d* V_B) {
    const Eigen::VectorXd q = y.head(n);
    const BaseStated xb = y.tail<7>();
    const Posed X_OB = PoseOfState<double>(xb);
    ForwardKinematics(robot, data, X_OB, q);
    CompositeInertia(robot, data, q);
    const Eigen::MatrixXd J = GeneralisedJacobian(robot, data, tool);
    const Posed X_OE = FramePose(robot, data, tool);
    const double tr = std::min(t, t_grasp);  // after the grasp the offset stays at zero
    const Posed X_OG = target.GraspFramePose(t);
    const Posed X_des = X_OG * ref.X_GE(tr);
    const Vector6d V_G = target.GraspFrameTwist(t);
    Vector6d V_des;
    V_des.head<3>() = V_G.head<3>();
    V_des.tail<3>() = V_G.tail<3>() + V_G.head<3>().cross(X_des.p - X_OG.p) +
                      (t < t_grasp ? Vector3d(X_OG.R * ref.V_GE(tr).tail<3>()) : Vector3d::Zero());
    Vector6d err;
    err.head<3>() = LogSO3(X_des.R * X_OE.R.transpose());
    err.tail<3>() = X_des.p - X_OE.p;
    const Vector6d v = V_des + options.position_gain * err;
    if (std::getenv("SPINGRASP_DEBUG_TRACKING"))
      fprintf(stderr, "t=%.3f err_rot=%.5f err_pos=%.5f vdes=%.4f\n", t, err.head<3>().norm(), err.tail<3>().norm(), V_des.norm());
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const double smin = svd.singularValues()(5);
    double lambda = 0.0;
    if (smin < options.damping_threshold) {
      const double r = smin / options.damping_threshold;
      lambda = options.max_damping * std::sqrt(1.0 - r * r);
    }
    result.max_singular_damping = std::max(result.max_singular_damping, lambda);
    const Eigen::MatrixXd JJt = J * J.transpose() + lambda * lambda * Eigen::MatrixXd::Identity(6, 6);
    const Eigen::MatrixXd Jpinv = J.transpose() * JJt.ldlt().solve(Eigen::MatrixXd::Identity(6, 6));
    const Eigen::VectorXd toward_mid = options.null_space_gain * (mid - q).cwiseQuotient(half.cwiseProduct(half));
    Eigen::VectorXd qd = Jpinv * v + (Eigen::MatrixXd::Identity(n, n) - Jpinv * J) * toward_mid;
    if (V_B) *V_B = BaseTwistFromMomentum(data, qd, Vector6d::Zero());
    return qd;
  };
  auto rhs = [&](const State& y, State& dy, double t) {
    dy.resize(n + 7);
    Vector6d V_B;
    dy.head(n) = joint_rates(y, t, &V_B);
    const BaseStated xb = y.tail<7>();
    const Posed X_OB = PoseOfState<double>(xb);
    dy.segment<3>(n) = X_OB.R * V_B.tail<3>();
    dy.tail<4>() = QuatDerivative<double>(Eigen::Vector4d(xb.tail<4>()), Vector3d(V_B.head<3>()));
  };

  State y(n + 7);
  y << theta1, base1;
  std::vector<double> times = sample_times;
  times.push_back(t_grasp);
  times.push_back(t_end);
  std::sort(times.begin(), times.end());
  for (double t : times)
    if (t < t_start - 1e-12 || t > t_end + 1e-12)
      throw std::invalid_argument("SimulateTracking: sample time " + std::to_string(t) + " outside the tracking phase");
  using Stepper = odeint::runge_kutta_dopri5<State, double, State, double, odeint::vector_space_algebra>;
  auto stepper = odeint::make_dense_output(options.integrator.abs_tolerance, options.integrator.rel_tolerance, Stepper());
  auto record = [&](const State& s, double t) {
    TrackingSample ts;
    ts.t = t;
    ts.q = s.head(n);
    ts.base = s.tail<7>();
    ts.qd = joint_rates(s, t, nullptr);
    if (std::abs(t - t_grasp) < 1e-12) {
      result.theta_grasp = ts.q;
      result.theta_dot_grasp = ts.qd;
      result.base_grasp = ts.base;
    }
    if (std::abs(t - t_end) < 1e-12) result.theta_2plus = ts.q;
    return ts;
  };
  std::vector<TrackingSample> all;
  odeint::integrate_times(stepper, rhs, y, times.begin(), times.end(), 1e-3,
                          [&](const State& s, double t) { all.push_back(record(s, t)); });
  // Keep only the samples that were asked for (times also holds the grasp and end instants).
  for (double t : sample_times)
    for (const TrackingSample& s : all)
      if (s.t == t) {
        result.samples.push_back(s);
        break;
      }
  return result;
}

}  // namespace spingrasp
