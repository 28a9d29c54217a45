// The Target's principal axes and the Cardan-angle parameterisation of its orientation at the grasp
// time (paper eq. 7): R_OT = Rz(phi1) Ry(phi2) Rx(phi3) R_pre, where R_pre
// turns the grasp point's position vector (from the centre of mass, T axes) onto -x of O.
//
// Conventions fixed here (the table keys depend on them):
// - Principal axes: columns of a right-handed matrix, moments ascending. The major and intermediate
//   axes are signed so that their component of largest magnitude is positive (the first such
//   component on exact ties); the minor axis completes the right-handed frame. The spin axis is the
//   major axis with that sign, and spin rates are right-handed about it.
// - R_pre is the minimal rotation taking u = p_TG / |p_TG| onto -e_x (rotation axis u x (-e_x),
//   angle acos(-u_x)), computed without cancellation arbitrarily close to the antipodal case. Exactly
//   antipodal (u = +e_x) it is the half turn about z, Rz(pi).
// - Cardan branch: phi2 in [-pi/2, pi/2], phi1 and phi3 in (-pi, pi]. At gimbal lock (|cos phi2|
//   below 1e-9, the grasp point at a pole of the hemisphere) phi1 is set to 0 and phi3 carries the
//   whole rotation about x.
#pragma once

#include "planner/dynamics/spatial.h"
#include "planner/model/scenario.h"

namespace spingrasp {

/// Principal moments and axes of a rotational inertia (about the centre of mass, T axes).
struct PrincipalAxes {
  Vector3d moments = Vector3d::Zero();  ///< ascending [kg m^2]
  Matrix3d axes = Matrix3d::Identity();  ///< column k: unit axis of moments(k) in T; det = +1
};

/// Eigen-decomposition of a symmetric positive-definite inertia with the sign rule above.
/// Throws std::invalid_argument if the matrix is not symmetric or not positive definite.
PrincipalAxes ComputePrincipalAxes(const Matrix3d& inertia_com);

/// Unit major axis (largest moment) in T, signed by the rule above. Throws std::invalid_argument if
/// the largest moment is not unique: (I_max - I_mid) <= relative_tolerance * I_max.
Vector3d MajorAxis(const Matrix3d& inertia_com, double relative_tolerance = 1e-6);

/// R_pre for the grasp point's position p_TG (from the com, T axes): R_pre p_TG = -|p_TG| e_x.
/// Throws std::invalid_argument if |p_TG| < 1e-9 m (the grasp point would sit on the com).
Matrix3d PreRotation(const Vector3d& p_TG);

/// Rz(phi(0)) Ry(phi(1)) Rx(phi(2)), angles in radians.
Matrix3d CardanRotation(const Vector3d& phi);

/// Inverse of CardanRotation on the documented branch. R must be a rotation matrix.
Vector3d CardanAnglesOfRotation(const Matrix3d& R);

/// R_OT at the grasp time for Cardan angles phi = (phi1, phi2, phi3) [rad]:
/// CardanRotation(phi) * PreRotation(target.X_TG.p).
Matrix3d TargetOrientationFromCardan(const TargetSpec& target, const Vector3d& phi);

/// Cardan angles (phi1, phi2, phi3) [rad] of a Target orientation R_OT on the documented branch, so
/// that TargetOrientationFromCardan(target, CardanAnglesOf(target, R_OT)) == R_OT. Throws
/// std::invalid_argument if R_OT is not a rotation matrix (orthonormality error above 1e-6).
Vector3d CardanAnglesOf(const TargetSpec& target, const Matrix3d& R_OT);

}  // namespace spingrasp
