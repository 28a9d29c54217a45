// The independent re-check (planner/validation/independent_check.h) against the dense validator: on
// the known feasible start both pass and their figures agree to the accuracy of the two routes; with a
// limit moved just beyond / short of the value both see (by a margin far above the routes' gap), both
// give the same verdict per phase and name the same checks (kind and phase) as fired; on plans that
// really fail (a fixed-base plan, the rate step of the tracking law without its fade-in, a Servicer
// manoeuvre outside its box or too fast) both fail the same checks. The RK4 figures converge with the
// step.
#include <gtest/gtest.h>

#include <functional>
#include <set>
#include <string>

#include "planner/model/scenario.h"
#include "planner/problem/grasp_task.h"
#include "planner/search/global_search.h"
#include "planner/search/initial_guess.h"
#include "planner/spline/joint_spline_layout.h"
#include "planner/validation/independent_check.h"
#include "planner/validation/maneuver.h"
#include "tests/support/effort_limits.h"
#include "tests/support/known_feasible_start.h"
#include "tests/support/reference_scenario.h"

namespace spingrasp {
namespace {

const Scenario& Reference() { return testing::ReferenceScenario(); }

const ManeuverParameters& KnownParams() {
  static const ManeuverParameters p = [] {
    const GraspTask task = GraspTask::FromDegrees(testing::kKnownFeasiblePhiDeg[0], testing::kKnownFeasiblePhiDeg[1],
                                                  testing::kKnownFeasiblePhiDeg[2], testing::kKnownFeasibleSpinDegS);
    const StartOutcome s = RunStart(Reference(), task, testing::kKnownFeasibleStart, SearchOptions());
    ManeuverParameters out;
    out.task = task;
    out.p1 = s.p1;
    out.p3 = s.p3;
    return out;
  }();
  return p;
}

const ManeuverTrajectory& KnownTrajectory() {
  static const ManeuverTrajectory m = SimulateManeuver(Reference(), KnownParams());
  return m;
}

const IndependentReport& KnownIndependent() {
  static const IndependentReport r = IndependentCheck(Reference(), KnownParams());
  return r;
}

std::string Names(const std::set<FiredCheck>& fired) {
  std::string out;
  for (const FiredCheck& f : fired) out += (out.empty() ? "" : ", ") + f.ToString();
  return out.empty() ? "none" : out;
}

// The same verdict per phase and the same fired checks, each with its phase.
void ExpectSameVerdict(const ValidationReport& v, const IndependentReport& i, const std::string& what) {
  EXPECT_EQ(v.feasible, i.feasible) << what << "\n  validator: " << v.BriefReport() << "\n  " << i.BriefReport();
  EXPECT_EQ(Names(v.fired), Names(i.fired)) << what << "\n  validator: " << v.BriefReport() << "\n  " << i.BriefReport();
  EXPECT_EQ(v.approach_ok, i.approach_ok) << what;
  EXPECT_EQ(v.tracking_ok, i.tracking_ok) << what;
  EXPECT_EQ(v.stabilisation_checked, i.stabilisation_checked) << what;
  EXPECT_EQ(v.stabilisation_ok, i.stabilisation_ok) << what;
}

TEST(IndependentCheckTest, BothPassTheKnownStartAndTheirFiguresAgree) {
  const ValidationReport v = ValidateTrajectory(Reference(), KnownTrajectory());
  const IndependentReport& i = KnownIndependent();
  ASSERT_TRUE(v.feasible) << v.BriefReport();
  EXPECT_TRUE(i.feasible) << i.BriefReport();
  EXPECT_TRUE(i.violations.empty()) << i.BriefReport();
  ExpectSameVerdict(v, i, "known start");
  EXPECT_NEAR(i.pregrasp_position_error, v.pregrasp_position_error, 1e-6);
  EXPECT_NEAR(i.pregrasp_closing_deg, v.pregrasp_orientation_error_deg, 1e-4);
  EXPECT_NEAR(i.pregrasp_cone_deg, v.pregrasp_cone_angle_deg, 1e-4);
  EXPECT_NEAR(i.grasp_position_error, v.grasp_position_error, 1e-6);
  EXPECT_NEAR(i.grasp_closing_deg, v.grasp_orientation_error_deg, 1e-4);
  EXPECT_NEAR(i.max_joint_speed, v.max_joint_speed, 1e-6);
  EXPECT_NEAR(i.max_joint_acceleration, v.max_joint_acceleration, 1e-4);
  EXPECT_NEAR(i.max_boundary_rate_jump, v.max_boundary_rate_jump, 1e-6);
  EXPECT_NEAR(i.max_base_rotation_deg, v.max_base_rotation_deg, 1e-5);
  EXPECT_NEAR(i.gamma_margin, v.gamma_margin, 1e-6);
  // The scenario's margins are 0: the least slack is the least distance.
  EXPECT_NEAR(i.least_slack, v.least_distance, 1e-6);
  const StabilisationReport sr = ValidateStabilisation(Reference(), KnownTrajectory().stabilisation);
  EXPECT_NEAR(i.max_force, sr.max_force, 1e-4 * sr.max_force);
  EXPECT_NEAR(i.max_torque, sr.max_torque, 1e-4 * sr.max_torque);
  EXPECT_LE(i.end_speed, 1e-9);
  EXPECT_LE(i.end_position_error, 1e-9);
  // Torques by each route's own base twist and accelerations (the held Target's load in the
  // stabilisation): the validator's tracking accelerations are sample differences, 10 ms apart.
  ASSERT_EQ(v.max_abs_torque.size(), i.max_abs_torque.size());
  for (int j = 0; j < v.max_abs_torque.size(); ++j)
    EXPECT_NEAR(i.max_abs_torque(j), v.max_abs_torque(j), 2e-3 * v.max_abs_torque(j) + 1e-6) << "joint " << j + 1;
  EXPECT_NEAR(i.max_torque_ratio, v.max_torque_ratio, 2e-3 * v.max_torque_ratio);
  EXPECT_LT(i.momentum_drift_approach, 1e-8);
  EXPECT_LT(i.momentum_drift_stabilisation, 1e-8);
  // A distance whose bounds did not meet is its lower bound: never flattering, and here within 1 um.
  EXPECT_LE(i.distances_unconverged, i.distance_queries / 1000) << i.BriefReport();
  EXPECT_LT(i.worst_distance_bound_gap, 1e-6) << i.BriefReport();
  EXPECT_GT(i.distance_queries, 0);
  // Every validator sample has its counterpart (stabilisation's grasp instant counted once).
  EXPECT_EQ(i.samples, static_cast<int>(KnownTrajectory().samples.size()));
}

// One scenario limit moved to `factor` times the value the validator measured (factor < 1: just
// failing, > 1: just passing, by 2%: far beyond the routes' gap, well inside every check's range).
struct LimitCase {
  std::string name;
  std::function<void(Scenario&, const ValidationReport&, const StabilisationReport&, double factor)> set;
};

TEST(IndependentCheckTest, SameVerdictAsTheValidatorWithEachLimitJustPastOrJustShortOfTheMeasuredValue) {
  const ValidationReport v0 = ValidateTrajectory(Reference(), KnownTrajectory());
  const StabilisationReport s0 = ValidateStabilisation(Reference(), KnownTrajectory().stabilisation);
  ASSERT_TRUE(v0.feasible) << v0.BriefReport();
  const std::vector<LimitCase> cases = {
      {"joint speed", [](Scenario& s, const ValidationReport& v, const StabilisationReport&, double f) {
         s.tolerances.joint_speed_limit = f * v.max_joint_speed;
       }},
      {"joint acceleration", [](Scenario& s, const ValidationReport& v, const StabilisationReport&, double f) {
         s.tolerances.joint_acceleration_limit = f * v.max_joint_acceleration;
       }},
      {"grasp position", [](Scenario& s, const ValidationReport& v, const StabilisationReport&, double f) {
         s.tolerances.pose_position = f * v.grasp_position_error;
       }},
      {"grasp closing axis", [](Scenario& s, const ValidationReport& v, const StabilisationReport&, double f) {
         s.tolerances.pose_orientation_deg = f * v.grasp_orientation_error_deg;
       }},
      {"approach cone", [](Scenario& s, const ValidationReport& v, const StabilisationReport&, double f) {
         s.gripper.approach_cone_deg = f * v.pregrasp_cone_angle_deg - s.tolerances.pose_orientation_deg;
       }},
      {"base rotation", [](Scenario& s, const ValidationReport& v, const StabilisationReport&, double f) {
         s.tolerances.max_base_rotation_deg = f * v.max_base_rotation_deg;
       }},
      {"least-distance pair margin", [](Scenario& s, const ValidationReport& v, const StabilisationReport&, double f) {
         for (CollisionPair& p : s.pairs)
           if (s.collision_bodies[p.a].name + "-" + s.collision_bodies[p.b].name == v.least_distance_pair)
             p.margin = v.least_distance / f;
       }},
      {"gripper force", [](Scenario& s, const ValidationReport&, const StabilisationReport& st, double f) {
         s.gripper.max_force = f * st.max_force;
       }},
      {"gripper torque", [](Scenario& s, const ValidationReport&, const StabilisationReport& st, double f) {
         s.gripper.max_torque = f * st.max_torque;
       }},
      // The joint nearest its effort limit, and joint 7 (the held Target's load is most of its torque).
      {"effort limit, largest ratio", [](Scenario& s, const ValidationReport& v, const StabilisationReport&, double f) {
         int j = 0;
         for (int k = 0; k < v.max_abs_torque.size(); ++k)
           if (v.max_abs_torque(k) / s.robot.body(k + 1).effort_limit > v.max_abs_torque(j) / s.robot.body(j + 1).effort_limit) j = k;
         s.robot = testing::WithEffortLimit(s.robot, j, f * v.max_abs_torque(j));
       }},
      {"effort limit, joint 7", [](Scenario& s, const ValidationReport& v, const StabilisationReport&, double f) {
         s.robot = testing::WithEffortLimit(s.robot, 6, f * v.max_abs_torque(6));
       }},
      // The held Target's nearest pair in the stabilisation (listed for the test if the scenario does not
      // list it: then the approach and tracking check it too, on both routes).
      {"held-Target pair margin", [](Scenario& s, const ValidationReport&, const StabilisationReport& st, double f) {
         const std::vector<CollisionPair> held = StabilisationPairs(s);
         for (const CollisionPair& p : held) {
           const std::string name = s.collision_bodies[p.a].name + "/" + s.collision_bodies[p.b].name;
           if (name != st.least_distance_pair) continue;
           bool listed = false;
           for (CollisionPair& q : s.pairs)
             if ((q.a == p.a && q.b == p.b) || (q.a == p.b && q.b == p.a)) {
               q.margin = st.least_distance / f;
               listed = true;
             }
           if (!listed) {
             CollisionPair added = p;
             added.margin = st.least_distance / f;
             s.pairs.push_back(added);
           }
         }
       }},
  };
  for (const LimitCase& c : cases)
    for (double factor : {0.98, 1.02}) {
      Scenario s = Reference();
      c.set(s, v0, s0, factor);
      // The validator on a fresh simulation of the changed scenario (margins and limits enter there).
      const ValidationReport v = ValidateTrajectory(s, SimulateManeuver(s, KnownParams()));
      const IndependentReport i = IndependentCheck(s, KnownParams());
      const std::string what = c.name + " x " + std::to_string(factor);
      EXPECT_EQ(v.feasible, factor > 1) << what << ": " << v.BriefReport();
      ExpectSameVerdict(v, i, what);
    }
}

// Plans that really fail. A fixed-base plan (the straight line to a pose reached with the base held):
// the free base misses the pre-grasp pose by far.
TEST(IndependentCheckTest, BothFailAFixedBasePlanInItsApproach) {
  const Scenario& s = Reference();
  const GraspTask task = GraspTask::FromDegrees(30, 0, 45, 4);
  const PreGraspIkResult ik = ProjectOntoPreGrasp(s, MakeTargetMotion(s, task), s.theta_in, 300);
  ASSERT_LT(ik.residual, 1e-6);
  ManeuverParameters p;
  p.task = task;
  p.p1 = JointSplineLayout::Approach(ApproachLayoutSpec{s.phases.approach, s.theta_in, 1, 4, s.robot.num_joints()})
             .StraightLineParameters(ik.theta);
  const ValidationReport v = ValidateTrajectory(s, SimulateManeuver(s, p));
  const IndependentReport i = IndependentCheck(s, p);
  EXPECT_FALSE(v.approach_ok) << v.BriefReport();
  ExpectSameVerdict(v, i, "fixed-base plan");
  EXPECT_GT(i.pregrasp_position_error, 50 * s.tolerances.pose_position) << i.BriefReport();
  EXPECT_NEAR(i.pregrasp_position_error, v.pregrasp_position_error, 1e-6);
}

// The tracking law without its fade-in steps the joint rates at the start of tracking.
TEST(IndependentCheckTest, BothNameTheRateStepOfTheLawWithoutItsFadeIn) {
  Scenario s = Reference();
  s.phases.tracking_ramp = 0.0;
  const IndependentReport i = IndependentCheck(s, KnownParams());
  const ValidationReport v = ValidateTrajectory(s, SimulateManeuver(s, KnownParams()));
  ExpectSameVerdict(v, i, "no fade-in");
  EXPECT_FALSE(i.tracking_ok) << i.BriefReport();
  bool named = false;
  for (const std::string& line : i.violations) named |= line.find("approach/tracking boundary") != std::string::npos;
  EXPECT_TRUE(named) << i.BriefReport();
  EXPECT_NEAR(i.max_boundary_rate_jump, v.max_boundary_rate_jump, 1e-5);
}

TEST(IndependentCheckTest, FiguresConvergeWithTheStep) {
  IndependentCheckOptions coarse;
  coarse.step = 5e-3;
  const IndependentReport c = IndependentCheck(Reference(), KnownParams(), coarse);
  const IndependentReport& f = KnownIndependent();
  const double gap_coarse = std::abs(c.grasp_position_error - f.grasp_position_error);
  IndependentCheckOptions fine;
  fine.step = 5e-4;
  const IndependentReport ff = IndependentCheck(Reference(), KnownParams(), fine);
  const double gap_fine = std::abs(ff.grasp_position_error - f.grasp_position_error);
  EXPECT_LT(gap_coarse, 1e-6);
  EXPECT_LE(gap_fine, gap_coarse);
  EXPECT_EQ(c.feasible, f.feasible);
}

TEST(IndependentCheckTest, BadOptionsAndSizesAreNamed) {
  IndependentCheckOptions o;
  o.step = 0.5;
  try {
    IndependentCheck(Reference(), KnownParams(), o);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("step must be in (0, 1 / rate_hz], got 0.5"), std::string::npos) << e.what();
  }
  ManeuverParameters p = KnownParams();
  p.p1.conservativeResize(p.p1.size() - 1);
  try {
    IndependentCheck(Reference(), p);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("p1 has " + std::to_string(p.p1.size()) + " values"), std::string::npos) << e.what();
  }
}

// Phase 0 on both routes: the known plan started from a mating point inside the box, on its edge,
// just outside it, and with the Servicer's speed limit 2% below and above the manoeuvre's peak. The
// approach planned from the Observation Point misses its pre-grasp pose from elsewhere: both routes
// must say so too, and name the same checks.
TEST(IndependentCheckTest, SameChecksFireForTheServicerManoeuvresBoxAndSpeed) {
  const ServicerManeuverSpec& spec = Reference().servicer_maneuver;
  struct Case {
    std::string name;
    Vector2d mp;
    double speed_factor;  // max_speed = factor x the manoeuvre's peak speed (0: the scenario's)
  };
  const std::vector<Case> cases = {{"inside", Vector2d(0.3, 0.2), 0.0},
                                   {"on the edge", Vector2d(spec.upper(0), 0.0), 0.0},
                                   {"just outside", Vector2d(spec.upper(0) + 1e-6, 0.0), 0.0},
                                   {"too fast", Vector2d(0.3, 0.2), 0.98},
                                   {"just slow enough", Vector2d(0.3, 0.2), 1.02}};
  for (const Case& c : cases) {
    Scenario s = Reference();
    if (c.speed_factor > 0)
      s.servicer_maneuver.max_speed = c.speed_factor * ServicerManeuverFiguresOf(spec, c.mp).peak_speed;
    ManeuverParameters p = KnownParams();
    p.p3.resize(0);  // the stabilisation after a missed grasp says nothing here
    p.mating_point = c.mp;
    const ValidationReport v = ValidateTrajectory(s, SimulateManeuver(s, p));
    const IndependentReport i = IndependentCheck(s, p);
    ExpectSameVerdict(v, i, c.name);
    EXPECT_TRUE(i.servicer_maneuver_planned) << c.name;
    const bool box = c.name == "just outside", speed = c.name == "too fast";
    EXPECT_EQ(i.fired.count(FiredCheck{1, CheckKind::kServicerBox}) == 1, box) << c.name << ": " << Names(i.fired);
    EXPECT_EQ(i.fired.count(FiredCheck{1, CheckKind::kServicerSpeed}) == 1, speed) << c.name << ": " << Names(i.fired);
    EXPECT_NEAR(i.servicer_peak_speed, ServicerManeuverFiguresOf(spec, c.mp).peak_speed, 1e-7 * i.servicer_peak_speed);
  }
}

}  // namespace
}  // namespace spingrasp
