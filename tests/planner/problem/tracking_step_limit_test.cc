// The step limits of the tracking simulation (the validator's adaptive run of the tracking law): a law
// too stiff for the explicit integrator, here a pose gain of 1e9 1/s, ends with an error that says so
// after a bounded number of steps instead of running for hours; the same start with the scenario's
// own gains integrates to finite samples.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "planner/integration/base_motion.h"
#include "planner/problem/approach_problem.h"
#include "planner/problem/tracking.h"
#include "tests/support/reference_scenario.h"

namespace spingrasp {
namespace {

std::vector<double> TrackingSamples(const Scenario& s) {
  const double t_start = s.phases.t0 + s.phases.approach;
  std::vector<double> times;
  for (int k = 1; k <= 100; ++k) times.push_back(t_start + 0.01 * k);
  return times;
}

TEST(TrackingStepLimit, AStiffLawStopsWithAClearError) {
  const Scenario& scenario = testing::ReferenceScenario();
  const ApproachProblem problem(scenario, GraspTask::FromDegrees(30, 0, 45, 4));
  TrackingOptions options;
  options.position_gain = 1e9;
  options.error_saturation = 1e3;  // no saturation: the full gain acts on the error
  try {
    SimulateTracking(scenario, problem.target_motion(), scenario.theta_in, StateOfPose(Posed::Identity()),
                     TrackingSamples(scenario), options);
    FAIL() << "a pose gain of 1e9 1/s integrated without reaching the step limit";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("SimulateTracking: step limit reached"), std::string::npos) << what;
    EXPECT_NE(what.find("too stiff or not finite"), std::string::npos) << what;
  }
}

TEST(TrackingStepLimit, TheScenariosOwnGainsIntegrate) {
  const Scenario& scenario = testing::ReferenceScenario();
  const ApproachProblem problem(scenario, GraspTask::FromDegrees(30, 0, 45, 4));
  const TrackingResult r = SimulateTracking(scenario, problem.target_motion(), scenario.theta_in,
                                            StateOfPose(Posed::Identity()), TrackingSamples(scenario), TrackingOptions());
  ASSERT_EQ(r.samples.size(), 100u);
  for (const TrackingSample& s : r.samples) EXPECT_TRUE(s.q.allFinite() && s.qd.allFinite() && s.base.allFinite());
}

}  // namespace
}  // namespace spingrasp
