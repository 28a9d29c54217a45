// FreeFloatingJointPower: one forward-mode direction (qd, qdd) through KineticEnergyPartials.
#include "planner/dynamics/joint_power.h"

#include <unsupported/Eigen/AutoDiff>

namespace spingrasp {

namespace {
using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;

Dual Seeded(double value, double rate) {
  Dual d(value);
  d.derivatives()(0) = rate;
  return d;
}
}  // namespace

JointPower FreeFloatingJointPower(const MultibodyModel& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                  const Eigen::VectorXd& qdd) {
  CheckJointVector(model, q.size(), "joint angles q");
  CheckJointVector(model, qd.size(), "joint rates qd");
  CheckJointVector(model, qdd.size(), "joint accelerations qdd");
  const int n = model.num_joints();
  MultibodyData<Dual>& data = ThreadWorkspace<Dual>(model);
  VecX<Dual> q_s(n), qd_s(n), G, p;
  for (int j = 0; j < n; ++j) {
    q_s(j) = Seeded(q(j), qd(j));
    qd_s(j) = Seeded(qd(j), qdd(j));
  }
  KineticEnergyPartials<Dual>(model, data, q_s, qd_s, &G, &p);
  JointPower out;
  out.d_q.resize(n);
  out.d_qd.resize(n);
  out.d_qdd.resize(n);
  for (int j = 0; j < n; ++j) {
    out.power += G(j).value() * qd(j) + p(j).value() * qdd(j);
    out.d_q(j) = G(j).derivatives()(0);
    out.d_qd(j) = G(j).value() + p(j).derivatives()(0);
    out.d_qdd(j) = p(j).value();
  }
  return out;
}

double FreeFloatingJointPowerValue(const MultibodyModel& model, MultibodyData<double>& data, const Eigen::VectorXd& q,
                                   const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd) {
  CheckJointVector(model, qdd.size(), "joint accelerations qdd");
  Eigen::VectorXd G, p;
  KineticEnergyPartials<double>(model, data, q, qd, &G, &p);
  return G.dot(qd) + p.dot(qdd);
}

}  // namespace spingrasp
