// TargetMotion construction and the flat-spin check of a Target state.
#include "planner/target/target_motion.h"

#include "planner/dynamics/angles.h"

#include <sstream>
#include <stdexcept>

#include "planner/target/target_orientation.h"

namespace spingrasp {

TargetMotion::TargetMotion(const TargetSpec& target, const Matrix3d& R_OT_ref, double t_ref, double spin_rate)
    : axis_T_(MajorAxis(target.inertia.inertia_com)),
      spin_rate_(spin_rate),
      t_ref_(t_ref),
      p_O_com_(target.p_O_com),
      X_TG_(target.X_TG) {
  const double err = (R_OT_ref.transpose() * R_OT_ref - Matrix3d::Identity()).norm();
  if (!R_OT_ref.allFinite() || err > 1e-6 || R_OT_ref.determinant() < 0.0) {
    std::ostringstream msg;
    msg << "TargetMotion: R_OT_ref is not a rotation matrix (|R^T R - I| = " << err
        << ", det = " << R_OT_ref.determinant() << ")";
    throw std::invalid_argument(msg.str());
  }
  if (!std::isfinite(t_ref) || !std::isfinite(spin_rate))
    throw std::invalid_argument("TargetMotion: t_ref = " + std::to_string(t_ref) +
                                " s and spin_rate = " + std::to_string(spin_rate) + " rad/s must be finite");
  if (!target.p_O_com.allFinite() || !target.X_TG.p.allFinite() || !target.X_TG.R.allFinite())
    throw std::invalid_argument("TargetMotion: non-finite p_O_com or X_TG");
  q_ref_ = RotationToQuat(R_OT_ref);
  omega_O_ = QuatToRotation<double>(q_ref_) * AngularVelocity_T();
}

TargetMotion TargetMotion::FromCardan(const TargetSpec& target, const Vector3d& phi, double t_grasp,
                                      double spin_rate) {
  return TargetMotion(target, TargetOrientationFromCardan(target, phi), t_grasp, spin_rate);
}

FlatSpinState FlatSpinFromState(const TargetSpec& target, const Eigen::Vector4d& q_OT, const Vector3d& omega_O,
                                double t_epoch, const FlatSpinCheck& check) {
  const double norm = q_OT.norm();
  if (!q_OT.allFinite() || std::abs(norm - 1.0) > check.quaternion_norm_tolerance) {
    std::ostringstream msg;
    msg << "target orientation quaternion (" << q_OT.transpose() << ") has norm " << norm
        << ", more than " << check.quaternion_norm_tolerance << " from 1";
    throw std::invalid_argument(msg.str());
  }
  if (!omega_O.allFinite()) throw std::invalid_argument("target angular velocity is not finite");
  const Matrix3d R_OT = QuatToRotation<double>(Eigen::Vector4d(q_OT / norm));
  const Vector3d axis_T = MajorAxis(target.inertia.inertia_com);
  const Vector3d omega_T = R_OT.transpose() * omega_O;
  const double rate = axis_T.dot(omega_T);
  const double off_axis = (omega_T - rate * axis_T).norm();
  if (off_axis > check.max_off_axis_rate) {
    std::ostringstream msg;
    msg << "target angular velocity (" << omega_O.transpose() << ") rad/s in O is not a flat spin about the "
        << "major axis: off-axis component " << off_axis << " rad/s (" << off_axis * 180.0 / kPi
        << " deg/s) exceeds " << check.max_off_axis_rate << " rad/s; on-axis rate " << rate << " rad/s";
    throw std::invalid_argument(msg.str());
  }
  return FlatSpinState{rate, off_axis, TargetMotion(target, R_OT, t_epoch, rate)};
}

}  // namespace spingrasp
