// Maps the optimizer's free parameters p to B-spline control points (C = A p + b per joint) for the
// approach and stabilisation phases, with parameter derivatives and convex-hull bounds as linear rows.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "planner/spline/bspline.h"

namespace spingrasp {

enum class SplineLayoutKind { kApproach, kStabilisation };

// Approach phase: theta(0) = theta_in at rest (velocity, acceleration, jerk zero), theta(T) = a free
// final position at rest.
struct ApproachLayoutSpec {
  double duration = 0.0;     // T > 0 [s]
  Eigen::VectorXd theta_in;  // num_joints
  int num_interior = 1;      // m >= 0 free interior control points per joint
  int degree = 4;            // >= 4 (zero jerk at the ends)
  int num_joints = 7;
};

// Stabilisation phase: theta(0) = theta0, theta_dot(0) = theta_dot0 (acceleration and jerk at 0 are
// free), theta(T) = theta_end at rest.
struct StabilisationLayoutSpec {
  double duration = 0.0;       // T > 0 [s]
  Eigen::VectorXd theta0;      // num_joints
  Eigen::VectorXd theta_dot0;  // num_joints
  Eigen::VectorXd theta_end;   // num_joints
  int num_interior = 2;        // m3 >= 0 free interior control points per joint
  int degree = 4;              // >= 4 (zero jerk at the end)
  int num_joints = 7;
};

// values = matrix * p + offset, one row per (joint, control point), joint-major:
// row = joint * (points per joint) + index.
struct AffineRows {
  Eigen::MatrixXd matrix;   // rows x num_params
  Eigen::VectorXd offset;   // rows
  std::vector<int> joint;   // joint of each row
  std::vector<int> index;   // control point (or derivative control point) index of each row
};

// matrix * p <= upper.
struct LinearInequalities {
  Eigen::MatrixXd matrix;
  Eigen::VectorXd upper;
};

// lower(i) <= values of rows of joint i <= upper(i) as matrix * p <= upper. An infinite bound gives no
// row. Rows whose value does not depend on p (fixed control points) are left out, since no p can change
// them; check their offsets against the bounds if the fixed data may violate them.
// Throws std::invalid_argument on NaN bounds, lower > upper, or a size that does not cover every joint.
LinearInequalities BoundInequalities(const AffineRows& rows, const Eigen::VectorXd& lower,
                                     const Eigen::VectorXd& upper);

// Convex-hull bounds per joint: lower(i) <= curve_i(t) <= upper(i) for all t in [0, T]. The bound is
// the extreme control point (index given); its gradient is that control point's row of the affine map
// (a one-sided derivative where several control points tie).
struct ControlPointBounds {
  Eigen::VectorXd lower;             // num_joints
  Eigen::VectorXd upper;             // num_joints
  Eigen::VectorXi lower_index;       // control point attaining lower(i)
  Eigen::VectorXi upper_index;       // control point attaining upper(i)
  Eigen::MatrixXd lower_gradient;    // num_joints x num_params, d lower(i) / dp
  Eigen::MatrixXd upper_gradient;    // num_joints x num_params, d upper(i) / dp
};

// Control points C (num_joints x n) of one phase's joint trajectory as an affine function of p.
//
// Parameter vector layout, joint-major: p = [joint 0's params, joint 1's params, ...], each joint having
// num_params_per_joint() entries starting at ParameterOffset(joint) = joint * num_params_per_joint().
//   Approach (n = 4 + m + 4 control points):
//     local 0          final position            -> c_{n-4} .. c_{n-1}
//     local 1 .. m     interior control points   -> c_4 .. c_{3+m}
//     c_0 .. c_3 = theta_in (fixed).
//   Stabilisation (n = 2 + m3 + 4 control points):
//     local 0 .. m3-1  interior control points   -> c_2 .. c_{1+m3}
//     c_0 = theta0, c_1 = theta0 + theta_dot0 (t_{d+1} - t_1) / d (so theta_dot(0) = theta_dot0),
//     c_{n-4} .. c_{n-1} = theta_end (fixed).
// Per joint i: C.row(i)^T = A p_i + b_i, with the same A (n x num_params_per_joint) for every joint,
// so d theta_i / dp_j = 0 for i != j.
// Methods taking Eigen::Ref outputs do not allocate; the ones returning matrices do.
class JointSplineLayout {
 public:
  // Local index of the final position in an approach joint's parameters.
  static constexpr int kFinalPositionIndex = 0;

  // Throw std::invalid_argument on bad sizes, non-finite values, T <= 0, degree < 4, m < 0, or too
  // few control points for the degree.
  static JointSplineLayout Approach(const ApproachLayoutSpec& spec);
  static JointSplineLayout Stabilisation(const StabilisationLayoutSpec& spec);
  // p3's size for a stabilisation layout with these counts (its interior control points are the
  // parameters), without building one: e.g. to check a stored p3 before using it as a warm start.
  static int StabilisationParameterCount(int num_joints, int num_interior) { return num_joints * num_interior; }

  SplineLayoutKind kind() const { return kind_; }
  const BSpline& spline() const { return spline_; }
  int num_joints() const { return num_joints_; }
  int num_interior() const { return num_interior_; }
  int num_params_per_joint() const { return static_cast<int>(joint_map_.cols()); }
  int num_params() const { return num_joints_ * num_params_per_joint(); }
  int num_control_points() const { return spline_.num_control_points(); }
  int ParameterOffset(int joint) const;

  // A: n x num_params_per_joint, shared by all joints.
  const Eigen::MatrixXd& joint_map() const { return joint_map_; }
  // b: num_joints x n, row i = joint i's fixed part.
  const Eigen::MatrixXd& offsets() const { return offsets_; }

  // C = A p + b per joint; control_points must be num_joints x n.
  void ControlPoints(const Eigen::Ref<const Eigen::VectorXd>& p, Eigen::Ref<Eigen::MatrixXd> control_points) const;
  Eigen::MatrixXd ControlPoints(const Eigen::Ref<const Eigen::VectorXd>& p) const;

  // derivatives.col(k) = theta^(k)(t), k = 0..3; derivatives must be num_joints x BSpline::kNumDerivatives.
  void Evaluate(const Eigen::Ref<const Eigen::VectorXd>& p, double t, Eigen::Ref<Eigen::MatrixXd> derivatives) const;

  // d theta_i^(k)(t) / d p_i (p_i: joint i's parameters), the same row for every joint i; it fills the
  // columns ParameterOffset(i) .. ParameterOffset(i) + num_params_per_joint() - 1 of row i of the dense
  // Jacobian. row must have num_params_per_joint entries.
  void ParameterRow(double t, int k, RowOutput row) const;
  // All orders at once: rows.row(k) = ParameterRow(t, k); rows is kNumDerivatives x num_params_per_joint.
  void ParameterRows(double t, Eigen::Ref<Eigen::MatrixXd> rows) const;
  // Dense d theta^(k)(t) / dp, num_joints x num_params (block diagonal).
  void ParameterJacobian(double t, int k, Eigen::Ref<Eigen::MatrixXd> jacobian) const;
  Eigen::MatrixXd ParameterJacobian(double t, int k) const;

  // Approach only: p such that theta(t) = theta_in + s(t) (theta_target - theta_in) with s non-decreasing
  // from 0 to 1, interior control points on the segment at their normalised Greville abscissae.
  Eigen::VectorXd StraightLineParameters(const Eigen::VectorXd& theta_target) const;

  // Position control points as rows of p (num_joints * n rows, row = joint * n + j).
  const AffineRows& PositionControlPointRows() const { return position_rows_; }
  // Velocity control points q_j = d (c_{j+1} - c_j) / (t_{j+d+1} - t_{j+1}), j = 0..n-2, as rows of p
  // (num_joints * (n - 1) rows, row = joint * (n - 1) + j). They bound theta_dot(t) for all t.
  const AffineRows& VelocityControlPointRows() const { return velocity_rows_; }

  // Convex-hull bounds of theta(t) and theta_dot(t) over [0, T], with gradients.
  ControlPointBounds PositionBounds(const Eigen::Ref<const Eigen::VectorXd>& p) const;
  ControlPointBounds VelocityBounds(const Eigen::Ref<const Eigen::VectorXd>& p) const;

 private:
  JointSplineLayout(SplineLayoutKind kind, BSpline spline, int num_joints, int num_interior,
                    Eigen::MatrixXd joint_map, Eigen::MatrixXd offsets);
  void CheckParameters(const Eigen::Ref<const Eigen::VectorXd>& p) const;
  ControlPointBounds Bounds(const AffineRows& rows, const Eigen::Ref<const Eigen::VectorXd>& p) const;

  SplineLayoutKind kind_;
  BSpline spline_;
  int num_joints_;
  int num_interior_;
  Eigen::MatrixXd joint_map_;
  Eigen::MatrixXd offsets_;
  AffineRows position_rows_;
  AffineRows velocity_rows_;
};

}  // namespace spingrasp
