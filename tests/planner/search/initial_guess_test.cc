// Initial guesses of the global search: the pre-grasp inverse kinematics puts the tool on the pre-grasp
// pose for the base pose it is given (re-checked by forward kinematics here), and the base-aware passes,
// which account for the base's drift during the approach, bring the straight-line guess closer to the
// pre-grasp equalities than the fixed-base projection does.
#include <gtest/gtest.h>

#include "planner/dynamics/algorithms.h"
#include "planner/model/scenario.h"
#include "planner/search/global_search.h"
#include "planner/search/initial_guess.h"

namespace spingrasp {
namespace {

const Scenario& Reference() {
  static const Scenario s = LoadScenario(std::string(std::getenv("SPINGRASP_SOURCE_DIR")) + "/scenarios/reference/scenario.yaml");
  return s;
}

ApproachOptions WithoutTracking() {
  ApproachOptions o;
  o.constrain_tracking = false;
  return o;
}

// The five pre-grasp equalities by forward kinematics at base pose X_OB (independent of the IK code).
double PreGraspResidual(const Scenario& s, const TargetMotion& target, const Posed& X_OB, const Eigen::VectorXd& q) {
  MultibodyData<double> data(s.robot);
  ForwardKinematics(s.robot, data, X_OB, q);
  const Posed X_OE = FramePose(s.robot, data, s.gripper.tool_frame);
  const Posed X_OG = target.GraspFramePose(s.phases.t0 + s.phases.approach);
  Eigen::Matrix<double, 5, 1> e;
  e.head<3>() = X_OE.p + s.gripper.d_pre * X_OE.R.col(2) - X_OG.p;
  e(3) = X_OE.R.col(0).dot(X_OG.R.col(1));
  e(4) = X_OE.R.col(0).dot(X_OG.R.col(2));
  return e.norm();
}

TEST(InitialGuessTest, ProjectionReachesThePreGraspPoseForTheGivenBasePose) {
  const Scenario& s = Reference();
  ApproachProblem approach(s, GraspTask::FromDegrees(30, 0, 45, 4), WithoutTracking());
  const TargetMotion& target = approach.target_motion();
  // A drifted base: 4 deg about a skew axis and a few centimetres.
  const Posed X_OB(Eigen::AngleAxisd(4.0 * 3.14159265358979323846 / 180.0, Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix(),
                   Vector3d(0.04, -0.02, 0.03));
  const Eigen::VectorXd seed = s.theta_in;
  const PreGraspIkResult held = ProjectOntoPreGrasp(s, target, seed, 200, X_OB);
  ASSERT_LT(held.residual, 1e-6) << "IK did not converge from theta_in";
  EXPECT_LT(PreGraspResidual(s, target, X_OB, held.theta), 1e-6);
  // The same projection with the base at its start pose misses the pose of the drifted base.
  const PreGraspIkResult fixed = ProjectOntoPreGrasp(s, target, seed, 200);
  EXPECT_LT(PreGraspResidual(s, target, Posed::Identity(), fixed.theta), 1e-6);
  EXPECT_GT(PreGraspResidual(s, target, X_OB, fixed.theta), 1e-2);
}

TEST(InitialGuessTest, BaseAwarePassesShrinkTheStraightLineResidual) {
  const Scenario& s = Reference();
  const GraspTask task = GraspTask::FromDegrees(30, 0, 45, 4);
  ApproachProblem approach(s, task, WithoutTracking());
  Eigen::VectorXd xl, xu;
  approach.VariableBounds(&xl, &xu);
  double fixed_base = 0.0, base_aware = 0.0;
  for (int start = 0; start < 6; ++start) {
    const std::uint64_t seed = StartSeed(1, task, start);
    const ApproachStartGuess a = MakeApproachStartGuess(s, approach, seed, true, 0);
    const ApproachStartGuess b = MakeApproachStartGuess(s, approach, seed, true, 2);
    for (const ApproachStartGuess* g : {&a, &b}) {
      EXPECT_TRUE((g->x.array() >= xl.array()).all() && (g->x.array() <= xu.array()).all());
      // The reported residual is that of the NLP's own rows at x (base motion simulated).
      NlpEvaluation eval;
      ASSERT_TRUE(approach.Evaluate(g->x, false, &eval));
      EXPECT_DOUBLE_EQ(g->residual, eval.g.head<5>().norm());
    }
    // Same seed, same guess.
    EXPECT_EQ(b.x, MakeApproachStartGuess(s, approach, seed, true, 2).x);
    fixed_base += a.residual;
    base_aware += b.residual;
  }
  EXPECT_LT(base_aware, 0.5 * fixed_base) << "fixed base " << fixed_base << ", base-aware " << base_aware;
}

}  // namespace
}  // namespace spingrasp
