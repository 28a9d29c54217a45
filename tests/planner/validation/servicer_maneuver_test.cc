// Phase 0, the Servicer manoeuvre: its profiles, its kinematic figures against a hand computation, the
// dense check catching a path that crosses an obstacle only between its ends (so the end poses alone
// would pass), the NLP's rows seeing the same crossing, and the sampling bound (no sampled distance
// below margin + v dt / 2) holding against a much finer re-sampling; the wait before an online
// plan's approach.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <set>
#include <string>

#include "planner/collision/collision_world.h"
#include "planner/dynamics/algorithms.h"
#include "planner/model/scenario.h"
#include "tests/support/reference_scenario.h"
#include "planner/problem/approach_problem.h"
#include "planner/problem/grasp_task.h"
#include "planner/problem/servicer_maneuver.h"

namespace spingrasp {
namespace {

const Scenario& Reference() { return testing::ReferenceScenario(); }

TEST(ServicerManeuverProfile, RestToRestWithThePeakSpeedItsFactorStates) {
  for (auto profile : {ServicerManeuverSpec::Profile::kQuintic, ServicerManeuverSpec::Profile::kTrapezoid}) {
    ServicerManeuverSpec m;
    m.profile = profile;
    EXPECT_EQ(m.Progress(0.0), 0.0);
    EXPECT_NEAR(m.Progress(1.0), 1.0, 1e-15);
    EXPECT_EQ(m.ProgressRate(0.0), 0.0);
    EXPECT_EQ(m.ProgressRate(1.0), 0.0);
    double peak = 0.0, integral = 0.0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      const double u = (i + 0.5) / n;
      peak = std::max(peak, m.ProgressRate(u));
      integral += m.ProgressRate(u) / n;
      // The rate is the derivative of the progress (central differences).
      const double h = 1e-6;
      if (i % 1000 == 0 && u > h && u < 1 - h) {
        EXPECT_NEAR(m.ProgressRate(u), (m.Progress(u + h) - m.Progress(u - h)) / (2 * h), 1e-5);
      }
    }
    EXPECT_NEAR(integral, 1.0, 1e-6);
    EXPECT_NEAR(peak, m.PeakSpeedFactor(), 1e-4);
    const ServicerManeuverFigures f = ServicerManeuverFiguresOf(m, Vector2d(0.3, -0.4));
    EXPECT_NEAR(f.distance, 0.5, 1e-15);
    EXPECT_NEAR(f.peak_speed, m.PeakSpeedFactor() * 0.5 / m.duration, 1e-15);
    EXPECT_NEAR(f.delta_v, 2 * f.peak_speed, 1e-15);
  }
}

// The reference scenario, Target not spinning, with a small box fixed in O (attached to the Target)
// half way along the gripper's path to `mating_point`: crossed in the middle, clear at both ends.
struct ObstacleCase {
  Scenario scenario;
  GraspTask task;
  Vector2d mating_point;
};

bool CaseFor(const GraspTask& task, const Vector2d& mating_point, ObstacleCase* out) {
  out->scenario = Reference();
  Scenario& s = out->scenario;
  s.servicer_maneuver.lower = Vector2d(-1, -1);
  s.servicer_maneuver.upper = Vector2d(1, 1);
  out->task = task;
  out->mating_point = mating_point;
  const TargetMotion target = MakeTargetMotion(s, out->task);
  MultibodyData<double> data(s.robot);
  ForwardKinematics(s.robot, data, Posed::Identity(), s.theta_in);
  int gripper = -1;
  for (size_t i = 0; i < s.collision_bodies.size(); ++i)
    if (s.collision_bodies[i].name == "gripper") gripper = static_cast<int>(i);
  const CollisionBody& g = s.collision_bodies.at(gripper);
  const Vector3d p_mid = (data.X_O[g.robot_body] * g.X_BG).p + 0.5 * PositionOfMatingPoint(mating_point);
  CollisionBody obstacle;
  obstacle.name = "test_obstacle";
  obstacle.on_target = true;
  obstacle.shape.kind = CollisionShape::Kind::kBox;
  obstacle.shape.box_size = Vector3d(0.02, 0.02, 0.02);
  obstacle.X_BG = target.BodyPose(0.0).Inverse() * Posed(Matrix3d::Identity(), p_mid);
  s.collision_bodies.push_back(obstacle);
  // The premise: without the obstacle the manoeuvre is clear (for a Target at rest the arm at theta_in
  // can sit close to a panel at some keys); with it, every robot body clears it at both ends.
  if (!CheckServicerManeuver(Reference(), target, mating_point).ok) return false;
  const CollisionWorld world(s);
  const int o = static_cast<int>(s.collision_bodies.size()) - 1;
  for (const Vector3d& shift : {Vector3d::Zero().eval(), PositionOfMatingPoint(mating_point)})
    for (size_t i = 0; i < s.collision_bodies.size(); ++i) {
      const CollisionBody& b = s.collision_bodies[i];
      if (b.on_target) continue;
      const Posed X = data.X_O[b.robot_body] * b.X_BG;
      if (world.BodyDistance(static_cast<int>(i), Posed(X.R, X.p + shift), o, s.collision_bodies[o].X_BG).distance <
          0.1)
        return false;
    }
  return true;
}

TEST(ServicerManeuverCheckTest, CatchesAPathThroughAnObstacleThatBothEndsClear) {
  ObstacleCase c;
  bool found = false;
  for (const GraspTask& task : {GraspTask::FromDegrees(30, 0, 45, 0), GraspTask::FromDegrees(30, 45, 90, 0),
                                 GraspTask::FromDegrees(60, 0, 180, 0), GraspTask::FromDegrees(60, 45, 270, 0)}) {
    for (const Vector2d& mp : {Vector2d(-0.6, 0.0), Vector2d(0.0, -0.6), Vector2d(0.0, 0.6), Vector2d(0.6, 0.0)})
      if ((found = CaseFor(task, mp, &c))) break;
    if (found) break;
  }
  ASSERT_TRUE(found) << "no direction with both ends clear of the obstacle";
  const TargetMotion target = MakeTargetMotion(c.scenario, c.task);
  const ServicerManeuverCheck check = CheckServicerManeuver(c.scenario, target, c.mating_point);
  EXPECT_TRUE(check.planned);
  EXPECT_FALSE(check.ok);
  ASSERT_FALSE(check.violations.empty());
  EXPECT_NE(check.least_pair.find("test_obstacle"), std::string::npos) << check.least_pair;
  // In the middle of the manoeuvre, not at its ends.
  const double t0 = c.scenario.phases.t0, T = c.scenario.servicer_maneuver.duration;
  EXPECT_GT(check.least_time, t0 - 0.9 * T);
  EXPECT_LT(check.least_time, t0 - 0.1 * T);
  // Without the obstacle the same manoeuvre passes.
  Scenario clean = c.scenario;
  clean.collision_bodies.pop_back();
  const ServicerManeuverCheck ok = CheckServicerManeuver(clean, MakeTargetMotion(clean, c.task), c.mating_point);
  EXPECT_TRUE(ok.ok) << (ok.violations.empty() ? "" : ok.violations.front());
  // The approach NLP with the mating point free sees the crossing on its phase-0 rows.
  ApproachOptions options;
  options.free_mating_point = true;
  ApproachProblem problem(c.scenario, c.task, options);
  Eigen::VectorXd x = problem.StraightLineTo(c.scenario.theta_in, c.mating_point);
  NlpEvaluation e;
  ASSERT_TRUE(problem.Evaluate(x, false, &e));
  Eigen::VectorXd gl, gu;
  problem.ConstraintBounds(&gl, &gu);
  bool violated = false;
  for (int i = 0; i < problem.num_constraints(); ++i)
    if (problem.ConstraintName(i).find("test_obstacle") != std::string::npos && e.g(i) < gl(i)) violated = true;
  EXPECT_TRUE(violated);
}

TEST(ServicerManeuverCheckTest, SampledBoundHoldsAgainstATenTimesFinerSampling) {
  const Scenario& s = Reference();
  const CollisionWorld world(s);
  const TargetMotion target = MakeTargetMotion(s, GraspTask::FromDegrees(60, 45, 90, -4));
  const Vector2d mp(0.5, 0.4);
  const ServicerManeuverDistances coarse(s, world, target, 41), fine(s, world, target, 401);
  std::vector<ServicerManeuverDistances::Row> a, b;
  coarse.Evaluate(mp, &a);
  fine.Evaluate(mp, &b);
  ASSERT_EQ(a.size(), b.size());
  for (size_t r = 0; r < a.size(); ++r) {
    // The true minimum is at least the sampled one minus v dt / 2: so is any finer sample.
    EXPECT_GE(b[r].distance, a[r].distance - 0.5 * coarse.SpeedBound() * coarse.SampleSpacing() - 1e-12)
        << coarse.RowName(static_cast<int>(r));
    EXPECT_LE(b[r].distance, a[r].distance + 1e-12) << "the fine samples include the coarse ones";
  }
}

// The box and the peak speed, each just past and just inside its bound: the past case fires that
// check and nothing else differs from the inside case.
TEST(ServicerManeuverCheckTest, BoxAndPeakSpeedJustPastAndJustInside) {
  const Scenario& s = Reference();
  const TargetMotion target = MakeTargetMotion(s, GraspTask::FromDegrees(60, 45, 90, -4));
  const ServicerManeuverSpec& spec = s.servicer_maneuver;
  // The box: its upper x edge, then 1e-8 m past it (the check allows 1e-9 m of round-off).
  for (int axis : {0, 1}) {
    Vector2d edge(0.2, 0.2), past(0.2, 0.2);
    edge(axis) = spec.upper(axis);
    past(axis) = spec.upper(axis) + 1e-8;
    const ServicerManeuverCheck inside = CheckServicerManeuver(s, target, edge);
    const ServicerManeuverCheck outside = CheckServicerManeuver(s, target, past);
    SCOPED_TRACE("axis " + std::to_string(axis));
    EXPECT_EQ(inside.fired.count(CheckKind::kServicerBox), 0u);
    EXPECT_EQ(outside.fired.count(CheckKind::kServicerBox), 1u);
    std::set<CheckKind> rest = outside.fired;
    rest.erase(CheckKind::kServicerBox);
    EXPECT_EQ(rest, inside.fired);
    EXPECT_FALSE(outside.ok);
    bool named = false;
    for (const std::string& v : outside.violations) named |= v.find("outside the scenario's box") != std::string::npos;
    EXPECT_TRUE(named);
  }
  // The peak speed: the limit 1e-8 (relative) below and above the manoeuvre's peak.
  const Vector2d mp(0.5, 0.4);
  const double peak = ServicerManeuverFiguresOf(spec, mp).peak_speed;
  ASSERT_GT(peak, 0.0);
  for (double rel : {1.0 - 1e-8, 1.0 + 1e-8}) {
    Scenario t = s;
    t.servicer_maneuver.max_speed = rel * peak;
    const ServicerManeuverCheck c = CheckServicerManeuver(t, target, mp);
    SCOPED_TRACE("limit x " + std::to_string(rel));
    EXPECT_EQ(c.fired.count(CheckKind::kServicerSpeed), rel < 1 ? 1u : 0u);
    EXPECT_EQ(c.ok, rel > 1 && c.fired.empty());
  }
  // The inside case passes as a whole (no collision either): the check can pass, not only fail.
  Scenario t = s;
  t.servicer_maneuver.max_speed = (1.0 + 1e-8) * peak;
  EXPECT_TRUE(CheckServicerManeuver(t, target, mp).ok);
}

// The wait before an online plan's approach (CheckWaitAtStart): the Servicer at rest at its start
// point, the arm at theta_in, while the Target turns. Over a whole turn at 4 deg/s some of the
// protocol's keys bring a panel into the arm (docs/spin-sign.md) and some do not; no wait is no check.
// Each failure is confirmed by a distance computed apart from the check's precomputed frames: the
// arm posed by forward kinematics at the start point, the Target at the reported instant.
TEST(WaitAtStart, AWholeTurnAtThetaInCollidesAtSomeKeysAndIsConfirmedApart) {
  const Scenario& s = Reference();
  const Vector2d op = s.servicer_maneuver.observation_point;
  const CollisionWorld world(s);
  MultibodyData<double> data(s.robot);
  ForwardKinematics(s.robot, data, Posed(Matrix3d::Identity(), PositionOfMatingPoint(op)), s.theta_in);
  int colliding = 0, clear = 0;
  for (const double phi1 : {30.0, 45.0, 60.0})
    for (const double phi3 : {0.0, 45.0}) {
      const TargetMotion target = MakeTargetMotion(s, GraspTask::FromDegrees(phi1, 0, phi3, 4));
      EXPECT_FALSE(CheckWaitAtStart(s, target, op, 0.0).planned);
      EXPECT_TRUE(CheckWaitAtStart(s, target, op, 0.0).ok);
      const ServicerManeuverCheck check = CheckWaitAtStart(s, target, op, 90.0);
      ASSERT_TRUE(check.planned);
      EXPECT_GE(check.samples, 2);
      if (check.ok) {
        ++clear;
        continue;
      }
      ++colliding;
      ASSERT_FALSE(check.violations.empty());
      EXPECT_NE(check.violations[0].find("wait before the approach"), std::string::npos) << check.violations[0];
      // The least pair at the reported instant, by the collision world directly.
      const Posed X_OT = target.BodyPose(check.least_time);
      double least = INFINITY;
      for (int a = 0; a < static_cast<int>(s.collision_bodies.size()); ++a) {
        const CollisionBody& ra = s.collision_bodies[a];
        if (ra.on_target) continue;
        for (int b = 0; b < static_cast<int>(s.collision_bodies.size()); ++b) {
          const CollisionBody& tb = s.collision_bodies[b];
          if (!tb.on_target) continue;
          if (check.least_pair != "(" + ra.name + ", " + tb.name + ")") continue;
          least = world.BodyDistance(a, data.X_O[ra.robot_body] * ra.X_BG, b, X_OT * tb.X_BG).distance;
        }
      }
      ASSERT_TRUE(std::isfinite(least)) << check.least_pair;
      EXPECT_LT(least, 0.05) << check.least_pair << " at t=" << check.least_time;  // at or inside any pair's margin
      EXPECT_LT(check.least_margin, 0.0);
    }
  EXPECT_GT(colliding, 0) << "no key's turn reached the arm: the check would have nothing to catch";
  EXPECT_GT(clear, 0);
}

}  // namespace
}  // namespace spingrasp
