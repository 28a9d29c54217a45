// Manoeuvre re-simulation and the dense validator.
#include "planner/validation/maneuver.h"

#include "planner/dynamics/angles.h"
#include "planner/problem/sample_times.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "planner/collision/collision_world.h"
#include "planner/dynamics/algorithms.h"
#include "planner/problem/spline_trajectory.h"

namespace spingrasp {

namespace {


// Always inlined, as GCC chose when ValidateTrajectory held every check: the build contracts
// a * b + c into FMAs per function, and an out-of-line AngleDeg rounds the pose angles differently.
[[gnu::always_inline]] inline double AngleDeg(const Vector3d& a, const Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kRadToDeg;
}
}  // namespace

void CheckManeuverSampleCount(const Scenario& scenario, double rate_hz, bool with_stabilisation) {
  const PhaseTimes& p = scenario.phases;
  const double seconds = p.approach + p.tracking + (with_stabilisation ? p.stabilisation : 0.0);
  const double samples = seconds * rate_hz;
  if (!(samples <= kMaxManeuverSamples)) {
    std::ostringstream o;
    o << "phases.approach (" << p.approach << " s) + phases.tracking (" << p.tracking << " s)";
    if (with_stabilisation) o << " + phases.stabilisation (" << p.stabilisation << " s)";
    o << " at a rate of " << rate_hz << " Hz is " << samples << " samples, more than " << kMaxManeuverSamples
      << " (about 2.3 kB each): shorten the phases or lower the rate";
    throw std::invalid_argument(o.str());
  }
}

ManeuverTrajectory SimulateManeuver(const Scenario& scenario, const ManeuverParameters& params,
                                    const SimulationOptions& options) {
  if (!(options.rate_hz >= 1.0)) throw std::invalid_argument("SimulateManeuver: rate_hz must be >= 1");
  CheckManeuverSampleCount(scenario, options.rate_hz, params.p3.size() > 0);
  const MultibodyModel& robot = scenario.robot;
  const int n = robot.num_joints();
  const JointSplineLayout layout = JointSplineLayout::Approach(ApproachLayoutSpec{
      scenario.phases.approach, scenario.theta_in, params.interior_points, params.degree, n});
  if (params.p1.size() != layout.num_params())
    throw std::invalid_argument("SimulateManeuver: p1 has " + std::to_string(params.p1.size()) + " values, expected " +
                                std::to_string(layout.num_params()) + " (" + std::to_string(n) + " joints x " +
                                std::to_string(layout.num_params_per_joint()) + ")");
  const TargetMotion target = MakeTargetMotion(scenario, params.task);
  const CollisionWorld world(scenario);
  const int tool = scenario.gripper.tool_frame;
  ManeuverTrajectory out;

  const double t0 = scenario.phases.t0, t1 = t0 + scenario.phases.approach;
  SplineTrajectory traj(layout, params.p1, t0);
  const std::vector<double> times = SampleTimes(t0, t1, options.rate_hz);
  const Vector2d mating_point = params.mating_point.value_or(scenario.servicer_maneuver.observation_point);
  if (!(std::isfinite(params.wait_s) && params.wait_s >= 0.0))
    throw std::invalid_argument("SimulateManeuver: wait_s must be finite and >= 0, got " + std::to_string(params.wait_s));
  if (params.wait_s > 0.0 && params.mating_point)
    throw std::invalid_argument("SimulateManeuver: a wait before the approach is defined at the Observation Point only");
  out.servicer_maneuver = params.wait_s > 0.0 ? CheckWaitAtStart(scenario, target, mating_point, params.wait_s)
                                              : CheckServicerManeuver(scenario, target, mating_point);
  const Posed X_OB0(Matrix3d::Identity(), PositionOfMatingPoint(mating_point));
  const auto base = IntegrateBaseMotion(robot, traj.AsFunction(), StateOfPose(X_OB0), Vector6d::Zero(), t0,
                                        t1, times, SampleMode::kDenseOutput, options.integrator);
  out.approach_steps = static_cast<int>(base.step_times.size()) - 1;
  MultibodyData<double> data(robot);
  JointSample<double> js;
  SignedDistanceRequest request;
  request.cull_above_least = !options.every_pair_distance;
  SignedDistanceResult dist;
  auto finish_sample = [&](ManeuverSample& s, bool skip_grasp_contact) {
    const Posed X_OB = PoseOfState<double>(s.base);
    ForwardKinematics(robot, data, X_OB, s.q);
    s.X_OE = FramePose(robot, data, tool);
    s.X_OG = target.GraspFramePose(s.t);
    request.skip_grasp_contact = skip_grasp_contact;
    ComputeSignedDistances(world, robot, data, target.BodyPose(s.t), request, &dist);
    s.least_distance = dist.least_distance;
    s.least_pair = dist.least_pair;
    s.pair_distances.resize(dist.pairs.size());
    for (size_t k = 0; k < dist.pairs.size(); ++k) s.pair_distances[k] = dist.pairs[k].distance;
  };
  for (size_t i = 0; i < times.size(); ++i) {
    ManeuverSample s;
    s.t = times[i];
    s.phase = Phase::kApproach;
    s.base = base.samples[i];
    traj.Sample(s.t, js);
    s.q = js.q;
    s.qd = js.qd;
    CompositeInertia(robot, data, js.q);
    const Vector6d V_B = BaseTwistFromMomentum(data, js.qd, Vector6d::Zero());
    s.tau = FloatingBaseInverseDynamics(robot, data, js.q, V_B, js.qd, js.qdd).tau;
    finish_sample(s, false);
    out.samples.push_back(s);
  }
  if (!options.include_tracking) return out;

  const double t2 = t1 + scenario.phases.tracking;
  std::vector<double> ttimes = SampleTimes(t1, t2, options.rate_hz);
  ttimes.erase(ttimes.begin());  // t1 is the approach's last sample
  const auto tracking = SimulateTracking(scenario, target, out.samples.back().q, out.samples.back().base, ttimes,
                                         options.tracking);
  out.theta_grasp = tracking.theta_grasp;
  out.theta_dot_grasp = tracking.theta_dot_grasp;
  out.theta_2plus = tracking.theta_2plus;
  out.base_grasp = tracking.base_grasp;
  const size_t first = out.samples.size();
  for (const TrackingSample& ts : tracking.samples) {
    ManeuverSample s;
    s.t = ts.t;
    s.phase = Phase::kTracking;
    s.base = ts.base;
    s.q = ts.q;
    s.qd = ts.qd;
    // The homing brings the gripper onto the ring: that contact is the grasp, not a collision.
    finish_sample(s, true);
    out.samples.push_back(s);
  }
  // Torques along tracking from the IK's joint rates; accelerations by central differences of them.
  for (size_t i = first; i < out.samples.size(); ++i) {
    const size_t a = i > first ? i - 1 : i, b = i + 1 < out.samples.size() ? i + 1 : i;
    Eigen::VectorXd qdd = Eigen::VectorXd::Zero(n);
    if (b > a) qdd = (out.samples[b].qd - out.samples[a].qd) / (out.samples[b].t - out.samples[a].t);
    ManeuverSample& s = out.samples[i];
    CompositeInertia(robot, data, s.q);
    const Vector6d V_B = BaseTwistFromMomentum(data, s.qd, Vector6d::Zero());
    s.tau = FloatingBaseInverseDynamics(robot, data, s.q, V_B, s.qd, qdd).tau;
  }
  if (params.p3.size() > 0) AppendStabilisation(scenario, params, options, &out);
  return out;
}

void AppendStabilisation(const Scenario& scenario, const ManeuverParameters& params, const SimulationOptions& options,
                         ManeuverTrajectory* trajectory) {
  ManeuverTrajectory& out = *trajectory;
  if (out.theta_grasp.size() == 0 || out.samples.empty() || out.samples.back().phase != Phase::kTracking)
    throw std::invalid_argument("AppendStabilisation: the trajectory must end with its tracking phase");
  const TargetMotion target = MakeTargetMotion(scenario, params.task);
  // Stabilisation: the Target held as a payload from the grasp on (planner/problem/stabilisation_phase.h).
  const StabilisationStart start = MakeStabilisationStart(scenario, target, out.theta_grasp, out.theta_dot_grasp,
                                                          out.base_grasp, out.theta_2plus);
  StabilisationSimulationOptions stabilisation_options;
  stabilisation_options.rate_hz = options.rate_hz;
  stabilisation_options.integrator = options.integrator;
  stabilisation_options.every_pair_distance = options.every_pair_distance;
  out.stabilisation = SimulateStabilisation(scenario, start, params.p3, stabilisation_options);
  // Its first sample is the grasp instant, already the tracking's last.
  for (size_t i = 1; i < out.stabilisation.samples.size(); ++i) {
    const StabilisationSample& ss = out.stabilisation.samples[i];
    ManeuverSample s;
    s.t = ss.t;
    s.phase = Phase::kStabilisation;
    s.base = ss.base;
    s.q = ss.q;
    s.qd = ss.qd;
    s.tau = ss.tau;
    s.X_OE = ss.X_OE;
    s.X_OG = ss.X_OG;  // the held grasp frame
    s.least_distance = ss.least_distance;
    s.least_pair = -1;  // a held-Target pair, not one of Scenario::pairs: ValidateStabilisation checks it
    out.samples.push_back(s);
  }
}

double GammaMargin(const Scenario& scenario, const std::vector<ManeuverSample>& samples) {
  const Eigen::VectorXd lo = scenario.robot.LowerLimits(), hi = scenario.robot.UpperLimits();
  const Eigen::VectorXd mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  Eigen::VectorXd worst = Eigen::VectorXd::Zero(lo.size());
  for (const ManeuverSample& s : samples)
    worst = worst.cwiseMax((s.q - mid).cwiseAbs() - scenario.tolerances.margin_k * half);
  return worst.sum();
}

namespace {

// The report as ValidateTrajectory builds it, with each phase's verdict so far (indices: Phase).
struct ReportBuilder {
  ValidationReport r;
  bool phase_ok[4] = {true, true, true, true};
  bool has_phase[4] = {false, false, false, false};

  // The first 8 violations are kept as text; one at a phase boundary always is (it is the check that
  // only ever fires there, and would otherwise hide behind a phase's own violations).
  void Violate(Phase phase, CheckKind kind, double amount, const std::string& what, bool always_kept = false) {
    phase_ok[static_cast<int>(phase)] = false;
    r.fired.insert(FiredCheck{static_cast<int>(phase), kind});
    r.worst_violation = std::max(r.worst_violation, amount);
    if (r.violations.size() < 8 || always_kept) r.violations.push_back(what);
  }
};

// Joint limits of one sample: positions within the phase's fraction of their range (mid, half: the
// range's centre and half width), speeds within vmax.
void CheckJointPositionsAndSpeeds(const Scenario& scenario, const ValidationTolerances& tol, const ManeuverSample& s,
                                  const Eigen::VectorXd& mid, const Eigen::VectorXd& half, const Eigen::VectorXd& vmax,
                                  ReportBuilder& b) {
  ValidationReport& r = b.r;
  const double fraction =
      s.phase == Phase::kApproach ? scenario.tolerances.approach_range_fraction : scenario.tolerances.stabilisation_range_fraction;
  for (int j = 0; j < s.q.size(); ++j) {
    const double excess = std::abs(s.q(j) - mid(j)) - fraction * half(j);
    if (excess > tol.position_limit) {
      std::ostringstream o;
      o << "t=" << s.t << " s: joint " << j + 1 << " at " << s.q(j) * kRadToDeg << " deg exceeds "
        << fraction * 100 << "% of its range by " << excess * kRadToDeg << " deg";
      b.Violate(s.phase, CheckKind::kJointPosition, excess, o.str());
    }
    const double over = std::abs(s.qd(j)) - vmax(j);
    r.max_joint_speed = std::max(r.max_joint_speed, std::abs(s.qd(j)));
    if (over > tol.speed) {
      std::ostringstream o;
      o << "t=" << s.t << " s: joint " << j + 1 << " speed " << std::abs(s.qd(j)) << " rad/s exceeds " << vmax(j);
      b.Violate(s.phase, CheckKind::kJointSpeed, over, o.str());
    }
  }
}

// Joint torques against the URDF's effort limits (0: none given, not checked). The stabilisation's
// samples carry the compound's torques, the held Target's load included.
void CheckJointTorques(const MultibodyModel& robot, const ValidationTolerances& tol, const ManeuverSample& s,
                       ReportBuilder& b) {
  ValidationReport& r = b.r;
  if (s.tau.size() != s.q.size()) return;
  if (r.max_abs_torque.size() != s.tau.size()) r.max_abs_torque = Eigen::VectorXd::Zero(s.tau.size());
  for (int j = 0; j < s.tau.size(); ++j) {
    const double effort = robot.body(j + 1).effort_limit, tau = std::abs(s.tau(j));
    r.max_abs_torque(j) = std::max(r.max_abs_torque(j), tau);
    if (!(effort > 0.0)) continue;
    r.max_torque_ratio = std::max(r.max_torque_ratio, tau / effort);
    if (tau - effort > tol.torque) {
      std::ostringstream o;
      o << "t=" << s.t << " s: joint " << j + 1 << " torque " << tau << " N m exceeds its effort limit " << effort;
      b.Violate(s.phase, CheckKind::kJointTorque, tau - effort, o.str());
    }
  }
}

// One sample's signed distances: the least one for the report, and every pair against its own margin
// (a sample without per-pair distances has only its least pair).
void CheckSampleDistances(const Scenario& scenario, const ValidationTolerances& tol, const ManeuverSample& s,
                          ReportBuilder& b) {
  ValidationReport& r = b.r;
  if (s.least_pair >= 0 && s.least_distance < r.least_distance) {
    const CollisionPair& pair = scenario.pairs[s.least_pair];
    r.least_distance = s.least_distance;
    r.least_distance_pair = scenario.collision_bodies[pair.a].name + "-" + scenario.collision_bodies[pair.b].name;
  }
  const bool all_pairs = s.pair_distances.size() == scenario.pairs.size();
  for (size_t k = 0; k < scenario.pairs.size(); ++k) {
    if (!all_pairs && static_cast<int>(k) != s.least_pair) continue;
    const CollisionPair& pair = scenario.pairs[k];
    const double d = all_pairs ? s.pair_distances[k] : s.least_distance;
    const double short_by = pair.margin - d;
    if (short_by > tol.distance) {
      std::ostringstream o;
      o << "t=" << s.t << " s: signed distance " << d << " m between " << scenario.collision_bodies[pair.a].name
        << " and " << scenario.collision_bodies[pair.b].name << " is below the margin " << pair.margin;
      b.Violate(s.phase, CheckKind::kDistance, short_by, o.str());
    }
  }
}

// Base attitude relative to the start of the approach (quaternions w, x, y, z in the state's tail).
void CheckBaseRotation(const Scenario& scenario, const ManeuverTrajectory& trajectory, const ValidationTolerances& tol,
                       ReportBuilder& b) {
  ValidationReport& r = b.r;
  double max_rotation_in_approach = 0.0;
  if (!trajectory.samples.empty()) {
    const Eigen::Vector4d q0 = trajectory.samples.front().base.tail<4>();
    const double t1 = scenario.phases.t0 + scenario.phases.approach;
    for (const ManeuverSample& s : trajectory.samples) {
      if (s.phase == Phase::kStabilisation) continue;
      const double c = std::min(1.0, std::abs(q0.dot(Eigen::Vector4d(s.base.tail<4>())) / s.base.tail<4>().norm() / q0.norm()));
      const double angle = 2.0 * std::acos(c) * kRadToDeg;
      r.max_base_rotation_deg = std::max(r.max_base_rotation_deg, angle);
      if (s.phase == Phase::kApproach) max_rotation_in_approach = std::max(max_rotation_in_approach, angle);
      if (s.phase == Phase::kApproach && std::abs(s.t - t1) < 1e-9) r.base_rotation_approach_deg = angle;
    }
  }
  if (scenario.tolerances.max_base_rotation_deg > 0 &&
      r.max_base_rotation_deg > scenario.tolerances.max_base_rotation_deg + tol.base_rotation_deg) {
    // Attributed to the approach when it already turned too far there (anywhere in it, not only at its
    // end: the base may turn back), else to the tracking.
    const bool in_approach = max_rotation_in_approach > scenario.tolerances.max_base_rotation_deg + tol.base_rotation_deg;
    std::ostringstream o;
    o << "base turned " << r.max_base_rotation_deg << " deg from its start attitude, more than "
      << scenario.tolerances.max_base_rotation_deg;
    b.Violate(in_approach ? Phase::kApproach : Phase::kTracking, CheckKind::kBaseTurn,
              r.max_base_rotation_deg - scenario.tolerances.max_base_rotation_deg, o.str());
  }
}

// Joint accelerations between consecutive samples: inside a phase the smoothness of the motion, at a
// phase boundary the rate continuity (a step of dv in one sample spacing dt reads dv / dt).
void CheckJointAccelerations(const Scenario& scenario, const ManeuverTrajectory& trajectory,
                             const ValidationTolerances& tol, ReportBuilder& b) {
  ValidationReport& r = b.r;
  const char* phase_names[] = {"", "approach", "tracking", "stabilisation"};
  for (size_t i = 1; i < trajectory.samples.size(); ++i) {
    const ManeuverSample& a = trajectory.samples[i - 1];
    const ManeuverSample& s = trajectory.samples[i];
    const double dt = s.t - a.t;
    if (!(dt > 1e-9) || a.qd.size() != s.qd.size()) continue;
    const Eigen::VectorXd dqd = s.qd - a.qd;
    const bool boundary = a.phase != s.phase;
    if (boundary) r.max_boundary_rate_jump = std::max(r.max_boundary_rate_jump, dqd.cwiseAbs().maxCoeff());
    for (int j = 0; j < dqd.size(); ++j) {
      const double acc = std::abs(dqd(j)) / dt;
      r.max_joint_acceleration = std::max(r.max_joint_acceleration, acc);
      const double over = acc - scenario.tolerances.joint_acceleration_limit;
      if (over > tol.acceleration) {
        std::ostringstream o;
        o << "t=" << a.t << ".." << s.t << " s";
        if (boundary) o << " (" << phase_names[static_cast<int>(a.phase)] << "/" << phase_names[static_cast<int>(s.phase)]
                        << " boundary)";
        o << ": joint " << j + 1 << " rate changes by " << dqd(j) << " rad/s, " << acc << " rad/s^2 exceeds "
          << scenario.tolerances.joint_acceleration_limit;
        b.Violate(s.phase, boundary ? CheckKind::kBoundaryRate : CheckKind::kJointAcceleration, over, o.str(), boundary);
      }
    }
  }
}

// Stabilisation: held-Target distances, gripper wrench, rest at theta_2+ and the compound's momentum
// (limits and speeds of its samples were checked with every phase's).
void MergeStabilisation(const Scenario& scenario, const ManeuverTrajectory& trajectory, ReportBuilder& b) {
  ValidationReport& r = b.r;
  if (trajectory.stabilisation.samples.empty()) return;
  const StabilisationReport sr = ValidateStabilisation(scenario, trajectory.stabilisation);
  if (sr.least_distance < r.least_distance) {
    r.least_distance = sr.least_distance;
    r.least_distance_pair = sr.least_distance_pair;
  }
  if (!sr.ok) {
    b.phase_ok[static_cast<int>(Phase::kStabilisation)] = false;
    for (CheckKind k : sr.fired) r.fired.insert(FiredCheck{static_cast<int>(Phase::kStabilisation), k});
    r.worst_violation = std::max(r.worst_violation, sr.worst_violation);
    for (const std::string& v : sr.violations)
      if (r.violations.size() < 8) r.violations.push_back("stabilisation: " + v);
  }
}

// Phase 0 (its own dense check, made by SimulateManeuver): a failure there fails the approach it leads to.
void MergeServicerManeuver(const ManeuverTrajectory& trajectory, ReportBuilder& b) {
  ValidationReport& r = b.r;
  const ServicerManeuverCheck& m = trajectory.servicer_maneuver;
  r.servicer_maneuver_planned = m.planned;
  r.servicer_maneuver_ok = m.ok;
  r.servicer_maneuver_delta_v = m.figures.delta_v;
  r.servicer_maneuver_least_margin = m.planned ? m.least_margin : 0.0;
  if (!m.ok) {
    b.phase_ok[1] = false;
    for (CheckKind k : m.fired) r.fired.insert(FiredCheck{static_cast<int>(Phase::kApproach), k});
    r.worst_violation = std::max(r.worst_violation, m.planned ? std::max(0.0, -m.least_margin) : 0.0);
    for (const std::string& v : m.violations) r.violations.push_back("servicer manoeuvre: " + v);
  }
}

}  // namespace

ValidationReport ValidateTrajectory(const Scenario& scenario, const ManeuverTrajectory& trajectory,
                                    const ValidationTolerances& tol) {
  ReportBuilder b;
  ValidationReport& r = b.r;
  const MultibodyModel& robot = scenario.robot;
  const Eigen::VectorXd lo = robot.LowerLimits(), hi = robot.UpperLimits();
  const Eigen::VectorXd mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  const Eigen::VectorXd vmax = robot.VelocityLimits().cwiseMin(scenario.tolerances.joint_speed_limit);
  r.least_distance = INFINITY;
  for (const ManeuverSample& s : trajectory.samples) {
    b.has_phase[static_cast<int>(s.phase)] = true;
    CheckJointPositionsAndSpeeds(scenario, tol, s, mid, half, vmax, b);
    CheckJointTorques(robot, tol, s, b);
    CheckSampleDistances(scenario, tol, s, b);
  }
  CheckBaseRotation(scenario, trajectory, tol, b);
  CheckJointAccelerations(scenario, trajectory, tol, b);
  MergeStabilisation(scenario, trajectory, b);
  // Pre-grasp at the end of the approach; grasp at the end of tracking. Kept in this function: split
  // out, the angles' last bits changed (FMA contraction follows GCC's inlining).
  const double t1 = scenario.phases.t0 + scenario.phases.approach, t2 = t1 + scenario.phases.tracking;
  const double max_angle = scenario.tolerances.pose_orientation_deg;
  bool pregrasp_seen = false, grasp_seen = false;
  for (const ManeuverSample& s : trajectory.samples) {
    const Vector3d x_E = s.X_OE.R.col(0), z_E = s.X_OE.R.col(2), x_G = s.X_OG.R.col(0), z_G = s.X_OG.R.col(2);
    const double closing = std::min(AngleDeg(x_E, x_G), AngleDeg(x_E, -x_G));
    if (s.phase == Phase::kApproach && std::abs(s.t - t1) < 1e-9) {
      pregrasp_seen = true;
      r.pregrasp_position_error = (s.X_OE.p + scenario.gripper.d_pre * z_E - s.X_OG.p).norm();
      r.pregrasp_orientation_error_deg = closing;
      r.pregrasp_cone_angle_deg = AngleDeg(z_E, z_G);
      if (r.pregrasp_position_error > scenario.tolerances.pose_position)
        b.Violate(Phase::kApproach, CheckKind::kPreGraspPose, r.pregrasp_position_error,
                  "pre-grasp position error " + std::to_string(r.pregrasp_position_error) + " m");
      if (closing > max_angle)
        b.Violate(Phase::kApproach, CheckKind::kPreGraspPose, closing, "pre-grasp closing-axis error " + std::to_string(closing) + " deg");
      if (r.pregrasp_cone_angle_deg > scenario.gripper.approach_cone_deg + max_angle)
        b.Violate(Phase::kApproach, CheckKind::kPreGraspPose, r.pregrasp_cone_angle_deg - scenario.gripper.approach_cone_deg,
                  "approach axis " + std::to_string(r.pregrasp_cone_angle_deg) + " deg off the grasp frame's");
    }
    if (s.phase == Phase::kTracking && std::abs(s.t - t2) < 1e-9) {
      grasp_seen = true;
      r.grasp_position_error = (s.X_OE.p - s.X_OG.p).norm();
      r.grasp_orientation_error_deg = closing;
      if (r.grasp_position_error > scenario.tolerances.pose_position)
        b.Violate(Phase::kTracking, CheckKind::kGraspPose, r.grasp_position_error,
                  "grasp position error " + std::to_string(r.grasp_position_error) + " m");
      if (closing > max_angle)
        b.Violate(Phase::kTracking, CheckKind::kGraspPose, closing, "grasp closing-axis error " + std::to_string(closing) + " deg");
    }
  }
  // A pose not sampled is a pose not checked: that fails the phase rather than passing it unseen.
  if (b.has_phase[1] && !pregrasp_seen)
    b.Violate(Phase::kApproach, CheckKind::kMissingSample, 0.0, "no approach sample at the pre-grasp time t=" + std::to_string(t1) + " s");
  if (b.has_phase[2] && !grasp_seen)
    b.Violate(Phase::kTracking, CheckKind::kMissingSample, 0.0, "no tracking sample at the grasp time t=" + std::to_string(t2) + " s");
  MergeServicerManeuver(trajectory, b);
  r.approach_ok = b.has_phase[1] && b.phase_ok[1];
  r.tracking_ok = b.has_phase[2] && b.phase_ok[2];
  r.stabilisation_checked = b.has_phase[3];
  r.stabilisation_ok = b.has_phase[3] && b.phase_ok[3];
  r.feasible = r.approach_ok && r.tracking_ok && (!r.stabilisation_checked || r.stabilisation_ok);
  r.gamma_margin = GammaMargin(scenario, trajectory.samples);
  return b.r;
}

std::string ValidationReport::BriefReport() const {
  std::ostringstream o;
  o << (feasible ? "feasible" : "infeasible") << ": ";
  if (servicer_maneuver_planned)
    o << "servicer manoeuvre " << (servicer_maneuver_ok ? "ok" : "FAIL") << " (delta-v " << servicer_maneuver_delta_v
      << " m/s, margin " << servicer_maneuver_least_margin << " m), ";
  o << "approach " << (approach_ok ? "ok" : "FAIL") << ", tracking "
    << (tracking_ok ? "ok" : "FAIL") << ", stabilisation "
    << (stabilisation_checked ? (stabilisation_ok ? "ok" : "FAIL") : "not planned") << "; pre-grasp error "
    << pregrasp_position_error * 1e3 << " mm / " << pregrasp_orientation_error_deg << " deg, grasp error "
    << grasp_position_error * 1e3 << " mm / " << grasp_orientation_error_deg << " deg, least distance "
    << least_distance << " m (" << least_distance_pair << "), max speed " << max_joint_speed
    << " rad/s, max acceleration " << max_joint_acceleration << " rad/s^2, boundary rate jump "
    << max_boundary_rate_jump << " rad/s, torque " << max_torque_ratio * 100 << "% of its limit, base rotation " << base_rotation_approach_deg << " deg (max "
    << max_base_rotation_deg << "), Gamma_margin " << gamma_margin;
  if (!violations.empty()) o << "; first violation: " << violations.front();
  return o.str();
}

}  // namespace spingrasp
