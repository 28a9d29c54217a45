// The paper's numerics as a baseline: any NlpProblem with its derivatives replaced by finite
// differences of its values (forward or central), so the speed-up of exact derivatives is a ratio
// measured in one run (bench/solve_bench).
#pragma once

#include "planner/solver/nlp.h"

namespace spingrasp {

class FiniteDifferenceProblem : public NlpProblem {
 public:
  enum class Scheme { kForward, kCentral };
  /// delta: the perturbation (the paper used 1e-5).
  FiniteDifferenceProblem(NlpProblem& inner, Scheme scheme, double delta = 1e-5)
      : inner_(inner), scheme_(scheme), delta_(delta) {}

  int num_variables() const override { return inner_.num_variables(); }
  int num_constraints() const override { return inner_.num_constraints(); }
  void VariableBounds(Eigen::VectorXd* l, Eigen::VectorXd* u) const override { inner_.VariableBounds(l, u); }
  void ConstraintBounds(Eigen::VectorXd* l, Eigen::VectorXd* u) const override { inner_.ConstraintBounds(l, u); }
  std::string ConstraintName(int i) const override { return inner_.ConstraintName(i); }

  bool Evaluate(const Eigen::VectorXd& x, bool with_derivatives, NlpEvaluation* out) override {
    if (!inner_.Evaluate(x, false, out)) return false;
    out->has_derivatives = with_derivatives;
    if (!with_derivatives) return true;
    const int n = num_variables();
    out->grad_f.resize(n);
    out->jac_g.resize(num_constraints(), n);
    NlpEvaluation plus, minus;
    for (int k = 0; k < n; ++k) {
      Eigen::VectorXd xp = x;
      xp(k) += delta_;
      if (!inner_.Evaluate(xp, false, &plus)) return false;
      if (scheme_ == Scheme::kForward) {
        out->grad_f(k) = (plus.f - out->f) / delta_;
        out->jac_g.col(k) = (plus.g - out->g) / delta_;
      } else {
        Eigen::VectorXd xm = x;
        xm(k) -= delta_;
        if (!inner_.Evaluate(xm, false, &minus)) return false;
        out->grad_f(k) = (plus.f - minus.f) / (2 * delta_);
        out->jac_g.col(k) = (plus.g - minus.g) / (2 * delta_);
      }
    }
    return true;
  }

 private:
  NlpProblem& inner_;
  Scheme scheme_;
  double delta_;
};

}  // namespace spingrasp
