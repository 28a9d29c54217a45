// Pre-grasp inverse kinematics for initial guesses (damped least squares, base held at a given pose).
#include "planner/search/initial_guess.h"

#include <random>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "planner/dynamics/algorithms.h"
#include "planner/problem/servicer_maneuver.h"

namespace spingrasp {

PreGraspIkResult ProjectOntoPreGrasp(const Scenario& scenario, const TargetMotion& target,
                                     const Eigen::VectorXd& theta_seed, int max_iterations,
                                     const Posed& X_OB) {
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
    ForwardKinematics(robot, data, X_OB, q);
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

ApproachStartGuess MakeApproachStartGuess(const Scenario& scenario, ApproachProblem& approach, std::uint64_t seed,
                                          bool project, int base_aware_passes) {
  std::mt19937_64 rng(seed);
  const Eigen::VectorXd lo = scenario.robot.LowerLimits(), hi = scenario.robot.UpperLimits();
  const double f = scenario.tolerances.approach_range_fraction;
  ApproachStartGuess guess;
  guess.theta.resize(lo.size());
  for (int j = 0; j < guess.theta.size(); ++j) {
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
    const double mid = 0.5 * (lo(j) + hi(j)), half = 0.5 * (hi(j) - lo(j));
    guess.theta(j) = mid + f * half * (2.0 * u - 1.0);
  }
  // A free mating point is drawn after the joints (paper III-B: uniformly between its bounds), so the
  // joints' draw of a seed is the same with the mating point on or off.
  const ServicerManeuverSpec& maneuver = scenario.servicer_maneuver;
  Vector2d mating_point = maneuver.observation_point;
  if (approach.free_mating_point()) {
    for (int i = 0; i < 2; ++i) {
      const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
      mating_point(i) = maneuver.lower(i) + u * (maneuver.upper(i) - maneuver.lower(i));
    }
  } else {
    mating_point = approach.MatingPointOf(approach.StraightLineTo(guess.theta));
  }
  const Posed X_OB0(Matrix3d::Identity(), PositionOfMatingPoint(mating_point));
  Eigen::VectorXd xl, xu;
  approach.VariableBounds(&xl, &xu);
  NlpEvaluation eval;
  auto straight_line = [&] {
    guess.x = approach.StraightLineTo(guess.theta, mating_point).cwiseMax(xl).cwiseMin(xu);
    if (!approach.Evaluate(guess.x, false, &eval))
      throw std::runtime_error("MakeApproachStartGuess: the straight-line guess does not evaluate");
  };
  if (project) guess.theta = ProjectOntoPreGrasp(scenario, approach.target_motion(), guess.theta, 100, X_OB0).theta;
  straight_line();
  for (int pass = 0; project && pass < base_aware_passes; ++pass) {
    guess.theta = ProjectOntoPreGrasp(scenario, approach.target_motion(), guess.theta, 100,
                                      approach.last_diagnostics().X_OB_final)
                      .theta;
    straight_line();
  }
  guess.residual = eval.g.head<5>().norm();
  return guess;
}

}  // namespace spingrasp
