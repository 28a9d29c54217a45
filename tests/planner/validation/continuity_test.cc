// Joint-rate continuity at the phase boundaries: the tracking law's desired tool motion blends from
// the rest in which the approach ends to following the grasp frame (phases.tracking_ramp), so the
// rates join without a step and the tool has no lag left at the blend's end; with the blend off (the
// paper's eq. 6 as it stands) the step returns and the dense validator's acceleration check names
// the boundary. The check itself is tested on a manoeuvre with one injected rate step just past and
// just inside its bound.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "planner/model/scenario.h"
#include "tests/support/reference_scenario.h"
#include "planner/problem/grasp_task.h"
#include "planner/problem/tracking.h"
#include "planner/search/initial_guess.h"
#include "planner/spline/joint_spline_layout.h"
#include "planner/validation/maneuver.h"

namespace spingrasp {
namespace {

// The reference scenario with 2000 t and 10^6 kg m^2 added at the bus centre: the base then hardly
// reacts, so the straight line to a configuration projected onto the pre-grasp pose ends on it, and
// the tracking law runs in its useful regime, as after a solved approach, without a solve here.
const Scenario& HeavyBase() {
  static const Scenario s = [] {
    Scenario heavy = testing::ReferenceScenario();
    RigidInertia ballast;
    ballast.mass = 2e6;
    ballast.inertia_com = 1e6 * Matrix3d::Identity();
    heavy.robot = heavy.robot.WithPayload(0, ballast, Posed::Identity());
    return heavy;
  }();
  return s;
}

const Scenario& Reference() { return HeavyBase(); }

Scenario WithoutRamp() {
  Scenario s = Reference();
  s.phases.tracking_ramp = 0.0;
  return s;
}

bool AnyContains(const std::vector<std::string>& lines, const std::string& what) {
  for (const std::string& l : lines)
    if (l.find(what) != std::string::npos) return true;
  return false;
}

// A manoeuvre that ends its approach near the pre-grasp pose (so the tracking law works in its
// useful regime): the straight line to the projected configuration. Feasibility is not needed here.
ManeuverParameters NearPreGrasp(const Scenario& s, const GraspTask& task) {
  const TargetMotion target = MakeTargetMotion(s, task);
  const Eigen::VectorXd theta = ProjectOntoPreGrasp(s, target, s.theta_in).theta;
  const JointSplineLayout layout = JointSplineLayout::Approach(
      ApproachLayoutSpec{s.phases.approach, s.theta_in, 1, 4, s.robot.num_joints()});
  ManeuverParameters p;
  p.task = task;
  p.p1 = layout.StraightLineParameters(theta);
  return p;
}

// The law's rates at the approach's end state, with and without the fade-in, at time t.
struct LawAtStart {
  Eigen::VectorXd faded, full;
};

LawAtStart RatesAt(const Scenario& s, const GraspTask& task, const Eigen::VectorXd& q, double dt) {
  const TargetMotion target = MakeTargetMotion(s, task);
  const double t_start = s.phases.t0 + s.phases.approach;
  MultibodyData<double> data(s.robot);
  const BaseStated xb = StateOfPose(Posed::Identity());
  ForwardKinematics(s.robot, data, Posed::Identity(), q);
  TrackingReference<double> ref =
      MakeTrackingReference(s, target, FramePose(s.robot, data, s.gripper.tool_frame), t_start);
  LawAtStart out;
  out.faded = TrackingJointRates<double>(s, target, ref, TrackingOptions(), data, q, xb, t_start + dt);
  ref.fade_in = false;
  out.full = TrackingJointRates<double>(s, target, ref, TrackingOptions(), data, q, xb, t_start + dt);
  return out;
}

TEST(TrackingFadeIn, RatesStartAtRestAndReachTheFullLawAfterTheRamp) {
  const Scenario& s = Reference();
  ASSERT_GT(s.phases.tracking_ramp, 0.0);
  const GraspTask task = GraspTask::FromDegrees(30, 0, 45, 4);
  const Eigen::VectorXd q = ProjectOntoPreGrasp(s, MakeTargetMotion(s, task), s.theta_in).theta;
  const LawAtStart at0 = RatesAt(s, task, q, 0.0);
  // The full law does not start at rest: that is the step the fade-in removes.
  EXPECT_GT(at0.full.cwiseAbs().maxCoeff(), 1e-2);
  // Zero up to the round-off of the orientation error of R R^T.
  EXPECT_LT(at0.faded.cwiseAbs().maxCoeff(), 1e-12);
  // Zero slope at the boundary: over h the rates grow faster than linearly (o(h)), so the
  // acceleration joins the spline's zero too.
  const double h = 1e-3;
  const LawAtStart ath = RatesAt(s, task, q, h);
  EXPECT_LT(ath.faded.cwiseAbs().maxCoeff() / h, 1e-3 * ath.full.cwiseAbs().maxCoeff());
  // After the ramp the law is the full one (same state, same time).
  const LawAtStart after = RatesAt(s, task, q, s.phases.tracking_ramp + 1e-6);
  EXPECT_LT((after.faded - after.full).cwiseAbs().maxCoeff(), 1e-12);
  // Without the ramp the law is the full one from the start.
  const LawAtStart step = RatesAt(WithoutRamp(), task, q, 0.0);
  EXPECT_LT((step.faded - step.full).cwiseAbs().maxCoeff(), 1e-12);
}

// The jump between the approach's last dense sample and the tracking's first, from the samples.
double BoundaryJump(const ManeuverTrajectory& m) {
  for (size_t i = 1; i < m.samples.size(); ++i)
    if (m.samples[i - 1].phase == Phase::kApproach && m.samples[i].phase == Phase::kTracking)
      return (m.samples[i].qd - m.samples[i - 1].qd).cwiseAbs().maxCoeff();
  ADD_FAILURE() << "no approach/tracking boundary in the samples";
  return 0.0;
}

class BoundaryTest : public ::testing::TestWithParam<std::tuple<double, double, double, double>> {};

TEST_P(BoundaryTest, FadeInJoinsTheRatesAndTheRestOptionStepsAndIsCaught) {
  const auto [phi1, phi2, phi3, spin] = GetParam();
  const GraspTask task = GraspTask::FromDegrees(phi1, phi2, phi3, spin);
  const double dt = 1.0 / SimulationOptions().rate_hz;
  const double limit = Reference().tolerances.joint_acceleration_limit;

  const ManeuverTrajectory smooth = SimulateManeuver(Reference(), NearPreGrasp(Reference(), task));
  const ValidationReport r = ValidateTrajectory(Reference(), smooth);
  // The test's premise: the approach ends on the pre-grasp pose and the law tracks without a strain.
  ASSERT_LT(r.pregrasp_position_error, 0.01) << r.BriefReport();
  ASSERT_LT(r.max_joint_speed, 1.0) << r.BriefReport();
  EXPECT_NEAR(r.max_boundary_rate_jump, BoundaryJump(smooth), 1e-15);
  EXPECT_LE(r.max_boundary_rate_jump, limit * dt) << r.BriefReport();
  EXPECT_FALSE(AnyContains(r.violations, "boundary")) << r.BriefReport();

  const Scenario rest = WithoutRamp();
  const ManeuverTrajectory stepped = SimulateManeuver(rest, NearPreGrasp(rest, task));
  const ValidationReport rs = ValidateTrajectory(rest, stepped);
  EXPECT_NEAR(rs.max_boundary_rate_jump, BoundaryJump(stepped), 1e-15);
  EXPECT_GT(rs.max_boundary_rate_jump, limit * dt) << rs.BriefReport();
  EXPECT_TRUE(AnyContains(rs.violations, "approach/tracking boundary")) << rs.BriefReport();
  EXPECT_FALSE(rs.feasible);
  EXPECT_FALSE(rs.tracking_ok);
}

// The blend's desired twist is its pose's derivative, so the tool rides the blend and, when it ends,
// is where following the grasp frame puts it (the offset along the approach axis homing, the start
// orientation in G kept): no lag is left for the pose feedback to close in a burst of rates. (Fading
// the law's rates in instead, as before, leaves it 3-4 mm behind here.)
TEST_P(BoundaryTest, TheToolFollowsTheGraspFrameWhenTheBlendEnds) {
  const auto [phi1, phi2, phi3, spin] = GetParam();
  const Scenario& s = Reference();
  const GraspTask task = GraspTask::FromDegrees(phi1, phi2, phi3, spin);
  const TargetMotion target = MakeTargetMotion(s, task);
  const ManeuverTrajectory m = SimulateManeuver(s, NearPreGrasp(s, task));
  const double t_start = s.phases.t0 + s.phases.approach, t_blend = t_start + s.phases.tracking_ramp;
  const ManeuverSample* start = nullptr;
  const ManeuverSample* blended = nullptr;
  for (const ManeuverSample& x : m.samples) {
    if (!start && x.t >= t_start - 1e-9) start = &x;
    if (!blended && x.t >= t_blend - 1e-9) blended = &x;
  }
  ASSERT_TRUE(start && blended);
  ASSERT_NEAR(blended->t, t_blend, 1e-9);
  const TrackingReference<double> ref = MakeTrackingReference(s, target, start->X_OE, start->t);
  const Posed X_OG = target.GraspFramePose(blended->t);
  const Vector3d lag = X_OG * ref.p_GE(blended->t) - blended->X_OE.p;
  // The grasp point moves at up to 0.05 m/s: a lag of 1 mm is 2% of one second's motion.
  EXPECT_LT(lag.norm(), 1e-3) << "lag " << lag.transpose();
  const Matrix3d R_err = X_OG.R * ref.R_GE0 * blended->X_OE.R.transpose();
  EXPECT_LT(Eigen::AngleAxisd(R_err).angle(), 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Keys, BoundaryTest,
                         ::testing::Values(std::make_tuple(30.0, 0.0, 45.0, 4.0), std::make_tuple(60.0, 45.0, 0.0, -4.0),
                                           std::make_tuple(45.0, 20.0, 90.0, 2.0)));

// One rate step of size (limit + eps) dt injected at sample i of joint j (every later sample shifted
// by the same amount, so it is the only step): caught just past the bound, passed just inside it.
TEST(AccelerationCheck, NamesAStepJustPastItsBoundAndPassesOneJustInside) {
  // Without collision pairs, so that the injected step is the manoeuvre's only violation.
  Scenario s = Reference();
  s.pairs.clear();
  const ManeuverTrajectory base = SimulateManeuver(s, NearPreGrasp(s, GraspTask::FromDegrees(30, 0, 45, 4)));
  const ValidationReport clean = ValidateTrajectory(s, base);
  ASSERT_TRUE(clean.approach_ok && clean.tracking_ok) << clean.BriefReport();
  const ValidationTolerances tol;
  const double limit = s.tolerances.joint_acceleration_limit;
  const size_t i = base.samples.size() / 4;  // inside the approach
  ASSERT_EQ(base.samples[i].phase, Phase::kApproach);
  const int j = 2;
  for (double eps : {+2.0 * tol.acceleration, -2.0 * tol.acceleration}) {
    ManeuverTrajectory m = base;
    const double dt = m.samples[i].t - m.samples[i - 1].t;
    const double shift = m.samples[i - 1].qd(j) + (limit + eps) * dt - m.samples[i].qd(j);
    for (size_t k = i; k < m.samples.size(); ++k) m.samples[k].qd(j) += shift;
    const ValidationReport r = ValidateTrajectory(s, m);
    EXPECT_NEAR(r.max_joint_acceleration, limit + eps, 1e-6);
    if (eps > 0) {
      EXPECT_TRUE(AnyContains(r.violations, "joint 3 rate changes")) << r.BriefReport();
      EXPECT_FALSE(r.approach_ok);
    } else {
      EXPECT_TRUE(r.approach_ok && r.tracking_ok) << r.BriefReport();
    }
  }
}

}  // namespace
}  // namespace spingrasp
