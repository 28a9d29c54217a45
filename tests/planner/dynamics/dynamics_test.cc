// Free-floating dynamics checked against invariants and independent code paths.
#include <gtest/gtest.h>

#include <random>

#include "planner/dynamics/algorithms.h"
#include "planner/dynamics/autodiff.h"
#include "planner/dynamics/base_twist_sensitivity.h"
#include "planner/dynamics/joint_direction_inertia.h"
#include "tests/support/random_chain.h"

namespace spingrasp {
namespace {

using Eigen::VectorXd;

struct RandomState {
  VectorXd q, qd, qdd;
  Vector6d V_B, A_B;
  Posed X_OB;
};

RandomState MakeState(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RandomState s;
  s.q = VectorXd::NullaryExpr(n, [&] { return 2.0 * u(rng); });
  s.qd = VectorXd::NullaryExpr(n, [&] { return u(rng); });
  s.qdd = VectorXd::NullaryExpr(n, [&] { return u(rng); });
  s.V_B = Vector6d::NullaryExpr([&] { return 0.3 * u(rng); });
  s.A_B = Vector6d::NullaryExpr([&] { return 0.3 * u(rng); });
  s.X_OB = Posed(ExpSO3(Vector3d(u(rng), u(rng), u(rng))), Vector3d(u(rng), u(rng), u(rng)));
  return s;
}

class DynamicsTest : public ::testing::TestWithParam<unsigned> {
 protected:
  void SetUp() override {
    model_ = testing::RandomChain(GetParam());
    rng_.seed(1000 + GetParam());
    s_ = MakeState(rng_, model_.num_joints());
  }
  MultibodyModel model_;
  std::mt19937 rng_;
  RandomState s_;
};

TEST_P(DynamicsTest, KineticEnergyEqualsHalfVMV) {
  MultibodyData<double> data(model_);
  const double e_bodies = KineticEnergy(model_, data, s_.q, s_.V_B, s_.qd);
  CompositeInertia(model_, data, s_.q);
  VectorXd v(6 + model_.num_joints());
  v << s_.V_B, s_.qd;
  const double e_matrix = 0.5 * v.dot(MassMatrix(model_, data) * v);
  EXPECT_NEAR(e_bodies, e_matrix, 1e-12 * std::max(1.0, e_bodies));
  EXPECT_GT(e_bodies, 0.0);
}

TEST_P(DynamicsTest, MassMatrixIsSymmetricPositiveDefinite) {
  MultibodyData<double> data(model_);
  CompositeInertia(model_, data, s_.q);
  const Eigen::MatrixXd M = MassMatrix(model_, data);
  EXPECT_LT((M - M.transpose()).norm(), 1e-12 * M.norm());
  EXPECT_EQ(M.llt().info(), Eigen::Success);
}

TEST_P(DynamicsTest, RneaEqualsMassMatrixTimesAccelerationPlusBias) {
  MultibodyData<double> data(model_);
  const int n = model_.num_joints();
  const Vector6d w = Rnea(model_, data, s_.q, s_.V_B, s_.qd, s_.A_B, s_.qdd);
  const VectorXd tau = data.tau;
  const Vector6d w0 = Rnea(model_, data, s_.q, s_.V_B, s_.qd, Vector6d::Zero(), VectorXd::Zero(n));
  const VectorXd tau0 = data.tau;
  CompositeInertia(model_, data, s_.q);
  VectorXd a(6 + n), lhs(6 + n), bias(6 + n);
  a << s_.A_B, s_.qdd;
  lhs << w, tau;
  bias << w0, tau0;
  const VectorXd rhs = MassMatrix(model_, data) * a + bias;
  EXPECT_LT((lhs - rhs).norm(), 1e-10 * (1.0 + lhs.norm()));
}

TEST_P(DynamicsTest, FloatingBaseInverseDynamicsLeavesZeroBaseWrench) {
  MultibodyData<double> data(model_);
  const auto id = FloatingBaseInverseDynamics(model_, data, s_.q, s_.V_B, s_.qd, s_.qdd);
  const Vector6d w = Rnea(model_, data, s_.q, s_.V_B, s_.qd, id.A_B, s_.qdd);
  EXPECT_LT(w.norm(), 1e-10) << w.transpose();
  EXPECT_LT((data.tau - id.tau).norm(), 1e-10);
  // Its torques fed to forward dynamics (no base wrench) give back the accelerations.
  const VectorXd acc = ForwardDynamics(model_, data, s_.q, s_.V_B, s_.qd, Vector6d::Zero(), id.tau);
  EXPECT_LT((acc.head<6>() - id.A_B).norm(), 1e-9);
  EXPECT_LT((acc.tail(model_.num_joints()) - s_.qdd).norm(), 1e-9);
}

TEST_P(DynamicsTest, MomentumMatchesSumOfBodyMomenta) {
  MultibodyData<double> data(model_);
  CompositeInertia(model_, data, s_.q);
  const Vector6d h = SpatialMomentumInBase(data, s_.V_B, s_.qd);
  // Independent path: body twists (as in KineticEnergy), each body's momentum moved to the base.
  KineticEnergy(model_, data, s_.q, s_.V_B, s_.qd);
  Vector6d h_sum = Vector6d::Zero();
  for (int i = 0; i < model_.num_bodies(); ++i) h_sum += data.X_base[i].ApplyForce(Vector6d(data.inertia[i] * data.v[i]));
  EXPECT_LT((h - h_sum).norm(), 1e-10 * (1.0 + h.norm()));
  // Base twist from momentum inverts it, for zero and non-zero momentum.
  EXPECT_LT((BaseTwistFromMomentum(data, s_.qd, h) - s_.V_B).norm(), 1e-10);
  const Vector6d V0 = BaseTwistFromMomentum(data, s_.qd, Vector6d::Zero());
  EXPECT_LT(SpatialMomentumInBase(data, V0, s_.qd).norm(), 1e-10);
}

TEST_P(DynamicsTest, FrameJacobianMatchesFiniteDifferencesOnTheManifold) {
  MultibodyData<double> data(model_);
  const int n = model_.num_joints();
  const int tool = model_.FrameIndex("tool");
  ForwardKinematics(model_, data, s_.X_OB, s_.q);
  const Eigen::MatrixXd J = FrameJacobian(model_, data, tool);
  const double h = 1e-6;
  auto pose_at = [&](const Vector6d& db, const VectorXd& dq) {
    // Base perturbed as X_OB * Exp(db): db is a twist in base coordinates.
    const Posed X = s_.X_OB * Posed(ExpSO3(db.head<3>()), db.tail<3>());
    ForwardKinematics(model_, data, X, VectorXd(s_.q + dq));
    return FramePose(model_, data, tool);
  };
  for (int k = 0; k < 6 + n; ++k) {
    Vector6d db = Vector6d::Zero();
    VectorXd dq = VectorXd::Zero(n);
    if (k < 6) db(k) = h; else dq(k - 6) = h;
    const Posed Xp = pose_at(db, dq), Xm = pose_at(-db, -dq);
    Vector6d fd;
    fd.head<3>() = LogSO3(Xp.R * Xm.R.transpose()) / (2 * h);
    fd.tail<3>() = (Xp.p - Xm.p) / (2 * h);
    // For the base columns the linear FD of X * Exp is exact only to first order; 1e-6 is ample.
    EXPECT_LT((fd - J.col(k)).norm(), 1e-6) << "column " << k;
  }
}

TEST_P(DynamicsTest, AutoDiffMatchesFiniteDifferences) {
  const int n = model_.num_joints();
  MultibodyData<AdScalar> data_ad(model_);
  VecX<AdScalar> q(n), qd(n);
  for (int i = 0; i < n; ++i) {
    q(i) = AdVariable(s_.q(i), n, i);
    qd(i) = AdConstant(s_.qd(i), n);
  }
  CompositeInertia(model_, data_ad, q);
  const Vec6<AdScalar> V = BaseTwistFromMomentum(data_ad, qd, Vec6<AdScalar>::Constant(AdConstant(0.0, n)));
  MultibodyData<double> data(model_);
  const double h = 1e-6;
  for (int i = 0; i < n; ++i) {
    VectorXd qp = s_.q, qm = s_.q;
    qp(i) += h;
    qm(i) -= h;
    CompositeInertia(model_, data, qp);
    const Vector6d Vp = BaseTwistFromMomentum(data, s_.qd, Vector6d::Zero());
    CompositeInertia(model_, data, qm);
    const Vector6d Vm = BaseTwistFromMomentum(data, s_.qd, Vector6d::Zero());
    for (int r = 0; r < 6; ++r) EXPECT_NEAR(V(r).derivatives()(i), (Vp(r) - Vm(r)) / (2 * h), 1e-7);
  }
}

// The joint-direction route (8-direction AD, chained with dq/dp) against the full AdScalar CRBA, with
// joint angles that depend on 14 parameters through a random dq/dp.
TEST_P(DynamicsTest, JointDirectionInertiaEqualsFullAutoDiff) {
  const int n = model_.num_joints(), np = 14;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VecX<AdScalar> q(n);
  for (int i = 0; i < n; ++i) {
    AdDerivatives d = AdZeroDerivatives();
    for (int k = 0; k < np; ++k) d(k) = u(rng_);
    q(i) = AdScalar(s_.q(i), d);
  }
  MultibodyData<AdScalar> full(model_), chained(model_);
  CompositeInertia(model_, full, q);
  CompositeInertiaByJointDirections(model_, chained, q);
  auto expect_same = [&](const AdScalar& a, const AdScalar& b, const std::string& what) {
    EXPECT_NEAR(a.value(), b.value(), 1e-12 * (1 + std::abs(a.value()))) << what;
    EXPECT_LT((a.derivatives() - b.derivatives()).norm(), 1e-10 * (1 + a.derivatives().norm())) << what;
  };
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) expect_same(full.I_C(r, c), chained.I_C(r, c), "I_C");
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < n; ++c) expect_same(full.H_bm(r, c), chained.H_bm(r, c), "H_bm");
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) expect_same(full.H_m(r, c), chained.H_m(r, c), "H_m");
  for (int b = 0; b < model_.num_bodies(); ++b)
    for (int i = 0; i < 3; ++i) {
      expect_same(full.X_base[b].p(i), chained.X_base[b].p(i), "X_base.p");
      for (int j = 0; j < 3; ++j) expect_same(full.X_base[b].R(i, j), chained.X_base[b].R(i, j), "X_base.R");
    }
}

TEST_P(DynamicsTest, BaseTwistSensitivityMatchesCentralDifferencesAndFullAutoDiff) {
  // The closed-form dV_B/dq against two independent routes: central differences of
  // BaseTwistFromMomentum, and the CRBA run in AD with the joint angles as the directions.
  const int n = model_.num_joints();
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const double h_scale : {0.0, 1.0}) {  // approach (zero momentum) and after the grasp
    const Vector6d h_B = h_scale * Vector6d::NullaryExpr([&] { return u(rng_); });
    MultibodyData<double> data(model_);
    BaseTwistSensitivity sens;
    BaseTwistJointSensitivity(model_, data, s_.q, s_.qd, h_B, &sens);
    auto twist = [&](const VectorXd& q) {
      MultibodyData<double> d(model_);
      CompositeInertia(model_, d, q);
      return Vector6d(BaseTwistFromMomentum(d, s_.qd, h_B));
    };
    EXPECT_LT((sens.V_B - twist(s_.q)).norm(), 1e-12 * (1 + sens.V_B.norm()));
    ASSERT_EQ(sens.dV_dq.cols(), n);
    VecX<AdScalar> q_ad(n), qd_ad(n);
    for (int j = 0; j < n; ++j) {
      q_ad(j) = AdVariable(s_.q(j), n, j);
      qd_ad(j) = AdConstant(s_.qd(j), n);
    }
    MultibodyData<AdScalar> data_ad(model_);
    CompositeInertia(model_, data_ad, q_ad);
    Vec6<AdScalar> h_ad;
    for (int r = 0; r < 6; ++r) h_ad(r) = AdConstant(h_B(r), n);
    const Vec6<AdScalar> V_ad = BaseTwistFromMomentum(data_ad, qd_ad, h_ad);
    const double delta = 1e-6;
    for (int j = 0; j < n; ++j) {
      VectorXd qp = s_.q, qm = s_.q;
      qp(j) += delta;
      qm(j) -= delta;
      const Vector6d fd = (twist(qp) - twist(qm)) / (2 * delta);
      for (int r = 0; r < 6; ++r) {
        EXPECT_NEAR(sens.dV_dq(r, j), fd(r), 1e-7 * (1 + std::abs(fd(r)))) << "row " << r << " joint " << j;
        EXPECT_NEAR(sens.dV_dq(r, j), V_ad(r).derivatives()(j), 1e-10 * (1 + std::abs(fd(r))))
            << "row " << r << " joint " << j;
      }
    }
  }
}

TEST(DynamicsLimitTest, GeneralisedJacobianTendsToFixedBaseJacobian) {
  const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(7, -1.0, 1.2);
  double previous = std::numeric_limits<double>::infinity();
  for (double base_mass : {1e2, 1e4, 1e6, 1e8}) {
    const MultibodyModel model = testing::RandomChain(7, 7, base_mass);
    MultibodyData<double> data(model);
    ForwardKinematics(model, data, Posed::Identity(), q);
    CompositeInertia(model, data, q);
    const int tool = model.FrameIndex("tool");
    const Eigen::MatrixXd Jg = GeneralisedJacobian(model, data, tool);
    const Eigen::MatrixXd Jfixed = FrameJacobian(model, data, tool).rightCols(7);
    const double gap = (Jg - Jfixed).norm();
    EXPECT_LT(gap, previous) << "base mass " << base_mass;
    previous = gap;
  }
  EXPECT_LT(previous, 1e-5);
}

TEST(DynamicsInputTest, WrongSizesThrowWithTheArgumentName) {
  const MultibodyModel model = testing::RandomChain(3);
  MultibodyData<double> data(model);
  try {
    KinematicsRelativeToBase(model, data, Eigen::VectorXd::Zero(6));
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joint angles q has size 6, expected 7"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Rnea(model, data, Eigen::VectorXd::Zero(7), Vector6d::Zero(), Eigen::VectorXd::Zero(3),
                    Vector6d::Zero(), Eigen::VectorXd::Zero(7)),
               std::invalid_argument);
}

TEST(DynamicsInputTest, ValidateRejectsBadInertia) {
  MultibodyModel model = testing::RandomChain(4, 2);
  RigidInertia bad;
  bad.mass = 1.0;
  bad.inertia_com = Eigen::Vector3d(1.0, 1.0, 3.0).asDiagonal();  // violates the triangle inequality
  MultibodyModel m2;
  m2.AddBase("b", bad);
  EXPECT_THROW(m2.Validate(), std::invalid_argument);
  RigidInertia neg = bad;
  neg.mass = -2.0;
  MultibodyModel m3;
  m3.AddBase("b", neg);
  EXPECT_THROW(m3.Validate(), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Seeds, DynamicsTest, ::testing::Values(1u, 2u, 3u, 4u));

}  // namespace
}  // namespace spingrasp
