// Rigid-body algorithms for the free-floating system, as free functions f(model, data, ...) templated
// on the scalar (double or AdScalar). Generalised coordinates: the base pose X_OB (not a vector: it
// enters only where a quantity is wanted in O) and the joint angles q (n). Generalised velocities:
// the base twist V_B = [omega_B; v_B] in base coordinates (v_B = velocity of the base-frame origin)
// and the joint rates qd (n). The (6+n) mass matrix is [[I_C, H_bm]; [H_bm^T, H_m]] (RBDA ch. 9).
// No gravity: the orbital frame is treated as inertial over the manoeuvre.
#pragma once

#include <cassert>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include "planner/dynamics/multibody_model.h"

namespace spingrasp {

template <typename T> using VecX = Eigen::Matrix<T, Eigen::Dynamic, 1>;
template <typename T> using MatX = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
template <typename T> using Mat6X = Eigen::Matrix<T, 6, Eigen::Dynamic>;

/// Blocks template deduction, so that the scalar comes from MultibodyData<T> alone and arguments may
/// be Eigen expressions (e.g. Vector6d::Zero()).
template <typename T> struct NonDeduced { using type = T; };
template <typename T> using In = typename NonDeduced<T>::type;

/// A spatial inertia by its parameters about a frame's origin, in that frame's axes: mass m, first
/// moment h = m c, rotational inertia I_o about the origin. The 6x6 form is
/// [[I_o, [h]x], [[h]x^T, m 1]]. Moving it to a parent frame costs a few 3x3 products instead of two
/// 6x6 ones, which matters most for AD scalars.
template <typename T>
struct InertiaParameters {
  T m;
  Vec3<T> h;
  Mat3<T> I_o;
  static InertiaParameters FromMatrix(const Mat6<T>& M) {
    return {M(3, 3), Vec3<T>(M(2, 4), M(0, 5), M(1, 3)), M.template topLeftCorner<3, 3>()};
  }
  Mat6<T> Matrix() const {
    Mat6<T> M;
    const Mat3<T> H = Skew<T>(h);
    M.template topLeftCorner<3, 3>() = I_o;
    M.template topRightCorner<3, 3>() = H;
    M.template bottomLeftCorner<3, 3>() = H.transpose();
    M.template bottomRightCorner<3, 3>() = m * Mat3<T>::Identity();
    return M;
  }
  /// The same inertia about the origin of frame A, in A's axes, given this frame's pose X_AB in A:
  /// I_o' = R I_o R^T - (p a^T + a p^T) + 2 (a.p) 1 - m (p p^T - (p.p) 1), a = R h, h' = a + m p
  /// (parallel-axis theorem written without dividing by m).
  InertiaParameters InParent(const Pose<T>& X_AB) const {
    const Mat3<T>& R = X_AB.R;
    const Vec3<T>& p = X_AB.p;
    const Vec3<T> a = R * h;
    Mat3<T> I = R * I_o * R.transpose() - p * a.transpose() - a * p.transpose() - m * (p * p.transpose());
    const T diagonal = T(2.0) * a.dot(p) + m * p.dot(p);
    for (int k = 0; k < 3; ++k) I(k, k) += diagonal;
    return {m, Vec3<T>(a + m * p), I};
  }
  void operator+=(const InertiaParameters& o) {
    m += o.m;
    h += o.h;
    I_o += o.I_o;
  }
};

/// Per-evaluation workspace: every buffer the algorithms need, sized once for a model. One per
/// solver instance or thread; algorithms never allocate on it after construction.
template <typename T>
struct MultibodyData {
  explicit MultibodyData(const MultibodyModel& model);

  std::vector<Pose<T>> X_PJ;        ///< constant joint placements, cast to T once
  std::vector<Mat6<T>> inertia;     ///< constant body spatial inertias about the body origin
  std::vector<Pose<T>> X_parent;    ///< body i in its parent's frame, at the current q
  std::vector<Pose<T>> X_base;      ///< body i in the base frame
  std::vector<Pose<T>> X_O;         ///< body i in the orbital frame (needs the base pose)
  std::vector<Vec6<T>> v, a, f;     ///< body twists, accelerations, forces (body coordinates)
  std::vector<Mat6<T>> composite;   ///< composite inertias (body coordinates)
  std::vector<InertiaParameters<T>> composite_parameters;  ///< the same as parameters (CRBA's working form)
  Mat6<T> I_C;                      ///< composite inertia of the whole system about the base origin
  Mat6X<T> H_bm;                    ///< base-manipulator coupling inertia (6 x n)
  MatX<T> H_m;                      ///< joint-space inertia (n x n)
  VecX<T> tau;                      ///< joint torques from the last RNEA / inverse dynamics
};

/// This thread's workspace of scalar T for `model`. The model's constants are copied in on every call:
/// keying a cache on the model's address alone would hand a model built at a reused address the
/// previous model's inertias.
template <typename T>
MultibodyData<T>& ThreadWorkspace(const MultibodyModel& model) {
  thread_local std::unique_ptr<MultibodyData<T>> data;
  const int nb = model.num_bodies();
  if (!data || static_cast<int>(data->X_PJ.size()) != nb || data->H_m.rows() != model.num_joints()) {
    data = std::make_unique<MultibodyData<T>>(model);
  } else {
    for (int i = 0; i < nb; ++i) {
      data->X_PJ[i] = model.body(i).X_PJ.template Cast<T>();
      data->inertia[i] = model.body(i).inertia.SpatialMatrix().template cast<T>();
    }
  }
  return *data;
}

// ---- kinematics -----------------------------------------------------------------------------

/// Rotation about a unit axis by angle q (Rodrigues).
template <typename T>
Mat3<T> AxisRotation(const Vector3d& axis, const T& q) {
  using std::cos;
  using std::sin;
  const Mat3<T> K = Skew<double>(axis).template cast<T>();
  return Mat3<T>::Identity() + sin(q) * K + (T(1) - cos(q)) * (K * K);
}

inline void CheckJointVector(const MultibodyModel& model, Eigen::Index size, const char* what) {
  if (size != model.num_joints())
    throw std::invalid_argument(std::string(what) + " has size " + std::to_string(size) + ", expected " +
                                std::to_string(model.num_joints()) + " (one per joint)");
}

/// Poses of every body relative to its parent and to the base (data.X_parent, data.X_base).
/// q: joint angles [rad], size n.
template <typename T>
void KinematicsRelativeToBase(const MultibodyModel& model, MultibodyData<T>& data, const In<VecX<T>>& q) {
  CheckJointVector(model, q.size(), "joint angles q");
  data.X_parent[0] = Pose<T>::Identity();
  data.X_base[0] = Pose<T>::Identity();
  for (int i = 1; i < model.num_bodies(); ++i) {
    const Body& b = model.body(i);
    const Pose<T>& J = data.X_PJ[i];
    data.X_parent[i] = Pose<T>(J.R * AxisRotation<T>(b.axis, q(i - 1)), J.p);
    data.X_base[i] = data.X_base[b.parent] * data.X_parent[i];
  }
}

/// Body poses in the orbital frame (data.X_O) from data.X_base and the base pose X_OB.
template <typename T>
void BodyPosesInO(const MultibodyModel& model, MultibodyData<T>& data, const In<Pose<T>>& X_OB) {
  for (int i = 0; i < model.num_bodies(); ++i) data.X_O[i] = X_OB * data.X_base[i];
}

/// Forward kinematics of every body in the orbital frame: X_OB base pose, q joint angles (size n).
/// Fills data.X_parent, data.X_base and data.X_O.
template <typename T>
void ForwardKinematics(const MultibodyModel& model, MultibodyData<T>& data, const In<Pose<T>>& X_OB,
                       const In<VecX<T>>& q) {
  KinematicsRelativeToBase(model, data, q);
  BodyPosesInO(model, data, X_OB);
}

/// Pose of a model frame in O, after ForwardKinematics.
template <typename T>
Pose<T> FramePose(const MultibodyModel& model, const MultibodyData<T>& data, int frame) {
  const Frame& f = model.frame(frame);
  return data.X_O[f.body] * f.X_BF.template Cast<T>();
}

/// Jacobian (6 x (6+n)) of frame `frame` after ForwardKinematics: [omega_F; v_F] in O axes, v_F the
/// velocity of the frame origin, = J * [V_B; qd] with V_B the base twist in base coordinates.
template <typename T>
Mat6X<T> FrameJacobian(const MultibodyModel& model, const MultibodyData<T>& data, int frame) {
  const int n = model.num_joints();
  Mat6X<T> J = Mat6X<T>::Zero(6, 6 + n);
  const Frame& f = model.frame(frame);
  const Vec3<T> p_OF = data.X_O[f.body] * f.X_BF.p.template cast<T>();
  const Pose<T>& X_OB = data.X_O[0];
  J.template block<3, 3>(0, 0) = X_OB.R;
  J.template block<3, 3>(3, 3) = X_OB.R;
  J.template block<3, 3>(3, 0) = -Skew<T>(Vec3<T>(p_OF - X_OB.p)) * X_OB.R;
  for (int i = f.body; i > 0; i = model.body(i).parent) {
    const Vec3<T> axis_O = data.X_O[i].R * model.body(i).axis.template cast<T>();
    J.template block<3, 1>(0, 5 + i) = axis_O;
    J.template block<3, 1>(3, 5 + i) = axis_O.cross(Vec3<T>(p_OF - data.X_O[i].p));
  }
  return J;
}

// ---- inertia ----------------------------------------------------------------------------------

/// Composite-rigid-body algorithm: fills data.I_C (6x6), data.H_bm (6 x n) and data.H_m (n x n), all
/// in base coordinates about the base origin. Calls KinematicsRelativeToBase.
template <typename T>
void CompositeInertia(const MultibodyModel& model, MultibodyData<T>& data, const In<VecX<T>>& q) {
  KinematicsRelativeToBase(model, data, q);
  const int nb = model.num_bodies();
  std::vector<InertiaParameters<T>>& composite = data.composite_parameters;
  for (int i = 0; i < nb; ++i) composite[i] = InertiaParameters<T>::FromMatrix(data.inertia[i]);
  for (int i = nb - 1; i > 0; --i) composite[model.body(i).parent] += composite[i].InParent(data.X_parent[i]);
  for (int i = 0; i < nb; ++i) data.composite[i] = composite[i].Matrix();
  data.I_C = data.composite[0];
  for (int i = 1; i < nb; ++i) {
    // F = composite * S with S = [axis; 0]: the left three columns only.
    Vec6<T> F = data.composite[i].template leftCols<3>() * model.body(i).axis.template cast<T>();
    data.H_m(i - 1, i - 1) = model.body(i).axis.template cast<T>().dot(F.template head<3>());
    int j = i;
    while (model.body(j).parent > 0) {
      F = data.X_parent[j].ApplyForce(F);
      j = model.body(j).parent;
      data.H_m(i - 1, j - 1) = model.body(j).axis.template cast<T>().dot(F.template head<3>());
      data.H_m(j - 1, i - 1) = data.H_m(i - 1, j - 1);
    }
    data.H_bm.col(i - 1) = data.X_parent[j].ApplyForce(F);
  }
}

/// Full (6+n) x (6+n) mass matrix; CompositeInertia must have run at the same q.
template <typename T>
MatX<T> MassMatrix(const MultibodyModel& model, const MultibodyData<T>& data) {
  const int n = model.num_joints();
  MatX<T> M(6 + n, 6 + n);
  M.topLeftCorner(6, 6) = data.I_C;
  M.topRightCorner(6, n) = data.H_bm;
  M.bottomLeftCorner(n, 6) = data.H_bm.transpose();
  M.bottomRightCorner(n, n) = data.H_m;
  return M;
}

// ---- dynamics ---------------------------------------------------------------------------------

/// Recursive Newton-Euler for the free-floating system: given joint angles q, base twist V_B and
/// joint rates qd, base spatial acceleration A_B (= d/dt of V_B's base-coordinate components) and
/// joint accelerations qdd, returns the base wrench (base coordinates, about the base origin) that the
/// motion needs and leaves the joint torques in data.tau. Equals M [A_B; qdd] + C(q, V_B, qd).
template <typename T>
Vec6<T> RneaAfterKinematics(const MultibodyModel& model, MultibodyData<T>& data, const In<Vec6<T>>& V_B,
                            const In<VecX<T>>& qd, const In<Vec6<T>>& A_B, const In<VecX<T>>& qdd);

template <typename T>
Vec6<T> Rnea(const MultibodyModel& model, MultibodyData<T>& data, const In<VecX<T>>& q, const In<Vec6<T>>& V_B,
             const In<VecX<T>>& qd, const In<Vec6<T>>& A_B, const In<VecX<T>>& qdd) {
  KinematicsRelativeToBase(model, data, q);
  return RneaAfterKinematics(model, data, V_B, qd, A_B, qdd);
}

/// Rnea's passes for the configuration that KinematicsRelativeToBase (or CompositeInertia, which runs
/// it) last saw: callers that already hold data.X_parent at q skip the kinematics, which in AdScalar
/// costs as much as the passes themselves.
template <typename T>
Vec6<T> RneaAfterKinematics(const MultibodyModel& model, MultibodyData<T>& data, const In<Vec6<T>>& V_B,
                            const In<VecX<T>>& qd, const In<Vec6<T>>& A_B, const In<VecX<T>>& qdd) {
  CheckJointVector(model, qd.size(), "joint rates qd");
  CheckJointVector(model, qdd.size(), "joint accelerations qdd");
  const int nb = model.num_bodies();
  data.v[0] = V_B;
  data.a[0] = A_B;
  for (int i = 1; i < nb; ++i) {
    const int p = model.body(i).parent;
    Vec6<T> S;
    S << model.body(i).axis.template cast<T>(), Vec3<T>::Zero();
    const Vec6<T> vJ = S * qd(i - 1);
    data.v[i] = data.X_parent[i].ApplyInverseMotion(data.v[p]) + vJ;
    data.a[i] = data.X_parent[i].ApplyInverseMotion(data.a[p]) + S * qdd(i - 1) + CrossMotion<T>(data.v[i], vJ);
  }
  for (int i = 0; i < nb; ++i) {
    const Vec6<T> Iv = data.inertia[i] * data.v[i];
    data.f[i] = data.inertia[i] * data.a[i] + CrossForce<T>(data.v[i], Iv);
  }
  for (int i = nb - 1; i > 0; --i) {
    data.tau(i - 1) = model.body(i).axis.template cast<T>().dot(data.f[i].template head<3>());
    data.f[model.body(i).parent] += data.X_parent[i].ApplyForce(data.f[i]);
  }
  return data.f[0];
}

/// Result of the floating-base inverse dynamics.
template <typename T>
struct FloatingBaseAcceleration {
  Vec6<T> A_B;  ///< base spatial acceleration in base coordinates
  VecX<T> tau;  ///< joint torques [N m]
};

/// Inverse dynamics with an unactuated base: the base acceleration that makes the base wrench zero,
/// and the joint torques that then produce qdd (RBDA 9.5, via two RNEA-equivalent passes).
template <typename T>
FloatingBaseAcceleration<T> FloatingBaseInverseDynamicsAfterInertia(const MultibodyModel& model,
                                                                    MultibodyData<T>& data,
                                                                    const Eigen::LLT<Mat6<T>>& I_C_llt,
                                                                    const In<Vec6<T>>& V_B, const In<VecX<T>>& qd,
                                                                    const In<VecX<T>>& qdd);

template <typename T>
FloatingBaseAcceleration<T> FloatingBaseInverseDynamics(const MultibodyModel& model, MultibodyData<T>& data,
                                                        const In<VecX<T>>& q, const In<Vec6<T>>& V_B,
                                                        const In<VecX<T>>& qd, const In<VecX<T>>& qdd) {
  CompositeInertia(model, data, q);
  return FloatingBaseInverseDynamicsAfterInertia(model, data, Eigen::LLT<Mat6<T>>(data.I_C), V_B, qd, qdd);
}

/// FloatingBaseInverseDynamics for the configuration CompositeInertia last saw, with I_C's Cholesky
/// factor: the Gamma_energy quadrature and the stabilisation have both already, and in AdScalar a
/// second CRBA would double the cost.
template <typename T>
FloatingBaseAcceleration<T> FloatingBaseInverseDynamicsAfterInertia(const MultibodyModel& model,
                                                                    MultibodyData<T>& data,
                                                                    const Eigen::LLT<Mat6<T>>& I_C_llt,
                                                                    const In<Vec6<T>>& V_B, const In<VecX<T>>& qd,
                                                                    const In<VecX<T>>& qdd) {
  // With A_B = 0 the base wrench is H_bm qdd + c_b; RNEA is linear in A_B, so A_B = -I_C^-1 (that).
  const Vec6<T> w0 = RneaAfterKinematics(model, data, V_B, qd, Vec6<T>::Zero(), qdd);
  FloatingBaseAcceleration<T> out;
  out.A_B = -I_C_llt.solve(w0);
  out.tau = data.tau + data.H_bm.transpose() * out.A_B;
  data.tau = out.tau;
  return out;
}

/// Forward dynamics: base wrench W_B (base coordinates) and joint torques tau -> [A_B; qdd], by
/// solving M x = [W_B; tau] - C with C from RNEA at zero acceleration. Used as an independent check.
template <typename T>
VecX<T> ForwardDynamics(const MultibodyModel& model, MultibodyData<T>& data, const In<VecX<T>>& q, const In<Vec6<T>>& V_B,
                        const In<VecX<T>>& qd, const In<Vec6<T>>& W_B, const In<VecX<T>>& tau) {
  CheckJointVector(model, tau.size(), "joint torques tau");
  const int n = model.num_joints();
  const Vec6<T> c_b = Rnea(model, data, q, V_B, qd, Vec6<T>::Zero(), VecX<T>::Zero(n));
  VecX<T> rhs(6 + n);
  rhs.head(6) = W_B - c_b;
  rhs.tail(n) = tau - data.tau;
  CompositeInertia(model, data, q);
  return MassMatrix(model, data).llt().solve(rhs);
}

/// Kinetic energy from the body twists (sum of 1/2 v_i^T I_i v_i); independent of the mass matrix.
template <typename T>
T KineticEnergy(const MultibodyModel& model, MultibodyData<T>& data, const In<VecX<T>>& q, const In<Vec6<T>>& V_B,
                const In<VecX<T>>& qd) {
  CheckJointVector(model, qd.size(), "joint rates qd");
  KinematicsRelativeToBase(model, data, q);
  data.v[0] = V_B;
  T e = T(0.5) * V_B.dot(data.inertia[0] * V_B);
  for (int i = 1; i < model.num_bodies(); ++i) {
    Vec6<T> S;
    S << model.body(i).axis.template cast<T>(), Vec3<T>::Zero();
    data.v[i] = data.X_parent[i].ApplyInverseMotion(data.v[model.body(i).parent]) + S * qd(i - 1);
    e += T(0.5) * data.v[i].dot(data.inertia[i] * data.v[i]);
  }
  return e;
}

/// Spatial momentum of the whole system about the base origin in base coordinates,
/// h_B = I_C V_B + H_bm qd. CompositeInertia must have run at the current q.
template <typename T>
Vec6<T> SpatialMomentumInBase(const MultibodyData<T>& data, const In<Vec6<T>>& V_B, const In<VecX<T>>& qd) {
  return data.I_C * V_B + data.H_bm * qd;
}

/// Base twist V_B that gives the system momentum h_B (base coordinates, about the base origin):
/// V_B = I_C^-1 (h_B - H_bm qd); h_B = 0 before the grasp. CompositeInertia must have run.
template <typename T>
Vec6<T> BaseTwistFromMomentum(const MultibodyData<T>& data, const In<VecX<T>>& qd, const In<Vec6<T>>& h_B) {
  return data.I_C.llt().solve(Vec6<T>(h_B - data.H_bm * qd));
}

/// Generalised Jacobian (6 x n) of a frame under zero momentum: V_F = (J_m - J_b I_C^-1 H_bm) qd.
/// ForwardKinematics and CompositeInertia must have run at the same configuration.
template <typename T>
MatX<T> GeneralisedJacobian(const MultibodyModel& model, const MultibodyData<T>& data, int frame) {
  const int n = model.num_joints();
  const Mat6X<T> J = FrameJacobian(model, data, frame);
  const Mat6X<T> base_reaction = data.I_C.llt().solve(data.H_bm);
  return J.rightCols(n) - J.leftCols(6) * base_reaction;
}

// ---- data ---------------------------------------------------------------------------------------

template <typename T>
MultibodyData<T>::MultibodyData(const MultibodyModel& model) {
  const int nb = model.num_bodies(), n = model.num_joints();
  X_PJ.resize(nb);
  inertia.resize(nb);
  for (int i = 0; i < nb; ++i) {
    X_PJ[i] = model.body(i).X_PJ.template Cast<T>();
    inertia[i] = model.body(i).inertia.SpatialMatrix().template cast<T>();
  }
  X_parent.resize(nb);
  X_base.resize(nb);
  X_O.resize(nb);
  v.assign(nb, Vec6<T>::Zero());
  a.assign(nb, Vec6<T>::Zero());
  f.assign(nb, Vec6<T>::Zero());
  composite.assign(nb, Mat6<T>::Zero());
  composite_parameters.resize(nb);
  I_C.setZero();
  H_bm = Mat6X<T>::Zero(6, n);
  H_m = MatX<T>::Zero(n, n);
  tau = VecX<T>::Zero(n);
}

}  // namespace spingrasp
