// Principal axes, R_pre and the Cardan angles of the Target orientation (conventions in the header).
#include "planner/target/target_orientation.h"

#include "planner/dynamics/angles.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace spingrasp {
namespace {


// Signs v so that its component of largest magnitude is positive.
Vector3d SignByLargestComponent(const Vector3d& v) {
  Eigen::Index k = 0;
  v.cwiseAbs().maxCoeff(&k);
  return v(k) < 0.0 ? Vector3d(-v) : v;
}

// Angle in (-pi, pi].
double Wrap(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

void CheckRotation(const Matrix3d& R, const char* what) {
  const double err = (R.transpose() * R - Matrix3d::Identity()).norm();
  if (!R.allFinite() || err > 1e-6 || R.determinant() < 0.0) {
    std::ostringstream msg;
    msg << what << " is not a rotation matrix (|R^T R - I| = " << err << ", det = " << R.determinant() << ")";
    throw std::invalid_argument(msg.str());
  }
}

}  // namespace

PrincipalAxes ComputePrincipalAxes(const Matrix3d& I) {
  if (!I.allFinite() || (I - I.transpose()).norm() > 1e-9 * (1.0 + I.norm())) {
    std::ostringstream msg;
    msg << "target inertia is not a finite symmetric matrix:\n" << I;
    throw std::invalid_argument(msg.str());
  }
  Eigen::SelfAdjointEigenSolver<Matrix3d> es(Matrix3d(0.5 * (I + I.transpose())));
  if (es.info() != Eigen::Success || !(es.eigenvalues()(0) > 0.0)) {
    std::ostringstream msg;
    msg << "target inertia is not positive definite (eigenvalues " << es.eigenvalues().transpose() << ")";
    throw std::invalid_argument(msg.str());
  }
  PrincipalAxes out;
  out.moments = es.eigenvalues();
  const Vector3d major = SignByLargestComponent(es.eigenvectors().col(2));
  const Vector3d mid = SignByLargestComponent(es.eigenvectors().col(1));
  out.axes.col(2) = major;
  out.axes.col(1) = mid;
  out.axes.col(0) = mid.cross(major);
  return out;
}

Vector3d MajorAxis(const Matrix3d& inertia_com, double relative_tolerance) {
  const PrincipalAxes pa = ComputePrincipalAxes(inertia_com);
  const double gap = pa.moments(2) - pa.moments(1);
  if (!(gap > relative_tolerance * pa.moments(2))) {
    std::ostringstream msg;
    msg << "target major axis is not unique: principal moments " << pa.moments.transpose()
        << " kg m^2, largest two differ by " << gap / pa.moments(2) << " (relative), need more than "
        << relative_tolerance;
    throw std::invalid_argument(msg.str());
  }
  return pa.axes.col(2);
}

Matrix3d PreRotation(const Vector3d& p_TG) {
  const double r = p_TG.norm();
  if (!(r >= 1e-9) || !p_TG.allFinite()) {
    std::ostringstream msg;
    msg << "grasp point position p_TG = (" << p_TG.transpose() << ") m is (nearly) at the centre of mass; "
        << "R_pre is undefined";
    throw std::invalid_argument(msg.str());
  }
  const Vector3d u = p_TG / r;
  const double s2 = u.y() * u.y() + u.z() * u.z();  // |u x e_x|^2
  // Antipodal (u = +e_x exactly): the minimal rotation is any half turn about an axis perpendicular
  // to x; take z. Near it the formula below stays exact, so no threshold is needed.
  if (u.y() == 0.0 && u.z() == 0.0 && u.x() > 0.0) return Vector3d(-1.0, -1.0, 1.0).asDiagonal();
  // Half-angle quaternion (1 + u.v, u x v) with v = -e_x; 1 + u.v = 1 - u_x written without
  // cancellation when u_x is close to 1.
  const double one_plus_c = u.x() > 0.0 ? s2 / (1.0 + u.x()) : 1.0 - u.x();
  Eigen::Vector4d q(one_plus_c, 0.0, -u.z(), u.y());
  q.stableNormalize();  // the components may be tiny (u_y, u_z of order 1e-200)
  return QuatToRotation<double>(q);
}

Matrix3d CardanRotation(const Vector3d& phi) {
  return (Eigen::AngleAxisd(phi(0), Vector3d::UnitZ()) * Eigen::AngleAxisd(phi(1), Vector3d::UnitY()) *
          Eigen::AngleAxisd(phi(2), Vector3d::UnitX()))
      .toRotationMatrix();
}

Vector3d CardanAnglesOfRotation(const Matrix3d& M) {
  CheckRotation(M, "Cardan rotation");
  const double cos2 = std::hypot(M(0, 0), M(1, 0));
  Vector3d phi;
  phi(1) = std::atan2(-M(2, 0), cos2);
  if (cos2 < 1e-9) {
    // Gimbal lock: only phi1 -/+ phi3 is defined; M = Ry(+-pi/2) Rx(phi3) with phi1 = 0.
    phi(0) = 0.0;
    phi(2) = Wrap(std::atan2(-M(1, 2), M(1, 1)));
  } else {
    phi(0) = Wrap(std::atan2(M(1, 0), M(0, 0)));
    phi(2) = Wrap(std::atan2(M(2, 1), M(2, 2)));
  }
  return phi;
}

Matrix3d TargetOrientationFromCardan(const TargetSpec& target, const Vector3d& phi) {
  return CardanRotation(phi) * PreRotation(target.X_TG.p);
}

Vector3d CardanAnglesOf(const TargetSpec& target, const Matrix3d& R_OT) {
  CheckRotation(R_OT, "target orientation R_OT");
  return CardanAnglesOfRotation(R_OT * PreRotation(target.X_TG.p).transpose());
}

}  // namespace spingrasp
