// Clamped uniform B-spline: knot vector, basis functions with derivatives (The NURBS Book, A2.3),
// evaluation of all joints at once, derivative-spline control points.
#include "planner/spline/bspline.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

namespace spingrasp {
namespace {

[[noreturn]] void Fail(const std::string& message) { throw std::invalid_argument("BSpline: " + message); }

// Shortest text that reads back as the same double.
std::string Num(double value) {
  char buffer[64];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

}  // namespace

BSpline::BSpline(int degree, int num_control_points, double duration)
    : degree_(degree), num_control_points_(num_control_points), duration_(duration) {
  if (degree < 1 || degree > kMaxDegree) {
    Fail("degree = " + std::to_string(degree) + " must be in [1, " + std::to_string(kMaxDegree) + "]");
  }
  if (num_control_points < degree + 1) {
    Fail("num_control_points = " + std::to_string(num_control_points) + " must be >= degree + 1 = " +
         std::to_string(degree + 1));
  }
  if (!std::isfinite(duration) || duration <= 0.0) {
    Fail("duration T = " + Num(duration) + " must be finite and > 0");
  }
  const int n = num_control_points_;
  const int d = degree_;
  const int num_spans = n - d;
  spans_per_second_ = num_spans / duration_;
  knots_.resize(n + d + 1);
  for (int i = 0; i <= d; ++i) knots_[i] = 0.0;
  for (int j = 1; j < num_spans; ++j) knots_[d + j] = duration_ * j / num_spans;
  // The end knots are exactly T so that t = T is recognised as the curve's end.
  for (int i = n; i <= n + d; ++i) knots_[i] = duration_;

  derivative_matrix_ = Eigen::MatrixXd::Zero(n - 1, n);
  for (int j = 0; j < n - 1; ++j) {
    const double factor = d / (knots_[j + d + 1] - knots_[j + 1]);
    derivative_matrix_(j, j) = -factor;
    derivative_matrix_(j, j + 1) = factor;
  }
}

Eigen::VectorXd BSpline::GrevilleAbscissae() const {
  Eigen::VectorXd greville(num_control_points_);
  for (int j = 0; j < num_control_points_; ++j) {
    greville[j] = knots_.segment(j + 1, degree_).sum() / degree_;
  }
  greville[0] = 0.0;
  greville[num_control_points_ - 1] = duration_;
  return greville;
}

double BSpline::CheckTime(double t) const {
  const double tolerance = 1e-12 * duration_;
  if (!std::isfinite(t) || t < -tolerance || t > duration_ + tolerance) {
    Fail("time t = " + Num(t) + " outside [0, T = " + Num(duration_) + "]");
  }
  return std::clamp(t, 0.0, duration_);
}

int BSpline::FindSpan(double t) const {
  const int last = num_control_points_ - 1;
  if (t >= duration_) return last;
  int span = degree_ + static_cast<int>(t * spans_per_second_);
  span = std::clamp(span, degree_, last);
  // Rounding in t * spans_per_second_ can land one span off next to a knot; the knots decide.
  while (span > degree_ && t < knots_[span]) --span;
  while (span < last && t >= knots_[span + 1]) ++span;
  return span;
}

int BSpline::EvaluateBasis(double t, Eigen::Ref<Eigen::MatrixXd> basis) const {
  const int p = degree_;
  if (basis.rows() != p + 1 || basis.cols() != kNumDerivatives) {
    Fail("basis is " + std::to_string(basis.rows()) + " x " + std::to_string(basis.cols()) +
         ", expected (degree + 1) x kNumDerivatives = " + std::to_string(p + 1) + " x " +
         std::to_string(kNumDerivatives));
  }
  t = CheckTime(t);
  const int span = FindSpan(t);
  const double* u = knots_.data();

  // ndu: upper triangle holds the basis functions of each degree, lower triangle the knot differences.
  double ndu[kMaxDegree + 1][kMaxDegree + 1];
  double left[kMaxDegree + 1];
  double right[kMaxDegree + 1];
  double a[2][kMaxDegree + 1];
  ndu[0][0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[j] = t - u[span + 1 - j];
    right[j] = u[span + j] - t;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[r + 1] + left[j - r];
      const double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j][j] = saved;
  }
  for (int j = 0; j <= p; ++j) basis(j, 0) = ndu[j][p];

  const int num_orders = std::min(kMaxDerivative, p);
  for (int r = 0; r <= p; ++r) {
    int s1 = 0;
    int s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= num_orders; ++k) {
      double value = 0.0;
      const int rk = r - k;
      const int pk = p - k;
      if (r >= k) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        value = a[s2][0] * ndu[rk][pk];
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = r - 1 <= pk ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        value += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
        value += a[s2][k] * ndu[r][pk];
      }
      basis(r, k) = value;
      std::swap(s1, s2);
    }
  }
  double factor = p;
  for (int k = 1; k <= num_orders; ++k) {
    for (int j = 0; j <= p; ++j) basis(j, k) *= factor;
    factor *= p - k;
  }
  for (int k = num_orders + 1; k <= kMaxDerivative; ++k) {
    for (int j = 0; j <= p; ++j) basis(j, k) = 0.0;
  }
  return span;
}

void BSpline::BasisRow(double t, int k, RowOutput row) const {
  if (k < 0 || k > kMaxDerivative) {
    Fail("derivative order k = " + std::to_string(k) + " must be in [0, " + std::to_string(kMaxDerivative) + "]");
  }
  if (row.size() != num_control_points_) {
    Fail("row has " + std::to_string(row.size()) + " entries, expected num_control_points = " +
         std::to_string(num_control_points_));
  }
  double storage[(kMaxDegree + 1) * kNumDerivatives];
  Eigen::Map<Eigen::MatrixXd> basis(storage, degree_ + 1, kNumDerivatives);
  const int span = EvaluateBasis(t, basis);
  row.setZero();
  for (int r = 0; r <= degree_; ++r) row[span - degree_ + r] = basis(r, k);
}

void BSpline::CheckControlPoints(const Eigen::Ref<const Eigen::MatrixXd>& control_points) const {
  if (control_points.cols() != num_control_points_) {
    Fail("control_points has " + std::to_string(control_points.cols()) +
         " columns, expected num_control_points = " + std::to_string(num_control_points_));
  }
  if (!control_points.allFinite()) Fail("control_points contains non-finite values");
}

void BSpline::Evaluate(const Eigen::Ref<const Eigen::MatrixXd>& control_points, double t,
                       Eigen::Ref<Eigen::MatrixXd> derivatives) const {
  CheckControlPoints(control_points);
  if (derivatives.rows() != control_points.rows() || derivatives.cols() != kNumDerivatives) {
    Fail("derivatives is " + std::to_string(derivatives.rows()) + " x " + std::to_string(derivatives.cols()) +
         ", expected control_points.rows() x kNumDerivatives = " + std::to_string(control_points.rows()) +
         " x " + std::to_string(kNumDerivatives));
  }
  double storage[(kMaxDegree + 1) * kNumDerivatives];
  Eigen::Map<Eigen::MatrixXd> basis(storage, degree_ + 1, kNumDerivatives);
  const int first = EvaluateBasis(t, basis) - degree_;
  const int num_rows = static_cast<int>(control_points.rows());
  for (int k = 0; k < kNumDerivatives; ++k) {
    for (int i = 0; i < num_rows; ++i) {
      double sum = 0.0;
      for (int r = 0; r <= degree_; ++r) sum += basis(r, k) * control_points(i, first + r);
      derivatives(i, k) = sum;
    }
  }
}

Eigen::VectorXd BSpline::Evaluate(const Eigen::Ref<const Eigen::MatrixXd>& control_points, double t,
                                  int k) const {
  if (k < 0 || k > kMaxDerivative) {
    Fail("derivative order k = " + std::to_string(k) + " must be in [0, " + std::to_string(kMaxDerivative) + "]");
  }
  CheckControlPoints(control_points);
  Eigen::MatrixXd derivatives(control_points.rows(), kNumDerivatives);
  Evaluate(control_points, t, derivatives);
  return derivatives.col(k);
}

Eigen::MatrixXd BSpline::DerivativeControlPoints(const Eigen::Ref<const Eigen::MatrixXd>& control_points) const {
  CheckControlPoints(control_points);
  return control_points * derivative_matrix_.transpose();
}

}  // namespace spingrasp
