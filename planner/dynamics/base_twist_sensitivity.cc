// Closed-form base-twist sensitivity (see the header for the formula).
#include "planner/dynamics/base_twist_sensitivity.h"

namespace spingrasp {

void BaseTwistJointSensitivity(const MultibodyModel& model, MultibodyData<double>& data, const Eigen::VectorXd& q,
                               const Eigen::VectorXd& qd, const Vector6d& h_B, BaseTwistSensitivity* out) {
  CheckJointVector(model, qd.size(), "joint rates qd");
  CompositeInertia(model, data, q);  // X_parent, X_base, composite (subtree inertias, body coordinates), I_C, H_bm
  const int nb = model.num_bodies(), n = model.num_joints();
  const Eigen::LLT<Matrix6d>& llt = out->I_C_llt.compute(data.I_C);
  out->V_B = llt.solve(h_B - data.H_bm * qd);
  // Body twists (outward) and subtree momenta (inward), in body coordinates.
  data.v[0] = out->V_B;
  for (int i = 1; i < nb; ++i) {
    Vector6d S;
    S << model.body(i).axis, Vector3d::Zero();
    data.v[i] = data.X_parent[i].ApplyInverseMotion(data.v[model.body(i).parent]) + S * qd(i - 1);
  }
  for (int i = 0; i < nb; ++i) data.f[i] = data.inertia[i] * data.v[i];
  for (int i = nb - 1; i > 0; --i) data.f[model.body(i).parent] += data.X_parent[i].ApplyForce(data.f[i]);
  Eigen::Matrix<double, 6, Eigen::Dynamic> dh(6, n);
  for (int i = 1; i < nb; ++i) {
    Vector6d S;
    S << model.body(i).axis, Vector3d::Zero();
    const Vector6d dh_body = CrossForce<double>(S, data.f[i]) - data.composite[i] * CrossMotion<double>(S, data.v[i]);
    dh.col(i - 1) = data.X_base[i].ApplyForce(dh_body);
  }
  out->dV_dq = -llt.solve(dh);
}

}  // namespace spingrasp
