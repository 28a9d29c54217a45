// The stabilisation phase: start state, solve, dense re-simulation with its cross-check, validation.
#include "planner/problem/stabilisation_phase.h"

#include "planner/dynamics/angles.h"
#include "planner/problem/sample_times.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <boost/numeric/odeint.hpp>
#include <boost/numeric/odeint/external/eigen/eigen.hpp>

#include "planner/collision/collision_world.h"
#include "planner/dynamics/numerical_failure.h"
#include "planner/problem/spline_trajectory.h"

namespace spingrasp {

namespace {

}  // namespace

StabilisationStart MakeStabilisationStart(const Scenario& scenario, const TargetMotion& target,
                                          const Eigen::VectorXd& theta_grasp, const Eigen::VectorXd& theta_dot_grasp,
                                          const BaseStated& base_grasp, const Eigen::VectorXd& theta_2plus) {
  StabilisationStart s;
  s.t_grasp = scenario.phases.GraspTime();
  s.theta = theta_grasp;
  s.theta_dot = theta_dot_grasp;
  s.base = base_grasp;
  s.X_OT = target.BodyPose(s.t_grasp);
  s.omega_T_O = target.AngularVelocity_O();
  s.v_T_O.setZero();  // flat spin about the fixed centre of mass
  s.theta_end = theta_2plus;
  s.Check(scenario.robot.num_joints());
  return s;
}

StabilisationSolveResult SolveStabilisation(const Scenario& scenario, const StabilisationStart& start,
                                            const StabilisationOptions& options, const SolverOptions& solver,
                                            const Eigen::VectorXd& guess) {
  StabilisationProblem problem(scenario, start, options);
  PrimalDual x0;
  if (guess.size() == 0) {
    x0.x = problem.InitialGuess();
  } else {
    if (guess.size() != problem.num_variables())
      throw std::invalid_argument("SolveStabilisation: guess has " + std::to_string(guess.size()) + " values, expected " +
                                  std::to_string(problem.num_variables()));
    Eigen::VectorXd lo, hi;
    problem.VariableBounds(&lo, &hi);
    x0.x = guess.cwiseMax(lo).cwiseMin(hi);
  }
  StabilisationSolveResult r;
  const std::string issue = problem.FixedDataIssue();
  if (!issue.empty()) {
    r.solve.status = SolveStatus::kInfeasible;
    r.solve.message = "stabilisation infeasible from its fixed data: " + issue;
    r.solve.solution.x = x0.x;
    r.p3 = x0.x;
    return r;
  }
  SolverOptions o = solver;
  o.lbfgs_memory = std::max(o.lbfgs_memory, problem.num_variables());
  r.solve = SolveNlp(problem, x0, o);
  r.p3 = r.solve.solution.x;
  if (r.p3.size() == problem.num_variables()) {
    NlpEvaluation eval;
    if (problem.Evaluate(r.p3, false, &eval)) r.diagnostics = problem.last_diagnostics();
  }
  return r;
}

StabilisationTrajectory SimulateStabilisation(const Scenario& scenario, const StabilisationStart& start,
                                              const Eigen::VectorXd& p3, const StabilisationSimulationOptions& options) {
  if (!(options.rate_hz >= 1.0)) throw std::invalid_argument("SimulateStabilisation: rate_hz must be >= 1");
  std::string why;
  if (!options.integrator.IsValid(&why)) throw std::invalid_argument("SimulateStabilisation: " + why);
  const MultibodyModel& robot = scenario.robot;
  const int n = robot.num_joints();
  start.Check(n);
  const JointSplineLayout layout = JointSplineLayout::Stabilisation(StabilisationLayoutSpec{
      scenario.phases.stabilisation, start.theta, start.theta_dot, start.theta_end, options.interior_points,
      options.degree, n});
  if (p3.size() != layout.num_params())
    throw std::invalid_argument("SimulateStabilisation: p3 has " + std::to_string(p3.size()) + " values, expected " +
                                std::to_string(layout.num_params()) + " (" + std::to_string(n) + " joints x " +
                                std::to_string(layout.num_params_per_joint()) + ")");
  const CompoundSystem sys = MakeCompoundSystem(scenario, start);
  const MultibodyModel& model = sys.model;
  StabilisationTrajectory out;
  out.pairs = StabilisationPairs(scenario);
  const CollisionWorld world(robot, scenario.collision_bodies, out.pairs);
  for (int k = 0; k < world.num_pairs(); ++k) out.pair_names.push_back(world.pair_name(k));
  out.h_O = sys.h_O;
  out.theta_end = start.theta_end;

  const double t0 = start.t_grasp, t1 = t0 + scenario.phases.stabilisation;
  SplineTrajectory traj(layout, p3, t0);
  const std::vector<double> times = SampleTimes(t0, t1, options.rate_hz);
  const BaseMotionResult base = IntegrateBaseMotion(model, traj.AsFunction(), start.base, sys.h_O, t0, t1, times,
                                                    SampleMode::kDenseOutput, options.integrator);
  out.steps = static_cast<int>(base.step_times.size()) - 1;

  MultibodyData<double> data(model);
  JointSample<double> js;
  SignedDistanceRequest request;
  request.cull_above_least = !options.every_pair_distance;
  SignedDistanceResult dist;
  for (size_t i = 0; i < times.size(); ++i) {
    StabilisationSample s;
    s.t = times[i];
    s.base = base.samples[i];
    traj.Sample(s.t, js);
    s.q = js.q;
    s.qd = js.qd;
    s.qdd = js.qdd;
    const Posed X_OB = PoseOfState<double>(s.base);
    ForwardKinematics(model, data, X_OB, s.q);
    s.X_OE = FramePose(model, data, scenario.gripper.tool_frame);
    s.X_OT = data.X_O[sys.body] * sys.X_BT;
    s.X_OG = s.X_OT * scenario.target.X_TG;
    ComputeSignedDistances(world, model, data, s.X_OT, request, &dist);
    s.least_distance = dist.least_distance;
    s.least_pair = dist.least_pair;
    s.pair_distances.clear();
    for (const PairSignedDistance& d : dist.pairs) s.pair_distances.push_back(d.evaluated ? d.distance : INFINITY);
    const CompoundInstant<double> c = CompoundDynamics<double>(sys, data, js, X_OB, sys.h_O);
    s.V_B = c.V_B;
    s.tau = c.tau;
    s.force_E = c.force_E;
    s.torque_E = c.torque_E;
    out.samples.push_back(s);
  }
  if (!options.cross_check) return out;

  // Second-order route: the base twist is a state, its rate the floating-base inverse dynamics'
  // acceleration; momentum enters only through the initial twist.
  namespace odeint = boost::numeric::odeint;
  using State = Eigen::Matrix<double, 13, 1>;
  auto rhs = [&](const State& x, State& dx, double t) {
    traj.Sample(t, js);
    const Vector6d V = x.tail<6>();
    const auto id = FloatingBaseInverseDynamics(model, data, js.q, V, js.qd, js.qdd);
    const Posed X = PoseOfState<double>(BaseStated(x.head<7>()));
    dx.head<3>() = X.R * V.tail<3>();
    dx.segment<4>(3) = QuatDerivative<double>(Eigen::Vector4d(x.segment<4>(3)), Vector3d(V.head<3>()));
    dx.tail<6>() = id.A_B;
  };
  State x;
  x << start.base, out.samples.front().V_B;
  traj.Sample(t0, js);
  CompositeInertia(model, data, js.q);
  const double scale = sys.h_O.norm() + (data.H_bm * js.qd).norm();
  using Stepper = odeint::runge_kutta_dopri5<State, double, State, double, odeint::vector_space_algebra>;
  size_t index = 0;
  // A controlled stepper steps to every sample time: no dense-output interpolation error in V_B. A
  // step limit between samples ends a stiff or non-finite system with an error, not a hang.
  constexpr int kMaxStepsBetweenSamples = 100000;
  try {
    odeint::integrate_times(odeint::make_controlled(options.integrator.abs_tolerance, options.integrator.rel_tolerance,
                                                    Stepper()),
                            rhs, x, times.begin(), times.end(), options.integrator.initial_step,
                            [&](const State& s, double t) {
                              traj.Sample(t, js);
                              const Posed X = PoseOfState<double>(BaseStated(s.head<7>()));
                              CompositeInertia(model, data, js.q);
                              const Vector6d h = X.ApplyForce(SpatialMomentumInBase(data, Vector6d(s.tail<6>()), js.qd));
                              if (scale > 0.0) out.momentum_drift = std::max(out.momentum_drift, (h - sys.h_O).norm() / scale);
                              const Posed Y = PoseOfState<double>(out.samples[index].base);
                              out.route_gap_position = std::max(out.route_gap_position, (X.p - Y.p).norm());
                              out.route_gap_angle = std::max(out.route_gap_angle, LogSO3(X.R * Y.R.transpose()).norm());
                              ++index;
                            },
                            odeint::max_step_checker(kMaxStepsBetweenSamples));
  } catch (const odeint::odeint_error&) {
    throw NumericalFailure("SimulateStabilisation (cross-check): step limit reached: more than " +
                                std::to_string(kMaxStepsBetweenSamples) + " Dormand-Prince steps between two samples after t = " +
                                std::to_string(index > 0 ? times[index - 1] : times.front()) +
                                " s (the compound's dynamics are too stiff or not finite)");
  }
  out.cross_checked = index == times.size();
  return out;
}

StabilisationReport ValidateStabilisation(const Scenario& scenario, const StabilisationTrajectory& trajectory,
                                          const StabilisationTolerances& tol) {
  StabilisationReport r;
  if (trajectory.samples.empty()) {
    r.violations.push_back("no stabilisation samples");
    r.fired.insert(CheckKind::kMissingSample);
    r.worst_violation = INFINITY;
    return r;
  }
  const MultibodyModel& robot = scenario.robot;
  const Eigen::VectorXd lo = robot.LowerLimits(), hi = robot.UpperLimits();
  const Eigen::VectorXd mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  const Eigen::VectorXd vmax = robot.VelocityLimits().cwiseMin(scenario.tolerances.joint_speed_limit);
  const double fraction = scenario.tolerances.stabilisation_range_fraction;
  bool ok = true;
  r.least_distance = INFINITY;
  auto violate = [&](CheckKind kind, double amount, const std::string& what) {
    ok = false;
    r.fired.insert(kind);
    r.worst_violation = std::max(r.worst_violation, amount);
    if (r.violations.size() < 8) r.violations.push_back(what);
  };
  for (const StabilisationSample& s : trajectory.samples) {
    for (int j = 0; j < s.q.size(); ++j) {
      const double excess = std::abs(s.q(j) - mid(j)) - fraction * half(j);
      if (excess > tol.position_limit) {
        std::ostringstream o;
        o << "t=" << s.t << " s: joint " << j + 1 << " at " << s.q(j) * kRadToDeg << " deg exceeds " << fraction * 100
          << "% of its range by " << excess * kRadToDeg << " deg";
        violate(CheckKind::kJointPosition, excess, o.str());
      }
      r.max_joint_speed = std::max(r.max_joint_speed, std::abs(s.qd(j)));
      const double over = std::abs(s.qd(j)) - vmax(j);
      if (over > tol.speed) {
        std::ostringstream o;
        o << "t=" << s.t << " s: joint " << j + 1 << " speed " << std::abs(s.qd(j)) << " rad/s exceeds " << vmax(j);
        violate(CheckKind::kJointSpeed, over, o.str());
      }
    }
    if (s.least_pair >= 0 && s.least_distance < r.least_distance) {
      r.least_distance = s.least_distance;
      r.least_distance_pair = trajectory.pair_names[s.least_pair];
    }
    // Every pair against its own margin (a record without per-pair distances: its nearest pair).
    auto check_pair = [&](int c, double distance) {
      const CollisionPair& pair = trajectory.pairs[c];
      if (pair.margin - distance > tol.distance) {
        std::ostringstream o;
        o << "t=" << s.t << " s: signed distance " << distance << " m of the held Target pair "
          << trajectory.pair_names[c] << " is below the margin " << pair.margin;
        violate(CheckKind::kDistance, pair.margin - distance, o.str());
      }
    };
    if (s.pair_distances.size() == trajectory.pairs.size()) {
      for (size_t c = 0; c < s.pair_distances.size(); ++c) check_pair(static_cast<int>(c), s.pair_distances[c]);
    } else if (s.least_pair >= 0) {
      check_pair(s.least_pair, s.least_distance);
    }
    const double f = s.force_E.norm(), m = s.torque_E.norm();
    r.max_force = std::max(r.max_force, f);
    r.max_torque = std::max(r.max_torque, m);
    if (f > scenario.gripper.max_force * (1.0 + tol.wrench)) {
      std::ostringstream o;
      o << "t=" << s.t << " s: gripper force " << f << " N exceeds " << scenario.gripper.max_force;
      violate(CheckKind::kGripperWrench, f / scenario.gripper.max_force - 1.0, o.str());
    }
    if (m > scenario.gripper.max_torque * (1.0 + tol.wrench)) {
      std::ostringstream o;
      o << "t=" << s.t << " s: gripper torque " << m << " N m exceeds " << scenario.gripper.max_torque;
      violate(CheckKind::kGripperWrench, m / scenario.gripper.max_torque - 1.0, o.str());
    }
  }
  const StabilisationSample& last = trajectory.samples.back();
  r.end_speed = last.qd.cwiseAbs().maxCoeff();
  r.end_position_error = trajectory.theta_end.size() == last.q.size() ? (last.q - trajectory.theta_end).cwiseAbs().maxCoeff()
                                                                       : INFINITY;
  if (r.end_speed > tol.end_speed) violate(CheckKind::kRest, r.end_speed, "joints not at rest at the end: " + std::to_string(r.end_speed) + " rad/s");
  if (r.end_position_error > tol.end_position)
    violate(CheckKind::kRest, r.end_position_error, "end configuration off theta_2+ by " + std::to_string(r.end_position_error) + " rad");
  r.momentum_drift = trajectory.momentum_drift;
  r.route_gap_position = trajectory.route_gap_position;
  r.route_gap_angle = trajectory.route_gap_angle;
  if (!trajectory.cross_checked) {
    violate(CheckKind::kMomentum, 0.0, "momentum cross-check not run");
  } else {
    if (r.momentum_drift > tol.momentum_drift)
      violate(CheckKind::kMomentum, r.momentum_drift, "compound momentum drifts by " + std::to_string(r.momentum_drift) + " (relative)");
    if (std::max(r.route_gap_position, r.route_gap_angle) > tol.route_gap)
      violate(CheckKind::kMomentum, std::max(r.route_gap_position, r.route_gap_angle),
              "base motion differs between the first- and second-order routes by " +
                  std::to_string(r.route_gap_position) + " m / " + std::to_string(r.route_gap_angle) + " rad");
  }
  r.ok = ok;
  return r;
}

std::string StabilisationReport::BriefReport() const {
  std::ostringstream o;
  o << "stabilisation " << (ok ? "ok" : "FAIL") << ": end speed " << end_speed << " rad/s, end error " << end_position_error
    << " rad, least distance " << least_distance << " m (" << least_distance_pair << "), max gripper force " << max_force
    << " N, torque " << max_torque << " N m, max speed " << max_joint_speed << " rad/s, momentum drift " << momentum_drift;
  if (!violations.empty()) o << "; first violation: " << violations.front();
  return o.str();
}

}  // namespace spingrasp
