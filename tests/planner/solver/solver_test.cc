// Tests of SolveNlp on the extended Rosenbrock function (optimum x = 1 known in closed form): the
// wall-clock deadline (SolverOptions::deadline) stops a solve with the time-limit status, and a
// deadline that does not pass leaves the solve exactly as it is without one. And the violation
// measures over row ranges (MaxConstraintViolation) and the whole problem (MaxViolation). And that
// bound_push and mu_init reach Ipopt. And the stall rule (SolverOptions::stall): it stops a solve
// exactly where its definition, applied here to the infeasibility history of the same solve run
// without it, says, and changes nothing where it does not apply.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <thread>
#include <vector>

#include "planner/solver/solver.h"

namespace spingrasp {
namespace {

using Clock = std::chrono::steady_clock;

// sum_i 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2 subject to x_0 + x_1 <= 10 (inactive at x = 1), from
// the classical start (-1.2, 1, -1.2, 1, ...). With sleep_at > 0, the derivative evaluation of that
// number sleeps until sleep_until: the deadline passes at a known point of the solve, whatever the
// machine's speed.
class Rosenbrock : public NlpProblem {
 public:
  explicit Rosenbrock(int n) : n_(n) {}
  int num_variables() const override { return n_; }
  int num_constraints() const override { return 1; }
  void VariableBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override {
    lower->setConstant(n_, -10.0);
    upper->setConstant(n_, 10.0);
  }
  void ConstraintBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override {
    lower->setConstant(1, -1e30);
    upper->setConstant(1, 10.0);
  }
  bool Evaluate(const Eigen::VectorXd& x, bool with_derivatives, NlpEvaluation* out) override {
    out->f = 0.0;
    out->g.resize(1);
    out->g(0) = x(0) + x(1);
    out->has_derivatives = with_derivatives;
    if (with_derivatives) {
      out->grad_f.setZero(n_);
      out->jac_g.setZero(1, n_);
      out->jac_g(0, 0) = out->jac_g(0, 1) = 1.0;
    }
    for (int i = 0; i + 1 < n_; ++i) {
      const double a = x(i + 1) - x(i) * x(i), b = 1.0 - x(i);
      out->f += 100.0 * a * a + b * b;
      if (with_derivatives) {
        out->grad_f(i) += -400.0 * a * x(i) - 2.0 * b;
        out->grad_f(i + 1) += 200.0 * a;
      }
    }
    if (with_derivatives && ++derivative_calls_ == sleep_at) std::this_thread::sleep_until(sleep_until);
    return true;
  }

  int sleep_at = 0;
  Clock::time_point sleep_until;

 private:
  int n_;
  int derivative_calls_ = 0;
};

constexpr int kN = 8;

PrimalDual ClassicalStart() {
  PrimalDual start;
  start.x.resize(kN);
  for (int i = 0; i < kN; ++i) start.x(i) = i % 2 == 0 ? -1.2 : 1.0;
  return start;
}

SolveResult Solve(const SolverOptions& options, int sleep_at = 0, Clock::time_point sleep_until = Clock::time_point()) {
  Rosenbrock problem(kN);
  problem.sleep_at = sleep_at;
  problem.sleep_until = sleep_until;
  return SolveNlp(problem, ClassicalStart(), options);
}

TEST(SolveNlpDeadline, NoDeadlineConvergesToTheKnownOptimum) {
  const SolveResult r = Solve(SolverOptions());
  ASSERT_TRUE(Converged(r.status)) << r.BriefReport();
  EXPECT_LT((r.solution.x - Eigen::VectorXd::Ones(kN)).cwiseAbs().maxCoeff(), 1e-3) << r.solution.x.transpose();
  EXPECT_GT(r.iterations, 10) << "the deadline tests below need a solve of many iterations";
}

TEST(SolveNlpDeadline, DeadlineThatDoesNotPassChangesNothing) {
  for (const SolverOptions::Hessian hessian : {SolverOptions::Hessian::kLimitedMemory, SolverOptions::Hessian::kDenseBfgs}) {
    SolverOptions plain;
    plain.hessian = hessian;
    SolverOptions far = plain;
    far.deadline = Clock::now() + std::chrono::hours(1);
    const SolveResult a = Solve(plain), b = Solve(far);
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.message, b.message);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.evaluations, b.evaluations);
    EXPECT_EQ(a.derivative_evaluations, b.derivative_evaluations);
    EXPECT_EQ(a.f, b.f);
    EXPECT_EQ(a.max_violation, b.max_violation);
    ASSERT_EQ(a.solution.x.size(), b.solution.x.size());
    EXPECT_TRUE(a.solution.x == b.solution.x) << a.solution.x.transpose() << "\n" << b.solution.x.transpose();
  }
}

TEST(SolveNlpDeadline, PastDeadlineStopsAtOnceWithTimeLimit) {
  const SolveResult reference = Solve(SolverOptions());
  SolverOptions o;
  o.deadline = Clock::now() - std::chrono::seconds(1);
  const SolveResult r = Solve(o);
  EXPECT_EQ(r.status, SolveStatus::kTimeLimit) << r.BriefReport();
  EXPECT_NE(r.message.find("User_Requested_Stop"), std::string::npos) << r.message;
  EXPECT_LE(r.iterations, 1);
  EXPECT_LT(r.iterations, reference.iterations);
  // The last iterate comes back, evaluated: here still the start.
  ASSERT_EQ(r.solution.x.size(), kN);
  EXPECT_TRUE(r.solution.x.allFinite());
  EXPECT_TRUE(std::isfinite(r.f));
}

TEST(SolveNlpDeadline, DeadlinePassingMidSolveStopsAtTheNextIteration) {
  const SolveResult reference = Solve(SolverOptions());
  constexpr int kSleepAt = 4;  // the 4th derivative evaluation: iterate 3 at the latest
  ASSERT_GT(reference.derivative_evaluations, kSleepAt + 2);
  for (const SolverOptions::Hessian hessian : {SolverOptions::Hessian::kLimitedMemory, SolverOptions::Hessian::kDenseBfgs}) {
    SolverOptions o;
    o.hessian = hessian;
    o.deadline = Clock::now() + std::chrono::milliseconds(20);
    // Sleeping does not count as CPU time: Ipopt's own max_cpu_time_s cannot be what stops it.
    const SolveResult r = Solve(o, kSleepAt, *o.deadline + std::chrono::milliseconds(1));
    EXPECT_EQ(r.status, SolveStatus::kTimeLimit) << r.BriefReport();
    EXPECT_LE(r.iterations, kSleepAt) << r.BriefReport();
    EXPECT_LE(r.derivative_evaluations, kSleepAt + 1) << r.BriefReport();
    EXPECT_LT(r.iterations, reference.iterations);
    ASSERT_EQ(r.solution.x.size(), kN);
    EXPECT_TRUE(r.solution.x.allFinite());
  }
}

TEST(SolveNlpDeadline, DeadlineIsNotAnInvalidOption) {
  SolverOptions o;
  o.deadline = Clock::time_point();  // the clock's epoch: long past
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
}

// Three rows with bounds [0, 1], [-inf, 2], [3, 3] and one variable in [0, 1]; Evaluate is not used.
class ThreeRows : public NlpProblem {
 public:
  int num_variables() const override { return 1; }
  int num_constraints() const override { return 3; }
  void VariableBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override {
    lower->setConstant(1, 0.0);
    upper->setConstant(1, 1.0);
  }
  void ConstraintBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override {
    *lower = Eigen::Vector3d(0.0, -INFINITY, 3.0);
    *upper = Eigen::Vector3d(1.0, 2.0, 3.0);
  }
  bool Evaluate(const Eigen::VectorXd&, bool, NlpEvaluation*) override { return false; }
};

TEST(Violation, RowRangesAndNaN) {
  ThreeRows problem;
  NlpEvaluation eval;
  eval.g = Eigen::Vector3d(-0.5, 2.25, 3.0);  // row 0 under by 0.5, row 1 over by 0.25, row 2 on its bound
  int worst = -2;
  EXPECT_DOUBLE_EQ(MaxConstraintViolation(problem, eval, 0, 3, &worst), 0.5);
  EXPECT_EQ(worst, 0);
  EXPECT_DOUBLE_EQ(MaxConstraintViolation(problem, eval, 1, 3, &worst), 0.25);
  EXPECT_EQ(worst, 1);
  EXPECT_DOUBLE_EQ(MaxConstraintViolation(problem, eval, 2, 3, &worst), 0.0);
  EXPECT_EQ(worst, -1);
  // The whole problem: the rows and the variable bounds (x = 1.75 is over by 0.75).
  EXPECT_DOUBLE_EQ(MaxViolation(problem, Eigen::VectorXd::Constant(1, 1.75), eval, &worst), 0.75);
  EXPECT_EQ(worst, 0);
  eval.g(2) = NAN;
  EXPECT_EQ(MaxConstraintViolation(problem, eval, 1, 3, &worst), INFINITY);
  EXPECT_EQ(worst, 2);
}

// min (x - 2)^2 on [0, 1], no constraints; records the first point evaluated off the start (the
// adapter itself evaluates the start). Started on the lower bound, Ipopt first moves x into the
// interior by min(bound_push * max(1, |0|), bound_frac * 1).
class FirstPoint : public NlpProblem {
 public:
  int num_variables() const override { return 1; }
  int num_constraints() const override { return 0; }
  void VariableBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override {
    lower->setConstant(1, 0.0);
    upper->setConstant(1, 1.0);
  }
  void ConstraintBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override {
    lower->resize(0);
    upper->resize(0);
  }
  bool Evaluate(const Eigen::VectorXd& x, bool with_derivatives, NlpEvaluation* out) override {
    if (!first && x(0) != 0.0) first = x(0);
    out->f = (x(0) - 2.0) * (x(0) - 2.0);
    out->g.resize(0);
    out->has_derivatives = with_derivatives;
    if (with_derivatives) {
      out->grad_f = Eigen::VectorXd::Constant(1, 2.0 * (x(0) - 2.0));
      out->jac_g.resize(0, 1);
    }
    return true;
  }
  std::optional<double> first;
};

TEST(SolverOptions, BoundPushMovesTheStartIntoItsBoundsByThatMuch) {
  for (const double push : {1e-2, 1e-6}) {
    FirstPoint problem;
    PrimalDual start;
    start.x = Eigen::VectorXd::Zero(1);
    SolverOptions o;
    o.bound_push = push;
    const SolveResult r = SolveNlp(problem, start, o);
    ASSERT_TRUE(problem.first.has_value());
    // Ipopt first relaxes the bound by bound_relax_factor (1e-8): the pushed point is 1e-8 short.
    EXPECT_NEAR(*problem.first, push, 1e-3 * push + 2e-8) << "bound_push " << push;
    EXPECT_NEAR(r.solution.x(0), 1.0, 1e-6) << r.BriefReport();  // the optimum on the upper bound
  }
}

TEST(SolverOptions, MonotoneBarrierFromSmallMuConvergesToo) {
  SolverOptions o;
  o.mu_strategy = "monotone";
  o.mu_init = 1e-4;
  o.bound_push = 1e-6;
  const SolveResult r = Solve(o);
  ASSERT_TRUE(Converged(r.status)) << r.BriefReport();
  for (int i = 0; i < kN; ++i) EXPECT_NEAR(r.solution.x(i), 1.0, 1e-4) << i;
}

TEST(SolverOptions, BadBarrierAndBoundPushAreRejectedByName) {
  const double bad_mu[] = {0.0, -1.0, NAN, INFINITY};
  for (const double mu : bad_mu) {
    SolverOptions o;
    o.mu_init = mu;
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << mu;
    EXPECT_NE(why.find("mu_init"), std::string::npos) << why;
  }
  const double bad_push[] = {0.0, -1e-3, 0.6, NAN};
  for (const double push : bad_push) {
    SolverOptions o;
    o.bound_push = push;
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << push;
    EXPECT_NE(why.find("bound_push"), std::string::npos) << why;
  }
}

// Rosenbrock on a circle: sum_i 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2 subject to x_0^2 + x_1^2 = 2
// (x = 1 satisfies it), from the classical start, where the row is violated: the infeasibility
// history is long and not monotone.
class RosenbrockOnACircle : public Rosenbrock {
 public:
  RosenbrockOnACircle() : Rosenbrock(kN) {}
  void ConstraintBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override {
    lower->setConstant(1, 2.0);
    upper->setConstant(1, 2.0);
  }
  bool Evaluate(const Eigen::VectorXd& x, bool with_derivatives, NlpEvaluation* out) override {
    Rosenbrock::Evaluate(x, with_derivatives, out);
    out->g(0) = x(0) * x(0) + x(1) * x(1);
    if (with_derivatives) {
      out->jac_g(0, 0) = 2.0 * x(0);
      out->jac_g(0, 1) = 2.0 * x(1);
    }
    return true;
  }
};

// At most 60 iterations (L-BFGS takes hundreds to converge here): the rule needs a history, not an optimum.
SolveResult SolveOnACircle(SolverOptions options) {
  options.max_iterations = 60;
  RosenbrockOnACircle problem;
  return SolveNlp(problem, ClassicalStart(), options);
}

// As SolveOnACircle, with the options' own iteration limit.
SolveResult SolveOnACircleWithin(const SolverOptions& options) {
  RosenbrockOnACircle problem;
  return SolveNlp(problem, ClassicalStart(), options);
}

TEST(SolveNlpStallRule, HistoryHasOneInfeasibilityPerIterationAndStartsAtTheStartsViolation) {
  const SolveResult r = SolveOnACircle(SolverOptions());
  EXPECT_EQ(r.iterations, 60) << r.BriefReport();
  ASSERT_EQ(static_cast<int>(r.infeasibility_history.size()), r.iterations + 1);
  // The start violates x0^2 + x1^2 = 2 by 1.44 + 1 - 2 = 0.44 (Ipopt does not scale a row whose
  // gradient is this small).
  EXPECT_NEAR(r.infeasibility_history.front(), 0.44, 1e-12);
  EXPECT_LT(r.infeasibility_history.back(), 1e-3);
}

TEST(SolveNlpStallRule, StopsWhereItsDefinitionSaysOnTheUnstoppedHistory) {
  const SolveResult plain = SolveOnACircle(SolverOptions());
  const std::vector<double>& h = plain.infeasibility_history;
  for (const int window : {1, 2, 3}) {
    SolverOptions o;
    o.stall.iterations = window;
    o.stall.reduction = 1.0;  // any window without a new least infeasibility
    o.stall.infeasibility = 0.0;
    // The definition, applied to the history of the solve without the rule: the first iteration k
    // (history entries 0..k) at which the least of the last `window` entries is above both the
    // threshold and the least before them.
    int expected_stop = -1;
    for (size_t n = window + 1; n <= h.size() && expected_stop < 0; ++n) {
      const double before = *std::min_element(h.begin(), h.begin() + (n - window));
      const double recent = *std::min_element(h.begin() + (n - window), h.begin() + n);
      if (recent > o.stall.infeasibility && recent > o.stall.reduction * before) expected_stop = static_cast<int>(n) - 1;
    }
    ASSERT_GE(expected_stop, 0) << "the history never stalls for window " << window << ": the test would be vacuous";
    const SolveResult r = SolveOnACircle(o);
    EXPECT_EQ(r.status, SolveStatus::kIterationLimit) << r.BriefReport();
    EXPECT_NE(r.message.find("stalled"), std::string::npos) << r.message;
    EXPECT_EQ(r.iterations, expected_stop) << "window " << window;
    ASSERT_EQ(r.infeasibility_history.size(), static_cast<size_t>(expected_stop) + 1);
    for (int k = 0; k <= expected_stop; ++k) EXPECT_EQ(r.infeasibility_history[k], h[k]) << k;
  }
}

TEST(SolveNlpStallRule, ARuleThatNeverAppliesChangesNothing) {
  SolverOptions never;
  never.stall.iterations = 1;
  never.stall.infeasibility = 1e30;  // every iterate counts as feasible enough
  const SolveResult a = SolveOnACircle(SolverOptions()), b = SolveOnACircle(never);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.infeasibility_history, b.infeasibility_history);
  EXPECT_TRUE(a.solution.x == b.solution.x);
}

TEST(SolveNlpStallRule, BadRuleParametersAreRejectedByName) {
  auto why_of = [](const SolverOptions& o) {
    std::string why;
    EXPECT_FALSE(o.IsValid(&why));
    return why;
  };
  SolverOptions o;
  o.stall.iterations = -1;
  EXPECT_NE(why_of(o).find("stall.iterations"), std::string::npos);
  for (const double bad : {0.0, 1.5, static_cast<double>(NAN)}) {
    SolverOptions r;
    r.stall.reduction = bad;
    EXPECT_NE(why_of(r).find("stall.reduction"), std::string::npos) << bad;
  }
  for (const double bad : {-1.0, static_cast<double>(INFINITY), static_cast<double>(NAN)}) {
    SolverOptions t;
    t.stall.infeasibility = bad;
    EXPECT_NE(why_of(t).find("stall.infeasibility"), std::string::npos) << bad;
  }
}

TEST(SolveNlpStallRule, TextFormReadsOffAndThreeNumbersAndRefusesTheRest) {
  EXPECT_FALSE(StallRuleFromText("off").enabled());
  const StallRule r = StallRuleFromText("30,0.9,0.1");
  EXPECT_EQ(r.iterations, 30);
  EXPECT_EQ(r.reduction, 0.9);
  EXPECT_EQ(r.infeasibility, 0.1);
  EXPECT_EQ(StallRuleText(r), "30,0.9,0.1");
  EXPECT_EQ(StallRuleText(StallRule()), "off");
  for (const char* bad : {"", "30", "30,0.9", "30,0.9,0.1,1", "thirty,0.9,0.1", "30,0.9x,0.1", "0,0.9,0.1",
                          "-3,0.9,0.1", "30,1.5,0.1", "30,0.9,-1", "2.5,0.9,0.1", "Off"}) {
    try {
      StallRuleFromText(bad);
      ADD_FAILURE() << "'" << bad << "' was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + bad + "'"), std::string::npos) << e.what();
    }
  }
}

// Every evaluation Ipopt asks of RosenbrockOnACircle, in order, for an independent account of the
// solve's best feasible point.
class RecordingCircle : public RosenbrockOnACircle {
 public:
  struct Record {
    Eigen::VectorXd x;
    double f;
    double violation;  // MaxViolation, recomputed here from the recorded evaluation
  };
  bool Evaluate(const Eigen::VectorXd& x, bool with_derivatives, NlpEvaluation* out) override {
    const bool ok = RosenbrockOnACircle::Evaluate(x, with_derivatives, out);
    records.push_back({x, out->f, MaxViolation(*this, x, *out)});
    return ok;
  }
  std::vector<Record> records;
};

// The least-cost record within `bound`, among the first `evaluations` (SolveNlp evaluates the
// returned point once more after Ipopt has finished).
std::optional<RecordingCircle::Record> LeastCostFeasible(const RecordingCircle& p, int evaluations, double bound) {
  std::optional<RecordingCircle::Record> best;
  for (int i = 0; i < evaluations && i < static_cast<int>(p.records.size()); ++i)
    if (p.records[i].violation <= bound && (!best || p.records[i].f < best->f)) best = p.records[i];
  return best;
}

TEST(SolveNlpBestFeasible, IsTheLeastCostFeasiblePointAmongAllItsEvaluations) {
  for (const int limit : {8, 15, 30, 60}) {
    SolverOptions o;
    o.max_iterations = limit;
    RecordingCircle problem;
    const SolveResult r = SolveNlp(problem, ClassicalStart(), o);
    ASSERT_EQ(r.status, SolveStatus::kIterationLimit) << r.BriefReport();
    ASSERT_GE(static_cast<int>(problem.records.size()), r.evaluations);
    const double bound = AcceptableConstraintViolation(o);
    const std::optional<RecordingCircle::Record> expected = LeastCostFeasible(problem, r.evaluations, bound);
    ASSERT_EQ(r.best_feasible.has_value(), expected.has_value()) << "limit " << limit;
    if (!expected) continue;
    EXPECT_TRUE(r.best_feasible->x == expected->x) << "limit " << limit;
    EXPECT_EQ(r.best_feasible->f, expected->f);
    EXPECT_NEAR(r.best_feasible->max_violation, expected->violation, 1e-15);
    const Eigen::VectorXd& x = r.best_feasible->x;
    EXPECT_LE(std::abs(x(0) * x(0) + x(1) * x(1) - 2.0), bound);
  }
}

TEST(SolveNlpBestFeasible, LaterLimitsFindCheaperOrEqualPointsAndTheTestIsNotVacuous) {
  // The iterates of a longer solve extend those of a shorter one, so its best can only be cheaper.
  double previous = INFINITY;
  int found = 0;
  for (const int limit : {8, 15, 30, 60}) {
    SolverOptions o;
    o.max_iterations = limit;
    const SolveResult r = SolveOnACircle(o);
    if (!r.best_feasible) {
      EXPECT_EQ(found, 0) << "a feasible point found at a shorter limit is lost at " << limit;
      continue;
    }
    ++found;
    EXPECT_LE(r.best_feasible->f, previous) << "limit " << limit;
    previous = r.best_feasible->f;
    // The last iterate of a solve stopped at its limit need not be that point.
    EXPECT_LE(r.best_feasible->f, r.max_violation <= AcceptableConstraintViolation(o) ? r.f : INFINITY);
  }
  EXPECT_GE(found, 2) << "too few of the solves reach a feasible point for the comparison to mean anything";
}

// stop_at_feasible: the solve ends at the first iteration by which a feasible point was evaluated,
// returns that point (the least-cost feasible of the evaluations so far) as acceptable, and the
// evaluations before the stop contain no earlier feasible iteration.
TEST(SolveNlpBestFeasible, StopAtFeasibleEndsAtTheFirstFeasibleIterationWithThatPoint) {
  SolverOptions o;
  o.max_iterations = 60;
  o.stop_at_feasible = true;
  RecordingCircle problem;
  const SolveResult r = SolveNlp(problem, ClassicalStart(), o);
  ASSERT_EQ(r.status, SolveStatus::kAcceptable) << r.BriefReport();
  EXPECT_NE(r.message.find("stopped at a feasible point"), std::string::npos) << r.message;
  ASSERT_TRUE(r.best_feasible.has_value());
  EXPECT_TRUE(r.solution.x == r.best_feasible->x);
  EXPECT_LE(r.max_violation, AcceptableConstraintViolation(o));
  const std::optional<RecordingCircle::Record> expected =
      LeastCostFeasible(problem, r.evaluations, AcceptableConstraintViolation(o));
  ASSERT_TRUE(expected.has_value());
  EXPECT_TRUE(expected->x == r.solution.x);
  // One iteration fewer and no feasible point has been evaluated yet.
  SolverOptions shorter;
  shorter.max_iterations = r.iterations - 1;
  const SolveResult before = SolveOnACircleWithin(shorter);
  EXPECT_FALSE(before.best_feasible.has_value()) << "stopped at " << r.iterations << ", but " << before.BriefReport();
}

TEST(SolveNlpBestFeasible, NoneWhenNoEvaluatedPointIsFeasible) {
  SolverOptions o;
  o.max_iterations = 0;  // the start only, which violates x0^2 + x1^2 = 2 by 0.44
  const SolveResult r = SolveOnACircleWithin(o);
  EXPECT_FALSE(r.best_feasible.has_value()) << r.BriefReport();
}

}  // namespace
}  // namespace spingrasp
