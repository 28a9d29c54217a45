// The base twist of the free-floating system under a given momentum and its derivatives with respect
// to the joint angles, in closed form. The base-motion ODE evaluates this at every integrator stage;
// its exact gradients used to run the composite-rigid-body algorithm in an n-direction AD scalar,
// the largest single cost of an approach NLP gradient (docs/numerics.md).
//
// With the total momentum h_B = I_C V_B + H_bm qd held fixed, only the joint angles move the twist:
//   dV_B/dq_j = -I_C^-1 dh/dq_j,   dh/dq_j = S_j x* h_j - I_j (S_j x v_j)
// where, for the subtree carried by joint j, h_j is its momentum, I_j its composite inertia, v_j the
// twist of joint j's child body and S_j the joint's axis (Featherstone, RBDA, the derivative of a
// Plücker transform about a joint axis: d/dq_j X = S_j x X for every body of the subtree).
// Every term is a spatial vector expression, so each is formed in the child body's coordinates and
// moved to the base once: O(n) spatial operations in doubles.
#pragma once

#include "planner/dynamics/algorithms.h"

namespace spingrasp {

struct BaseTwistSensitivity {
  Vector6d V_B = Vector6d::Zero();                      ///< base twist [omega; v], base coordinates
  Eigen::Matrix<double, 6, Eigen::Dynamic> dV_dq;       ///< 6 x n: dV_B/dq at fixed h_B and qd
  Eigen::LLT<Matrix6d> I_C_llt;                         ///< factor of I_C, for the linear terms
};

/// V_B = I_C^-1 (h_B - H_bm qd) and dV_B/dq at (q, qd, h_B). Leaves CompositeInertia's results in data
/// (I_C, H_bm: with out->I_C_llt, dV_B/dqd = -I_C^-1 H_bm and dV_B/dh_B = I_C^-1), and body twists and
/// subtree momenta in data.v and data.f (body coordinates).
void BaseTwistJointSensitivity(const MultibodyModel& model, MultibodyData<double>& data, const Eigen::VectorXd& q,
                               const Eigen::VectorXd& qd, const Vector6d& h_B, BaseTwistSensitivity* out);

}  // namespace spingrasp
