// The forward-mode AD scalar used for exact derivatives (Eigen's AutoDiffScalar). The derivative
// vector has a fixed size: the compiler unrolls and vectorises every derivative operation and no
// operation has to check for empty (constant) derivative vectors. 16 directions cover the approach
// and stabilisation problems (7 x 2 spline parameters) plus the online mating point and grasp-time
// shift; a problem with more parameters is refused where its directions are seeded. Directions
// beyond a problem's own count stay zero; read derivatives with .head(n).
#pragma once

#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "planner/dynamics/spatial.h"

namespace spingrasp {

constexpr int kMaxAdDirections = 16;
using AdDerivatives = Eigen::Matrix<double, kMaxAdDirections, 1>;
using AdScalar = Eigen::AutoDiffScalar<AdDerivatives>;

inline double ValueOf(double x) { return x; }
inline double ValueOf(const AdScalar& x) { return x.value(); }

/// The values of a vector or matrix of AdScalar (or double), the derivatives dropped.
template <typename Derived>
Eigen::Matrix<double, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime> ValuesOf(const Eigen::MatrixBase<Derived>& m) {
  return m.unaryExpr([](const typename Derived::Scalar& v) { return ValueOf(v); });
}
/// The value part of a pose of AdScalar (or double): what double-precision kinematics and reports use.
template <typename T>
Posed PoseValueOf(const Pose<T>& X) {
  return Posed(ValuesOf(X.R), ValuesOf(X.p));
}

/// Throws unless n directions fit in AdScalar.
inline void CheckAdDirections(int n) {
  if (n < 0 || n > kMaxAdDirections)
    throw std::invalid_argument("AD: " + std::to_string(n) + " derivative directions requested, AdScalar holds " +
                                std::to_string(kMaxAdDirections) + " (raise kMaxAdDirections in planner/dynamics/autodiff.h)");
}

/// An AD variable with value v, seeded as direction `index` of `n`.
inline AdScalar AdVariable(double v, int n, int index) {
  CheckAdDirections(n);
  if (index < 0 || index >= n) throw std::invalid_argument("AD: direction " + std::to_string(index) + " of " + std::to_string(n));
  return AdScalar(v, AdDerivatives::Unit(index));
}
/// An AD constant (zero derivatives); n is the problem's direction count, checked against the capacity.
inline AdScalar AdConstant(double v, int n) {
  CheckAdDirections(n);
  return AdScalar(v, AdDerivatives::Zero());
}
/// Zero derivative vector.
inline AdDerivatives AdZeroDerivatives() { return AdDerivatives::Zero(); }

}  // namespace spingrasp
