// The reference scenario's mass ratio matters (a fixed-base controller would fail): a joint
// trajectory planned as if the base were held fixed (the straight line to a configuration that reaches
// the pre-grasp pose with the base at rest) misses the pre-grasp pose by far more than the validator's
// tolerance once the base floats freely, over keys across the demo region. And the same plan does hit
// it when the bus is made so heavy that it hardly reacts, so the miss is the base's reaction and
// nothing else.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "planner/model/scenario.h"
#include "tests/support/reference_scenario.h"
#include "planner/problem/grasp_task.h"
#include "planner/search/initial_guess.h"
#include "planner/spline/joint_spline_layout.h"
#include "planner/validation/maneuver.h"

namespace spingrasp {
namespace {

const Scenario& Reference() { return testing::ReferenceScenario(); }

// The pre-grasp miss [m] and the base's turn [deg] of the fixed-base plan for `task`, flown on `s`;
// false if the fixed-base pose itself is not reached.
bool FixedBasePlanMiss(const Scenario& s, const GraspTask& task, double* miss, double* turn_deg) {
  const TargetMotion target = MakeTargetMotion(s, task);
  const PreGraspIkResult ik = ProjectOntoPreGrasp(s, target, s.theta_in, 300);
  if (ik.residual > 1e-6) return false;
  ManeuverParameters p;
  p.task = task;
  p.p1 = JointSplineLayout::Approach(ApproachLayoutSpec{s.phases.approach, s.theta_in, 1, 4, s.robot.num_joints()})
             .StraightLineParameters(ik.theta);
  SimulationOptions options;
  options.include_tracking = false;
  const ValidationReport r = ValidateTrajectory(s, SimulateManeuver(s, p, options));
  *miss = r.pregrasp_position_error;
  *turn_deg = r.base_rotation_approach_deg;
  return true;
}

TEST(FixedBaseCounterExample, AFixedBasePlanMissesThePreGraspPoseByFar) {
  const Scenario& s = Reference();
  Scenario heavy = s;
  // The same Servicer with 2000 t and 10^6 kg m^2 added at the bus centre: a fixed base, in effect.
  RigidInertia ballast;
  ballast.mass = 2e6;
  ballast.inertia_com = 1e6 * Matrix3d::Identity();
  heavy.robot = s.robot.WithPayload(0, ballast, Posed::Identity());
  int keys = 0;
  for (double phi1 : {30.0, 60.0})
    for (double phi2 : {0.0, 45.0})
      for (double phi3 : {0.0, 90.0, 180.0, 270.0}) {
        const GraspTask task = GraspTask::FromDegrees(phi1, phi2, phi3, 4);
        double miss = 0, turn = 0, heavy_miss = 0, heavy_turn = 0;
        if (!FixedBasePlanMiss(s, task, &miss, &turn)) continue;
        ASSERT_TRUE(FixedBasePlanMiss(heavy, task, &heavy_miss, &heavy_turn));
        ++keys;
        EXPECT_GT(miss, 50 * s.tolerances.pose_position) << task.ToString() << ": base turned " << turn << " deg";
        EXPECT_GT(turn, 2.0) << task.ToString();
        EXPECT_LT(heavy_miss, s.tolerances.pose_position) << task.ToString();
      }
  EXPECT_GE(keys, 8) << "too few keys where the fixed-base pose is reachable for the test to mean much";
}

}  // namespace
}  // namespace spingrasp
