// Constraint generation (planner/solver/row_screening.h) on a problem whose answer is known in closed
// form: min |x - (2, 2)|^2 s.t. x0 + x1 <= 3 (active at the optimum (1.5, 1.5)), x0 - x1 = 0, and
// far half-planes x0 <= 50 + k that never matter. From x = 0 the active row is 3 away, so a screening
// slack of 1 leaves it out of the first round; that round ends at (2, 2), violating it, and the second
// round must bring it in and land on the true optimum.
#include <gtest/gtest.h>

#include <cmath>

#include "planner/solver/row_screening.h"

namespace spingrasp {
namespace {

constexpr int kFarRows = 20;

class HalfPlanes : public NlpProblem {
 public:
  int num_variables() const override { return 2; }
  int num_constraints() const override { return 2 + kFarRows; }
  void VariableBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override {
    lower->setConstant(2, -100.0);
    upper->setConstant(2, 100.0);
  }
  void ConstraintBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override {
    lower->setConstant(num_constraints(), -INFINITY);
    upper->resize(num_constraints());
    (*upper)(0) = 3.0;                              // x0 + x1 <= 3
    (*lower)(1) = (*upper)(1) = 0.0;                // x0 - x1 = 0
    for (int k = 0; k < kFarRows; ++k) (*upper)(2 + k) = 50.0 + k;  // x0 <= 50 + k
  }
  bool Evaluate(const Eigen::VectorXd& x, bool with_derivatives, NlpEvaluation* out) override {
    const Eigen::Vector2d d = x - Eigen::Vector2d(2.0, 2.0);
    out->f = d.squaredNorm();
    out->g.resize(num_constraints());
    out->g(0) = x(0) + x(1);
    out->g(1) = x(0) - x(1);
    for (int k = 0; k < kFarRows; ++k) out->g(2 + k) = x(0);
    out->has_derivatives = with_derivatives;
    if (with_derivatives) {
      out->grad_f = 2.0 * d;
      out->jac_g.setZero(num_constraints(), 2);
      out->jac_g.row(0) << 1.0, 1.0;
      out->jac_g.row(1) << 1.0, -1.0;
      for (int k = 0; k < kFarRows; ++k) out->jac_g(2 + k, 0) = 1.0;
    }
    return true;
  }
};

PrimalDual Origin() {
  PrimalDual start;
  start.x = Eigen::Vector2d::Zero();
  return start;
}

TEST(RowScreening, ScreenKeepsEqualitiesAndNearRowsOnly) {
  HalfPlanes problem;
  NlpEvaluation eval;
  ASSERT_TRUE(problem.Evaluate(Eigen::Vector2d(1.4, 1.4), false, &eval));
  EXPECT_EQ(ScreenRows(problem, eval, 1.0), (std::vector<int>{0, 1}));  // slack 0.2 and the equality
  ASSERT_TRUE(problem.Evaluate(Eigen::Vector2d(0.0, 0.0), false, &eval));
  EXPECT_EQ(ScreenRows(problem, eval, 1.0), (std::vector<int>{1}));     // slack 3: out
  EXPECT_EQ(ScreenRows(problem, eval, 51.5).size(), 4u);                // rows 0, 1 and x0 <= 50, 51
}

TEST(RowScreening, SubsetProblemSelectsRowsValuesAndDerivatives) {
  HalfPlanes problem;
  RowSubsetProblem subset(problem, {0, 3});
  NlpEvaluation full, part;
  const Eigen::Vector2d x(0.3, -0.7);
  ASSERT_TRUE(problem.Evaluate(x, true, &full));
  ASSERT_TRUE(subset.Evaluate(x, true, &part));
  ASSERT_EQ(subset.num_constraints(), 2);
  EXPECT_EQ(part.g(0), full.g(0));
  EXPECT_EQ(part.g(1), full.g(3));
  EXPECT_EQ(part.jac_g.row(1), full.jac_g.row(3));
  EXPECT_EQ(part.grad_f, full.grad_f);
  Eigen::VectorXd lo, hi;
  subset.ConstraintBounds(&lo, &hi);
  EXPECT_EQ(hi(1), 51.0);
  EXPECT_EQ(subset.ConstraintName(1), problem.ConstraintName(3));
  EXPECT_THROW(RowSubsetProblem(problem, {0, 22}), std::invalid_argument);
}

TEST(RowScreening, AnOmittedRowThatTheSolutionViolatesJoinsAndTheOptimumIsTheFullProblems) {
  HalfPlanes problem;
  const SolverOptions options;
  const SolveResult full = SolveNlp(problem, Origin(), options);
  ASSERT_TRUE(Converged(full.status)) << full.BriefReport();
  RowScreeningOptions screening;
  screening.slack = 1.0;
  int rounds = 0, rows = 0;
  const SolveResult screened = SolveNlpWithRowScreening(problem, Origin(), options, screening, &rounds, &rows);
  ASSERT_TRUE(Converged(screened.status)) << screened.BriefReport();
  EXPECT_EQ(rounds, 2);
  EXPECT_EQ(rows, 2);  // the far rows never joined
  EXPECT_NEAR(screened.solution.x(0), 1.5, 1e-6);
  EXPECT_NEAR(screened.solution.x(1), 1.5, 1e-6);
  EXPECT_LT((screened.solution.x - full.solution.x).norm(), 1e-6);
  EXPECT_LE(screened.max_violation, 1e-6);
  EXPECT_GE(screened.iterations, 2);
  // Multipliers at the full problem's size: the active row carries one, the omitted rows none.
  ASSERT_EQ(screened.solution.lambda.size(), problem.num_constraints());
  EXPECT_GT(std::abs(screened.solution.lambda(0)), 0.1);
  for (int k = 2; k < problem.num_constraints(); ++k) EXPECT_EQ(screened.solution.lambda(k), 0.0);
}

TEST(RowScreening, OneRoundCarriesEveryRowAndOffMeansThePlainSolve) {
  HalfPlanes problem;
  const SolverOptions options;
  RowScreeningOptions screening;
  screening.slack = 1.0;
  screening.max_rounds = 1;  // the last round carries every row
  int rounds = 0, rows = 0;
  SolveResult r = SolveNlpWithRowScreening(problem, Origin(), options, screening, &rounds, &rows);
  EXPECT_EQ(rounds, 1);
  EXPECT_EQ(rows, problem.num_constraints());
  EXPECT_NEAR(r.solution.x(0), 1.5, 1e-6);
  screening = RowScreeningOptions();  // slack 0: off
  r = SolveNlpWithRowScreening(problem, Origin(), options, screening, &rounds, &rows);
  EXPECT_EQ(r.BriefReport(), SolveNlp(problem, Origin(), options).BriefReport());
}

TEST(RowScreening, BadOptionsAreRejectedByName) {
  HalfPlanes problem;
  RowScreeningOptions screening;
  screening.slack = -0.1;
  std::string why;
  EXPECT_FALSE(screening.IsValid(&why));
  EXPECT_NE(why.find("slack"), std::string::npos) << why;
  EXPECT_THROW(SolveNlpWithRowScreening(problem, Origin(), SolverOptions(), screening), std::invalid_argument);
  screening.slack = 1.0;
  screening.max_rounds = 0;
  EXPECT_FALSE(screening.IsValid(&why));
  EXPECT_NE(why.find("max_rounds"), std::string::npos) << why;
}

}  // namespace
}  // namespace spingrasp
