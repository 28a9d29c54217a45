// The independent re-check: de Boor splines, second-order base dynamics and fixed-step RK4, distances
// by projections and support functions, its own constraint evaluation (independent_check.h says what
// is and is not shared with the dense validator).
#include "planner/validation/independent_check.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "planner/dynamics/algorithms.h"
#include "planner/validation/de_boor.h"
#include "planner/validation/support_distance.h"

namespace spingrasp {

namespace {

constexpr double kDegPerRad = 57.29577951308232;
using State13 = Eigen::Matrix<double, 13, 1>;

const char* PhaseName(Phase p) {
  return p == Phase::kApproach ? "approach" : p == Phase::kTracking ? "tracking" : "stabilisation";
}

// Sample times of [a, b] at `rate`, both ends included, evenly spaced (the sampled bounds are defined
// at this rate, so the grid is part of the check's definition).
std::vector<double> SampleTimes(double a, double b, double rate) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a) * rate - 1e-9)));
  std::vector<double> t(n + 1);
  for (int i = 0; i <= n; ++i) t[i] = a + (b - a) * i / n;
  return t;
}

// One classical RK4 step of dx/dt = f(t, x); the quaternion at quat_offset (w, x, y, z) renormalised.
template <typename State, typename F>
void Rk4Step(F&& f, double t, double h, Eigen::Index quat_offset, State& x) {
  const State k1 = f(t, x);
  const State k2 = f(t + 0.5 * h, State(x + 0.5 * h * k1));
  const State k3 = f(t + 0.5 * h, State(x + 0.5 * h * k2));
  const State k4 = f(t + h, State(x + h * k3));
  x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  x.template segment<4>(quat_offset).normalize();
}

template <typename State, typename F>
void Rk4Advance(F&& f, double ta, double tb, double max_step, Eigen::Index quat_offset, State& x) {
  const int m = std::max(1, static_cast<int>(std::ceil((tb - ta) / max_step - 1e-9)));
  const double h = (tb - ta) / m;
  for (int k = 0; k < m; ++k) Rk4Step(f, ta + k * h, h, quat_offset, x);
}

double AngleDegByAcos(const Vector3d& a, const Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * kDegPerRad;
}

double TurnDeg(const Matrix3d& R0, const Matrix3d& R) {
  return std::acos(std::clamp(0.5 * ((R0.transpose() * R).trace() - 1.0), -1.0, 1.0)) * kDegPerRad;
}

// A spline phase's joints by de Boor, from the layout's control points, starting at t_start.
struct DeBoorJoints {
  DeBoorJoints(const JointSplineLayout& layout, const Eigen::VectorXd& p, double t_start)
      : curve(layout.spline().degree(), layout.spline().duration(), layout.ControlPoints(p)), t0(t_start) {}
  void Sample(double t, JointSample<double>& s) const { curve.Evaluate(t - t0, &s.q, &s.qd, &s.qdd); }
  DeBoorCurve curve;
  double t0;
};

// Second-order base dynamics of `model` along the joint trajectory: [p (3), q_OB (4), V_B (6)].
struct SecondOrderBase {
  const MultibodyModel& model;
  MultibodyData<double>& data;
  const DeBoorJoints& joints;
  JointSample<double> js;
  State13 operator()(double t, const State13& x) {
    joints.Sample(t, js);
    const Vector6d V = x.tail<6>();
    const Vector6d A_B = FloatingBaseInverseDynamics(model, data, js.q, V, js.qd, js.qdd).A_B;
    const Matrix3d R = PoseOfState<double>(BaseStated(x.head<7>())).R;
    State13 dx;
    dx.head<3>() = R * V.tail<3>();
    dx.segment<4>(3) = QuatDerivative<double>(Eigen::Vector4d(x.segment<4>(3)), Vector3d(V.head<3>()));
    dx.tail<6>() = A_B;
    return dx;
  }
};

double BoundingRadius(const CollisionShape& s) {
  return s.kind == CollisionShape::Kind::kBox ? 0.5 * s.box_size.norm() : 0.5 * s.length + s.radius;
}

// Shape-frame poses of every collision body: robot bodies from the kinematics in `data`, Target
// bodies from X_OT.
std::vector<Posed> ShapePoses(const std::vector<CollisionBody>& bodies, const MultibodyData<double>& data,
                              const Posed& X_OT) {
  std::vector<Posed> out(bodies.size());
  for (size_t i = 0; i < bodies.size(); ++i)
    out[i] = (bodies[i].on_target ? X_OT : data.X_O[bodies[i].robot_body]) * bodies[i].X_BG;
  return out;
}

// Momentum drift of a route that does not impose momentum: fed the momentum in O and |H_bm qd|.
struct Drift {
  bool started = false;
  Vector6d h0 = Vector6d::Zero();
  double deviation = 0.0, arm = 0.0;
  void Add(const Vector6d& h, double arm_momentum) {
    if (!started) {
      h0 = h;
      started = true;
    }
    deviation = std::max(deviation, (h - h0).norm());
    arm = std::max(arm, arm_momentum);
  }
  double Relative() const {
    const double scale = h0.norm() + arm;
    return scale > 0.0 ? deviation / scale : deviation;
  }
};

// The constraint evaluation, fed sample by sample in time order.
class Checker {
 public:
  Checker(const Scenario& s, const IndependentCheckOptions& o, IndependentReport* r) : s_(s), o_(o), r_(*r) {
    r_.least_slack = INFINITY;
    r_.max_abs_torque = Eigen::VectorXd::Zero(s.robot.num_joints());
  }

  void Violate(Phase p, CheckKind kind, const std::string& text) {
    ok_[static_cast<int>(p)] = false;
    r_.fired.insert(FiredCheck{static_cast<int>(p), kind});
    if (counts_[kind]++ < 8) r_.violations.push_back(std::string(PhaseName(p)) + ": " + text);
  }

  // Joint range, speed, torque, the rate change from the previous sample (phase boundaries
  // included), Gamma_margin.
  void Joints(Phase p, double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& tau) {
    seen_[static_cast<int>(p)] = true;
    ++r_.samples;
    if (o_.record_joints) r_.joints.emplace_back(t, q);
    const double f = p == Phase::kApproach ? s_.tolerances.approach_range_fraction : s_.tolerances.stabilisation_range_fraction;
    if (worst_margin_.size() == 0) worst_margin_ = Eigen::VectorXd::Zero(q.size());
    for (int j = 0; j < q.size(); ++j) {
      const Body& b = s_.robot.body(j + 1);
      const double shrink = 0.5 * (1.0 - f) * (b.upper - b.lower);
      const double low = b.lower + shrink, high = b.upper - shrink;
      if (q(j) > high + o_.tolerances.position_limit || q(j) < low - o_.tolerances.position_limit) {
        std::ostringstream m;
        m << "t=" << t << " s: joint " << j + 1 << " at " << q(j) << " rad outside [" << low << ", " << high << "]";
        Violate(p, CheckKind::kJointPosition, m.str());
      }
      const double vmax = std::min(b.velocity_limit, s_.tolerances.joint_speed_limit);
      r_.max_joint_speed = std::max(r_.max_joint_speed, std::abs(qd(j)));
      if (std::abs(qd(j)) > vmax + o_.tolerances.speed) {
        std::ostringstream m;
        m << "t=" << t << " s: joint " << j + 1 << " speed " << qd(j) << " rad/s beyond " << vmax;
        Violate(p, CheckKind::kJointSpeed, m.str());
      }
      r_.max_abs_torque(j) = std::max(r_.max_abs_torque(j), std::abs(tau(j)));
      if (b.effort_limit > 0.0) {
        r_.max_torque_ratio = std::max(r_.max_torque_ratio, std::abs(tau(j)) / b.effort_limit);
        if (std::abs(tau(j)) > b.effort_limit + o_.tolerances.torque) {
          std::ostringstream m;
          m << "t=" << t << " s: joint " << j + 1 << " torque " << tau(j) << " N m beyond the effort limit " << b.effort_limit;
          Violate(p, CheckKind::kJointTorque, m.str());
        }
      }
      const double mid = 0.5 * (b.lower + b.upper), k_half = s_.tolerances.margin_k * 0.5 * (b.upper - b.lower);
      worst_margin_(j) = std::max({worst_margin_(j), q(j) - (mid + k_half), (mid - k_half) - q(j)});
    }
    if (has_prev_ && t > t_prev_ + 1e-9) {
      const bool boundary = p != phase_prev_;
      for (int j = 0; j < qd.size(); ++j) {
        const double step = std::abs(qd(j) - qd_prev_(j)), acc = step / (t - t_prev_);
        r_.max_joint_acceleration = std::max(r_.max_joint_acceleration, acc);
        if (boundary) r_.max_boundary_rate_jump = std::max(r_.max_boundary_rate_jump, step);
        if (acc > s_.tolerances.joint_acceleration_limit + o_.tolerances.acceleration) {
          std::ostringstream m;
          m << "t=" << t_prev_ << ".." << t << " s";
          if (boundary) m << " (" << PhaseName(phase_prev_) << "/" << PhaseName(p) << " boundary)";
          m << ": joint " << j + 1 << " acceleration " << acc << " rad/s^2 beyond " << s_.tolerances.joint_acceleration_limit;
          Violate(p, boundary ? CheckKind::kBoundaryRate : CheckKind::kJointAcceleration, m.str());
        }
      }
    }
    has_prev_ = true;
    t_prev_ = t;
    qd_prev_ = qd;
    phase_prev_ = p;
  }

  // Every pair (skip_grasp: not the grasp contact) against its own margin. A pair whose bounding
  // spheres are farther apart than its margin plus the least slack found so far can neither fail nor
  // set the least slack: its exact distance is not needed.
  void Distances(Phase p, double t, const std::vector<CollisionBody>& bodies, const std::vector<CollisionPair>& pairs,
                 const std::vector<Posed>& X, bool skip_grasp) {
    for (const CollisionPair& pair : pairs) {
      if (skip_grasp && pair.is_grasp_contact) continue;
      const double apart = (X[pair.a].p - X[pair.b].p).norm() - BoundingRadius(bodies[pair.a].shape) -
                           BoundingRadius(bodies[pair.b].shape);
      if (apart - pair.margin > std::max(r_.least_slack, 0.0) + 1e-9) continue;
      const SupportDistanceResult d = SupportDistance(bodies[pair.a].shape, X[pair.a], bodies[pair.b].shape, X[pair.b]);
      ++r_.distance_queries;
      if (!d.converged) {
        ++r_.distances_unconverged;
        r_.worst_distance_bound_gap = std::max(r_.worst_distance_bound_gap, d.bound_gap);
      }
      const double slack = d.distance - pair.margin;
      const std::string name = bodies[pair.a].name + "/" + bodies[pair.b].name;
      if (slack < r_.least_slack) {
        r_.least_slack = slack;
        r_.least_slack_pair = name;
      }
      if (slack < -o_.tolerances.distance) {
        std::ostringstream m;
        m << "t=" << t << " s: pair " << name << " at " << d.distance << " m, margin " << pair.margin;
        Violate(p, CheckKind::kDistance, m.str());
      }
    }
  }

  void BaseTurn(Phase p, double turn_deg) {
    r_.max_base_rotation_deg = std::max(r_.max_base_rotation_deg, turn_deg);
    const double budget = s_.tolerances.max_base_rotation_deg;
    if (budget > 0 && turn_deg > budget + o_.tolerances.base_rotation_deg && !turned_too_far_) {
      turned_too_far_ = true;  // one violation, in the phase where the budget is first exceeded
      std::ostringstream m;
      m << "base turned " << turn_deg << " deg, budget " << budget;
      Violate(p, CheckKind::kBaseTurn, m.str());
    }
  }

  void Finish() {
    r_.approach_ok = seen_[1] && ok_[1];
    r_.tracking_ok = seen_[2] && ok_[2];
    r_.stabilisation_ok = seen_[3] && ok_[3];
    r_.feasible = r_.approach_ok && r_.tracking_ok && (!r_.stabilisation_checked || r_.stabilisation_ok);
    r_.gamma_margin = worst_margin_.size() ? worst_margin_.cwiseMax(0.0).sum() : 0.0;
  }

 private:
  const Scenario& s_;
  const IndependentCheckOptions& o_;
  IndependentReport& r_;
  bool ok_[4] = {true, true, true, true}, seen_[4] = {false, false, false, false};
  std::map<CheckKind, int> counts_;
  bool has_prev_ = false, turned_too_far_ = false;
  double t_prev_ = 0.0;
  Eigen::VectorXd qd_prev_, worst_margin_;
  Phase phase_prev_ = Phase::kApproach;
};

// Phase 0: the Servicer translates from the Observation Point to the mating point over the
// manoeuvre's duration, arm at theta_in, attitude fixed; or, for a plan that waits wait_s at the
// Observation Point, it stays there that long. Its failures fail the approach.
void CheckPhaseZero(const Scenario& scenario, const TargetMotion& target, const Vector2d& mp, double wait_s,
                    Checker& check, IndependentReport& r) {
  ServicerManeuverSpec spec = scenario.servicer_maneuver;
  r.servicer_maneuver_planned = mp != spec.observation_point || wait_s > 0.0;
  // A wait is a manoeuvre from the Observation Point to itself over the wait.
  if (mp == spec.observation_point && wait_s > 0.0) spec.duration = wait_s;
  auto fail = [&](CheckKind kind, const std::string& text) {
    r.servicer_maneuver_ok = false;
    check.Violate(Phase::kApproach, kind, "servicer manoeuvre: " + text);
  };
  const bool inside = mp.allFinite() && mp(0) >= spec.lower(0) - 1e-9 && mp(0) <= spec.upper(0) + 1e-9 &&
                      mp(1) >= spec.lower(1) - 1e-9 && mp(1) <= spec.upper(1) + 1e-9;
  if (!inside) {
    std::ostringstream m;
    m << "mating point (" << mp(0) << ", " << mp(1) << ") m outside [" << spec.lower(0) << ", " << spec.upper(0)
      << "] x [" << spec.lower(1) << ", " << spec.upper(1) << "]";
    fail(CheckKind::kServicerBox, m.str());
    if (!mp.allFinite()) return;
  }
  // The peak speed from positions 1/20000 of the duration apart (the profile's peak, to 1e-8 of it).
  const Vector2d op = spec.observation_point;
  constexpr int kSpeedSamples = 20000;
  double peak = 0.0, previous = 0.0;
  for (int k = 1; k <= kSpeedSamples; ++k) {
    const double s = spec.Progress(static_cast<double>(k) / kSpeedSamples);
    peak = std::max(peak, std::abs(s - previous) * (mp - op).norm() * kSpeedSamples / spec.duration);
    previous = s;
  }
  r.servicer_peak_speed = peak;
  if (peak > spec.max_speed * (1 + 1e-6)) {
    std::ostringstream m;
    m << "peak speed " << peak << " m/s beyond " << spec.max_speed;
    fail(CheckKind::kServicerSpeed, m.str());
  }
  if (!r.servicer_maneuver_planned) return;
  // Every (robot body, Target body) at the validator's sampling bound: a distance changes no faster
  // than v = max_speed + |spin| r_T, so samples dt apart at >= margin + v dt / 2 prove >= margin.
  const int samples = std::max(2, static_cast<int>(std::ceil(spec.duration * spec.check_rate_hz)) + 1);
  const double dt = spec.duration / (samples - 1);
  const double v = spec.max_speed + std::abs(target.spin_rate()) * TargetReach(scenario);
  MultibodyData<double> data(scenario.robot);
  const std::vector<CollisionBody>& bodies = scenario.collision_bodies;
  r.servicer_least_margin = INFINITY;
  int reported = 0;
  for (int k = 0; k < samples; ++k) {
    const double u = static_cast<double>(k) / (samples - 1), t = scenario.phases.t0 - spec.duration + u * spec.duration;
    const Vector2d at = op + spec.Progress(u) * (mp - op);
    ForwardKinematics(scenario.robot, data, Posed(Matrix3d::Identity(), Vector3d(at(0), 0.0, at(1))), scenario.theta_in);
    const std::vector<Posed> X = ShapePoses(bodies, data, target.BodyPose(t));
    for (size_t i = 0; i < bodies.size(); ++i) {
      if (bodies[i].on_target) continue;
      for (size_t j = 0; j < bodies.size(); ++j) {
        if (!bodies[j].on_target) continue;
        double margin = 0.0;
        for (const CollisionPair& p : scenario.pairs)
          if ((p.a == static_cast<int>(i) && p.b == static_cast<int>(j)) || (p.a == static_cast<int>(j) && p.b == static_cast<int>(i)))
            margin = p.margin;
        const double required = margin + 0.5 * v * dt;
        const double apart = (X[i].p - X[j].p).norm() - BoundingRadius(bodies[i].shape) - BoundingRadius(bodies[j].shape);
        if (apart - required > std::max(r.servicer_least_margin, 0.0) + 1e-9) continue;
        const double d = SupportDistance(bodies[i].shape, X[i], bodies[j].shape, X[j]).distance;
        r.servicer_least_margin = std::min(r.servicer_least_margin, d - required);
        if (d < required && reported++ < 8) {
          std::ostringstream m;
          m << "t=" << t << " s: " << bodies[i].name << "/" << bodies[j].name << " at " << d << " m, below the "
            << required << " m the sampling needs";
          fail(CheckKind::kServicerDistance, m.str());
        } else if (d < required) {
          r.servicer_maneuver_ok = false;
        }
      }
    }
  }
}

}  // namespace

bool IndependentCheckOptions::IsValid(std::string* why) const {
  if (!(rate_hz >= 1.0)) {
    *why = "rate_hz must be >= 1, got " + std::to_string(rate_hz);
    return false;
  }
  if (!(step > 0.0) || !(step <= 1.0 / rate_hz)) {
    *why = "step must be in (0, 1 / rate_hz], got " + std::to_string(step);
    return false;
  }
  return true;
}

namespace {

// What the approach leaves to the tracking: the base state [p, q_OB, V_B], the joints and the tool.
struct ApproachEnd {
  State13 x;
  Eigen::VectorXd theta;
  Posed X_OE;
};

// The phases below are IndependentCheck's own steps, inlined into it as they were written there (the
// build contracts a * b + c into FMAs per function: out of line, their last bits would differ).
[[gnu::always_inline]] inline ApproachEnd CheckApproach(const Scenario& scenario, const ManeuverParameters& params,
                                                        const IndependentCheckOptions& options,
                                                        const JointSplineLayout& layout, const TargetMotion& target,
                                                        const Vector2d& mp, MultibodyData<double>& data, Checker& check,
                                                        IndependentReport& r) {
  const MultibodyModel& robot = scenario.robot;
  const std::vector<CollisionBody>& bodies = scenario.collision_bodies;
  const int tool = scenario.gripper.tool_frame;
  const double ang_tol = scenario.tolerances.pose_orientation_deg, pos_tol = scenario.tolerances.pose_position;
  // Spline joints, second-order base from rest at the mating point.
  ApproachEnd end;
  const double t0 = scenario.phases.t0, t1 = t0 + scenario.phases.approach;
  const DeBoorJoints joints1(layout, params.p1, t0);
  SecondOrderBase approach_rhs{robot, data, joints1, {}};
  State13& x = end.x;
  x.head<3>() = Vector3d(mp(0), 0.0, mp(1));
  x.segment<4>(3) << 1.0, 0.0, 0.0, 0.0;
  JointSample<double> js;
  joints1.Sample(t0, js);
  CompositeInertia(robot, data, js.q);
  x.tail<6>() = BaseTwistFromMomentum(data, js.qd, Vector6d::Zero());  // zero momentum before the grasp
  const Matrix3d R0 = Matrix3d::Identity();
  const std::vector<double> ta = SampleTimes(t0, t1, options.rate_hz);
  Posed& X_OE1 = end.X_OE;
  Drift drift1;
  for (size_t i = 0; i < ta.size(); ++i) {
    if (i > 0) Rk4Advance(approach_rhs, ta[i - 1], ta[i], options.step, 3, x);
    joints1.Sample(ta[i], js);
    const Posed X_OB = PoseOfState<double>(BaseStated(x.head<7>()));
    const Vector6d V = x.tail<6>();
    const Eigen::VectorXd tau = FloatingBaseInverseDynamics(robot, data, js.q, V, js.qd, js.qdd).tau;
    drift1.Add(X_OB.ApplyForce(SpatialMomentumInBase(data, V, js.qd)), (data.H_bm * js.qd).norm());
    check.Joints(Phase::kApproach, ta[i], js.q, js.qd, tau);
    check.BaseTurn(Phase::kApproach, TurnDeg(R0, X_OB.R));
    ForwardKinematics(robot, data, X_OB, js.q);
    check.Distances(Phase::kApproach, ta[i], bodies, scenario.pairs, ShapePoses(bodies, data, target.BodyPose(ta[i])), false);
    X_OE1 = FramePose(robot, data, tool);
  }
  r.momentum_drift_approach = drift1.Relative();
  if (r.momentum_drift_approach > options.stabilisation_tolerances.momentum_drift)
    check.Violate(Phase::kApproach, CheckKind::kMomentum,
                  "momentum drifts by " + std::to_string(r.momentum_drift_approach) + " (relative)");
  end.theta = js.q;
  {
    const Posed X_OG = target.GraspFramePose(t1);
    const Vector3d z_E = X_OE1.R.col(2);
    r.pregrasp_position_error = (X_OE1.p + scenario.gripper.d_pre * z_E - X_OG.p).norm();
    r.pregrasp_closing_deg = std::acos(std::clamp(std::abs(X_OE1.R.col(0).dot(X_OG.R.col(0))), 0.0, 1.0)) * kDegPerRad;
    r.pregrasp_cone_deg = AngleDegByAcos(z_E, X_OG.R.col(2));
    if (r.pregrasp_position_error > pos_tol)
      check.Violate(Phase::kApproach, CheckKind::kPreGraspPose,
                    "pre-grasp position error " + std::to_string(r.pregrasp_position_error) + " m");
    if (r.pregrasp_closing_deg > ang_tol)
      check.Violate(Phase::kApproach, CheckKind::kPreGraspPose,
                    "pre-grasp closing axis off by " + std::to_string(r.pregrasp_closing_deg) + " deg");
    if (r.pregrasp_cone_deg > scenario.gripper.approach_cone_deg + ang_tol)
      check.Violate(Phase::kApproach, CheckKind::kPreGraspPose,
                    "approach axis " + std::to_string(r.pregrasp_cone_deg) + " deg outside the cone");
  }
  return end;
}

// What the tracking leaves to the stabilisation: the state at the grasp and theta_2+.
struct GraspState {
  Eigen::VectorXd theta, theta_dot, theta_2plus;
  BaseStated base;
};

// Tracking from the approach's end; theta_2+ (the law run on past the grasp) when `with_extension`.
[[gnu::always_inline]] inline GraspState CheckTracking(const Scenario& scenario, const IndependentCheckOptions& options,
                                                       const TargetMotion& target, const ApproachEnd& approach,
                                                       bool with_extension, MultibodyData<double>& data, Checker& check,
                                                       IndependentReport& r) {
  const MultibodyModel& robot = scenario.robot;
  const int n = robot.num_joints();
  const std::vector<CollisionBody>& bodies = scenario.collision_bodies;
  const int tool = scenario.gripper.tool_frame;
  const double ang_tol = scenario.tolerances.pose_orientation_deg, pos_tol = scenario.tolerances.pose_position;
  const double t1 = scenario.phases.t0 + scenario.phases.approach;
  const Matrix3d R0 = Matrix3d::Identity();
  // The law's joint rates integrated with the base pose [q (n), p (3), q_OB (4)].
  const double t2 = t1 + scenario.phases.tracking, t_end = t2 + scenario.phases.tracking_extension;
  const TrackingReference<double> ref = MakeTrackingReference(scenario, target, approach.X_OE, t1);
  auto tracking_rhs = [&](double t, const Eigen::VectorXd& y, Vector6d* V) {
    Eigen::VectorXd dy(n + 7);
    dy.head(n) = TrackingJointRates<double>(scenario, target, ref, options.tracking, data, Eigen::VectorXd(y.head(n)),
                                            BaseStated(y.tail<7>()), t, V);
    dy.segment<3>(n) = PoseOfState<double>(BaseStated(y.tail<7>())).R * V->tail<3>();
    dy.tail<4>() = QuatDerivative<double>(Eigen::Vector4d(y.tail<4>()), Vector3d(V->head<3>()));
    return dy;
  };
  auto tracking_f = [&](double t, const Eigen::VectorXd& y) {
    Vector6d V;
    return tracking_rhs(t, y, &V);
  };
  Eigen::VectorXd y(n + 7);
  y << approach.theta, approach.x.head<7>();
  std::vector<double> tt = SampleTimes(t1, t2, options.rate_hz);
  GraspState grasp;
  Eigen::VectorXd& theta_grasp = grasp.theta;
  Eigen::VectorXd& theta_dot_grasp = grasp.theta_dot;
  BaseStated& base_grasp = grasp.base;
  constexpr double kDiffStep = 1e-4;  // [s] central differences of the law's rates for its accelerations
  for (size_t i = 1; i < tt.size(); ++i) {
    Rk4Advance(tracking_f, tt[i - 1], tt[i], options.step, n + 3, y);
    Vector6d V;
    const Eigen::VectorXd qd = tracking_rhs(tt[i], y, &V).head(n);
    Eigen::VectorXd y_plus = y, y_minus = y;
    Rk4Step(tracking_f, tt[i], kDiffStep, n + 3, y_plus);
    Rk4Step(tracking_f, tt[i], -kDiffStep, n + 3, y_minus);
    const Eigen::VectorXd qdd =
        (tracking_f(tt[i] + kDiffStep, y_plus).head(n) - tracking_f(tt[i] - kDiffStep, y_minus).head(n)) / (2 * kDiffStep);
    const Posed X_OB = PoseOfState<double>(BaseStated(y.tail<7>()));
    const Eigen::VectorXd q = y.head(n);
    const Eigen::VectorXd tau = FloatingBaseInverseDynamics(robot, data, q, V, qd, qdd).tau;
    check.Joints(Phase::kTracking, tt[i], q, qd, tau);
    check.BaseTurn(Phase::kTracking, TurnDeg(R0, X_OB.R));
    ForwardKinematics(robot, data, X_OB, q);
    // The gripper closing on the ring is the grasp, not a collision.
    check.Distances(Phase::kTracking, tt[i], bodies, scenario.pairs, ShapePoses(bodies, data, target.BodyPose(tt[i])), true);
    if (i + 1 == tt.size()) {
      const Posed X_OE = FramePose(robot, data, tool), X_OG = target.GraspFramePose(t2);
      r.grasp_position_error = (X_OE.p - X_OG.p).norm();
      r.grasp_closing_deg = std::acos(std::clamp(std::abs(X_OE.R.col(0).dot(X_OG.R.col(0))), 0.0, 1.0)) * kDegPerRad;
      if (r.grasp_position_error > pos_tol)
        check.Violate(Phase::kTracking, CheckKind::kGraspPose,
                      "grasp position error " + std::to_string(r.grasp_position_error) + " m");
      if (r.grasp_closing_deg > ang_tol)
        check.Violate(Phase::kTracking, CheckKind::kGraspPose,
                      "grasp closing axis off by " + std::to_string(r.grasp_closing_deg) + " deg");
      theta_grasp = q;
      theta_dot_grasp = qd;
      base_grasp = y.tail<7>();
    }
  }

  if (with_extension) {
    // theta_2+: the law run on past the grasp (the stabilisation's end configuration).
    Rk4Advance(tracking_f, t2, t_end, options.step, n + 3, y);
    grasp.theta_2plus = y.head(n);
  }
  return grasp;
}

// The stabilisation from the grasp, the held Target as the tool body's payload.
[[gnu::always_inline]] inline void CheckStabilisation(const Scenario& scenario, const ManeuverParameters& params,
                                                      const IndependentCheckOptions& options,
                                                      const TargetMotion& target, const GraspState& grasp,
                                                      Checker& check, IndependentReport& r) {
  const int n = scenario.robot.num_joints();
  const std::vector<CollisionBody>& bodies = scenario.collision_bodies;
  const Eigen::VectorXd& theta_2plus = grasp.theta_2plus;
  JointSample<double> js;
  const StabilisationStart start =
      MakeStabilisationStart(scenario, target, grasp.theta, grasp.theta_dot, grasp.base, theta_2plus);
  const StabilisationSimulationOptions layout_of_p3;  // p3's layout: the stabilisation's defaults
  const JointSplineLayout layout3 = JointSplineLayout::Stabilisation(StabilisationLayoutSpec{
      scenario.phases.stabilisation, start.theta, start.theta_dot, start.theta_end, layout_of_p3.interior_points,
      layout_of_p3.degree, n});
  if (params.p3.size() != layout3.num_params())
    throw std::invalid_argument("IndependentCheck: p3 has " + std::to_string(params.p3.size()) + " values, expected " +
                                std::to_string(layout3.num_params()));
  r.stabilisation_checked = true;
  const CompoundSystem sys = MakeCompoundSystem(scenario, start);
  const std::vector<CollisionPair> pairs3 = StabilisationPairs(scenario);
  MultibodyData<double> d3(sys.model);
  const DeBoorJoints joints3(layout3, params.p3, start.t_grasp);
  SecondOrderBase stab_rhs{sys.model, d3, joints3, {}};
  State13 z;
  joints3.Sample(start.t_grasp, js);
  z << start.base, CompoundDynamics<double>(sys, d3, js, PoseOfState<double>(start.base), sys.h_O).V_B;
  const std::vector<double> ts = SampleTimes(start.t_grasp, start.t_grasp + scenario.phases.stabilisation, options.rate_hz);
  const StabilisationTolerances& st = options.stabilisation_tolerances;
  Drift drift3;
  // The held Target's pose at time t from a state z of this route at time t_z (moved by one RK4
  // step when t differs).
  auto target_pose = [&](double t_z, const State13& state, double t) {
    State13 moved = state;
    if (t != t_z) Rk4Step(stab_rhs, t_z, t - t_z, 3, moved);
    joints3.Sample(t, js);
    ForwardKinematics(sys.model, d3, PoseOfState<double>(BaseStated(moved.head<7>())), js.q);
    return Posed(d3.X_O[sys.body] * sys.X_BT);
  };
  const RigidInertia& load = scenario.target.inertia;  // about the Target's com, the origin of T
  constexpr double kWrenchStep = 1e-3;                 // [s] differences of the Target's pose
  for (size_t i = 0; i < ts.size(); ++i) {
    if (i > 0) Rk4Advance(stab_rhs, ts[i - 1], ts[i], options.step, 3, z);
    // The gripper wrench as the held Target's rate of momentum, f = m a_com,
    // n = I alpha + omega x I omega + (p_com - p_E) x f, with a_com, omega and alpha from the Target's
    // pose at instants kWrenchStep apart along this route: centred differences inside the phase,
    // second-order one-sided ones at its ends (positions p_k, rotation vectors th_k of R_k R_0^T).
    const double h = kWrenchStep;
    const Posed P0 = target_pose(ts[i], z, ts[i]);
    auto rotation = [&](const Posed& P) { return Vector3d(LogSO3(P.R * P0.R.transpose())); };
    Vector3d a_com, omega, alpha;
    if (i > 0 && i + 1 < ts.size()) {
      const Posed Pm = target_pose(ts[i], z, ts[i] - h), Pp = target_pose(ts[i], z, ts[i] + h);
      const Vector3d thm = rotation(Pm), thp = rotation(Pp);
      a_com = ((Pp.p - P0.p) - (P0.p - Pm.p)) / (h * h);
      omega = (thp - thm) / (2 * h);
      alpha = (thp + thm) / (h * h);
    } else {
      const double dir = i == 0 ? 1.0 : -1.0;  // forward at the grasp, backward at the end
      const Posed P1 = target_pose(ts[i], z, ts[i] + dir * h), P2 = target_pose(ts[i], z, ts[i] + 2 * dir * h),
                  P3 = target_pose(ts[i], z, ts[i] + 3 * dir * h);
      const Vector3d th1 = rotation(P1), th2 = rotation(P2), th3 = rotation(P3);
      a_com = ((2 * P0.p - 5 * P1.p) + (4 * P2.p - P3.p)) / (h * h);
      omega = dir * (4 * th1 - th2) / (2 * h);
      alpha = (-5 * th1 + 4 * th2 - th3) / (h * h);
    }
    joints3.Sample(ts[i], js);
    const Posed X_OB = PoseOfState<double>(BaseStated(z.head<7>()));
    const Vector6d V = z.tail<6>();
    // The compound model carries the held Target as a payload of the tool body: its load is in tau.
    const Eigen::VectorXd tau = FloatingBaseInverseDynamics(sys.model, d3, js.q, V, js.qd, js.qdd).tau;
    drift3.Add(X_OB.ApplyForce(SpatialMomentumInBase(d3, V, js.qd)), (d3.H_bm * js.qd).norm());
    if (i > 0) check.Joints(Phase::kStabilisation, ts[i], js.q, js.qd, tau);  // ts[0] is the grasp, checked above
    ForwardKinematics(sys.model, d3, X_OB, js.q);
    const Posed X_OT = d3.X_O[sys.body] * sys.X_BT, X_OE = d3.X_O[sys.body] * sys.X_BE;
    check.Distances(Phase::kStabilisation, ts[i], bodies, pairs3, ShapePoses(bodies, d3, X_OT), false);
    const Matrix3d I_O = X_OT.R * load.inertia_com * X_OT.R.transpose();
    const Vector3d force = load.mass * a_com;
    const Vector3d torque = I_O * alpha + omega.cross(I_O * omega) + (X_OT.p - X_OE.p).cross(force);
    const double f = force.norm(), m = torque.norm();
    r.max_force = std::max(r.max_force, f);
    r.max_torque = std::max(r.max_torque, m);
    if (f > scenario.gripper.max_force * (1.0 + st.wrench))
      check.Violate(Phase::kStabilisation, CheckKind::kGripperWrench,
                    "t=" + std::to_string(ts[i]) + " s: gripper force " + std::to_string(f) + " N");
    if (m > scenario.gripper.max_torque * (1.0 + st.wrench))
      check.Violate(Phase::kStabilisation, CheckKind::kGripperWrench,
                    "t=" + std::to_string(ts[i]) + " s: gripper torque " + std::to_string(m) + " N m");
  }
  r.momentum_drift_stabilisation = drift3.Relative();
  if (r.momentum_drift_stabilisation > st.momentum_drift)
    check.Violate(Phase::kStabilisation, CheckKind::kMomentum,
                  "compound momentum drifts by " + std::to_string(r.momentum_drift_stabilisation) + " (relative)");
  r.end_speed = js.qd.cwiseAbs().maxCoeff();
  r.end_position_error = (js.q - theta_2plus).cwiseAbs().maxCoeff();
  if (r.end_speed > st.end_speed)
    check.Violate(Phase::kStabilisation, CheckKind::kRest,
                  "joints moving at the end: " + std::to_string(r.end_speed) + " rad/s");
  if (r.end_position_error > st.end_position)
    check.Violate(Phase::kStabilisation, CheckKind::kRest,
                  "end off theta_2+ by " + std::to_string(r.end_position_error) + " rad");
}

}  // namespace

IndependentReport IndependentCheck(const Scenario& scenario, const ManeuverParameters& params,
                                   const IndependentCheckOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("IndependentCheck: " + why);
  const MultibodyModel& robot = scenario.robot;
  const int n = robot.num_joints();
  const JointSplineLayout layout = JointSplineLayout::Approach(ApproachLayoutSpec{
      scenario.phases.approach, scenario.theta_in, params.interior_points, params.degree, n});
  if (params.p1.size() != layout.num_params())
    throw std::invalid_argument("IndependentCheck: p1 has " + std::to_string(params.p1.size()) + " values, expected " +
                                std::to_string(layout.num_params()));
  IndependentReport r;
  Checker check(scenario, options, &r);
  const TargetMotion target = MakeTargetMotion(scenario, params.task);
  MultibodyData<double> data(robot);
  const Vector2d mp = params.mating_point.value_or(scenario.servicer_maneuver.observation_point);
  CheckPhaseZero(scenario, target, mp, params.wait_s, check, r);
  const ApproachEnd approach = CheckApproach(scenario, params, options, layout, target, mp, data, check, r);
  const bool with_stabilisation = params.p3.size() > 0;
  const GraspState grasp = CheckTracking(scenario, options, target, approach, with_stabilisation, data, check, r);
  if (with_stabilisation) CheckStabilisation(scenario, params, options, target, grasp, check, r);
  check.Finish();
  return r;
}

std::string IndependentReport::BriefReport() const {
  std::ostringstream o;
  o << "independent re-check " << (feasible ? "feasible" : "infeasible") << ": ";
  if (servicer_maneuver_planned)
    o << "servicer manoeuvre " << (servicer_maneuver_ok ? "ok" : "FAIL") << " (peak " << servicer_peak_speed
      << " m/s, margin " << servicer_least_margin << " m), ";
  o << "approach " << (approach_ok ? "ok" : "FAIL") << ", tracking " << (tracking_ok ? "ok" : "FAIL") << ", stabilisation "
    << (stabilisation_checked ? (stabilisation_ok ? "ok" : "FAIL") : "not planned") << "; pre-grasp "
    << pregrasp_position_error * 1e3 << " mm / " << pregrasp_closing_deg << " deg (cone " << pregrasp_cone_deg
    << " deg), grasp " << grasp_position_error * 1e3 << " mm / " << grasp_closing_deg << " deg, least slack " << least_slack
    << " m (" << least_slack_pair << "), max speed " << max_joint_speed << " rad/s, max acceleration "
    << max_joint_acceleration << " rad/s^2, boundary jump " << max_boundary_rate_jump << " rad/s, torque "
    << max_torque_ratio * 100 << "% of its limit, base turn " << max_base_rotation_deg << " deg, momentum drift "
    << momentum_drift_approach << " / " << momentum_drift_stabilisation << ", Gamma_margin " << gamma_margin << ", "
    << samples << " samples";
  if (stabilisation_checked) o << ", gripper " << max_force << " N / " << max_torque << " N m";
  if (distances_unconverged > 0)
    o << ", " << distances_unconverged << " distances at their lower bound (bounds within " << worst_distance_bound_gap << " m)";
  if (!violations.empty()) o << "; first violation: " << violations.front();
  return o.str();
}

}  // namespace spingrasp
