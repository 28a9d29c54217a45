// Base-motion integration: momentum conservation against a second-order forward-dynamics simulation
// (an independent route), centre-of-mass invariance, non-holonomy, replay vs Odeint, and exact
// derivatives through the frozen-step replay against finite differences.
#include <gtest/gtest.h>

#include <boost/numeric/odeint.hpp>
#include <boost/numeric/odeint/external/eigen/eigen.hpp>

#include "planner/dynamics/autodiff.h"
#include "planner/integration/base_motion.h"
#include "tests/support/random_chain.h"

namespace spingrasp {
namespace {

using Eigen::VectorXd;
constexpr double kDuration = 10.0;
constexpr double kPi = 3.14159265358979323846;

/// Even joints theta0_i + a_i (1 - cos(w t)), odd joints theta0_i + a_i sin(w t), w = 2 pi / T: a
/// closed loop in joint space that encloses area (not a path retraced backwards), smooth, rates up to
/// ~0.4 rad/s. a is the parameter vector.
template <typename T>
JointTrajectoryFn<T> LoopTrajectory(const VecX<T>& a) {
  return [a](double t, JointSample<T>& s) {
    const int n = static_cast<int>(a.size());
    s.q.resize(n);
    s.qd.resize(n);
    s.qdd.resize(n);
    for (int i = 0; i < n; ++i) {
      const double w = 2.0 * kPi / kDuration, c = std::cos(w * t), sn = std::sin(w * t);
      if (i % 2 == 0) {
        s.q(i) = T(0.2 * (i - 3)) + a(i) * T(1.0 - c);
        s.qd(i) = a(i) * T(w * sn);
        s.qdd(i) = a(i) * T(w * w * c);
      } else {
        s.q(i) = T(0.2 * (i - 3)) + a(i) * T(sn);
        s.qd(i) = a(i) * T(w * c);
        s.qdd(i) = a(i) * T(-w * w * sn);
      }
    }
  };
}

VectorXd Amplitudes() { return (VectorXd(7) << 0.5, -0.4, 0.6, 0.45, -0.5, 0.3, 0.4).finished(); }

Vector3d SystemCom(const MultibodyModel& model, MultibodyData<double>& data, const Posed& X_OB, const VectorXd& q) {
  ForwardKinematics(model, data, X_OB, q);
  Vector3d c = Vector3d::Zero();
  for (int i = 0; i < model.num_bodies(); ++i) c += model.body(i).inertia.mass * (data.X_O[i] * model.body(i).inertia.com);
  return c / model.TotalMass();
}

Vector6d MomentumInO(const MultibodyModel& model, MultibodyData<double>& data, const Posed& X_OB, const VectorXd& q,
                     const Vector6d& V_B, const VectorXd& qd) {
  CompositeInertia(model, data, q);
  return X_OB.ApplyForce(SpatialMomentumInBase(data, V_B, qd));
}

/// Second-order simulation: state [pose (7); V_B (6)], base acceleration from the floating-base
/// inverse dynamics (zero base wrench). Momentum is not imposed, so its conservation is a real check.
struct SecondOrderResult {
  double max_relative_momentum_drift = 0.0;
  BaseStated final_pose;
};
SecondOrderResult SimulateSecondOrder(const MultibodyModel& model, const Vector6d& V_B0, double tol) {
  namespace odeint = boost::numeric::odeint;
  using State = Eigen::Matrix<double, 13, 1>;
  MultibodyData<double> data(model);
  const auto traj = LoopTrajectory<double>(Amplitudes());
  JointSample<double> js;
  State x;
  x << 0, 0, 0, 1, 0, 0, 0, V_B0;
  auto rhs = [&](const State& s, State& ds, double t) {
    traj(t, js);
    const Vector6d V = s.tail<6>();
    const auto id = FloatingBaseInverseDynamics(model, data, js.q, V, js.qd, js.qdd);
    const Posed X = PoseOfState<double>(s.head<7>());
    ds.head<3>() = X.R * V.tail<3>();
    ds.segment<4>(3) = QuatDerivative<double>(Eigen::Vector4d(s.segment<4>(3)), Vector3d(V.head<3>()));
    ds.tail<6>() = id.A_B;
  };
  traj(0.0, js);
  const Vector6d h0 = MomentumInO(model, data, Posed::Identity(), js.q, V_B0, js.qd);
  SecondOrderResult r;
  using Stepper = odeint::runge_kutta_dopri5<State, double, State, double, odeint::vector_space_algebra>;
  odeint::integrate_adaptive(odeint::make_controlled(tol, tol, Stepper()), rhs, x, 0.0, kDuration, 1e-3,
                             [&](const State& s, double t) {
                               traj(t, js);
                               const Vector6d h = MomentumInO(model, data, PoseOfState<double>(s.head<7>()), js.q,
                                                              s.tail<6>(), js.qd);
                               r.max_relative_momentum_drift =
                                   std::max(r.max_relative_momentum_drift, (h - h0).norm() / h0.norm());
                             });
  r.final_pose = x.head<7>();
  return r;
}

class BaseMotionTest : public ::testing::Test {
 protected:
  MultibodyModel model_ = testing::RandomChain(11);
};

TEST_F(BaseMotionTest, MomentumIsConservedAndDriftShrinksWithTolerance) {
  const Vector6d V_B0 = (Vector6d() << 0.02, -0.01, 0.015, 0.05, 0.02, -0.03).finished();
  const auto loose = SimulateSecondOrder(model_, V_B0, 1e-6);
  const auto tight = SimulateSecondOrder(model_, V_B0, 1e-9);
  const auto tighter = SimulateSecondOrder(model_, V_B0, 1e-11);
  EXPECT_LE(tight.max_relative_momentum_drift, 1e-8);
  EXPECT_LT(tight.max_relative_momentum_drift, loose.max_relative_momentum_drift);
  EXPECT_LT(tighter.max_relative_momentum_drift, tight.max_relative_momentum_drift);
}

TEST_F(BaseMotionTest, FirstOrderRouteAgreesWithSecondOrderDynamics) {
  // Same initial twist -> same momentum; the momentum-based first-order ODE must give the same pose.
  const Vector6d V_B0 = (Vector6d() << 0.02, -0.01, 0.015, 0.05, 0.02, -0.03).finished();
  MultibodyData<double> data(model_);
  const auto traj = LoopTrajectory<double>(Amplitudes());
  JointSample<double> js;
  traj(0.0, js);
  const Vector6d h_O = MomentumInO(model_, data, Posed::Identity(), js.q, V_B0, js.qd);
  BaseStated x0;
  x0 << 0, 0, 0, 1, 0, 0, 0;
  BaseMotionOptions opt;
  opt.abs_tolerance = opt.rel_tolerance = 1e-11;
  const auto first = IntegrateBaseMotion(model_, traj, x0, h_O, 0.0, kDuration, {kDuration},
                                         SampleMode::kDenseOutput, opt);
  const auto second = SimulateSecondOrder(model_, V_B0, 1e-11);
  const Posed A = PoseOfState<double>(first.samples.back()), B = PoseOfState<double>(second.final_pose);
  EXPECT_LT((A.p - B.p).norm(), 1e-7);
  EXPECT_LT(LogSO3(A.R * B.R.transpose()).norm(), 1e-7);
}

TEST_F(BaseMotionTest, ZeroMomentumKeepsTheCentreOfMassAndLoopRotatesTheBase) {
  MultibodyData<double> data(model_);
  const auto traj = LoopTrajectory<double>(Amplitudes());
  std::vector<double> samples;
  for (int k = 0; k <= 100; ++k) samples.push_back(kDuration * k / 100.0);
  BaseStated x0;
  x0 << 0, 0, 0, 1, 0, 0, 0;
  JointSample<double> js;
  traj(0.0, js);
  const Vector3d c0 = SystemCom(model_, data, Posed::Identity(), js.q);
  auto com_drift = [&](double tol, double* excursion) {
    BaseMotionOptions opt;
    opt.abs_tolerance = opt.rel_tolerance = tol;
    const auto r = IntegrateBaseMotion(model_, traj, x0, Vector6d::Zero(), 0.0, kDuration, samples,
                                       SampleMode::kDenseOutput, opt);
    double drift = 0.0;
    for (size_t k = 0; k < samples.size(); ++k) {
      traj(samples[k], js);
      const Posed X = PoseOfState<double>(r.samples[k]);
      drift = std::max(drift, (SystemCom(model_, data, X, js.q) - c0).norm());
      if (excursion) *excursion = std::max(*excursion, X.p.norm());
    }
    return std::make_pair(drift, r);
  };
  double excursion = 0.0;
  const auto [drift_default, r] = com_drift(1e-9, &excursion);
  const double drift_loose = com_drift(1e-6, nullptr).first;
  EXPECT_LT(drift_default, 1e-8);  // [m], over a base excursion of centimetres
  EXPECT_LT(drift_default, drift_loose);
  EXPECT_GT(excursion, 1e-3);  // the base does move, so the check above has teeth
  // Non-holonomy: the joints return to their start, the base attitude does not.
  const double net_rotation = LogSO3(PoseOfState<double>(r.samples.back()).R).norm();
  EXPECT_GT(net_rotation, 1e-4);
}

TEST_F(BaseMotionTest, ReplayReproducesOdeintOnItsStepSequence) {
  const auto traj = LoopTrajectory<double>(Amplitudes());
  std::vector<double> via;
  for (int k = 1; k <= 20; ++k) via.push_back(kDuration * k / 20.0);
  BaseStated x0;
  x0 << 0.1, -0.2, 0.05, std::cos(0.2), std::sin(0.2), 0, 0;
  const Vector6d h_O = (Vector6d() << 0.3, -0.1, 0.2, 0.5, 0.1, -0.2).finished();
  const auto r = IntegrateBaseMotion(model_, traj, x0, h_O, 0.0, kDuration, via, SampleMode::kStepToSamples,
                                     BaseMotionOptions());
  MultibodyData<double> data(model_);
  const auto replay = ReplayBaseMotion<double>(model_, data, traj, x0, h_O, r.step_times);
  ASSERT_EQ(replay.size(), r.step_times.size());
  size_t s = 0;
  for (size_t i = 0; i < r.step_times.size() && s < via.size(); ++i) {
    if (std::abs(r.step_times[i] - via[s]) < 1e-12) {
      EXPECT_LT((replay[i] - r.samples[s]).norm(), 1e-12) << "via point " << s;
      ++s;
    }
  }
  EXPECT_EQ(s, via.size()) << "every via point must be a step end point";
}

TEST_F(BaseMotionTest, AutoDiffReplayMatchesFiniteDifferences) {
  // Zero momentum (approach) and non-zero momentum (after the grasp), the latter with the momentum
  // itself depending on the parameters, as the stabilisation's does.
  for (const double h_scale : {0.0, 1.0}) {
  const Vector6d h_base = h_scale * (Vector6d() << 0.3, -0.1, 0.2, 0.5, 0.1, -0.2).finished();
  auto h_of = [&](const VectorXd& a) { return Vector6d(h_base * (1.0 + 0.1 * a(0))); };
  const VectorXd a = Amplitudes();
  const int n = static_cast<int>(a.size());
  BaseStated x0;
  x0 << 0, 0, 0, 1, 0, 0, 0;
  const std::vector<double> via{kDuration / 2, kDuration};
  const auto nominal = IntegrateBaseMotion(model_, LoopTrajectory<double>(a), x0, h_of(a), 0.0, kDuration,
                                           via, SampleMode::kStepToSamples, BaseMotionOptions());
  VecX<AdScalar> a_ad(n);
  for (int i = 0; i < n; ++i) a_ad(i) = AdVariable(a(i), n, i);
  BaseState<AdScalar> x0_ad;
  for (int i = 0; i < 7; ++i) x0_ad(i) = AdConstant(x0(i), n);
  MultibodyData<AdScalar> data_ad(model_);
  Vec6<AdScalar> h_ad;
  for (int i = 0; i < 6; ++i) h_ad(i) = AdScalar(h_base(i) * (1.0 + 0.1 * a(0)), 0.1 * h_base(i) * AdVariable(0.0, n, 0).derivatives());
  const auto ad = ReplayBaseMotion<AdScalar>(model_, data_ad, LoopTrajectory<AdScalar>(a_ad), x0_ad, h_ad,
                                             nominal.step_times);
  MultibodyData<double> data(model_);
  const double h = 1e-6;
  for (int i = 0; i < n; ++i) {
    VectorXd ap = a, am = a;
    ap(i) += h;
    am(i) -= h;
    // Frozen step sequence: the finite difference of the same discrete map.
    const auto xp = ReplayBaseMotion<double>(model_, data, LoopTrajectory<double>(ap), x0, h_of(ap),
                                             nominal.step_times).back();
    const auto xm = ReplayBaseMotion<double>(model_, data, LoopTrajectory<double>(am), x0, h_of(am),
                                             nominal.step_times).back();
    for (int r = 0; r < 7; ++r) {
      const double fd = (xp(r) - xm(r)) / (2 * h);
      EXPECT_NEAR(ad.back()(r).derivatives()(i), fd, 1e-8 + 1e-6 * std::abs(fd)) << "state " << r << " param " << i;
    }
    // Adaptive steps: the continuous sensitivity, to within the integrator's accuracy.
    const auto fp = IntegrateBaseMotion(model_, LoopTrajectory<double>(ap), x0, h_of(ap), 0.0, kDuration, via,
                                        SampleMode::kStepToSamples, BaseMotionOptions()).samples.back();
    const auto fm = IntegrateBaseMotion(model_, LoopTrajectory<double>(am), x0, h_of(am), 0.0, kDuration, via,
                                        SampleMode::kStepToSamples, BaseMotionOptions()).samples.back();
    for (int r = 0; r < 7; ++r) EXPECT_NEAR(ad.back()(r).derivatives()(i), (fp(r) - fm(r)) / (2 * h), 1e-4);
  }
  }
}

TEST_F(BaseMotionTest, BadArgumentsThrow) {
  const auto traj = LoopTrajectory<double>(Amplitudes());
  BaseStated x0;
  x0 << 0, 0, 0, 1, 0, 0, 0;
  BaseMotionOptions bad;
  bad.abs_tolerance = -1.0;
  EXPECT_THROW(IntegrateBaseMotion(model_, traj, x0, Vector6d::Zero(), 0, 1, {}, SampleMode::kDenseOutput, bad),
               std::invalid_argument);
  EXPECT_THROW(IntegrateBaseMotion(model_, traj, x0, Vector6d::Zero(), 0, 1, {0.5, 0.2}, SampleMode::kDenseOutput,
                                   BaseMotionOptions()),
               std::invalid_argument);
  EXPECT_THROW(IntegrateBaseMotion(model_, traj, x0, Vector6d::Zero(), 1, 1, {}, SampleMode::kDenseOutput,
                                   BaseMotionOptions()),
               std::invalid_argument);
}

}  // namespace
}  // namespace spingrasp

namespace spingrasp {
namespace {

// The generalised Jacobian predicts the tool motion of the free-floating system: integrate a short
// constant-rate joint motion with zero momentum and compare the tool's displacement.
TEST(GeneralisedJacobianTest, PredictsFreeFloatingToolMotion) {
  const MultibodyModel model = testing::RandomChain(21);
  const VectorXd q0 = VectorXd::LinSpaced(7, -0.8, 0.9), qd = VectorXd::LinSpaced(7, 0.3, -0.2);
  const Posed X_OB0(ExpSO3(Vector3d(0.3, -0.2, 0.5)), Vector3d(0.1, 0.2, -0.3));
  const double dt = 1e-4;
  JointTrajectoryFn<double> traj = [&](double t, JointSample<double>& s) {
    s.q = q0 + t * qd;
    s.qd = qd;
    s.qdd = VectorXd::Zero(7);
  };
  BaseMotionOptions opt;
  opt.abs_tolerance = opt.rel_tolerance = 1e-13;
  const auto r = IntegrateBaseMotion(model, traj, StateOfPose(X_OB0), Vector6d::Zero(), -dt, dt, {-dt, dt},
                                     SampleMode::kDenseOutput, opt);
  MultibodyData<double> data(model);
  const int tool = model.FrameIndex("tool");
  auto tool_at = [&](const BaseStated& x, double t) {
    ForwardKinematics(model, data, PoseOfState<double>(x), VectorXd(q0 + t * qd));
    return FramePose(model, data, tool);
  };
  const Posed Xm = tool_at(r.samples[0], -dt), Xp = tool_at(r.samples[1], dt);
  Vector6d fd;
  fd.head<3>() = LogSO3(Xp.R * Xm.R.transpose()) / (2 * dt);
  fd.tail<3>() = (Xp.p - Xm.p) / (2 * dt);
  ForwardKinematics(model, data, X_OB0, q0);
  CompositeInertia(model, data, q0);
  const Vector6d predicted = GeneralisedJacobian(model, data, tool) * qd;
  EXPECT_LT((predicted - fd).norm(), 1e-5 * (1.0 + fd.norm())) << predicted.transpose() << "\n" << fd.transpose();
}

}  // namespace
}  // namespace spingrasp
