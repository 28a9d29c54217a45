// Constraint generation over SolveNlp (see the header).
#include "planner/solver/row_screening.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace spingrasp {

bool RowScreeningOptions::IsValid(std::string* why) const {
  std::ostringstream e;
  if (!(slack >= 0) || !std::isfinite(slack)) e << "row screening slack must be finite and >= 0, got " << slack;
  else if (max_rounds < 1 || max_rounds > 20) e << "row screening max_rounds must be in 1..20, got " << max_rounds;
  if (why) *why = e.str();
  return e.str().empty();
}

std::vector<int> ScreenRows(const NlpProblem& problem, const NlpEvaluation& at_x, double slack) {
  Eigen::VectorXd gl, gu;
  problem.ConstraintBounds(&gl, &gu);
  std::vector<int> rows;
  for (int i = 0; i < static_cast<int>(gl.size()); ++i) {
    const double g = at_x.g(i);
    const double distance = std::min(g - gl(i), gu(i) - g);  // negative when violated; inf for a free row
    if (gl(i) == gu(i) || !std::isfinite(g) || distance < slack) rows.push_back(i);
  }
  return rows;
}

RowSubsetProblem::RowSubsetProblem(NlpProblem& inner, std::vector<int> rows) : inner_(inner), rows_(std::move(rows)) {
  Eigen::VectorXd gl, gu;
  inner_.ConstraintBounds(&gl, &gu);
  lower_.resize(rows_.size());
  upper_.resize(rows_.size());
  for (size_t k = 0; k < rows_.size(); ++k) {
    if (rows_[k] < 0 || rows_[k] >= gl.size())
      throw std::invalid_argument("RowSubsetProblem: row " + std::to_string(rows_[k]) + " outside 0.." +
                                  std::to_string(gl.size() - 1));
    lower_(k) = gl(rows_[k]);
    upper_(k) = gu(rows_[k]);
  }
}

void RowSubsetProblem::ConstraintBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const {
  *lower = lower_;
  *upper = upper_;
}

bool RowSubsetProblem::Evaluate(const Eigen::VectorXd& x, bool with_derivatives, NlpEvaluation* out) {
  if (!inner_.Evaluate(x, with_derivatives, &full_)) return false;
  const int m = num_constraints();
  out->f = full_.f;
  out->has_derivatives = full_.has_derivatives;
  out->g.resize(m);
  for (int k = 0; k < m; ++k) out->g(k) = full_.g(rows_[k]);
  if (with_derivatives) {
    out->grad_f = full_.grad_f;
    out->jac_g.resize(m, x.size());
    for (int k = 0; k < m; ++k) out->jac_g.row(k) = full_.jac_g.row(rows_[k]);
  }
  return true;
}

SolveResult SolveNlpWithRowScreening(NlpProblem& problem, const PrimalDual& start, const SolverOptions& options,
                                     const RowScreeningOptions& screening, int* rounds, int* rows_out) {
  std::string why;
  if (!screening.IsValid(&why)) throw std::invalid_argument("SolveNlpWithRowScreening: " + why);
  if (rounds) *rounds = 1;
  if (rows_out) *rows_out = problem.num_constraints();
  NlpEvaluation eval;
  // A warm start brings the full problem's multipliers: it solves the full problem.
  if (screening.slack == 0 || options.warm_start || !problem.Evaluate(start.x, false, &eval))
    return SolveNlp(problem, start, options);
  const int m = problem.num_constraints();
  std::vector<char> included(m, 0);
  for (int i : ScreenRows(problem, eval, screening.slack)) included[i] = 1;
  PrimalDual from;
  from.x = start.x;
  SolverOptions round_options = options;
  Eigen::VectorXd lambda_full = Eigen::VectorXd::Zero(m);  // the last round's multipliers, full size
  SolveResult total;
  for (int round = 1;; ++round) {
    const bool last = round == screening.max_rounds;
    if (last) std::fill(included.begin(), included.end(), 1);
    std::vector<int> rows;
    for (int i = 0; i < m; ++i)
      if (included[i]) rows.push_back(i);
    RowSubsetProblem subset(problem, rows);
    from.lambda.resize(static_cast<Eigen::Index>(rows.size()));
    for (size_t k = 0; k < rows.size(); ++k) from.lambda(k) = lambda_full(rows[k]);
    SolveResult r = SolveNlp(subset, from, round_options);
    // Accumulate the effort of every round.
    total.iterations += r.iterations;
    total.evaluations += r.evaluations;
    total.derivative_evaluations += r.derivative_evaluations;
    total.time_s += r.time_s;
    total.value_time_s += r.value_time_s;
    total.derivative_time_s += r.derivative_time_s;
    total.infeasibility_history.insert(total.infeasibility_history.end(), r.infeasibility_history.begin(),
                                       r.infeasibility_history.end());
    // A round's feasible point holds only the rows it carried: it counts if the full problem holds.
    if (r.best_feasible && (!total.best_feasible || r.best_feasible->f < total.best_feasible->f)) {
      NlpEvaluation at_best;
      if (problem.Evaluate(r.best_feasible->x, false, &at_best)) {
        const double v = MaxViolation(problem, r.best_feasible->x, at_best);
        if (v <= AcceptableConstraintViolation(options)) {
          total.best_feasible = r.best_feasible;
          total.best_feasible->max_violation = v;
        }
      }
    }
    if (rounds) *rounds = round;
    if (rows_out) *rows_out = static_cast<int>(rows.size());
    // The full problem at the round's point: if a row that was left out has come within half the
    // screening slack (or is violated, or not finite there), every row near its bound there joins.
    NlpEvaluation full;
    const bool evaluated = problem.Evaluate(r.solution.x, false, &full);
    bool missing = false;
    if (evaluated) {
      for (int i : ScreenRows(problem, full, 0.5 * screening.slack)) missing = missing || !included[i];
      if (missing)
        for (int i : ScreenRows(problem, full, screening.slack)) included[i] = 1;
    }
    if (!missing || last) {
      // Report on the full problem: its violation and worst row, multipliers at full size.
      total.status = r.status;
      total.message = round > 1 ? r.message + " (round " + std::to_string(round) + " of row screening)" : r.message;
      total.solution.x = r.solution.x;
      total.solution.z_lower = r.solution.z_lower;
      total.solution.z_upper = r.solution.z_upper;
      total.solution.lambda = Eigen::VectorXd::Zero(m);
      if (r.solution.lambda.size() == static_cast<Eigen::Index>(rows.size()))
        for (size_t k = 0; k < rows.size(); ++k) total.solution.lambda(rows[k]) = r.solution.lambda(k);
      total.f = r.f;
      if (evaluated) {
        int worst = -1;
        total.max_violation = MaxViolation(problem, r.solution.x, full, &worst);
        total.worst_constraint = worst >= 0 && total.max_violation > 0 ? problem.ConstraintName(worst) : "";
      } else {
        total.max_violation = INFINITY;
        if (Converged(total.status)) total.status = SolveStatus::kEvaluationError;
      }
      return total;
    }
    // The next round resumes from this one's primal-dual point: the rows it kept keep their
    // multipliers, the added ones start at zero (inactive, they were outside the slack). A cold
    // restart would throw away what the round learnt about the active set.
    from.x = r.solution.x;
    from.z_lower = r.solution.z_lower;
    from.z_upper = r.solution.z_upper;
    lambda_full.setZero();
    if (r.solution.lambda.size() == static_cast<Eigen::Index>(rows.size()))
      for (size_t k = 0; k < rows.size(); ++k) lambda_full(rows[k]) = r.solution.lambda(k);
    round_options.warm_start = from.z_lower.size() == from.x.size() && from.z_upper.size() == from.x.size();
  }
}

}  // namespace spingrasp
