// The signs of the moving Target as the tracking law sees it, at both spin signs, against independent
// finite differences:
// - the tool's twist that the law's rates produce (joints at the law's rates, the base at the twist
//   that keeps the momentum zero, BasePoseRate, not the law's own base reaction) against the central
//   difference of the desired tool pose, a pose rigidly carried by the predicted grasp frame;
// - the Target's spin: right-handed about the major axis, its rate's sign the key's.
// A sign slip in the law's feed-forward (the grasp frame's twist, the offset's lever arm) makes the tool
// move against the grasp frame: the relative error is then about 2, not a few percent.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "planner/dynamics/algorithms.h"
#include "planner/integration/base_motion.h"
#include "planner/model/scenario.h"
#include "planner/problem/grasp_task.h"
#include "planner/problem/tracking.h"
#include "planner/search/initial_guess.h"
#include "planner/target/target_orientation.h"

namespace spingrasp {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

const Scenario& Reference() {
  static const Scenario s =
      LoadScenario(std::string(std::getenv("SPINGRASP_SOURCE_DIR")) + "/scenarios/reference/scenario.yaml");
  return s;
}

// The tool's twist [omega; v] (O axes, v of the tool point) by central differences over +-h of the
// joints moving at qd and the base at V_B (body axes), from q and the base pose X_OB.
Vector6d ToolTwistByDifferences(const Scenario& s, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Posed& X_OB,
                                const Vector6d& V_B, double h) {
  MultibodyData<double> data(s.robot);
  auto tool_at = [&](double dt) {
    const Posed X(X_OB.R * Eigen::AngleAxisd(dt * V_B.head<3>().norm(),
                                             V_B.head<3>().norm() > 0 ? Vector3d(V_B.head<3>().normalized())
                                                                      : Vector3d::UnitX())
                              .toRotationMatrix(),
                  X_OB.p + dt * (X_OB.R * V_B.tail<3>()));
    ForwardKinematics(s.robot, data, X, Eigen::VectorXd(q + dt * qd));
    return FramePose(s.robot, data, s.gripper.tool_frame);
  };
  const Posed a = tool_at(-h), b = tool_at(h);
  Vector6d V;
  V.head<3>() = LogSO3(b.R * a.R.transpose()) / (2 * h);
  V.tail<3>() = (b.p - a.p) / (2 * h);
  return V;
}

class TrackingSignTest : public ::testing::TestWithParam<std::tuple<double, double, double, double>> {};

// The tool on its desired pose (the pre-grasp, offset d_pre along z_E, no blend): the law's rates move
// it with the grasp frame.
TEST_P(TrackingSignTest, TheLawsRatesMoveTheToolWithThePredictedGraspFrame) {
  const auto [phi1, phi2, phi3, spin] = GetParam();
  const Scenario& s = Reference();
  const GraspTask task = GraspTask::FromDegrees(phi1, phi2, phi3, spin);
  const TargetMotion target = MakeTargetMotion(s, task);
  const double t1 = s.phases.t0 + s.phases.approach;
  const Posed X_OB = Posed::Identity();
  const PreGraspIkResult ik = ProjectOntoPreGrasp(s, target, s.theta_in, 200, X_OB);
  ASSERT_LT(ik.residual, 1e-6) << "the test's premise: the tool on the pre-grasp pose";
  MultibodyData<double> data(s.robot);
  ForwardKinematics(s.robot, data, X_OB, ik.theta);
  const Posed X_OE = FramePose(s.robot, data, s.gripper.tool_frame);
  TrackingReference<double> ref = MakeTrackingReference(s, target, X_OE, t1);
  ref.fade_in = false;  // following the grasp frame from t1 on: the desired pose is X_OG(t) X_GE(t)
  ASSERT_NEAR(ref.d_pre, s.gripper.d_pre, 1e-5);
  const Eigen::VectorXd qd =
      TrackingJointRates<double>(s, target, ref, TrackingOptions(), data, ik.theta, StateOfPose(X_OB), t1);
  // The base's twist from zero momentum, by the base integration's own route.
  JointSample<double> js{ik.theta, qd, Eigen::VectorXd::Zero(qd.size())};
  Vector6d V_B;
  BasePoseRate<double>(s.robot, data, js, StateOfPose(X_OB), Vector6d::Zero(), &V_B);
  const double h = 1e-5;
  const Vector6d V_tool = ToolTwistByDifferences(s, ik.theta, qd, X_OB, V_B, h);
  // The desired pose: the tool's pose in G at t1 with the offset homing (quintic, zero rate at t1),
  // carried by the predicted grasp frame.
  auto desired = [&](double t) {
    Posed X_GE(ref.R_GE0, ref.p_GE(t));
    return target.GraspFramePose(t) * X_GE;
  };
  const Posed a = desired(t1 - h), b = desired(t1 + h);
  Vector6d V_des;
  V_des.head<3>() = LogSO3(b.R * a.R.transpose()) / (2 * h);
  V_des.tail<3>() = (b.p - a.p) / (2 * h);
  // The grasp frame turns at |w| and its origin moves at 0.71 m x |w|: the test means something only
  // if the desired twist is of that size.
  ASSERT_GT(V_des.norm(), 0.25 * std::abs(task.spin_rate)) << "the grasp frame does not move";
  // Damped least squares (lambda 0.03) and the null-space pull leave a few percent.
  EXPECT_LT((V_tool - V_des).norm(), 0.1 * V_des.norm()) << "tool " << V_tool.transpose() << "\ndesired "
                                                         << V_des.transpose();
  EXPECT_GT(V_tool.dot(V_des), 0.9 * V_des.squaredNorm());
}

INSTANTIATE_TEST_SUITE_P(Keys, TrackingSignTest,
                         ::testing::Values(std::make_tuple(30.0, 0.0, 45.0, 4.0), std::make_tuple(30.0, 0.0, 45.0, -4.0),
                                           std::make_tuple(50.0, 30.0, 15.0, 2.0),
                                           std::make_tuple(50.0, 30.0, 15.0, -2.0)));

// The Target turns right-handedly about its major axis at the key's rate: over a small dt the
// orientation changes by exp([w z_T] dt) in T, and a point on the +x_T side moves along +y_T when w > 0.
TEST(TargetSpinSign, RightHandedAboutTheMajorAxisWithTheKeysSign) {
  const Scenario& s = Reference();
  const Vector3d z = MajorAxis(s.target.inertia.inertia_com);
  ASSERT_GT(z.z(), 0.99) << "the reference's major axis is +z_T";
  for (double spin : {4.0, -4.0, 2.0, -2.0}) {
    const TargetMotion m = MakeTargetMotion(s, GraspTask::FromDegrees(40, 15, 30, spin));
    const double dt = 1e-3, t = 11.0;
    const Matrix3d R_rel = m.Orientation(t).transpose() * m.Orientation(t + dt);  // in T
    const Vector3d x_moved = R_rel * Vector3d::UnitX();
    EXPECT_GT(x_moved.y() * spin, 0.0) << spin;
    EXPECT_NEAR(x_moved.y(), std::sin(spin * kDeg * dt), 1e-12) << spin;
    EXPECT_NEAR(m.AngularVelocity_T().dot(z), spin * kDeg, 1e-15);
  }
}

}  // namespace
}  // namespace spingrasp
