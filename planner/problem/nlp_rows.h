// Small pieces shared by the problems' templated evaluations (approach, stabilisation): quadrature
// nodes, lifting constants into the scalar type, storing a value (with its derivatives) as a
// constraint row, and the terms of the aggregated distance rows.
#pragma once

#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "planner/dynamics/autodiff.h"
#include "planner/solver/nlp.h"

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
