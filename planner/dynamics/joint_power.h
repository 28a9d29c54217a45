// The joint power of the free-floating system under zero momentum, P = tau . qd, and its exact
// partial derivatives in closed form. Gamma_energy (the approach's cost) is a quadrature of P^2; its
// gradient used to run the CRBA and the floating-base inverse dynamics in a 16-direction AD scalar at
// every quadrature point, half of a stage-1 gradient (docs/numerics.md, "Joint power").
//
// With the base free and the momentum zero, P is the rate of the kinetic energy T(q, qd) (the base
// twist eliminated): P = G . qd + p . qdd, with G = dT/dq and p = dT/dqd. Both are the partials of
// the full kinetic energy at the momentum-free base twist (the envelope theorem: dT/dV_B is the
// momentum, zero), in O(n):
//   p_j = S_j . h_j,   G_j = -h_j . (S_j x v_j),
// h_j the momentum of the subtree below joint j and v_j its child body's twist (body coordinates).
// Because second partials of T commute, the partials of P are those of G and p along the motion:
//   dP/dq = dG/dt,   dP/dqd = G + dp/dt,   dP/dqdd = p,
// and dG/dt, dp/dt come from one forward-mode direction (qd, qdd) through the same O(n) passes.
#pragma once

#include "planner/dynamics/algorithms.h"

namespace spingrasp {

struct JointPower {
  double power = 0.0;       ///< P = tau . qd [W]
  Eigen::VectorXd d_q;      ///< dP/dq
  Eigen::VectorXd d_qd;     ///< dP/dqd
  Eigen::VectorXd d_qdd;    ///< dP/dqdd
};

/// G = dT/dq and p = dT/dqd at (q, qd) under zero momentum, for any scalar type (see the header).
/// Overwrites data (CompositeInertia's results, body twists in data.v, subtree momenta in data.f).
template <typename T>
void KineticEnergyPartials(const MultibodyModel& model, MultibodyData<T>& data, const In<VecX<T>>& q,
                           const In<VecX<T>>& qd, VecX<T>* G, VecX<T>* p) {
  CheckJointVector(model, qd.size(), "joint rates qd");
  CompositeInertia(model, data, q);
  const int nb = model.num_bodies(), n = model.num_joints();
  data.v[0] = -Eigen::LLT<Mat6<T>>(data.I_C).solve(Vec6<T>(data.H_bm * qd));
  for (int i = 1; i < nb; ++i) {
    Vec6<T> S;
    S << model.body(i).axis.template cast<T>(), Vec3<T>::Zero();
    data.v[i] = data.X_parent[i].ApplyInverseMotion(data.v[model.body(i).parent]) + S * qd(i - 1);
  }
  for (int i = 0; i < nb; ++i) data.f[i] = data.inertia[i] * data.v[i];
  for (int i = nb - 1; i > 0; --i) data.f[model.body(i).parent] += data.X_parent[i].ApplyForce(data.f[i]);
  G->resize(n);
  p->resize(n);
  for (int i = 1; i < nb; ++i) {
    Vec6<T> S;
    S << model.body(i).axis.template cast<T>(), Vec3<T>::Zero();
    (*p)(i - 1) = S.dot(data.f[i]);
    (*G)(i - 1) = -data.f[i].dot(CrossMotion<T>(S, data.v[i]));
  }
}

/// P and its partials at (q, qd, qdd) (see the header); doubles throughout.
JointPower FreeFloatingJointPower(const MultibodyModel& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                  const Eigen::VectorXd& qdd);

/// P alone, by the same route (for the value evaluations of the quadrature that JointPower differentiates).
double FreeFloatingJointPowerValue(const MultibodyModel& model, MultibodyData<double>& data, const Eigen::VectorXd& q,
                                   const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd);

}  // namespace spingrasp
