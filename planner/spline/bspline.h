// Clamped B-spline with uniform interior knots on [0, T], evaluated for all joints at once, with time
// derivatives up to third order (docs/numerics.md).
#pragma once

#include <Eigen/Dense>

namespace spingrasp {

// Output row that may be strided, so a row of a column-major matrix can be filled in place.
using RowOutput = Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>>;

// A clamped B-spline basis of degree d with n control points over [0, T]:
//   knots t_0 = ... = t_d = 0, t_{d+j} = j T / (n - d) for j = 1..n-d-1, t_n = ... = t_{n+d} = T.
// The curve is theta(t) = sum_j N_j(t) c_j, with the control points as the columns of a
// (n_joints x n) matrix C, so one call evaluates every joint.
// The evaluation methods taking Eigen::Ref outputs do not allocate; the ones returning matrices do.
// Thread-safe: the object is immutable after construction.
class BSpline {
 public:
  // Derivatives 0..kMaxDerivative (position, velocity, acceleration, jerk) are always computed.
  static constexpr int kMaxDerivative = 3;
  static constexpr int kNumDerivatives = kMaxDerivative + 1;
  // Bound for the stack workspace of the basis evaluation (so it never allocates).
  static constexpr int kMaxDegree = 15;

  // Throws std::invalid_argument unless 1 <= degree <= kMaxDegree,
  // num_control_points >= degree + 1 and duration is finite and > 0.
  BSpline(int degree, int num_control_points, double duration);

  int degree() const { return degree_; }
  int num_control_points() const { return num_control_points_; }
  double duration() const { return duration_; }
  // Knot vector, num_control_points + degree + 1 entries.
  const Eigen::VectorXd& knots() const { return knots_; }

  // Greville abscissae g_j = (t_{j+1} + ... + t_{j+d}) / d, non-decreasing, g_0 = 0, g_{n-1} = T.
  Eigen::VectorXd GrevilleAbscissae() const;

  // Checks t (finite, inside [0, T] up to 1e-12 T) and returns it clamped to [0, T].
  // Throws std::invalid_argument naming `t` otherwise.
  double CheckTime(double t) const;

  // Knot span index s in [d, n-1] with t_s <= t < t_{s+1} (t = T belongs to the last span).
  // The non-zero basis functions at t are N_{s-d} .. N_s. t must already be checked.
  int FindSpan(double t) const;

  // Non-zero basis functions and their time derivatives at t:
  //   basis(r, k) = d^k N_{s-d+r}(t) / dt^k, r = 0..d, k = 0..kMaxDerivative,
  // where s is the returned span. basis must be (degree + 1) x kNumDerivatives.
  // Derivatives above the degree are zero.
  int EvaluateBasis(double t, Eigen::Ref<Eigen::MatrixXd> basis) const;

  // Full basis row of derivative order k: row(j) = d^k N_j(t) / dt^k, j = 0..n-1 (mostly zeros).
  // row must have num_control_points entries.
  void BasisRow(double t, int k, RowOutput row) const;

  // theta^(k)(t) for all joints and k = 0..kMaxDerivative:
  //   derivatives.col(k) = C * (row k of the basis), derivatives is (C.rows() x kNumDerivatives).
  void Evaluate(const Eigen::Ref<const Eigen::MatrixXd>& control_points, double t,
                Eigen::Ref<Eigen::MatrixXd> derivatives) const;
  // Convenience (allocates): the k-th time derivative at t, one entry per joint.
  Eigen::VectorXd Evaluate(const Eigen::Ref<const Eigen::MatrixXd>& control_points, double t,
                           int k) const;

  // The first derivative of the spline is a degree d-1 B-spline on knots t_1..t_{n+d-1} with
  // control points q_j = d (c_{j+1} - c_j) / (t_{j+d+1} - t_{j+1}), j = 0..n-2. In matrix form
  // Q = C D^T with D the (n-1 x n) matrix returned here.
  const Eigen::MatrixXd& DerivativeMatrix() const { return derivative_matrix_; }
  // Q = C D^T (allocates). control_points must have num_control_points columns.
  Eigen::MatrixXd DerivativeControlPoints(const Eigen::Ref<const Eigen::MatrixXd>& control_points) const;

 private:
  void CheckControlPoints(const Eigen::Ref<const Eigen::MatrixXd>& control_points) const;

  int degree_;
  int num_control_points_;
  double duration_;
  // (n - d) / T: uniform interior knots allow an O(1) span look-up.
  double spans_per_second_;
  Eigen::VectorXd knots_;
  Eigen::MatrixXd derivative_matrix_;
};

}  // namespace spingrasp
