// The stabilisation problem and phase on the reference scenario, from a hand-made grasp state (a bent
// arm reaching along +x, the Target placed so that its grasp frame is the tool frame, spinning at
// 4 deg/s): exact derivatives against central finite differences with the step sequence frozen, rest
// at theta_2+ at the end, conservation of the compound's momentum along an independent second-order
// simulation (momentum computed as robot + Target separately, not from the compound model), the
// gripper wrench against the time derivative of the Target's momentum, zero wrench at rest, the
// held-Target pairs, input checks, and a solve that passes the phase validator.
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include <boost/numeric/odeint.hpp>
#include <boost/numeric/odeint/external/eigen/eigen.hpp>

#include "planner/collision/collision_world.h"
#include "planner/model/scenario.h"
#include "planner/problem/stabilisation_phase.h"
#include "planner/problem/stabilisation_problem.h"
#include "tests/support/aggregated_rows.h"

namespace spingrasp {
namespace {

using Eigen::VectorXd;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

const Scenario& Reference() {
  static const Scenario s = [] {
    const char* root = std::getenv("SPINGRASP_SOURCE_DIR");
    return LoadScenario(std::string(root ? root : ".") + "/scenarios/reference/scenario.yaml");
  }();
  return s;
}

int HoldingBody(const Scenario& s) { return s.robot.frame(s.gripper.tool_frame).body; }

/// A plausible grasp state: joints q0 moving at qd0, the base slightly turned and displaced, the Target
/// with its grasp frame on the tool frame, spinning about its major axis (z_T) at spin_deg deg/s.
StabilisationStart HandMadeStart(const VectorXd& q0, const VectorXd& qd0, double spin_deg) {
  const Scenario& s = Reference();
  StabilisationStart start;
  start.t_grasp = s.phases.GraspTime();
  start.theta = q0;
  start.theta_dot = qd0;
  const Posed X_OB(ExpSO3(Vector3d(0.01, -0.02, 0.015)), Vector3d(-0.01, 0.005, 0.002));
  start.base = StateOfPose(X_OB);
  MultibodyData<double> data(s.robot);
  ForwardKinematics(s.robot, data, X_OB, q0);
  const Posed X_OE = FramePose(s.robot, data, s.gripper.tool_frame);
  start.X_OT = X_OE * s.target.X_TG.Inverse();
  start.omega_T_O = start.X_OT.R.col(2) * spin_deg * kDeg;
  start.theta_end = q0 + 2.0 * qd0;  // roughly where 2 s more of tracking would take the joints
  return start;
}

VectorXd GraspConfiguration() { return (VectorXd(7) << 0.1, 0.4, -0.1, -0.8, 0.15, 0.45, 0.2).finished(); }
VectorXd GraspRates() { return (VectorXd(7) << 0.04, -0.03, 0.05, 0.06, -0.05, 0.03, 0.08).finished(); }

/// The Servicer's momentum (robot model alone) plus the Target's (riding on the holding body at X_BT),
/// about O's origin in O axes: independent of the compound model and of the momentum-to-twist map.
Vector6d IndependentMomentum(const Scenario& s, const Posed& X_BT, const Posed& X_OB, const VectorXd& q,
                             const Vector6d& V_B, const VectorXd& qd) {
  const MultibodyModel& robot = s.robot;
  MultibodyData<double> data(robot);
  CompositeInertia(robot, data, q);
  const Vector6d h_robot = X_OB.ApplyForce(SpatialMomentumInBase(data, V_B, qd));
  ForwardKinematics(robot, data, X_OB, q);
  const int b = HoldingBody(s);
  const Eigen::MatrixXd J = FrameJacobian(robot, data, robot.FrameIndex(robot.body(b).name));
  VectorXd nu(6 + q.size());
  nu << V_B, qd;
  const Vector6d V = J * nu;  // [omega; velocity of the body origin], O axes
  const Posed X_OT = data.X_O[b] * X_BT;
  const RigidInertia& I = s.target.inertia;
  const Vector3d p_c = X_OT * I.com, omega = V.head<3>();
  const Vector3d v_c = V.tail<3>() + omega.cross(Vector3d(p_c - data.X_O[b].p));
  const Matrix3d I_O = X_OT.R * I.inertia_com * X_OT.R.transpose();
  Vector6d h;
  h << I_O * omega + p_c.cross(I.mass * v_c), I.mass * v_c;
  return h_robot + h;
}

Posed IndependentX_BT(const Scenario& s, const StabilisationStart& start) {
  MultibodyData<double> data(s.robot);
  ForwardKinematics(s.robot, data, PoseOfState<double>(start.base), start.theta);
  return data.X_O[HoldingBody(s)].Inverse() * start.X_OT;
}

/// A random p3 near the initial guess (own uniform map: reproducible across standard libraries).
VectorXd RandomP3(const StabilisationProblem& problem, std::mt19937_64& rng, double spread) {
  VectorXd p = problem.InitialGuess(), lo, hi;
  problem.VariableBounds(&lo, &hi);
  for (int i = 0; i < p.size(); ++i) p(i) += spread * (2.0 * (static_cast<double>(rng() >> 11) * 0x1.0p-53) - 1.0);
  return p.cwiseMax(lo).cwiseMin(hi);
}

TEST(Stabilisation, StartStateIsCollisionFreeAndPairsExcludeTheHoldingBody) {
  const Scenario& s = Reference();
  const StabilisationStart start = HandMadeStart(GraspConfiguration(), GraspRates(), 4.0);
  const std::vector<CollisionPair> pairs = StabilisationPairs(s);
  const int holding = HoldingBody(s);
  bool target_bus_vs_servicer_bus = false;
  for (const CollisionPair& p : pairs) {
    const CollisionBody &a = s.collision_bodies[p.a], &b = s.collision_bodies[p.b];
    EXPECT_NE(a.on_target, b.on_target) << a.name << "/" << b.name;
    const CollisionBody& robot_side = a.on_target ? b : a;
    EXPECT_NE(robot_side.robot_body, holding) << robot_side.name << " rides with the held Target";
    if ((a.name == "servicer_bus" && b.name == "target_bus") || (b.name == "servicer_bus" && a.name == "target_bus"))
      target_bus_vs_servicer_bus = true;
  }
  EXPECT_TRUE(target_bus_vs_servicer_bus);
  const CollisionWorld world(s.robot, s.collision_bodies, pairs);
  MultibodyData<double> data(s.robot);
  ForwardKinematics(s.robot, data, PoseOfState<double>(start.base), start.theta);
  SignedDistanceResult r;
  ComputeSignedDistances(world, s.robot, data, start.X_OT, SignedDistanceRequest(), &r);
  ASSERT_GT(r.least_distance, 0.05) << r.BriefReport(world);
}

/// Exact derivatives against central differences, the step sequence frozen, at three random p3.
void ExpectDerivativesMatchCentralDifferences(const StabilisationOptions& options) {
  const Scenario& s = Reference();
  StabilisationProblem problem(s, HandMadeStart(GraspConfiguration(), GraspRates(), 4.0), options);
  std::mt19937_64 rng(20240611);
  for (int trial = 0; trial < 3; ++trial) {
    const VectorXd x = RandomP3(problem, rng, 0.15);
    ASSERT_TRUE(problem.FreezeStepSequence(x));
    NlpEvaluation exact;
    ASSERT_TRUE(problem.Evaluate(x, true, &exact));
    const int n = problem.num_variables(), m = problem.num_constraints();
    Eigen::MatrixXd jac_fd(m, n);
    VectorXd grad_fd(n);
    const double h = 1e-6;
    for (int j = 0; j < n; ++j) {
      NlpEvaluation plus, minus;
      VectorXd xp = x, xm = x;
      xp(j) += h;
      xm(j) -= h;
      ASSERT_TRUE(problem.Evaluate(xp, false, &plus));
      ASSERT_TRUE(problem.Evaluate(xm, false, &minus));
      jac_fd.col(j) = (plus.g - minus.g) / (2 * h);
      grad_fd(j) = (plus.f - minus.f) / (2 * h);
    }
    for (int i = 0; i < m; ++i) {
      const double scale = 1.0 + exact.jac_g.row(i).cwiseAbs().maxCoeff();
      for (int j = 0; j < n; ++j)
        ASSERT_NEAR(exact.jac_g(i, j), jac_fd(i, j), 1e-6 * scale)
            << problem.ConstraintName(i) << ", variable " << j << ", trial " << trial;
    }
    const double gscale = 1.0 + exact.grad_f.cwiseAbs().maxCoeff();
    for (int j = 0; j < n; ++j) EXPECT_NEAR(exact.grad_f(j), grad_fd(j), 1e-6 * gscale) << "variable " << j;
    EXPECT_GT(exact.grad_f.norm(), 0.0);
    problem.UnfreezeStepSequence();
  }
}

TEST(Stabilisation, ExactDerivativesMatchCentralDifferences) {
  StabilisationOptions per_point;
  per_point.distance_aggregation = 0.0;
  ExpectDerivativesMatchCentralDifferences(per_point);
}

// Aggregated distance rows (StabilisationOptions::distance_aggregation) with a 1 m buffer, so that
// most pairs have terms at most via points.
TEST(Stabilisation, AggregatedDistanceDerivativesMatchCentralDifferences) {
  StabilisationOptions aggregated;
  aggregated.distance_aggregation = 1.0;
  ExpectDerivativesMatchCentralDifferences(aggregated);
}

// Every aggregated row against the sum formed here from the per-point rows of the same problem
// without aggregation; every other row unchanged.
TEST(Stabilisation, AggregatedDistanceRowsAreTheSumsOfThePerPointRows) {
  const Scenario& s = Reference();
  const StabilisationStart start = HandMadeStart(GraspConfiguration(), GraspRates(), 4.0);
  StabilisationOptions per_point, aggregated;
  per_point.distance_aggregation = 0.0;
  const double buffer = 0.5;
  aggregated.distance_aggregation = buffer;
  StabilisationProblem a(s, start, per_point), b(s, start, aggregated);
  const int pairs = static_cast<int>(a.pairs().size()), via = static_cast<int>(a.via_times().size()) - 1;
  ASSERT_EQ(a.num_constraints() - b.num_constraints(), (via - 1) * pairs);
  std::mt19937_64 rng(7);
  const VectorXd x = RandomP3(a, rng, 0.15);
  NlpEvaluation ea, eb;
  ASSERT_TRUE(a.Evaluate(x, false, &ea));
  ASSERT_TRUE(b.Evaluate(x, false, &eb));
  VectorXd al, au;
  a.ConstraintBounds(&al, &au);
  // "stabilisation_signed_distance[via k](A, B)" -> "stabilisation_signed_distance_aggregate(A, B)".
  const std::string per_point_prefix = "stabilisation_signed_distance[via ";
  std::map<std::string, double> expected, others_a;
  for (int i = 0; i < a.num_constraints(); ++i) {
    const std::string name = a.ConstraintName(i);
    if (name.rfind(per_point_prefix, 0) != 0) {
      others_a[name] = ea.g(i);
      continue;
    }
    const double excess = std::max(0.0, (al(i) + buffer - ea.g(i)) / buffer);
    expected["stabilisation_signed_distance_aggregate" + name.substr(name.find(']') + 1)] += excess * excess;
  }
  const testing::AggregatedRows rows = testing::CompareAggregatedRows(b, eb, expected);
  EXPECT_EQ(rows.compared, pairs);
  EXPECT_GT(rows.active, 0) << "no pair within the buffer: the comparison would be vacuous";
  EXPECT_EQ(others_a, rows.others) << "every other row is unchanged";
  EXPECT_EQ(a.last_diagnostics().min_signed_distance, b.last_diagnostics().min_signed_distance);
}

TEST(Stabilisation, EndsAtRestAtThetaTwoPlus) {
  const Scenario& s = Reference();
  const StabilisationStart start = HandMadeStart(GraspConfiguration(), GraspRates(), 4.0);
  StabilisationProblem problem(s, start);
  std::mt19937_64 rng(7);
  for (const VectorXd& p3 : {problem.InitialGuess(), RandomP3(problem, rng, 0.2)}) {
    StabilisationSimulationOptions options;
    options.cross_check = false;
    const StabilisationTrajectory traj = SimulateStabilisation(s, start, p3, options);
    ASSERT_GE(traj.samples.size(), 1001u);  // >= 100 Hz over 10 s
    const StabilisationSample &first = traj.samples.front(), &last = traj.samples.back();
    EXPECT_NEAR(first.t, start.t_grasp, 1e-12);
    EXPECT_NEAR(last.t, start.t_grasp + s.phases.stabilisation, 1e-9);
    EXPECT_LT((first.q - start.theta).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((first.qd - start.theta_dot).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((last.q - start.theta_end).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(last.qd.cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(last.qdd.cwiseAbs().maxCoeff(), 1e-10);
    // The grasp holds: the held grasp frame stays on the tool frame.
    for (const StabilisationSample& smp : traj.samples) {
      ASSERT_LT((smp.X_OE.p - smp.X_OG.p).norm(), 1e-9);
      ASSERT_LT(LogSO3(smp.X_OE.R.transpose() * smp.X_OG.R).norm(), 1e-9);
    }
  }
}

TEST(Stabilisation, ConservesTheCompoundsMomentumAlongAnIndependentSimulation) {
  namespace odeint = boost::numeric::odeint;
  const Scenario& s = Reference();
  const StabilisationStart start = HandMadeStart(GraspConfiguration(), GraspRates(), 4.0);
  StabilisationProblem problem(s, start);
  std::mt19937_64 rng(11);
  const VectorXd p3 = RandomP3(problem, rng, 0.2);
  const Posed X_BT = IndependentX_BT(s, start);

  // The expected momentum: the Servicer has none before the grasp, the Target spins about its fixed
  // centre of mass.
  const Matrix3d I_O = start.X_OT.R * s.target.inertia.inertia_com * start.X_OT.R.transpose();
  Vector6d h_expected;
  h_expected << I_O * start.omega_T_O, Vector3d::Zero();
  ASSERT_GT(h_expected.norm(), 1.0);
  EXPECT_LT((problem.compound().h_O - h_expected).norm(), 1e-12 * h_expected.norm());

  // Initial base twist with that momentum, solved from the independent (affine) momentum map.
  const Posed X_OB0 = PoseOfState<double>(start.base);
  const Vector6d h_zero = IndependentMomentum(s, X_BT, X_OB0, start.theta, Vector6d::Zero(), start.theta_dot);
  Matrix6d M;
  for (int i = 0; i < 6; ++i)
    M.col(i) = IndependentMomentum(s, X_BT, X_OB0, start.theta, Vector6d::Unit(i), start.theta_dot) - h_zero;
  const Vector6d V_B0 = M.fullPivLu().solve(h_expected - h_zero);

  // Second-order simulation of the compound (robot with the Target as a payload, built here).
  const MultibodyModel compound = s.robot.WithPayload(HoldingBody(s), s.target.inertia, X_BT);
  const JointSplineLayout layout = JointSplineLayout::Stabilisation(StabilisationLayoutSpec{
      s.phases.stabilisation, start.theta, start.theta_dot, start.theta_end, 2, 4, 7});
  MultibodyData<double> data(compound);
  JointSample<double> js;
  Eigen::MatrixXd derivs(7, 4);
  auto joints = [&](double t) {
    layout.Evaluate(p3, std::min(std::max(t - start.t_grasp, 0.0), s.phases.stabilisation), derivs);
    js.q = derivs.col(0);
    js.qd = derivs.col(1);
    js.qdd = derivs.col(2);
  };
  using State = Eigen::Matrix<double, 13, 1>;
  auto rhs = [&](const State& x, State& dx, double t) {
    joints(t);
    const Vector6d V = x.tail<6>();
    const Posed X = PoseOfState<double>(BaseStated(x.head<7>()));
    dx.head<3>() = X.R * V.tail<3>();
    dx.segment<4>(3) = QuatDerivative<double>(Eigen::Vector4d(x.segment<4>(3)), Vector3d(V.head<3>()));
    dx.tail<6>() = FloatingBaseInverseDynamics(compound, data, js.q, V, js.qd, js.qdd).A_B;
  };
  StabilisationSimulationOptions options;
  const StabilisationTrajectory traj = SimulateStabilisation(s, start, p3, options);
  std::vector<double> times;
  for (const StabilisationSample& smp : traj.samples) times.push_back(smp.t);
  State x;
  x << start.base, V_B0;
  double drift = 0.0, gap = 0.0;
  size_t k = 0;
  using Stepper = odeint::runge_kutta_dopri5<State, double, State, double, odeint::vector_space_algebra>;
  odeint::integrate_times(odeint::make_controlled(1e-9, 1e-9, Stepper()), rhs, x, times.begin(), times.end(), 1e-3,
                          [&](const State& y, double t) {
                            joints(t);
                            const Posed X = PoseOfState<double>(BaseStated(y.head<7>()));
                            const Vector6d h = IndependentMomentum(s, X_BT, X, js.q, Vector6d(y.tail<6>()), js.qd);
                            drift = std::max(drift, (h - h_expected).norm() / h_expected.norm());
                            const Posed Y = PoseOfState<double>(traj.samples[k++].base);
                            gap = std::max({gap, (X.p - Y.p).norm(), LogSO3(X.R * Y.R.transpose()).norm()});
                          });
  ASSERT_EQ(k, times.size());
  std::cout << "independent second-order route: momentum drift " << drift << ", gap to the first-order route " << gap
            << "; phase cross-check drift " << traj.momentum_drift << "\n";
  EXPECT_LE(drift, 1e-8);
  // The momentum-based first-order route (what the optimizer and the validator use) follows the same
  // motion; and the phase's own cross-check agrees.
  EXPECT_LE(gap, 1e-6);
  EXPECT_TRUE(traj.cross_checked);
  EXPECT_LE(traj.momentum_drift, 1e-8);
  // The compound really moves (the check is not vacuous): the base turns by more than a degree.
  const Posed X_first = PoseOfState<double>(traj.samples.front().base), X_last = PoseOfState<double>(traj.samples.back().base);
  EXPECT_GT(LogSO3(X_first.R.transpose() * X_last.R).norm(), 1.0 * kDeg);
}

TEST(Stabilisation, GripperWrenchIsTheRateOfTheTargetsMomentum) {
  const Scenario& s = Reference();
  const StabilisationStart start = HandMadeStart(GraspConfiguration(), GraspRates(), 4.0);
  StabilisationProblem problem(s, start);
  std::mt19937_64 rng(13);
  const VectorXd p3 = RandomP3(problem, rng, 0.2);
  StabilisationSimulationOptions options;
  options.rate_hz = 1000.0;
  options.cross_check = false;
  options.integrator.abs_tolerance = options.integrator.rel_tolerance = 1e-11;
  const StabilisationTrajectory traj = SimulateStabilisation(s, start, p3, options);
  const Posed X_BT = IndependentX_BT(s, start);
  // The Target's momentum alone: total (independent) minus the robot's.
  auto target_momentum = [&](const StabilisationSample& smp) {
    const Posed X_OB = PoseOfState<double>(smp.base);
    const Vector6d total = IndependentMomentum(s, X_BT, X_OB, smp.q, smp.V_B, smp.qd);
    MultibodyData<double> data(s.robot);
    CompositeInertia(s.robot, data, smp.q);
    return Vector6d(total - X_OB.ApplyForce(SpatialMomentumInBase(data, smp.V_B, smp.qd)));
  };
  double worst = 0.0, largest = 0.0;
  for (size_t i = 1; i + 1 < traj.samples.size(); i += 97) {
    const StabilisationSample &a = traj.samples[i - 1], &c = traj.samples[i], &b = traj.samples[i + 1];
    const Vector6d rate = (target_momentum(b) - target_momentum(a)) / (b.t - a.t);
    Vector6d W_E;
    W_E << c.torque_E, c.force_E;
    const Vector6d W_O = c.X_OE.ApplyForce(W_E);  // about O's origin, O axes, like the momentum
    worst = std::max(worst, (rate - W_O).norm());
    largest = std::max(largest, W_O.norm());
  }
  std::cout << "wrench vs momentum rate: worst difference " << worst << " of largest " << largest << "\n";
  ASSERT_GT(largest, 1e-2);
  EXPECT_LE(worst, 1e-4 * largest);
}

TEST(Stabilisation, GripperWrenchOfAMotionAtRestIsZero) {
  const Scenario& s = Reference();
  const VectorXd q0 = GraspConfiguration();
  StabilisationStart start = HandMadeStart(q0, VectorXd::Zero(7), 0.0);
  start.theta_end = q0;
  StabilisationProblem problem(s, start);
  const VectorXd p3 = problem.InitialGuess();
  for (int j = 0; j < 7; ++j)
    for (int i = 0; i < problem.layout().num_params_per_joint(); ++i)
      ASSERT_DOUBLE_EQ(p3(problem.layout().ParameterOffset(j) + i), q0(j));
  StabilisationSimulationOptions options;
  options.cross_check = false;
  const StabilisationTrajectory traj = SimulateStabilisation(s, start, p3, options);
  for (const StabilisationSample& smp : traj.samples) {
    ASSERT_LT(smp.force_E.norm(), 1e-12);
    ASSERT_LT(smp.torque_E.norm(), 1e-12);
    ASSERT_LT(smp.tau.norm(), 1e-12);
  }
  NlpEvaluation eval;
  ASSERT_TRUE(problem.Evaluate(p3, true, &eval));
  EXPECT_LT(eval.f, 1e-20);
  for (int i = 0; i < problem.num_constraints(); ++i)
    if (problem.ConstraintName(i).rfind("gripper_", 0) == 0) {
      EXPECT_LT(eval.g(i), 1e-20) << problem.ConstraintName(i);
    }
}

TEST(Stabilisation, BadInputThrows) {
  const Scenario& s = Reference();
  const StabilisationStart good = HandMadeStart(GraspConfiguration(), GraspRates(), 4.0);
  StabilisationStart short_theta = good;
  short_theta.theta.conservativeResize(6);
  EXPECT_THROW(StabilisationProblem(s, short_theta), std::invalid_argument);
  StabilisationStart long_end = good;
  long_end.theta_end.conservativeResize(8);
  long_end.theta_end(7) = 0.0;
  EXPECT_THROW(StabilisationProblem(s, long_end), std::invalid_argument);
  StabilisationStart nan_rate = good;
  nan_rate.theta_dot(2) = NAN;
  EXPECT_THROW(StabilisationProblem(s, nan_rate), std::invalid_argument);
  StabilisationStart bad_base = good;
  bad_base.base(3) = 2.0;
  EXPECT_THROW(MakeCompoundSystem(s, bad_base), std::invalid_argument);

  StabilisationProblem problem(s, good);
  NlpEvaluation eval;
  EXPECT_THROW(problem.Evaluate(VectorXd::Zero(13), false, &eval), std::invalid_argument);
  EXPECT_THROW(problem.FreezeStepSequence(VectorXd::Zero(15)), std::invalid_argument);
  EXPECT_THROW(SimulateStabilisation(s, good, VectorXd::Zero(13)), std::invalid_argument);
  EXPECT_THROW(SolveStabilisation(s, good, StabilisationOptions(), SolverOptions(), VectorXd::Zero(3)),
               std::invalid_argument);
  StabilisationOptions bad_quadrature;
  bad_quadrature.quadrature_points = 9;
  EXPECT_THROW(StabilisationProblem(s, good, bad_quadrature), std::invalid_argument);
  for (double buffer : {-0.01, 1.5, static_cast<double>(NAN)}) {
    StabilisationOptions bad_buffer;
    bad_buffer.distance_aggregation = buffer;
    EXPECT_THROW(StabilisationProblem(s, good, bad_buffer), std::invalid_argument) << buffer;
  }
}

TEST(Stabilisation, EndOutsideTheJointRangeIsInfeasibleWithoutASolve) {
  // A tracking extension that runs a joint past its limit gives a theta_2+ no p3 can reach.
  const Scenario& s = Reference();
  StabilisationStart start = HandMadeStart(GraspConfiguration(), GraspRates(), 4.0);
  start.theta_end(0) = s.robot.UpperLimits()(0) + 0.1;
  const StabilisationSolveResult r = SolveStabilisation(s, start, StabilisationOptions(), SolverOptions());
  EXPECT_EQ(r.solve.status, SolveStatus::kInfeasible);
  EXPECT_EQ(r.solve.iterations, 0);
  EXPECT_NE(r.solve.message.find("theta_2+"), std::string::npos) << r.solve.message;
  EXPECT_EQ(r.p3.size(), 14);
  EXPECT_TRUE(StabilisationProblem(s, HandMadeStart(GraspConfiguration(), GraspRates(), 4.0)).FixedDataIssue().empty());
}

TEST(Stabilisation, SolvedStabilisationPassesTheValidator) {
  const Scenario& s = Reference();
  const StabilisationStart start = HandMadeStart(GraspConfiguration(), GraspRates(), 4.0);
  const auto t_begin = std::chrono::steady_clock::now();
  const StabilisationSolveResult r =
      SolveStabilisation(s, start, StabilisationOptions(), SolverOptions::TableGeneration());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  std::cout << "stabilisation solve: " << r.solve.BriefReport() << " (" << seconds << " s wall)\n";
  ASSERT_TRUE(Converged(r.solve.status)) << r.solve.BriefReport();
  const StabilisationTrajectory traj = SimulateStabilisation(s, start, r.p3);
  const StabilisationReport report = ValidateStabilisation(s, traj);
  EXPECT_TRUE(report.ok) << report.BriefReport();
  std::cout << report.BriefReport() << "\n";
  // The optimizer's wrench at its via points agrees with the dense re-simulation's there.
  StabilisationProblem problem(s, start);
  NlpEvaluation eval;
  ASSERT_TRUE(problem.Evaluate(r.p3, false, &eval));
  EXPECT_NEAR(problem.last_diagnostics().gamma_energy, r.diagnostics.gamma_energy, 1e-12 * (1 + r.diagnostics.gamma_energy));
  double dense_max_force = 0.0;
  for (double t : problem.via_times())
    for (const StabilisationSample& smp : traj.samples)
      if (std::abs(smp.t - t) < 1e-9) dense_max_force = std::max(dense_max_force, smp.force_E.norm());
  EXPECT_NEAR(problem.last_diagnostics().max_force, dense_max_force, 1e-5 * (1.0 + dense_max_force));
}

}  // namespace
}  // namespace spingrasp
