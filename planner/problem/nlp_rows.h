// The problem kit: the pieces both NLPs (approach, stabilisation) are built from. Their set-up:
// quadrature nodes over the spline's knot spans, joint ranges, the linear speed rows of velocity
// control points. Their templated evaluations: lifting constants into the scalar type, storing a
// value (with its derivatives) as a constraint row, and the terms of the aggregated distance and
// limit rows. The row layout itself is planner/problem/row_layout.h.
#pragma once

#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "planner/dynamics/autodiff.h"
#include "planner/dynamics/multibody_model.h"
#include "planner/solver/nlp.h"
#include "planner/spline/joint_spline_layout.h"

namespace spingrasp::problem_internal {

/// Gauss-Legendre nodes and weights on [-1, 1] (n = 1..5).
inline void GaussLegendre(int n, std::vector<double>* x, std::vector<double>* w) {
  switch (n) {
    case 1: *x = {0.0}; *w = {2.0}; break;
    case 2: *x = {-0.5773502691896257, 0.5773502691896257}; *w = {1.0, 1.0}; break;
    case 3: *x = {-0.7745966692414834, 0.0, 0.7745966692414834};
            *w = {0.5555555555555556, 0.8888888888888888, 0.5555555555555556}; break;
    case 4: *x = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
            *w = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538}; break;
    case 5: *x = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
            *w = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665, 0.2369268850561891};
            break;
    default: throw std::invalid_argument("quadrature_points must be 1..5, got " + std::to_string(n));
  }
}

/// Gauss-Legendre nodes (absolute times: t0 + spline time) and weights, `points` per non-empty knot
/// span of `knots` (the spline is smooth inside a span, so each span's rule is exact for it).
inline void KnotSpanQuadrature(const Eigen::VectorXd& knots, int points, double t0, std::vector<double>* times,
                               std::vector<double>* weights) {
  std::vector<double> gx, gw;
  GaussLegendre(points, &gx, &gw);
  for (int s = 0; s + 1 < knots.size(); ++s) {
    const double a = knots(s), b = knots(s + 1);
    if (b <= a) continue;
    for (size_t i = 0; i < gx.size(); ++i) {
      times->push_back(t0 + 0.5 * (a + b) + 0.5 * (b - a) * gx[i]);
      weights->push_back(0.5 * (b - a) * gw[i]);
    }
  }
}

/// The joints' ranges shrunk to `fraction` of themselves about their middles.
inline void JointRange(const MultibodyModel& robot, double fraction, Eigen::VectorXd* lower, Eigen::VectorXd* upper) {
  const Eigen::VectorXd lo = robot.LowerLimits(), hi = robot.UpperLimits();
  const int n = static_cast<int>(lo.size());
  lower->resize(n);
  upper->resize(n);
  for (int j = 0; j < n; ++j) {
    const double mid = 0.5 * (lo(j) + hi(j)), half = 0.5 * (hi(j) - lo(j));
    (*lower)(j) = mid - fraction * half;
    (*upper)(j) = mid + fraction * half;
  }
}

/// The speed rows of the velocity control points (linear in the parameters; they bound the speed for
/// all t by the convex hull), without those the parameters cannot change (data, left to the dense
/// check): joint speed = matrix * p + offset, row i of joint joint[i].
inline AffineRows MovableVelocityControlPointRows(const JointSplineLayout& layout) {
  const AffineRows& rows = layout.VelocityControlPointRows();
  std::vector<int> keep;
  for (int r = 0; r < rows.matrix.rows(); ++r)
    if (rows.matrix.row(r).cwiseAbs().maxCoeff() > 0.0) keep.push_back(r);
  AffineRows out;
  out.matrix.resize(keep.size(), rows.matrix.cols());
  out.offset.resize(keep.size());
  for (size_t i = 0; i < keep.size(); ++i) {
    out.matrix.row(i) = rows.matrix.row(keep[i]);
    out.offset(i) = rows.offset(keep[i]);
    out.joint.push_back(rows.joint[keep[i]]);
    if (!rows.index.empty()) out.index.push_back(rows.index[keep[i]]);
  }
  return out;
}

/// A constant in the evaluation's scalar type (n_dirs zero derivatives for AdScalar).
template <typename T>
T Lift(double v, int n_dirs) {
  if constexpr (std::is_same_v<T, double>) return v; else return AdConstant(v, n_dirs);
}

/// Stores v as constraint row `row` (and its gradient row, for AdScalar).
template <typename T>
void Store(const T& v, int row, NlpEvaluation* out) {
  if constexpr (std::is_same_v<T, double>) {
    out->g(row) = v;
  } else {
    out->g(row) = v.value();
    out->jac_g.row(row) = v.derivatives().head(out->jac_g.cols()).transpose();
  }
}

/// Aggregated signed-distance rows (docs/numerics.md): a point at distance d from a pair whose bound
/// is lb adds max(0, (lb + b - d) / b)^2 to the pair's row, b the buffer. Only points inside the
/// buffer have a term, so only they need their distance's derivatives formed.
inline bool InAggregationBuffer(double d, double lb, double buffer) { return d < lb + buffer; }
/// The term of a point inside the buffer (InAggregationBuffer), with the distance's derivatives.
template <typename T>
T AggregationTerm(const T& distance, double lb, double buffer) {
  const T excess = (T(lb + buffer) - distance) / T(buffer);
  return excess * excess;
}

/// Aggregated limit rows (docs/numerics.md): a value v with bounds [lo, hi] adds
/// max(0, (v - (hi - b)) / b)^2 + max(0, ((lo + b) - v) / b)^2 to its row, b the buffer; as for the
/// distances, each term stays <= 1 exactly when v stays within its bounds, and only values within b of
/// a bound have a term (and need their derivatives).
inline bool InLimitBuffer(double v, double lo, double hi, double buffer) { return v > hi - buffer || v < lo + buffer; }
/// The term of a value inside the buffer (InLimitBuffer), with its derivatives.
template <typename T>
T LimitAggregationTerm(const T& v, double lo, double hi, double buffer) {
  const double value = ValueOf(v);
  const T excess = value > hi - buffer ? T((v - T(hi - buffer)) / T(buffer)) : T((T(lo + buffer) - v) / T(buffer));
  return excess * excess;
}

}  // namespace spingrasp::problem_internal
