// The forward-mode AD scalar used for exact derivatives (Eigen's AutoDiffScalar). The derivative
// vector has a fixed maximum size so hot loops don't touch the heap; 32 covers the approach problem
// (7 x (1 + m) spline parameters, plus the online mating point and grasp-time shift).
#pragma once

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

namespace spingrasp {

constexpr int kMaxAdDirections = 32;
using AdDerivatives = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxAdDirections, 1>;
using AdScalar = Eigen::AutoDiffScalar<AdDerivatives>;

inline double ValueOf(double x) { return x; }
inline double ValueOf(const AdScalar& x) { return x.value(); }

/// An AD variable with value v, seeded as direction `index` of `n`.
inline AdScalar AdVariable(double v, int n, int index) {
  return AdScalar(v, AdDerivatives::Unit(n, index));
}
/// An AD constant with n (zero) derivative slots.
inline AdScalar AdConstant(double v, int n) { return AdScalar(v, AdDerivatives::Zero(n)); }

}  // namespace spingrasp
