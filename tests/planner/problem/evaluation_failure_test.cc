// What an NLP evaluation does with an exception: a numerical failure of the dynamics (the
// integrator's step limit, NumericalFailure) is a failed evaluation, on which Ipopt backtracks; any
// other exception is a bug or a caller's error and propagates, out of Evaluate and out of SolveNlp,
// instead of reading as "evaluation failed".
#include <gtest/gtest.h>

#include <stdexcept>

#include "planner/dynamics/numerical_failure.h"
#include "planner/problem/approach_problem.h"
#include "planner/solver/solver.h"
#include "tests/support/random_chain.h"
#include "tests/support/reference_scenario.h"

namespace spingrasp {
namespace {

const GraspTask kTask = GraspTask::FromDegrees(30, 0, 45, 4);

// Spline coefficients far outside the joint ranges, alternating in sign: joint rates of about 1e6
// rad/s, which the base integration's error control cannot follow within its step limit.
Eigen::VectorXd Violent(const ApproachProblem& problem) {
  Eigen::VectorXd x = problem.StraightLineTo(testing::ReferenceScenario().theta_in);
  for (int i = 0; i < x.size(); ++i) x(i) += (i % 2 == 0 ? 1.0 : -1.0) * 1e6;
  return x;
}

TEST(EvaluationFailure, TheIntegratorsStepLimitIsAFailedEvaluation) {
  ApproachProblem problem(testing::ReferenceScenario(), kTask);
  const Eigen::VectorXd x = Violent(problem);
  // The same integration outside Evaluate: this x does reach the step limit, as a NumericalFailure.
  EXPECT_THROW(problem.FreezeStepSequence(x), NumericalFailure);
  problem.Unfreeze();
  NlpEvaluation out;
  bool ok = true;
  EXPECT_NO_THROW(ok = problem.Evaluate(x, false, &out));
  EXPECT_FALSE(ok);
}

TEST(EvaluationFailure, AnErrorThatIsNotNumericalPropagates) {
  // A problem whose scenario changed under it (it holds a reference): the robot now has 6 joints,
  // the spline 7. The dynamics' size check throws std::invalid_argument inside the integration.
  Scenario scenario = testing::ReferenceScenario();
  ApproachProblem problem(scenario, kTask);
  const Eigen::VectorXd x = problem.StraightLineTo(scenario.theta_in);
  NlpEvaluation out;
  ASSERT_TRUE(problem.Evaluate(x, false, &out));
  scenario.robot = testing::RandomChain(1, 6);
  try {
    problem.Evaluate(x, false, &out);
    FAIL() << "Evaluate returned instead of throwing";
  } catch (const NumericalFailure& e) {
    FAIL() << "a size mismatch reported as a numerical failure: " << e.what();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected 6"), std::string::npos) << e.what();
  }
}

// A one-variable NLP, min (x - 1)^2, whose Evaluate fails as told.
class ScriptedNlp : public NlpProblem {
 public:
  enum class Failure { kNone, kReturnFalse, kLogicError };
  explicit ScriptedNlp(Failure failure) : failure_(failure) {}
  int num_variables() const override { return 1; }
  int num_constraints() const override { return 0; }
  void VariableBounds(Eigen::VectorXd* lo, Eigen::VectorXd* hi) const override {
    *lo = Eigen::VectorXd::Constant(1, -10.0);
    *hi = Eigen::VectorXd::Constant(1, 10.0);
  }
  void ConstraintBounds(Eigen::VectorXd* lo, Eigen::VectorXd* hi) const override {
    lo->resize(0);
    hi->resize(0);
  }
  bool Evaluate(const Eigen::VectorXd& x, bool with_derivatives, NlpEvaluation* out) override {
    if (failure_ == Failure::kLogicError) throw std::logic_error("scripted bug");
    out->f = (x(0) - 1.0) * (x(0) - 1.0);
    out->g.resize(0);
    out->has_derivatives = with_derivatives;
    if (with_derivatives) {
      out->grad_f = Eigen::VectorXd::Constant(1, 2.0 * (x(0) - 1.0));
      out->jac_g.resize(0, 1);
    }
    return failure_ != Failure::kReturnFalse;
  }

 private:
  Failure failure_;
};

PrimalDual StartAtZero() {
  PrimalDual start;
  start.x = Eigen::VectorXd::Zero(1);
  return start;
}

TEST(EvaluationFailure, SolveNlpRethrowsWhatEvaluateThrew) {
  ScriptedNlp bug(ScriptedNlp::Failure::kLogicError);
  EXPECT_THROW(SolveNlp(bug, StartAtZero(), SolverOptions()), std::logic_error);
}

TEST(EvaluationFailure, SolveNlpReportsAFailedEvaluationAsAStatus) {
  ScriptedNlp failing(ScriptedNlp::Failure::kReturnFalse);
  SolveResult result;
  EXPECT_NO_THROW(result = SolveNlp(failing, StartAtZero(), SolverOptions()));
  EXPECT_FALSE(Converged(result.status)) << result.message;
  ScriptedNlp fine(ScriptedNlp::Failure::kNone);
  EXPECT_TRUE(Converged(SolveNlp(fine, StartAtZero(), SolverOptions()).status));
}

}  // namespace
}  // namespace spingrasp
