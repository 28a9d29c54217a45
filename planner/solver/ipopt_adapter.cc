// Ipopt adapter: an internal TNLP over NlpProblem that caches evaluations keyed on x (Ipopt asks for
// f, g and their derivatives in separate callbacks at the same point), plus SolveNlp.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include "planner/solver/kkt_ldl.h"
#include "planner/solver/solver.h"

namespace spingrasp {

double MaxConstraintViolation(const NlpProblem& problem, const NlpEvaluation& eval, int first_row, int end_row,
                              int* worst) {
  Eigen::VectorXd gl, gu;
  problem.ConstraintBounds(&gl, &gu);
  double v = 0.0;
  if (worst) *worst = -1;
  for (int i = first_row; i < end_row; ++i) {
    const double vi = std::max({0.0, gl(i) - eval.g(i), eval.g(i) - gu(i)});
    if (vi > v || std::isnan(eval.g(i))) {
      v = std::isnan(eval.g(i)) ? INFINITY : vi;
      if (worst) *worst = i;
    }
  }
  return v;
}

double MaxViolation(const NlpProblem& problem, const Eigen::VectorXd& x, const NlpEvaluation& eval, int* worst) {
  double v = MaxConstraintViolation(problem, eval, 0, static_cast<int>(eval.g.size()), worst);
  Eigen::VectorXd xl, xu;
  problem.VariableBounds(&xl, &xu);
  for (int i = 0; i < x.size(); ++i) v = std::max({v, xl(i) - x(i), x(i) - xu(i)});
  return v;
}

namespace {

class IpoptAdapter : public Ipopt::TNLP {
 public:
  IpoptAdapter(NlpProblem& problem, const PrimalDual& start, bool warm, bool dense_bfgs,
               std::optional<std::chrono::steady_clock::time_point> deadline, const std::atomic<bool>* stop,
               const StallRule& stall, double feasible_violation, bool stop_at_feasible)
      : problem_(problem), start_(start), warm_(warm), dense_bfgs_(dense_bfgs), deadline_(deadline), stop_(stop),
        stall_(stall),
        stop_at_feasible_(stop_at_feasible), n_(problem.num_variables()), m_(problem.num_constraints()),
        feasible_violation_(feasible_violation) {
    problem_.VariableBounds(&xl_, &xu_);
    problem_.ConstraintBounds(&gl_, &gu_);
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = n_;
    m = m_;
    nnz_jac = n_ * m_;
    nnz_h = dense_bfgs_ ? n_ * (n_ + 1) / 2 : 0;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override {
    for (int i = 0; i < n_; ++i) {
      x_l[i] = std::isfinite(xl_(i)) ? xl_(i) : -1e20;
      x_u[i] = std::isfinite(xu_(i)) ? xu_(i) : 1e20;
    }
    for (int i = 0; i < m_; ++i) {
      g_l[i] = std::isfinite(gl_(i)) ? gl_(i) : -1e20;
      g_u[i] = std::isfinite(gu_(i)) ? gu_(i) : 1e20;
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number* z_L,
                          Ipopt::Number* z_U, Ipopt::Index, bool init_lambda, Ipopt::Number* lambda) override {
    if (init_x)
      for (int i = 0; i < n_; ++i) x[i] = start_.x(i);
    if (init_z) {
      if (!warm_ || start_.z_lower.size() != n_ || start_.z_upper.size() != n_) return false;
      for (int i = 0; i < n_; ++i) {
        z_L[i] = start_.z_lower(i);
        z_U[i] = start_.z_upper(i);
      }
    }
    if (init_lambda) {
      if (!warm_ || start_.lambda.size() != m_) return false;
      for (int i = 0; i < m_; ++i) lambda[i] = start_.lambda(i);
    }
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Number& obj) override {
    if (!Ensure(x, new_x, false)) return false;
    obj = eval_.f;
    return true;
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Number* grad) override {
    if (!Ensure(x, new_x, true)) return false;
    for (int i = 0; i < n_; ++i) grad[i] = eval_.grad_f(i);
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Index, Ipopt::Number* g) override {
    if (!Ensure(x, new_x, false)) return false;
    for (int i = 0; i < m_; ++i) g[i] = eval_.g(i);
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Index, Ipopt::Index, Ipopt::Index* iRow,
                  Ipopt::Index* jCol, Ipopt::Number* values) override {
    if (values == nullptr) {
      int k = 0;
      for (int i = 0; i < m_; ++i)
        for (int j = 0; j < n_; ++j, ++k) {
          iRow[k] = i;
          jCol[k] = j;
        }
      return true;
    }
    if (!Ensure(x, new_x, true)) return false;
    int k = 0;
    for (int i = 0; i < m_; ++i)
      for (int j = 0; j < n_; ++j) values[k++] = eval_.jac_g(i, j);
    return true;
  }
  // The dense quasi-Newton Hessian of the Lagrangian (SolverOptions::Hessian::kDenseBfgs), passed to
  // Ipopt as if exact: the problems here have n <= 16 variables, so one dense n x n block in the KKT
  // system is cheaper than Ipopt's limited-memory low-rank update (two extra solves per stored pair
  // and iteration) and keeps the whole curvature history instead of the last few pairs.
  bool eval_h(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* iRow, Ipopt::Index* jCol,
              Ipopt::Number* values) override {
    if (values == nullptr) {
      int k = 0;
      for (int i = 0; i < n_; ++i)
        for (int j = 0; j <= i; ++j, ++k) {
          iRow[k] = i;
          jCol[k] = j;
        }
      return true;
    }
    if (!Ensure(x, new_x, true)) return false;
    const Eigen::Map<const Eigen::VectorXd> lam(lambda, m_);
    if (B_.size() == 0) B_ = Eigen::MatrixXd::Identity(n_, n_);
    if (bfgs_x_.size() == n_ && bfgs_x_ != cached_x_) {
      // The secant pair of the Lagrangian with today's multipliers at both points.
      const Eigen::VectorXd s = cached_x_ - bfgs_x_;
      const Eigen::VectorXd y = obj_factor * (eval_.grad_f - bfgs_grad_f_) + (eval_.jac_g - bfgs_jac_).transpose() * lam;
      if (!bfgs_scaled_ && y.dot(s) > 0) {
        B_ = Eigen::MatrixXd::Identity(n_, n_) * (y.squaredNorm() / y.dot(s));  // Shanno-Phua initial scaling
        bfgs_scaled_ = true;
      }
      DampedBfgsUpdate(s, y);
    }
    bfgs_x_ = cached_x_;
    bfgs_grad_f_ = eval_.grad_f;
    bfgs_jac_ = eval_.jac_g;
    int k = 0;
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j <= i; ++j) values[k++] = B_(i, j);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index, const Ipopt::Number* x, const Ipopt::Number* z_L,
                         const Ipopt::Number* z_U, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number* lambda,
                         Ipopt::Number obj, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    final_.x = Eigen::Map<const Eigen::VectorXd>(x, n_);
    final_.z_lower = Eigen::Map<const Eigen::VectorXd>(z_L, n_);
    final_.z_upper = Eigen::Map<const Eigen::VectorXd>(z_U, n_);
    final_.lambda = Eigen::Map<const Eigen::VectorXd>(lambda, m_);
    final_f_ = obj;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index iter, Ipopt::Number, Ipopt::Number inf_pr,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Index, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    infeasibility_history_.push_back(inf_pr);
    // false makes Ipopt stop with User_Requested_Stop (also from its restoration phase).
    if (deadline_ && std::chrono::steady_clock::now() >= *deadline_) return false;
    if (stop_ != nullptr && stop_->load(std::memory_order_relaxed)) {
      stopped_by_caller_ = true;
      return false;
    }
    // The restoration phase reports its own problem's infeasibility: the rule waits for it to end.
    if (stall_.enabled() && mode == Ipopt::RegularMode && Stalled()) {
      stalled_ = true;
      return false;
    }
    if (stop_at_feasible_ && best_feasible_) {
      stopped_at_feasible_ = true;
      return false;
    }
    return true;
  }
  bool stalled() const { return stalled_; }
  bool stopped_by_caller() const { return stopped_by_caller_; }
  bool stopped_at_feasible() const { return stopped_at_feasible_; }

  const PrimalDual& final_point() const { return final_; }
  double final_f() const { return final_f_; }
  int iterations() const { return iterations_; }
  int evaluations() const { return evaluations_; }
  int derivative_evaluations() const { return derivative_evaluations_; }
  bool evaluation_failed() const { return evaluation_failed_; }
  std::exception_ptr evaluate_error() const { return evaluate_error_; }
  double value_time_s() const { return value_time_s_; }
  double derivative_time_s() const { return derivative_time_s_; }
  const std::vector<double>& infeasibility_history() const { return infeasibility_history_; }
  const std::optional<FeasibleIterate>& best_feasible() const { return best_feasible_; }

 private:
  // Evaluates at x unless the cache already holds it (with derivatives if needed).
  bool Ensure(const Ipopt::Number* x, bool new_x, bool derivatives) {
    const Eigen::Map<const Eigen::VectorXd> xv(x, n_);
    const bool same = !new_x && cached_ && cached_x_ == xv;
    if (same && (!derivatives || eval_.has_derivatives)) return cached_ok_;
    cached_x_ = xv;
    cached_ = true;
    ++evaluations_;
    if (derivatives) ++derivative_evaluations_;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      cached_ok_ = problem_.Evaluate(cached_x_, derivatives, &eval_) && std::isfinite(eval_.f) && eval_.g.allFinite() &&
                   (!derivatives || (eval_.grad_f.allFinite() && eval_.jac_g.allFinite()));
    } catch (...) {
      // Not a failed evaluation (that returns false) but a bug or a caller's error. Ipopt catches
      // every exception and returns NonIpopt_Exception_Thrown; SolveNlp rethrows this one.
      cached_ = false;
      evaluate_error_ = std::current_exception();
      throw;
    }
    (derivatives ? derivative_time_s_ : value_time_s_) +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!cached_ok_) evaluation_failed_ = true;
    if (cached_ok_) KeepIfBestFeasible();
    return cached_ok_;
  }

  // SolveResult::best_feasible: the evaluation just made, if it is feasible and cheaper than the best.
  void KeepIfBestFeasible() {
    if (best_feasible_ && !(eval_.f < best_feasible_->f)) return;
    const double v = MaxViolation(problem_, cached_x_, eval_);
    if (!(v <= feasible_violation_)) return;
    if (!best_feasible_) best_feasible_.emplace();
    best_feasible_->x = cached_x_;
    best_feasible_->f = eval_.f;
    best_feasible_->max_violation = v;
    best_feasible_->evaluation = evaluations_;
  }

  // SolverOptions' stall rule on the history so far (the current iteration last).
  bool Stalled() const {
    const std::vector<double>& h = infeasibility_history_;
    const size_t w = static_cast<size_t>(stall_.iterations);
    if (h.size() <= w) return false;
    const double before = *std::min_element(h.begin(), h.end() - w);
    const double recent = *std::min_element(h.end() - w, h.end());
    return recent > stall_.infeasibility && recent > stall_.reduction * before;
  }

  // Powell's damping keeps B positive definite when the curvature along s is negative or small
  // (constraint curvature makes that common): y is blended with B s until s'y >= 0.2 s'B s.
  void DampedBfgsUpdate(const Eigen::VectorXd& s, const Eigen::VectorXd& y) {
    const Eigen::VectorXd Bs = B_ * s;
    const double sBs = s.dot(Bs), sy = s.dot(y);
    if (!(sBs > 1e-300) || !std::isfinite(sy)) return;
    const double theta = sy >= 0.2 * sBs ? 1.0 : 0.8 * sBs / (sBs - sy);
    const Eigen::VectorXd r = theta * y + (1.0 - theta) * Bs;
    const double sr = s.dot(r);
    if (!(sr > 1e-300)) return;
    B_ += r * r.transpose() / sr - Bs * Bs.transpose() / sBs;
    B_ = 0.5 * (B_ + B_.transpose()).eval();
  }

  NlpProblem& problem_;
  PrimalDual start_;
  bool warm_, dense_bfgs_;
  std::optional<std::chrono::steady_clock::time_point> deadline_;
  const std::atomic<bool>* stop_ = nullptr;
  bool stopped_by_caller_ = false;
  StallRule stall_;
  bool stalled_ = false;
  bool stop_at_feasible_, stopped_at_feasible_ = false;
  int n_, m_;
  Eigen::VectorXd xl_, xu_, gl_, gu_;
  Eigen::VectorXd cached_x_;
  bool cached_ = false, cached_ok_ = false, evaluation_failed_ = false;
  std::exception_ptr evaluate_error_;
  std::vector<double> infeasibility_history_;
  double feasible_violation_;
  std::optional<FeasibleIterate> best_feasible_;
  NlpEvaluation eval_;
  PrimalDual final_;
  double final_f_ = NAN;
  int iterations_ = 0, evaluations_ = 0, derivative_evaluations_ = 0;
  double value_time_s_ = 0.0, derivative_time_s_ = 0.0;
  Eigen::MatrixXd B_;                 // dense BFGS Hessian of the Lagrangian
  Eigen::VectorXd bfgs_x_, bfgs_grad_f_;
  Eigen::MatrixXd bfgs_jac_;
  bool bfgs_scaled_ = false;
};

SolveStatus Translate(Ipopt::ApplicationReturnStatus s, bool evaluation_failed) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return SolveStatus::kSolved;
    case Ipopt::Solved_To_Acceptable_Level: return SolveStatus::kAcceptable;
    case Ipopt::Infeasible_Problem_Detected: return SolveStatus::kInfeasible;
    case Ipopt::Maximum_Iterations_Exceeded: return SolveStatus::kIterationLimit;
    case Ipopt::Maximum_CpuTime_Exceeded: return SolveStatus::kTimeLimit;
    case Ipopt::User_Requested_Stop: return SolveStatus::kTimeLimit;  // the deadline (the stall rule: SolveNlp)
    case Ipopt::Invalid_Number_Detected: return SolveStatus::kEvaluationError;
    default: return evaluation_failed ? SolveStatus::kEvaluationError : SolveStatus::kSolverError;
  }
}

const char* IpoptStatusName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    default: return "Ipopt_Internal_Error";
  }
}

std::mutex& IpoptMutex() {
  static std::mutex m;
  return m;
}

}  // namespace

double AcceptableConstraintViolation(const SolverOptions& options) { return 10 * options.constraint_tolerance; }

SolverOptions SolverOptions::TableGeneration() {
  // A start that has not converged in 150 iterations rarely does later (measured on the reference
  // scenario); with 100 starts per grid point the budget is better spent on other starts.
  SolverOptions o;
  o.max_iterations = 150;
  return o;
}

SolverOptions SolverOptions::Online() {
  SolverOptions o;
  o.tolerance = 1e-4;
  o.constraint_tolerance = 1e-6;
  o.acceptable_tolerance = 1e-2;
  o.acceptable_iterations = 3;
  o.max_iterations = 150;
  o.max_cpu_time_s = 10.0;
  return o;
}

bool SolverOptions::IsValid(std::string* why) const {
  std::ostringstream e;
  std::string stall_why;
  if (!(tolerance > 0)) e << "tolerance must be positive, got " << tolerance;
  else if (!(constraint_tolerance > 0)) e << "constraint_tolerance must be positive, got " << constraint_tolerance;
  else if (!(acceptable_tolerance > 0)) e << "acceptable_tolerance must be positive, got " << acceptable_tolerance;
  else if (max_iterations < 0) e << "max_iterations must be >= 0, got " << max_iterations;
  else if (!(max_cpu_time_s > 0)) e << "max_cpu_time_s must be positive, got " << max_cpu_time_s;
  else if (lbfgs_memory < 1) e << "lbfgs_memory must be >= 1, got " << lbfgs_memory;
  else if (mu_strategy != "adaptive" && mu_strategy != "monotone") e << "mu_strategy must be adaptive or monotone";
  else if (!(mu_init > 0 && std::isfinite(mu_init))) e << "mu_init must be positive, got " << mu_init;
  else if (!(bound_push > 0 && bound_push <= 0.5)) e << "bound_push must be in (0, 0.5], got " << bound_push;
  else if (!stall.IsValid(&stall_why)) e << stall_why;
  if (why) *why = e.str();
  return e.str().empty();
}

const char* ToString(SolverOptions::LinearSolver solver) {
  switch (solver) {
    case SolverOptions::LinearSolver::kMumps: return "mumps";
    case SolverOptions::LinearSolver::kKktLdl: return "kkt-ldl";
  }
  return "unknown";
}

namespace {
constexpr SolverOptions::LinearSolver kLinearSolvers[] = {SolverOptions::LinearSolver::kMumps,
                                                          SolverOptions::LinearSolver::kKktLdl};
}  // namespace

std::optional<SolverOptions::LinearSolver> LinearSolverFromString(std::string_view text) {
  for (auto solver : kLinearSolvers)
    if (text == ToString(solver)) return solver;
  return std::nullopt;
}

std::vector<std::string> LinearSolverNames() {
  std::vector<std::string> names;
  for (auto solver : kLinearSolvers) names.emplace_back(ToString(solver));
  return names;
}

const char* ToString(SolveStatus s) {
  switch (s) {
    case SolveStatus::kSolved: return "solved";
    case SolveStatus::kAcceptable: return "acceptable";
    case SolveStatus::kInfeasible: return "infeasible";
    case SolveStatus::kIterationLimit: return "iteration_limit";
    case SolveStatus::kTimeLimit: return "time_limit";
    case SolveStatus::kEvaluationError: return "evaluation_error";
    case SolveStatus::kSolverError: return "solver_error";
  }
  return "unknown";
}

std::string SolveResult::BriefReport() const {
  std::ostringstream o;
  o << ToString(status) << " (" << message << "): f=" << f << " max_violation=" << max_violation;
  if (!worst_constraint.empty()) o << " (" << worst_constraint << ")";
  o
    << " iterations=" << iterations << " evaluations=" << evaluations << "/" << derivative_evaluations;
  return o.str();
}

SolveResult SolveNlp(NlpProblem& problem, const PrimalDual& start, const SolverOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("SolverOptions: " + why);
  if (start.x.size() != problem.num_variables())
    throw std::invalid_argument("SolveNlp: start has " + std::to_string(start.x.size()) + " variables, problem has " +
                                std::to_string(problem.num_variables()));
  if (!start.x.allFinite()) throw std::invalid_argument("SolveNlp: start point is not finite");

  // MUMPS solves one at a time per process (see solver.h); KktLdl solves run side by side.
  std::unique_lock<std::mutex> lock(IpoptMutex(), std::defer_lock);
  if (options.linear_solver == SolverOptions::LinearSolver::kMumps) lock.lock();
  const auto t_start = std::chrono::steady_clock::now();
  const bool dense_bfgs = options.hessian == SolverOptions::Hessian::kDenseBfgs;
  Ipopt::SmartPtr<IpoptAdapter> nlp =
      new IpoptAdapter(problem, start, options.warm_start, dense_bfgs, options.deadline, options.stop, options.stall,
                       AcceptableConstraintViolation(options), options.stop_at_feasible);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  auto& o = *app->Options();
  o.SetIntegerValue("print_level", options.print_level);
  o.SetStringValue("sb", "yes");  // no banner
  if (dense_bfgs) {
    o.SetStringValue("hessian_approximation", "exact");
  } else {
    o.SetStringValue("hessian_approximation", "limited-memory");
    o.SetIntegerValue("limited_memory_max_history", options.lbfgs_memory);
  }
  o.SetNumericValue("tol", options.tolerance);
  o.SetNumericValue("constr_viol_tol", options.constraint_tolerance);
  o.SetNumericValue("acceptable_tol", options.acceptable_tolerance);
  o.SetNumericValue("acceptable_constr_viol_tol", AcceptableConstraintViolation(options));
  o.SetIntegerValue("acceptable_iter", options.acceptable_iterations);
  o.SetIntegerValue("max_iter", options.max_iterations);
  o.SetNumericValue("max_cpu_time", options.max_cpu_time_s);
  o.SetStringValue("mu_strategy", options.mu_strategy);
  o.SetNumericValue("mu_init", options.mu_init);
  for (const char* name : {"bound_push", "bound_frac", "slack_bound_push", "slack_bound_frac"}) {
    o.SetNumericValue(name, options.bound_push);  // IsValid keeps it <= 0.5, the fractions' cap
  }
  if (options.linear_solver == SolverOptions::LinearSolver::kKktLdl) {
    kkt_ldl::RegisterWithIpopt();
    o.SetStringValue("linear_solver", "ma27");  // Ipopt's MA27 interface, driving KktLdl
    o.SetStringValue("linear_system_scaling", "none");  // MC19 (HSL) is not there
  } else {
    o.SetStringValue("linear_solver", "mumps");
    // MUMPS's automatic scaling (77) is recomputed at every factorisation and was 30-60% of Ipopt's
    // own time per iteration on the approach and stabilisation KKT systems; without it the same
    // corners gave the same feasible counts (docs/history/2026-12-20-solve-time.md).
    o.SetIntegerValue("mumps_scaling", 0);
    // Ipopt's default workspace margin (1000%) makes MUMPS allocate and touch eleven times the
    // estimated workspace at every factorisation; on these small KKT systems that was 5-7% of a
    // start's CPU (half of it page faults). 20% (MUMPS's own default) gave the same iteration counts
    // at the corners; should it be short, MUMPS reports it and Ipopt doubles the margin and refactors
    // (docs/history/2026-12-21-solve-time.md).
    o.SetIntegerValue("mumps_mem_percent", 20);
  }
  if (options.derivative_test) {
    o.SetStringValue("derivative_test", "first-order");
    o.SetNumericValue("derivative_test_perturbation", 1e-6);
    o.SetNumericValue("derivative_test_tol", 1e-4);
  }
  if (options.warm_start) {
    o.SetStringValue("warm_start_init_point", "yes");
    o.SetNumericValue("warm_start_bound_push", 1e-6);
    o.SetNumericValue("warm_start_mult_bound_push", 1e-6);
    o.SetNumericValue("mu_init", 1e-4);
  }
  SolveResult result;
  // Initialize("") so that a stray ./ipopt.opt cannot override the options set above.
  if (app->Initialize("") != Ipopt::Solve_Succeeded) {
    result.status = SolveStatus::kSolverError;
    result.message = "Ipopt initialisation failed";
    return result;
  }
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  if (nlp->evaluate_error()) std::rethrow_exception(nlp->evaluate_error());
  result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  result.status = Translate(status, nlp->evaluation_failed());
  result.message = IpoptStatusName(status);
  if (status == Ipopt::User_Requested_Stop && nlp->stalled()) {
    result.status = SolveStatus::kIterationLimit;
    std::ostringstream why;
    why << ", stalled: infeasibility not below " << options.stall.reduction << " x its least in "
        << options.stall.iterations << " iterations";
    result.message += why.str();
  } else if (status == Ipopt::User_Requested_Stop && nlp->stopped_at_feasible()) {
    result.status = SolveStatus::kAcceptable;
    result.message += ", stopped at a feasible point";
  } else if (status == Ipopt::User_Requested_Stop && nlp->stopped_by_caller()) {
    result.message += ", stopped by its caller";
  } else if (status == Ipopt::User_Requested_Stop) {
    result.message += ", stopped at the wall-clock deadline";
  }
  result.solution = nlp->final_point().x.size() == problem.num_variables() ? nlp->final_point() : start;
  // The feasible point need not be Ipopt's current iterate (a line-search trial can be it); the
  // multipliers stay the iterate's.
  if (nlp->stopped_at_feasible()) result.solution.x = nlp->best_feasible()->x;
  result.iterations = nlp->iterations();
  result.evaluations = nlp->evaluations();
  result.derivative_evaluations = nlp->derivative_evaluations();
  result.value_time_s = nlp->value_time_s();
  result.derivative_time_s = nlp->derivative_time_s();
  result.infeasibility_history = nlp->infeasibility_history();
  result.best_feasible = nlp->best_feasible();
  NlpEvaluation final_eval;
  if (problem.Evaluate(result.solution.x, false, &final_eval)) {
    result.f = final_eval.f;
    int worst = -1;
    result.max_violation = MaxViolation(problem, result.solution.x, final_eval, &worst);
    if (worst >= 0 && result.max_violation > 0) result.worst_constraint = problem.ConstraintName(worst);
  } else {
    result.f = NAN;
    result.max_violation = INFINITY;
    if (Converged(result.status)) result.status = SolveStatus::kEvaluationError;
  }
  return result;
}

}  // namespace spingrasp
