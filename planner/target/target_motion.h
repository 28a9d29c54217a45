// Torque-free flat spin of the Target about its major principal axis: the angular
// velocity is constant in T and in O, so the orientation has the closed form
//   R_OT(t) = R_OT(t_ref) * exp([omega_T] (t - t_ref)),   omega_T = spin_rate * major_axis_T,
// propagated as a quaternion product. The centre of mass stays at TargetSpec::p_O_com. Queries are
// templated on the scalar of t so that a grasp-time shift can be an AD variable.
#pragma once

#include <cmath>
#include <string>

#include "planner/dynamics/spatial.h"
#include "planner/model/scenario.h"

namespace spingrasp {

class TargetMotion {
 public:
  /// target: inertia (unique major axis, see MajorAxis), grasp frame X_TG and p_O_com;
  /// R_OT_ref: Target orientation at time t_ref [s] (a rotation matrix within 1e-6);
  /// spin_rate [rad/s], right-handed about the major axis as signed by MajorAxis.
  /// Throws std::invalid_argument on a non-unique major axis, a non-rotation or non-finite input.
  TargetMotion(const TargetSpec& target, const Matrix3d& R_OT_ref, double t_ref, double spin_rate);

  /// The motion whose orientation at t_grasp has Cardan angles phi [rad] (target_orientation.h).
  static TargetMotion FromCardan(const TargetSpec& target, const Vector3d& phi, double t_grasp,
                                 double spin_rate);

  double t_ref() const { return t_ref_; }
  double spin_rate() const { return spin_rate_; }
  /// Unit spin (major) axis in T.
  const Vector3d& spin_axis_T() const { return axis_T_; }
  /// Angular velocity of T in T axes and in O axes [rad/s]; both constant.
  Vector3d AngularVelocity_T() const { return spin_rate_ * axis_T_; }
  Vector3d AngularVelocity_O() const { return omega_O_; }
  const Vector3d& p_O_com() const { return p_O_com_; }
  const Posed& X_TG() const { return X_TG_; }

  /// Unit quaternion (w, x, y, z) of R_OT(t); t in seconds.
  template <typename T>
  Vec4<T> Quaternion(const T& t) const;
  /// R_OT(t).
  template <typename T>
  Mat3<T> Orientation(const T& t) const {
    return QuatToRotation<T>(Quaternion(t));
  }
  /// X_OT(t): the Target body frame (origin at the centre of mass) in O.
  template <typename T>
  Pose<T> BodyPose(const T& t) const {
    return Pose<T>(Orientation(t), p_O_com_.template cast<T>());
  }
  /// X_OG(t): the grasp frame in O.
  template <typename T>
  Pose<T> GraspFramePose(const T& t) const {
    return BodyPose(t) * X_TG_.template Cast<T>();
  }
  /// [omega; v] of the grasp frame at t, both in O axes; v is the velocity of G's origin.
  template <typename T>
  Vec6<T> GraspFrameTwist(const T& t) const;
  /// Time derivative of GraspFrameTwist: [d omega/dt (= 0); acceleration of G's origin], O axes.
  /// (The classical derivative, not the spatial acceleration at the O origin.)
  template <typename T>
  Vec6<T> GraspFrameAcceleration(const T& t) const;

 private:
  Vector3d axis_T_;
  double spin_rate_ = 0.0;
  double t_ref_ = 0.0;
  Eigen::Vector4d q_ref_;  ///< R_OT(t_ref), w >= 0
  Vector3d omega_O_;
  Vector3d p_O_com_;
  Posed X_TG_;
};

/// Checks of a measured or predicted Target state against the flat-spin model.
struct FlatSpinCheck {
  /// Largest angular-velocity component perpendicular to the major axis [rad/s] still called flat.
  double max_off_axis_rate = 1e-6;
  /// Largest | |q| - 1 | accepted for the orientation quaternion (it is then normalised).
  double quaternion_norm_tolerance = 1e-6;
};

struct FlatSpinState {
  double spin_rate = 0.0;      ///< [rad/s] about the major axis
  double off_axis_rate = 0.0;  ///< [rad/s] perpendicular part of the given angular velocity
  TargetMotion motion;
};

/// The daemon's request format: orientation q_OT = (w, x, y, z) of the Target and its angular
/// velocity omega_O (O axes, rad/s) at time t_epoch. Throws std::invalid_argument, saying by how much,
/// if omega is not a flat spin about the major axis within check.max_off_axis_rate or q is not unit.
FlatSpinState FlatSpinFromState(const TargetSpec& target, const Eigen::Vector4d& q_OT, const Vector3d& omega_O,
                                double t_epoch, const FlatSpinCheck& check = FlatSpinCheck());

// ---- implementation ---------------------------------------------------------------------------

template <typename T>
Vec4<T> TargetMotion::Quaternion(const T& t) const {
  using std::cos;
  using std::sin;
  const T half = T(0.5 * spin_rate_) * (t - T(t_ref_));
  const T s = sin(half);
  Vec4<T> dq;
  dq << cos(half), s * T(axis_T_(0)), s * T(axis_T_(1)), s * T(axis_T_(2));
  return QuatMultiply<T>(q_ref_.template cast<T>(), dq);
}

template <typename T>
Vec6<T> TargetMotion::GraspFrameTwist(const T& t) const {
  const Vec3<T> w = omega_O_.template cast<T>();
  const Vec3<T> r = Orientation(t) * X_TG_.p.template cast<T>();
  Vec6<T> V;
  V << w, w.cross(r);
  return V;
}

template <typename T>
Vec6<T> TargetMotion::GraspFrameAcceleration(const T& t) const {
  const Vec3<T> w = omega_O_.template cast<T>();
  const Vec3<T> r = Orientation(t) * X_TG_.p.template cast<T>();
  Vec6<T> A;
  A << Vec3<T>::Zero(), w.cross(Vec3<T>(w.cross(r)));
  return A;
}

}  // namespace spingrasp
