// A smooth nonlinear program as the solvers see it: min f(x) s.t. g_l <= g(x) <= g_u, x_l <= x <= x_u,
// with exact first derivatives. Problems (planner/problem) implement it; solver adapters consume it.
#pragma once

#include <string>

#include <Eigen/Core>

namespace spingrasp {

/// One evaluation of a problem at x. Derivatives are filled only when asked for.
struct NlpEvaluation {
  double f = 0.0;
  Eigen::VectorXd grad_f;     ///< n
  Eigen::VectorXd g;          ///< m
  Eigen::MatrixXd jac_g;      ///< m x n (dense: the problems here have n <= 32)
  bool has_derivatives = false;
};

class NlpProblem {
 public:
  virtual ~NlpProblem() = default;
  virtual int num_variables() const = 0;
  virtual int num_constraints() const = 0;
  virtual void VariableBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const = 0;
  virtual void ConstraintBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const = 0;
  /// Evaluates f and g at x, and grad_f, jac_g when with_derivatives. Throws only on caller errors
  /// and bugs (SolveNlp rethrows them); a numerically failed evaluation returns false (the solver
  /// then backtracks).
  virtual bool Evaluate(const Eigen::VectorXd& x, bool with_derivatives, NlpEvaluation* out) = 0;
  /// Human-readable name of constraint i, for reports ("collision[via 12](link6, panel_left)").
  virtual std::string ConstraintName(int i) const { return "g[" + std::to_string(i) + "]"; }
};

/// Largest violation of the constraint and variable bounds of `problem` at an evaluation.
double MaxViolation(const NlpProblem& problem, const Eigen::VectorXd& x, const NlpEvaluation& eval,
                    int* worst_index = nullptr);

/// The same over constraint rows [first_row, end_row) only (a NaN row counts as infinitely violated);
/// worst_index gets that row, or -1 when none is violated.
double MaxConstraintViolation(const NlpProblem& problem, const NlpEvaluation& eval, int first_row, int end_row,
                              int* worst_index = nullptr);

}  // namespace spingrasp
