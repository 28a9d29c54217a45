// CompleteManeuver, the pipeline the global search and the online planner share: from the known
// feasible start's approach solution, the stabilised manoeuvre it makes must be judged as the whole
// manoeuvre simulated afresh is (the appended stabilisation against a full re-simulation), and each of
// its ways to stop short (the stabilisation not planned, no solve time left, a stop request, an
// approach that fails its check, a quick round) must leave the result that says so.
#include <gtest/gtest.h>

#include <atomic>

#include "planner/search/global_search.h"
#include "planner/validation/complete_maneuver.h"
#include "tests/support/known_feasible_start.h"
#include "tests/support/reference_scenario.h"

namespace spingrasp {
namespace {

const Scenario& Reference() { return testing::ReferenceScenario(); }

GraspTask KnownTask() {
  return GraspTask::FromDegrees(testing::kKnownFeasiblePhiDeg[0], testing::kKnownFeasiblePhiDeg[1],
                                testing::kKnownFeasiblePhiDeg[2], testing::kKnownFeasibleSpinDegS);
}

// The known feasible start's approach solution (the search's p1), solved once per process.
const Eigen::VectorXd& KnownP1() {
  static const Eigen::VectorXd p1 =
      RunStart(Reference(), KnownTask(), testing::kKnownFeasibleStart, SearchOptions()).p1;
  return p1;
}

ManeuverParameters ParamsOf(const Eigen::VectorXd& p1) {
  ManeuverParameters params;
  params.task = KnownTask();
  params.p1 = p1;
  return params;
}

CompletionOptions SearchLike() {
  CompletionOptions options;
  options.stabilisation_solver = SolverOptions::TableGeneration();
  return options;
}

CompletedManeuver Complete(const Eigen::VectorXd& p1, const CompletionOptions& options) {
  ApproachProblem problem(Reference(), KnownTask());
  return CompleteManeuver(Reference(), problem, p1, problem.target_motion(), ParamsOf(p1), options);
}

TEST(CompleteManeuver, StabilisedManeuverIsJudgedAsItsFullReSimulation) {
  const CompletedManeuver m = Complete(KnownP1(), SearchLike());
  ASSERT_TRUE(m.validated);
  ASSERT_TRUE(m.report.feasible) << m.report.BriefReport();
  EXPECT_TRUE(m.report.stabilisation_checked);
  EXPECT_TRUE(m.stabilisation_ran);
  ASSERT_EQ(m.stabilisation_solves.size(), 1u);
  EXPECT_EQ(m.params.p3, m.stabilisation_solves.back().solution.x);
  EXPECT_EQ(m.params.p1, KnownP1());
  // The appended stabilisation against the whole manoeuvre simulated from its parameters.
  ManeuverTrajectory whole;
  const ValidationReport again = ValidateWholeManeuver(Reference(), m.params, SimulationOptions(),
                                                       ValidationTolerances(), &whole);
  EXPECT_TRUE(again.feasible) << again.BriefReport();
  EXPECT_EQ(whole.samples.size(), m.trajectory.samples.size());
  EXPECT_NEAR(again.gamma_margin, m.gamma_margin, 1e-9);
  EXPECT_EQ(m.gamma_margin, m.report.gamma_margin);
  // Gamma_energy is the approach spline's: a fresh problem at the same point gives it.
  ApproachProblem fresh(Reference(), KnownTask());
  NlpEvaluation eval;
  ASSERT_TRUE(fresh.Evaluate(KnownP1(), false, &eval));
  EXPECT_GT(m.gamma_energy, 0.0);
  EXPECT_EQ(m.gamma_energy, fresh.last_diagnostics().gamma_energy);
}

TEST(CompleteManeuver, WithoutStabilisationTheApproachAndTrackingDecide) {
  CompletionOptions options = SearchLike();
  options.plan_stabilisation = false;
  const CompletedManeuver m = Complete(KnownP1(), options);
  EXPECT_TRUE(m.validated);
  EXPECT_TRUE(m.report.feasible);
  EXPECT_FALSE(m.report.stabilisation_checked);
  EXPECT_FALSE(m.stabilisation_ran);
  EXPECT_TRUE(m.stabilisation_solves.empty());
  EXPECT_EQ(m.params.p3.size(), 0);
}

TEST(CompleteManeuver, NoSolveTimeLeftLeavesTheManeuverUnjudged) {
  CompletionOptions options = SearchLike();
  options.solve_time_left = [] { return 0.0; };
  const CompletedManeuver m = Complete(KnownP1(), options);
  EXPECT_FALSE(m.validated);
  EXPECT_TRUE(m.out_of_time);
  EXPECT_FALSE(m.stabilisation_ran);
  EXPECT_TRUE(m.stabilisation_solves.empty());
  EXPECT_TRUE(m.trajectory.samples.empty());
  EXPECT_EQ(m.gamma_energy, 0.0);
}

TEST(CompleteManeuver, AStopBeforeTheStabilisationIsNoPlan) {
  std::atomic<bool> stop{true};
  CompletionOptions options = SearchLike();
  options.stop = &stop;
  const CompletedManeuver m = Complete(KnownP1(), options);
  EXPECT_TRUE(m.validated);
  EXPECT_TRUE(m.stabilisation_ran);
  EXPECT_TRUE(m.stabilisation_solves.empty());
  EXPECT_FALSE(m.report.feasible);
  EXPECT_TRUE(m.report.approach_ok);  // the approach and tracking passed; only the stop denied the plan
}

TEST(CompleteManeuver, AnApproachThatFailsItsCheckIsNotStabilised) {
  // The straight line to the middle of the ranges from the start: the pre-grasp pose is not reached.
  ApproachProblem problem(Reference(), KnownTask());
  const Eigen::VectorXd lo = Reference().robot.LowerLimits(), hi = Reference().robot.UpperLimits();
  const Eigen::VectorXd p1 = problem.StraightLineTo(0.5 * (lo + hi));
  for (bool energy_when_infeasible : {false, true}) {
    CompletionOptions options = SearchLike();
    options.energy_when_infeasible = energy_when_infeasible;
    const CompletedManeuver m =
        CompleteManeuver(Reference(), problem, p1, problem.target_motion(), ParamsOf(p1), options);
    EXPECT_TRUE(m.validated);
    EXPECT_FALSE(m.report.feasible);
    EXPECT_FALSE(m.stabilisation_ran);
    EXPECT_TRUE(m.stabilisation_solves.empty());
    EXPECT_EQ(m.params.p3.size(), 0);
    EXPECT_EQ(m.gamma_energy > 0.0, energy_when_infeasible);
  }
}

TEST(CompleteManeuver, AQuickRoundIsResumedOnlyWhenItsPlanFails) {
  CompletionOptions options = SearchLike();
  options.quick_iterations = 1;
  const CompletedManeuver m = Complete(KnownP1(), options);
  ASSERT_TRUE(m.validated);
  ASSERT_FALSE(m.stabilisation_solves.empty());
  ASSERT_LE(m.stabilisation_solves.size(), 2u);
  EXPECT_LE(m.stabilisation_solves.front().iterations, 1);
  if (m.stabilisation_solves.size() == 1) {
    // Not resumed: the quick round's plan passed (or its solve had already converged).
    EXPECT_TRUE(m.report.feasible || Converged(m.stabilisation_solves.front().status));
  } else {
    EXPECT_LE(m.stabilisation_solves.back().iterations, options.stabilisation_solver.max_iterations);
    EXPECT_EQ(m.params.p3, m.stabilisation_solves.back().solution.x);
  }
}

}  // namespace
}  // namespace spingrasp
