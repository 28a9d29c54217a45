// de Boor's recursion on a clamped uniform knot vector (de_boor.h).
#include "planner/validation/de_boor.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace spingrasp {

DeBoorCurve::DeBoorCurve(int degree, double duration, const Eigen::MatrixXd& control_points) : duration_(duration) {
  const int n = static_cast<int>(control_points.cols());
  if (degree < 2) throw std::invalid_argument("DeBoorCurve: degree " + std::to_string(degree) + " must be >= 2");
  if (n < degree + 1)
    throw std::invalid_argument("DeBoorCurve: " + std::to_string(n) + " control points, degree " + std::to_string(degree) +
                                " needs at least " + std::to_string(degree + 1));
  if (!(duration > 0.0)) throw std::invalid_argument("DeBoorCurve: duration must be > 0, got " + std::to_string(duration));
  Level& c = levels_[0];
  c.degree = degree;
  c.points = control_points;
  const int spans = n - degree;
  for (int i = 0; i <= degree; ++i) c.knots.push_back(0.0);
  for (int j = 1; j < spans; ++j) c.knots.push_back(duration * j / spans);
  for (int i = 0; i <= degree; ++i) c.knots.push_back(duration);
  // The derivative of a degree-p curve is a degree p-1 curve on the knots without the two end ones,
  // with control points p (c_{i+1} - c_i) / (t_{i+p+1} - t_{i+1}).
  for (int k = 1; k < 3; ++k) {
    const Level& a = levels_[k - 1];
    Level& b = levels_[k];
    b.degree = a.degree - 1;
    b.knots.assign(a.knots.begin() + 1, a.knots.end() - 1);
    const int m = static_cast<int>(a.points.cols()) - 1;
    b.points.resize(a.points.rows(), m);
    for (int i = 0; i < m; ++i)
      b.points.col(i) = a.degree * (a.points.col(i + 1) - a.points.col(i)) / (a.knots[i + a.degree + 1] - a.knots[i + 1]);
  }
}

Eigen::VectorXd DeBoorCurve::Point(const Level& level, double t) {
  const int p = level.degree, n = static_cast<int>(level.points.cols());
  // The span k with t_k <= t < t_{k+1}, k in [p, n-1]; the curve's end belongs to the last span.
  int k = p;
  while (k < n - 1 && level.knots[k + 1] <= t) ++k;
  std::vector<Eigen::VectorXd> d(p + 1);
  for (int j = 0; j <= p; ++j) d[j] = level.points.col(j + k - p);
  for (int r = 1; r <= p; ++r)
    for (int j = p; j >= r; --j) {
      const double lo = level.knots[j + k - p], hi = level.knots[j + 1 + k - r];
      const double alpha = hi > lo ? (t - lo) / (hi - lo) : 0.0;
      d[j] = (1.0 - alpha) * d[j - 1] + alpha * d[j];
    }
  return d[p];
}

void DeBoorCurve::Evaluate(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd, Eigen::VectorXd* qdd) const {
  const double u = std::clamp(t, 0.0, duration_);
  *q = Point(levels_[0], u);
  *qd = Point(levels_[1], u);
  *qdd = Point(levels_[2], u);
}

}  // namespace spingrasp
