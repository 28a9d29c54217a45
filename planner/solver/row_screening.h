// Constraint generation (TrajOpt's way, Schulman et al. 2014): the NLP Ipopt sees carries only the
// inequality rows that are within a screening slack of their bounds, plus every equality; after the
// solve the full problem is evaluated, and if an omitted row is violated (or has come within half the
// screening slack) the rows near their bounds at that point are added and the solve resumes from it.
// Most rows of the approach NLP are signed distances of pairs that stay far apart; each one costs
// Ipopt's linear algebra at every iteration whether it is near or not (docs/history/2026-12-20-solve-time.md).
//
// Nothing is lost: the returned result's violation and worst constraint are those of the full
// problem, and its multipliers are the full problem's size (zero on the omitted rows, which are
// inactive there). The dense validator checks every trajectory regardless.
#pragma once

#include <vector>

#include "planner/solver/solver.h"

namespace spingrasp {

struct RowScreeningOptions {
  /// An inequality row enters the NLP when its slack (distance to its nearer finite bound, in the
  /// row's own units: m, rad, rad/s, cosines) is below this. 0 = no screening (every row, one solve).
  double slack = 0.0;
  int max_rounds = 4;  ///< solves at most; the last one carries every row
  bool IsValid(std::string* why) const;
};

/// The rows of `problem` that a solve from x would carry: equalities, rows within `slack` of a bound,
/// and rows whose value at x is not finite.
std::vector<int> ScreenRows(const NlpProblem& problem, const NlpEvaluation& at_x, double slack);

/// A view of `inner` with only the constraint rows `rows` (in that order).
class RowSubsetProblem : public NlpProblem {
 public:
  RowSubsetProblem(NlpProblem& inner, std::vector<int> rows);
  int num_variables() const override { return inner_.num_variables(); }
  int num_constraints() const override { return static_cast<int>(rows_.size()); }
  void VariableBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override {
    inner_.VariableBounds(lower, upper);
  }
  void ConstraintBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override;
  bool Evaluate(const Eigen::VectorXd& x, bool with_derivatives, NlpEvaluation* out) override;
  std::string ConstraintName(int i) const override { return inner_.ConstraintName(rows_.at(i)); }

 private:
  NlpProblem& inner_;
  std::vector<int> rows_;
  Eigen::VectorXd lower_, upper_;
  NlpEvaluation full_;
};

/// SolveNlp with constraint generation. Iterations, evaluations and times add up over the rounds;
/// `rounds` (if given) gets the number of solves and `rows` the row count of the last one.
SolveResult SolveNlpWithRowScreening(NlpProblem& problem, const PrimalDual& start, const SolverOptions& options,
                                     const RowScreeningOptions& screening, int* rounds = nullptr, int* rows = nullptr);

}  // namespace spingrasp
