// Pre-grasp inverse kinematics for initial guesses (damped least squares, fixed base).
#include "planner/search/initial_guess.h"

#include <Eigen/Cholesky>

#include "planner/dynamics/algorithms.h"

namespace spingrasp {

PreGraspIkResult ProjectOntoPreGrasp(const Scenario& scenario, const TargetMotion& target,
                                     const Eigen::VectorXd& theta_seed, int max_iterations) {
  const MultibodyModel& robot = scenario.robot;
  const int n = robot.num_joints(), tool = scenario.gripper.tool_frame;
  const double t1 = scenario.phases.t0 + scenario.phases.approach, d = scenario.gripper.d_pre;
  const Posed X_OG = target.GraspFramePose(t1);
  const Eigen::VectorXd lo = robot.LowerLimits(), hi = robot.UpperLimits();
  const Eigen::VectorXd mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  const double f = scenario.tolerances.approach_range_fraction;
  MultibodyData<double> data(robot);
  PreGraspIkResult r;
  r.theta = theta_seed;
  Eigen::Matrix<double, 5, 1> e;
  Eigen::Matrix<double, 5, Eigen::Dynamic> J(5, n);
  auto evaluate = [&](const Eigen::VectorXd& q) {
    ForwardKinematics(robot, data, Posed::Identity(), q);
    const Posed X_OE = FramePose(robot, data, tool);
    const Vector3d z_E = X_OE.R.col(2), x_E = X_OE.R.col(0);
    e.head<3>() = X_OE.p + d * z_E - X_OG.p;
    e(3) = x_E.dot(X_OG.R.col(1));
    e(4) = x_E.dot(X_OG.R.col(2));
    const Eigen::MatrixXd Jf = FrameJacobian(robot, data, tool).rightCols(n);
    J.topRows<3>() = Jf.bottomRows<3>() - d * Skew<double>(z_E) * Jf.topRows<3>();
    J.row(3) = x_E.cross(Vector3d(X_OG.R.col(1))).transpose() * Jf.topRows<3>();
    J.row(4) = x_E.cross(Vector3d(X_OG.R.col(2))).transpose() * Jf.topRows<3>();
  };
  for (r.iterations = 0; r.iterations < max_iterations; ++r.iterations) {
    evaluate(r.theta);
    if (e.norm() < 1e-6) break;
    const double lambda2 = 1e-3;
    const Eigen::Matrix<double, 5, 5> JJt = J * J.transpose() + lambda2 * Eigen::Matrix<double, 5, 5>::Identity();
    Eigen::VectorXd step = -J.transpose() * JJt.ldlt().solve(e);
    const double norm = step.norm();
    if (norm > 0.3) step *= 0.3 / norm;  // trust region [rad]
    r.theta = (r.theta + step).cwiseMax(mid - f * half).cwiseMin(mid + f * half);
  }
  evaluate(r.theta);
  r.residual = e.norm();
  return r;
}

}  // namespace spingrasp
