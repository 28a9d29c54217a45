// Affine parameter-to-control-point layouts for the approach and stabilisation phases, their parameter
// derivatives, straight-line initial guesses and convex-hull bounds.
#include "planner/spline/joint_spline_layout.h"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace spingrasp {
namespace {

// Control points fixed by the end conditions: approach 4 + 4, stabilisation 2 + 4.
constexpr int kRestPoints = 4;
constexpr int kApproachFixedPoints = 2 * kRestPoints;
constexpr int kStabilisationFixedPoints = 2 + kRestPoints;
// Zero velocity, acceleration and jerk at an end need the third derivative to exist.
constexpr int kMinDegreeForZeroJerk = 3 + 1;

// Shortest text that reads back as the same double.
std::string Num(double value) {
  char buffer[64];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

// where is a C string so that the checks on the hot path never build a std::string unless they fail.
[[noreturn]] void Fail(const char* where, const std::string& message) {
  throw std::invalid_argument(std::string(where) + ": " + message);
}

void CheckVector(const char* where, const char* name, const Eigen::Ref<const Eigen::VectorXd>& v,
                 Eigen::Index expected_size, const char* expected_name) {
  if (v.size() != expected_size) {
    Fail(where, std::string(name) + " has size " + std::to_string(v.size()) + ", expected " + expected_name +
                    " = " + std::to_string(expected_size));
  }
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      Fail(where, std::string(name) + "[" + std::to_string(i) + "] = " + Num(v[i]) + " is not finite");
    }
  }
}

void CheckCommon(const char* where, double duration, int degree, int num_interior, int num_joints,
                 int num_fixed_points) {
  if (num_joints < 1) Fail(where, "num_joints = " + std::to_string(num_joints) + " must be >= 1");
  if (!std::isfinite(duration) || duration <= 0.0) {
    Fail(where, "duration T = " + Num(duration) + " must be finite and > 0");
  }
  if (degree < kMinDegreeForZeroJerk) {
    Fail(where, "degree = " + std::to_string(degree) + " < " + std::to_string(kMinDegreeForZeroJerk) +
                    ": zero jerk at the ends needs degree >= " + std::to_string(kMinDegreeForZeroJerk));
  }
  if (degree > BSpline::kMaxDegree) {
    Fail(where, "degree = " + std::to_string(degree) + " > BSpline::kMaxDegree = " +
                    std::to_string(BSpline::kMaxDegree));
  }
  if (num_interior < 0) Fail(where, "num_interior = " + std::to_string(num_interior) + " must be >= 0");
  const int n = num_fixed_points + num_interior;
  if (n < degree + 1) {
    Fail(where, "num_control_points = " + std::to_string(num_fixed_points) + " fixed + num_interior " +
                    std::to_string(num_interior) + " = " + std::to_string(n) + " < degree + 1 = " +
                    std::to_string(degree + 1) + "; need num_interior >= " +
                    std::to_string(degree + 1 - num_fixed_points));
  }
}

// Rows (joint-major) of values = matrix * p + offset for points P_i = map * p_i + offsets.row(i)^T.
AffineRows MakeRows(const Eigen::MatrixXd& map, const Eigen::MatrixXd& offsets) {
  const int num_joints = static_cast<int>(offsets.rows());
  const int num_points = static_cast<int>(map.rows());
  const int per_joint = static_cast<int>(map.cols());
  AffineRows rows;
  rows.matrix = Eigen::MatrixXd::Zero(num_joints * num_points, num_joints * per_joint);
  rows.offset.resize(num_joints * num_points);
  rows.joint.resize(num_joints * num_points);
  rows.index.resize(num_joints * num_points);
  for (int i = 0; i < num_joints; ++i) {
    rows.matrix.block(i * num_points, i * per_joint, num_points, per_joint) = map;
    rows.offset.segment(i * num_points, num_points) = offsets.row(i).transpose();
    for (int j = 0; j < num_points; ++j) {
      rows.joint[i * num_points + j] = i;
      rows.index[i * num_points + j] = j;
    }
  }
  return rows;
}

}  // namespace

LinearInequalities BoundInequalities(const AffineRows& rows, const Eigen::VectorXd& lower,
                                     const Eigen::VectorXd& upper) {
  const char* const where = "BoundInequalities";
  if (lower.size() != upper.size()) {
    Fail(where, "lower has size " + std::to_string(lower.size()) + " but upper has size " +
                    std::to_string(upper.size()));
  }
  for (Eigen::Index i = 0; i < lower.size(); ++i) {
    if (std::isnan(lower[i]) || std::isnan(upper[i]) || lower[i] > upper[i]) {
      Fail(where, "joint " + std::to_string(i) + ": lower = " + Num(lower[i]) + ", upper = " + Num(upper[i]) +
                      " must be non-NaN with lower <= upper");
    }
  }
  std::vector<std::pair<int, double>> selected;  // (row, sign): sign * value <= bound
  std::vector<double> bounds;
  for (int r = 0; r < static_cast<int>(rows.offset.size()); ++r) {
    const int joint = rows.joint[r];
    if (joint < 0 || joint >= lower.size()) {
      Fail(where, "row " + std::to_string(r) + " belongs to joint " + std::to_string(joint) +
                      " but the bounds have size " + std::to_string(lower.size()));
    }
    if (rows.matrix.row(r).isZero(0.0)) continue;
    if (std::isfinite(upper[joint])) {
      selected.emplace_back(r, 1.0);
      bounds.push_back(upper[joint] - rows.offset[r]);
    }
    if (std::isfinite(lower[joint])) {
      selected.emplace_back(r, -1.0);
      bounds.push_back(rows.offset[r] - lower[joint]);
    }
  }
  LinearInequalities result;
  result.matrix.resize(static_cast<Eigen::Index>(selected.size()), rows.matrix.cols());
  result.upper.resize(static_cast<Eigen::Index>(selected.size()));
  for (size_t q = 0; q < selected.size(); ++q) {
    result.matrix.row(q) = selected[q].second * rows.matrix.row(selected[q].first);
    result.upper[q] = bounds[q];
  }
  return result;
}

JointSplineLayout::JointSplineLayout(SplineLayoutKind kind, BSpline spline, int num_joints, int num_interior,
                                     Eigen::MatrixXd joint_map, Eigen::MatrixXd offsets)
    : kind_(kind),
      spline_(std::move(spline)),
      num_joints_(num_joints),
      num_interior_(num_interior),
      joint_map_(std::move(joint_map)),
      offsets_(std::move(offsets)) {
  position_rows_ = MakeRows(joint_map_, offsets_);
  const Eigen::MatrixXd& derivative = spline_.DerivativeMatrix();
  velocity_rows_ = MakeRows(derivative * joint_map_, offsets_ * derivative.transpose());
}

JointSplineLayout JointSplineLayout::Approach(const ApproachLayoutSpec& spec) {
  const char* const where = "JointSplineLayout::Approach";
  CheckCommon(where, spec.duration, spec.degree, spec.num_interior, spec.num_joints, kApproachFixedPoints);
  CheckVector(where, "theta_in", spec.theta_in, spec.num_joints, "num_joints");
  const int m = spec.num_interior;
  const int n = kApproachFixedPoints + m;
  BSpline spline(spec.degree, n, spec.duration);

  Eigen::MatrixXd joint_map = Eigen::MatrixXd::Zero(n, 1 + m);
  for (int j = 0; j < m; ++j) joint_map(kRestPoints + j, 1 + j) = 1.0;
  for (int j = n - kRestPoints; j < n; ++j) joint_map(j, kFinalPositionIndex) = 1.0;
  Eigen::MatrixXd offsets = Eigen::MatrixXd::Zero(spec.num_joints, n);
  for (int j = 0; j < kRestPoints; ++j) offsets.col(j) = spec.theta_in;
  return JointSplineLayout(SplineLayoutKind::kApproach, std::move(spline), spec.num_joints, m,
                           std::move(joint_map), std::move(offsets));
}

JointSplineLayout JointSplineLayout::Stabilisation(const StabilisationLayoutSpec& spec) {
  const char* const where = "JointSplineLayout::Stabilisation";
  CheckCommon(where, spec.duration, spec.degree, spec.num_interior, spec.num_joints, kStabilisationFixedPoints);
  CheckVector(where, "theta0", spec.theta0, spec.num_joints, "num_joints");
  CheckVector(where, "theta_dot0", spec.theta_dot0, spec.num_joints, "num_joints");
  CheckVector(where, "theta_end", spec.theta_end, spec.num_joints, "num_joints");
  const int m = spec.num_interior;
  const int n = kStabilisationFixedPoints + m;
  BSpline spline(spec.degree, n, spec.duration);

  Eigen::MatrixXd joint_map = Eigen::MatrixXd::Zero(n, m);
  for (int j = 0; j < m; ++j) joint_map(2 + j, j) = 1.0;
  Eigen::MatrixXd offsets = Eigen::MatrixXd::Zero(spec.num_joints, n);
  // theta_dot(0) = d (c_1 - c_0) / (t_{d+1} - t_1), the first derivative control point.
  const Eigen::VectorXd& knots = spline.knots();
  const double first_step = (knots[spec.degree + 1] - knots[1]) / spec.degree;
  offsets.col(0) = spec.theta0;
  offsets.col(1) = spec.theta0 + first_step * spec.theta_dot0;
  for (int j = n - kRestPoints; j < n; ++j) offsets.col(j) = spec.theta_end;
  return JointSplineLayout(SplineLayoutKind::kStabilisation, std::move(spline), spec.num_joints, m,
                           std::move(joint_map), std::move(offsets));
}

int JointSplineLayout::ParameterOffset(int joint) const {
  if (joint < 0 || joint >= num_joints_) {
    Fail("JointSplineLayout::ParameterOffset",
         "joint = " + std::to_string(joint) + " outside [0, num_joints = " + std::to_string(num_joints_) + ")");
  }
  return joint * num_params_per_joint();
}

void JointSplineLayout::CheckParameters(const Eigen::Ref<const Eigen::VectorXd>& p) const {
  CheckVector("JointSplineLayout", "p", p, num_params(), "num_params");
}

void JointSplineLayout::ControlPoints(const Eigen::Ref<const Eigen::VectorXd>& p,
                                      Eigen::Ref<Eigen::MatrixXd> control_points) const {
  CheckParameters(p);
  const int n = num_control_points();
  if (control_points.rows() != num_joints_ || control_points.cols() != n) {
    Fail("JointSplineLayout::ControlPoints",
         "control_points is " + std::to_string(control_points.rows()) + " x " +
             std::to_string(control_points.cols()) + ", expected num_joints x num_control_points = " +
             std::to_string(num_joints_) + " x " + std::to_string(n));
  }
  const int per_joint = num_params_per_joint();
  for (int i = 0; i < num_joints_; ++i) {
    for (int j = 0; j < n; ++j) {
      double value = offsets_(i, j);
      for (int q = 0; q < per_joint; ++q) value += joint_map_(j, q) * p[i * per_joint + q];
      control_points(i, j) = value;
    }
  }
}

Eigen::MatrixXd JointSplineLayout::ControlPoints(const Eigen::Ref<const Eigen::VectorXd>& p) const {
  Eigen::MatrixXd control_points(num_joints_, num_control_points());
  ControlPoints(p, control_points);
  return control_points;
}

void JointSplineLayout::Evaluate(const Eigen::Ref<const Eigen::VectorXd>& p, double t,
                                 Eigen::Ref<Eigen::MatrixXd> derivatives) const {
  CheckParameters(p);
  if (derivatives.rows() != num_joints_ || derivatives.cols() != BSpline::kNumDerivatives) {
    Fail("JointSplineLayout::Evaluate",
         "derivatives is " + std::to_string(derivatives.rows()) + " x " + std::to_string(derivatives.cols()) +
             ", expected num_joints x kNumDerivatives = " + std::to_string(num_joints_) + " x " +
             std::to_string(BSpline::kNumDerivatives));
  }
  const int d = spline_.degree();
  double storage[(BSpline::kMaxDegree + 1) * BSpline::kNumDerivatives];
  Eigen::Map<Eigen::MatrixXd> basis(storage, d + 1, BSpline::kNumDerivatives);
  const int first = spline_.EvaluateBasis(t, basis) - d;
  const int per_joint = num_params_per_joint();
  derivatives.setZero();
  for (int i = 0; i < num_joints_; ++i) {
    for (int r = 0; r <= d; ++r) {
      const int j = first + r;
      double point = offsets_(i, j);
      for (int q = 0; q < per_joint; ++q) point += joint_map_(j, q) * p[i * per_joint + q];
      for (int k = 0; k < BSpline::kNumDerivatives; ++k) derivatives(i, k) += basis(r, k) * point;
    }
  }
}

void JointSplineLayout::ParameterRows(double t, Eigen::Ref<Eigen::MatrixXd> rows) const {
  const int per_joint = num_params_per_joint();
  if (rows.rows() != BSpline::kNumDerivatives || rows.cols() != per_joint) {
    Fail("JointSplineLayout::ParameterRows",
         "rows is " + std::to_string(rows.rows()) + " x " + std::to_string(rows.cols()) +
             ", expected kNumDerivatives x num_params_per_joint = " + std::to_string(BSpline::kNumDerivatives) +
             " x " + std::to_string(per_joint));
  }
  const int d = spline_.degree();
  double storage[(BSpline::kMaxDegree + 1) * BSpline::kNumDerivatives];
  Eigen::Map<Eigen::MatrixXd> basis(storage, d + 1, BSpline::kNumDerivatives);
  const int first = spline_.EvaluateBasis(t, basis) - d;
  rows.setZero();
  for (int k = 0; k < BSpline::kNumDerivatives; ++k) {
    for (int r = 0; r <= d; ++r) {
      for (int q = 0; q < per_joint; ++q) rows(k, q) += basis(r, k) * joint_map_(first + r, q);
    }
  }
}

void JointSplineLayout::ParameterRow(double t, int k, RowOutput row) const {
  const int per_joint = num_params_per_joint();
  if (k < 0 || k > BSpline::kMaxDerivative) {
    Fail("JointSplineLayout::ParameterRow", "derivative order k = " + std::to_string(k) + " must be in [0, " +
                                                std::to_string(BSpline::kMaxDerivative) + "]");
  }
  if (row.size() != per_joint) {
    Fail("JointSplineLayout::ParameterRow", "row has " + std::to_string(row.size()) +
                                                " entries, expected num_params_per_joint = " +
                                                std::to_string(per_joint));
  }
  const int d = spline_.degree();
  double storage[(BSpline::kMaxDegree + 1) * BSpline::kNumDerivatives];
  Eigen::Map<Eigen::MatrixXd> basis(storage, d + 1, BSpline::kNumDerivatives);
  const int first = spline_.EvaluateBasis(t, basis) - d;
  row.setZero();
  for (int r = 0; r <= d; ++r) {
    for (int q = 0; q < per_joint; ++q) row[q] += basis(r, k) * joint_map_(first + r, q);
  }
}

void JointSplineLayout::ParameterJacobian(double t, int k, Eigen::Ref<Eigen::MatrixXd> jacobian) const {
  if (jacobian.rows() != num_joints_ || jacobian.cols() != num_params()) {
    Fail("JointSplineLayout::ParameterJacobian",
         "jacobian is " + std::to_string(jacobian.rows()) + " x " + std::to_string(jacobian.cols()) +
             ", expected num_joints x num_params = " + std::to_string(num_joints_) + " x " +
             std::to_string(num_params()));
  }
  const int per_joint = num_params_per_joint();
  jacobian.setZero();
  // The row is built in joint 0's block, then copied into the other joints' diagonal blocks.
  ParameterRow(t, k, jacobian.row(0).head(per_joint));
  for (int i = 1; i < num_joints_; ++i) {
    jacobian.row(i).segment(i * per_joint, per_joint) = jacobian.row(0).head(per_joint);
  }
}

Eigen::MatrixXd JointSplineLayout::ParameterJacobian(double t, int k) const {
  Eigen::MatrixXd jacobian(num_joints_, num_params());
  ParameterJacobian(t, k, jacobian);
  return jacobian;
}

Eigen::VectorXd JointSplineLayout::StraightLineParameters(const Eigen::VectorXd& theta_target) const {
  const char* const where = "JointSplineLayout::StraightLineParameters";
  if (kind_ != SplineLayoutKind::kApproach) Fail(where, "only defined for the approach layout");
  CheckVector(where, "theta_target", theta_target, num_joints_, "num_joints");
  const int n = num_control_points();
  const Eigen::VectorXd greville = spline_.GrevilleAbscissae();
  // Interior points sit between the last start rest point (c_3) and the first end rest point (c_{n-4});
  // Greville abscissae increase strictly, so the fractions are strictly inside (0, 1) and increasing.
  const double g_start = greville[kRestPoints - 1];
  const double g_end = greville[n - kRestPoints];
  const Eigen::VectorXd theta_in = offsets_.col(0);
  const int per_joint = num_params_per_joint();
  Eigen::VectorXd p(num_params());
  for (int i = 0; i < num_joints_; ++i) {
    p[i * per_joint + kFinalPositionIndex] = theta_target[i];
    for (int j = 0; j < num_interior_; ++j) {
      const double s = (greville[kRestPoints + j] - g_start) / (g_end - g_start);
      p[i * per_joint + 1 + j] = theta_in[i] + s * (theta_target[i] - theta_in[i]);
    }
  }
  return p;
}

ControlPointBounds JointSplineLayout::Bounds(const AffineRows& rows,
                                             const Eigen::Ref<const Eigen::VectorXd>& p) const {
  CheckParameters(p);
  const Eigen::VectorXd values = rows.matrix * p + rows.offset;
  const int num_points = static_cast<int>(values.size()) / num_joints_;
  ControlPointBounds bounds;
  bounds.lower.resize(num_joints_);
  bounds.upper.resize(num_joints_);
  bounds.lower_index.resize(num_joints_);
  bounds.upper_index.resize(num_joints_);
  bounds.lower_gradient.resize(num_joints_, num_params());
  bounds.upper_gradient.resize(num_joints_, num_params());
  for (int i = 0; i < num_joints_; ++i) {
    Eigen::Index lo = 0;
    Eigen::Index hi = 0;
    bounds.lower[i] = values.segment(i * num_points, num_points).minCoeff(&lo);
    bounds.upper[i] = values.segment(i * num_points, num_points).maxCoeff(&hi);
    bounds.lower_index[i] = static_cast<int>(lo);
    bounds.upper_index[i] = static_cast<int>(hi);
    bounds.lower_gradient.row(i) = rows.matrix.row(i * num_points + lo);
    bounds.upper_gradient.row(i) = rows.matrix.row(i * num_points + hi);
  }
  return bounds;
}

ControlPointBounds JointSplineLayout::PositionBounds(const Eigen::Ref<const Eigen::VectorXd>& p) const {
  return Bounds(position_rows_, p);
}

ControlPointBounds JointSplineLayout::VelocityBounds(const Eigen::Ref<const Eigen::VectorXd>& p) const {
  return Bounds(velocity_rows_, p);
}

}  // namespace spingrasp
