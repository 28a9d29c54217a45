// The closed-form joint power and its partials (planner/dynamics/joint_power.h) against an independent
// route: tau . qd from the floating-base inverse dynamics (RNEA and the CRBA), differentiated by
// central differences. Random chains (also branched-free, heavy and light bases) and zero momentum.
#include <gtest/gtest.h>

#include <random>

#include "planner/dynamics/algorithms.h"
#include "planner/dynamics/joint_power.h"
#include "tests/support/random_chain.h"

namespace spingrasp {
namespace {

using Eigen::VectorXd;

// tau . qd with the base twist that makes the momentum zero: the route the validator's torque
// samples take (CompositeInertia, BaseTwistFromMomentum, FloatingBaseInverseDynamics).
double PowerByInverseDynamics(const MultibodyModel& model, const VectorXd& q, const VectorXd& qd, const VectorXd& qdd) {
  MultibodyData<double> data(model);
  CompositeInertia(model, data, q);
  const Vector6d V_B = BaseTwistFromMomentum(data, qd, Vector6d::Zero());
  return FloatingBaseInverseDynamics(model, data, q, V_B, qd, qdd).tau.dot(qd);
}

struct Case {
  unsigned seed;
  double base_mass;
};
void PrintTo(const Case& c, std::ostream* os) { *os << "seed " << c.seed << ", base " << c.base_mass << " kg"; }

class JointPowerTest : public ::testing::TestWithParam<Case> {};

TEST_P(JointPowerTest, PowerAndPartialsMatchInverseDynamicsAndCentralDifferences) {
  const MultibodyModel model = testing::RandomChain(GetParam().seed, 7, GetParam().base_mass);
  std::mt19937 rng(GetParam().seed + 77);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = model.num_joints();
  for (int trial = 0; trial < 5; ++trial) {
    const VectorXd q = VectorXd::NullaryExpr(n, [&] { return 2.0 * u(rng); });
    const VectorXd qd = VectorXd::NullaryExpr(n, [&] { return u(rng); });
    const VectorXd qdd = VectorXd::NullaryExpr(n, [&] { return u(rng); });
    const JointPower jp = FreeFloatingJointPower(model, q, qd, qdd);
    const double reference = PowerByInverseDynamics(model, q, qd, qdd);
    ASSERT_NEAR(jp.power, reference, 1e-9 * (1.0 + std::abs(reference))) << "trial " << trial;
    MultibodyData<double> data(model);
    EXPECT_NEAR(FreeFloatingJointPowerValue(model, data, q, qd, qdd), jp.power, 1e-12 * (1.0 + std::abs(jp.power)));
    // The subtree momentum at the base is the system's: zero by construction of the base twist.
    EXPECT_LT(data.f[0].norm(), 1e-9 * (1.0 + data.f[1].norm()));

    const double h = 1e-6;
    double scale = 1.0;
    for (int j = 0; j < n; ++j) scale = std::max({scale, std::abs(jp.d_q(j)), std::abs(jp.d_qd(j)), std::abs(jp.d_qdd(j))});
    for (int j = 0; j < n; ++j) {
      auto central = [&](int which) {
        VectorXd a[3] = {q, qd, qdd}, b[3] = {q, qd, qdd};
        a[which](j) += h;
        b[which](j) -= h;
        return (PowerByInverseDynamics(model, a[0], a[1], a[2]) - PowerByInverseDynamics(model, b[0], b[1], b[2])) / (2 * h);
      };
      EXPECT_NEAR(jp.d_q(j), central(0), 1e-6 * scale) << "dP/dq_" << j << ", trial " << trial;
      EXPECT_NEAR(jp.d_qd(j), central(1), 1e-6 * scale) << "dP/dqd_" << j << ", trial " << trial;
      EXPECT_NEAR(jp.d_qdd(j), central(2), 1e-6 * scale) << "dP/dqdd_" << j << ", trial " << trial;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Chains, JointPowerTest,
                         ::testing::Values(Case{1, 200.0}, Case{2, 200.0}, Case{3, 20.0}, Case{4, 2000.0}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return "seed" + std::to_string(info.param.seed) + "_base" +
                                  std::to_string(static_cast<int>(info.param.base_mass)) + "kg";
                         });

TEST(JointPowerTest, RejectsVectorsOfTheWrongSize) {
  const MultibodyModel model = testing::RandomChain(5);
  const VectorXd ok = VectorXd::Zero(model.num_joints()), short_vector = VectorXd::Zero(model.num_joints() - 1);
  EXPECT_THROW(FreeFloatingJointPower(model, ok, ok, short_vector), std::invalid_argument);
  EXPECT_THROW(FreeFloatingJointPower(model, ok, short_vector, ok), std::invalid_argument);
  EXPECT_THROW(FreeFloatingJointPower(model, short_vector, ok, ok), std::invalid_argument);
}

}  // namespace
}  // namespace spingrasp
