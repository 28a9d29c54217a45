// A clamped uniform B-spline evaluated by de Boor's recursion, for the independent re-check: the
// curve from its control points by repeated convex combinations, and its derivatives as the
// de Boor evaluation of the derivative splines (control points differenced once per order). The
// planner's own evaluation (planner/spline/bspline.h) multiplies the control points by basis-function
// values (The NURBS Book, A2.3); this one never forms a basis function, so a fault in either shows
// as a disagreement between the routes.
#pragma once

#include <vector>

#include <Eigen/Dense>

namespace spingrasp {

class DeBoorCurve {
 public:
  /// control_points: one row per joint, one column per control point; knots clamped and uniform on
  /// [0, duration] (degree + 1 equal end knots, interior knots evenly spaced). Throws
  /// std::invalid_argument on degree < 2, too few control points or a non-positive duration.
  DeBoorCurve(int degree, double duration, const Eigen::MatrixXd& control_points);

  /// Position, velocity and acceleration at local time t (clamped to [0, duration]).
  void Evaluate(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd, Eigen::VectorXd* qdd) const;
  double duration() const { return duration_; }

 private:
  struct Level {
    int degree = 0;
    std::vector<double> knots;
    Eigen::MatrixXd points;  ///< joints x control points
  };
  static Eigen::VectorXd Point(const Level& level, double t);
  double duration_;
  Level levels_[3];  ///< the curve and its first two derivative curves
};

}  // namespace spingrasp
