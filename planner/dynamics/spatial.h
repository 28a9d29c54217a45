// Spatial algebra for the multibody code: poses, quaternions, 6-D motion and force vectors.
//
// Conventions: a twist is V = [omega; v], a wrench or momentum is [n; f] (angular
// first). X_AB is the pose of frame B in frame A: p_AB = R_AB p_B + p_AB. A motion vector "in B" has
// v = velocity of the point at B's origin, both parts in B's axes. Quaternions are (w, x, y, z),
// Hamilton convention, and represent R_AB. Everything is templated on the scalar so the same code
// runs on double and on forward-mode AD scalars.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace spingrasp {

template <typename T> using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T> using Vec4 = Eigen::Matrix<T, 4, 1>;
template <typename T> using Vec6 = Eigen::Matrix<T, 6, 1>;
template <typename T> using Mat3 = Eigen::Matrix<T, 3, 3>;
template <typename T> using Mat6 = Eigen::Matrix<T, 6, 6>;
using Vector2d = Eigen::Vector2d;
using Vector3d = Eigen::Vector3d;
using Matrix3d = Eigen::Matrix3d;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Skew-symmetric matrix: Skew(a) * b == a.cross(b).
template <typename T>
Mat3<T> Skew(const Vec3<T>& a) {
  Mat3<T> S;
  S << T(0), -a(2), a(1), a(2), T(0), -a(0), -a(1), a(0), T(0);
  return S;
}

/// Rotation matrix of a unit quaternion q = (w, x, y, z).
template <typename T>
Mat3<T> QuatToRotation(const Vec4<T>& q) {
  const T w = q(0), x = q(1), y = q(2), z = q(3);
  Mat3<T> R;
  R << T(1) - T(2) * (y * y + z * z), T(2) * (x * y - w * z), T(2) * (x * z + w * y),
      T(2) * (x * y + w * z), T(1) - T(2) * (x * x + z * z), T(2) * (y * z - w * x),
      T(2) * (x * z - w * y), T(2) * (y * z + w * x), T(1) - T(2) * (x * x + y * y);
  return R;
}

/// Hamilton product a (x) b.
template <typename T>
Vec4<T> QuatMultiply(const Vec4<T>& a, const Vec4<T>& b) {
  Vec4<T> r;
  r << a(0) * b(0) - a(1) * b(1) - a(2) * b(2) - a(3) * b(3),
      a(0) * b(1) + a(1) * b(0) + a(2) * b(3) - a(3) * b(2),
      a(0) * b(2) - a(1) * b(3) + a(2) * b(0) + a(3) * b(1),
      a(0) * b(3) + a(1) * b(2) - a(2) * b(1) + a(3) * b(0);
  return r;
}

/// dq/dt for body-frame angular velocity omega_B: 1/2 q (x) [0, omega_B].
template <typename T>
Vec4<T> QuatDerivative(const Vec4<T>& q, const Vec3<T>& omega_B) {
  Vec4<T> w;
  w << T(0), omega_B(0), omega_B(1), omega_B(2);
  return T(0.5) * QuatMultiply(q, w);
}

/// Unit quaternion of a rotation matrix (double only: used at the user's edge and in tests).
inline Eigen::Vector4d RotationToQuat(const Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
}

/// Rotation vector (axis * angle) to matrix, exact for any angle.
inline Matrix3d ExpSO3(const Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-300) return Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

/// Matrix to rotation vector (angle in [0, pi]).
inline Vector3d LogSO3(const Matrix3d& R) {
  Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

/// Rigid pose X_AB = (R_AB, p_AB).
template <typename T>
struct Pose {
  Mat3<T> R = Mat3<T>::Identity();
  Vec3<T> p = Vec3<T>::Zero();

  static Pose Identity() { return Pose(); }
  Pose() = default;
  Pose(const Mat3<T>& R_in, const Vec3<T>& p_in) : R(R_in), p(p_in) {}

  /// X_AC = X_AB * X_BC.
  Pose operator*(const Pose& X_BC) const { return Pose(R * X_BC.R, R * X_BC.p + p); }
  Vec3<T> operator*(const Vec3<T>& p_B) const { return R * p_B + p; }
  Pose Inverse() const { return Pose(R.transpose(), -(R.transpose() * p)); }

  /// Motion vector in B -> the same motion vector in A.
  Vec6<T> ApplyMotion(const Vec6<T>& V_B) const {
    Vec6<T> V_A;
    V_A.template head<3>() = R * V_B.template head<3>();
    V_A.template tail<3>() = R * V_B.template tail<3>() + p.cross(V_A.template head<3>());
    return V_A;
  }
  /// Motion vector in A -> in B (inverse transform, without forming the inverse).
  Vec6<T> ApplyInverseMotion(const Vec6<T>& V_A) const {
    Vec6<T> V_B;
    V_B.template head<3>() = R.transpose() * V_A.template head<3>();
    V_B.template tail<3>() = R.transpose() * (V_A.template tail<3>() - p.cross(V_A.template head<3>()));
    return V_B;
  }
  /// Force vector in B -> in A.
  Vec6<T> ApplyForce(const Vec6<T>& F_B) const {
    Vec6<T> F_A;
    F_A.template tail<3>() = R * F_B.template tail<3>();
    F_A.template head<3>() = R * F_B.template head<3>() + p.cross(F_A.template tail<3>());
    return F_A;
  }
  /// Force vector in A -> in B.
  Vec6<T> ApplyInverseForce(const Vec6<T>& F_A) const {
    Vec6<T> F_B;
    F_B.template tail<3>() = R.transpose() * F_A.template tail<3>();
    F_B.template head<3>() = R.transpose() * (F_A.template head<3>() - p.cross(F_A.template tail<3>()));
    return F_B;
  }
  /// 6x6 motion transform matrix (B -> A).
  Mat6<T> MotionMatrix() const {
    Mat6<T> X = Mat6<T>::Zero();
    X.template topLeftCorner<3, 3>() = R;
    X.template bottomRightCorner<3, 3>() = R;
    X.template bottomLeftCorner<3, 3>() = Skew<T>(p) * R;
    return X;
  }

  template <typename U>
  Pose<U> Cast() const {
    return Pose<U>(R.template cast<U>(), p.template cast<U>());
  }
};

using Posed = Pose<double>;

/// Motion cross product v x m (spatial acceleration terms).
template <typename T>
Vec6<T> CrossMotion(const Vec6<T>& v, const Vec6<T>& m) {
  const Vec3<T> w = v.template head<3>(), vl = v.template tail<3>();
  Vec6<T> r;
  r.template head<3>() = w.cross(m.template head<3>());
  r.template tail<3>() = w.cross(m.template tail<3>()) + vl.cross(m.template head<3>());
  return r;
}

/// Force cross product v x* f.
template <typename T>
Vec6<T> CrossForce(const Vec6<T>& v, const Vec6<T>& f) {
  const Vec3<T> w = v.template head<3>(), vl = v.template tail<3>();
  Vec6<T> r;
  r.template head<3>() = w.cross(f.template head<3>()) + vl.cross(f.template tail<3>());
  r.template tail<3>() = w.cross(f.template tail<3>());
  return r;
}

/// Rigid-body inertia: mass, centre of mass c (body frame) and rotational inertia about the centre of
/// mass in body axes.
struct RigidInertia {
  double mass = 0.0;
  Vector3d com = Vector3d::Zero();
  Matrix3d inertia_com = Matrix3d::Zero();

  /// 6x6 spatial inertia about the body-frame origin (angular first).
  Matrix6d SpatialMatrix() const {
    Matrix6d I;
    const Matrix3d C = Skew<double>(com);
    I.topLeftCorner<3, 3>() = inertia_com + mass * C * C.transpose();
    I.topRightCorner<3, 3>() = mass * C;
    I.bottomLeftCorner<3, 3>() = mass * C.transpose();
    I.bottomRightCorner<3, 3>() = mass * Matrix3d::Identity();
    return I;
  }
  /// This inertia combined with `other`, which is rigidly attached at pose X_this_other.
  RigidInertia Combined(const RigidInertia& other, const Posed& X_this_other) const;
};

inline RigidInertia RigidInertia::Combined(const RigidInertia& other, const Posed& X) const {
  RigidInertia out;
  out.mass = mass + other.mass;
  if (out.mass <= 0.0) return out;
  const Vector3d c_other = X * other.com;
  out.com = (mass * com + other.mass * c_other) / out.mass;
  auto shifted = [](double m, const Matrix3d& I, const Vector3d& d) {
    return Matrix3d(I + m * (d.squaredNorm() * Matrix3d::Identity() - d * d.transpose()));
  };
  out.inertia_com = shifted(mass, inertia_com, com - out.com) +
                    shifted(other.mass, X.R * other.inertia_com * X.R.transpose(), c_other - out.com);
  return out;
}

}  // namespace spingrasp
