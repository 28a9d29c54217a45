// The tracking law (templated) and its adaptive integration for the validator.
#include "planner/problem/tracking.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <boost/numeric/odeint.hpp>
#include <boost/numeric/odeint/external/eigen/eigen.hpp>

#include "planner/dynamics/autodiff.h"
#include "planner/dynamics/joint_direction_inertia.h"
#include "planner/dynamics/numerical_failure.h"

namespace spingrasp {

bool TrackingOptions::IsValid(std::string* why) const {
  std::ostringstream e;
  std::string sub;
  const auto gain = [&](const char* name, double v) {
    if (e.str().empty() && !(std::isfinite(v) && v >= 0)) e << name << " must be finite and >= 0, got " << v;
  };
  gain("position_gain", position_gain);
  gain("null_space_gain", null_space_gain);
  gain("damping", damping);
  if (e.str().empty() && !(error_saturation > 0)) e << "error_saturation must be positive, got " << error_saturation;
  if (e.str().empty() && !integrator.IsValid(&sub)) e << "integrator: " << sub;
  if (why) *why = e.str();
  return e.str().empty();
}

namespace {
constexpr int kMaxStepsBetweenSamples = 100000;

double Quintic(double s) { return s <= 0 ? 0 : s >= 1 ? 1 : s * s * s * (10 - 15 * s + 6 * s * s); }
double QuinticRate(double s) { return s <= 0 || s >= 1 ? 0 : 30 * s * s * (1 - s) * (1 - s); }

/// Rotation by `angle` [rad] about the unit axis n.
Matrix3d AxisRotation(const Vector3d& n, double angle) { return Eigen::AngleAxisd(angle, n).toRotationMatrix(); }

/// Orientation error vee(R - R^T)/2 of R = R_des R^T: equals the rotation vector to first order,
/// is smooth everywhere (unlike the logarithm at zero), and vanishes exactly at R_des = R.
template <typename T>
Vec3<T> OrientationError(const Mat3<T>& R) {
  return Vec3<T>(T(0.5) * (R(2, 1) - R(1, 2)), T(0.5) * (R(0, 2) - R(2, 0)), T(0.5) * (R(1, 0) - R(0, 1)));
}
}  // namespace

template <typename T>
Vec3<T> TrackingReference<T>::p_GE(double t) const {
  const double s = Quintic((t - t_start) / duration);
  return Vec3<T>(-(d_pre * T(1.0 - s)) * R_GE0.col(2));
}

template <typename T>
Vec3<T> TrackingReference<T>::v_GE(double t) const {
  const double rate = QuinticRate((t - t_start) / duration) / duration;
  return Vec3<T>((d_pre * T(rate)) * R_GE0.col(2));
}

template <typename T>
TrackingReference<T> MakeTrackingReference(const Scenario& scenario, const TargetMotion& target, const Pose<T>& X_OE,
                                           double t_start, const T* target_shift) {
  const Pose<T> X_GE0 = GraspFrameAt(target, t_start, target_shift).Inverse() * X_OE;
  TrackingReference<T> ref;
  ref.R_GE0 = X_GE0.R;
  ref.X_OE0 = X_OE;
  ref.t_start = t_start;
  ref.duration = scenario.phases.tracking;
  // The start offset is the actual one along z_E (d_pre when the pre-grasp equalities hold).
  ref.d_pre = -X_GE0.p.dot(Vec3<T>(X_GE0.R.col(2)));
  return ref;
}

template <typename T>
VecX<T> TrackingJointRates(const Scenario& scenario, const TargetMotion& target, const TrackingReference<T>& ref,
                           const TrackingOptions& options, MultibodyData<T>& data, const VecX<T>& q,
                           const BaseState<T>& xb, double t, Vec6<T>* V_B, const T* target_shift) {
  const MultibodyModel& robot = scenario.robot;
  const int n = robot.num_joints();
  const int tool = scenario.gripper.tool_frame;
  ConfigurationTerms<T>(robot, data, PoseOfState<T>(xb), q);
  // The generalised Jacobian J* = J_m - J_b I_C^-1 H_bm, keeping I_C^-1 H_bm: under zero momentum the
  // base twist is -(I_C^-1 H_bm) qd, so it needs no second factorisation of I_C.
  const Mat6X<T> J_full = FrameJacobian(robot, data, tool);
  const Mat6X<T> base_reaction = Eigen::LLT<Mat6<T>>(data.I_C).solve(data.H_bm);
  const MatX<T> J = J_full.rightCols(n) - J_full.leftCols(6) * base_reaction;
  const Pose<T> X_OE = FramePose(robot, data, tool);
  const double t_grasp = ref.t_start + ref.duration;
  const double tr = std::min(t, t_grasp);
  const Pose<T> X_OG = GraspFrameAt(target, t, target_shift);
  const Vec6<T> V_G =
      target_shift ? target.GraspFrameTwist(T(T(t) + *target_shift)) : Vec6<T>(target.GraspFrameTwist(t).template cast<T>());
  // Following the grasp frame: the pose the tool keeps relative to G (offset homing to zero) and its twist.
  Vec3<T> p_des = X_OG * ref.p_GE(tr);
  Mat3<T> R_des = X_OG.R * ref.R_GE0;
  Vec3<T> w_des = V_G.template head<3>();
  Vec3<T> v_des = V_G.template tail<3>() + Vec3<T>(V_G.template head<3>()).cross(Vec3<T>(p_des - X_OG.p)) +
                  (t < t_grasp ? Vec3<T>(X_OG.R * ref.v_GE(tr)) : Vec3<T>(Vec3<T>::Zero()));
  // The blend from rest (header): sigma and its time rate; the grasp frame turns at a constant rate
  // about a fixed axis (flat spin), so the following orientation is the start one turned by
  // omega (t - t_start), and the blended one is turned by sigma times that.
  const double ramp = ref.fade_in ? scenario.phases.tracking_ramp : 0.0;
  double sigma = 1.0;
  if (ramp > 0.0 && t < ref.t_start + ramp) {
    const double elapsed = t - ref.t_start, u = elapsed / ramp;
    sigma = Quintic(u);
    const double sigma_rate = QuinticRate(u) / ramp;
    const Vector3d omega = target.AngularVelocity_O();
    const double rate = omega.norm();
    const Vec3<T> p_follow = p_des;
    p_des = ref.X_OE0.p + T(sigma) * Vec3<T>(p_follow - ref.X_OE0.p);
    v_des = T(sigma) * v_des + T(sigma_rate) * Vec3<T>(p_follow - ref.X_OE0.p);
    R_des = rate > 0.0 ? Mat3<T>(AxisRotation(omega / rate, sigma * rate * elapsed).template cast<T>() * ref.X_OE0.R)
                       : ref.X_OE0.R;
    w_des = (omega * (sigma + sigma_rate * elapsed)).template cast<T>();
  }
  // Pose error [rotation; position], saturated smoothly (the rotation error scaled to metres by 1 m).
  Vec6<T> e;
  e.template head<3>() = OrientationError<T>(Mat3<T>(R_des * X_OE.R.transpose()));
  e.template tail<3>() = p_des - X_OE.p;
  using std::sqrt;
  const T e_norm = sqrt(e.squaredNorm() + T(1e-12));
  e *= T(options.position_gain) / (T(1.0) + e_norm / T(options.error_saturation));
  Vec6<T> v;
  v.template head<3>() = w_des + Vec3<T>(e.template head<3>());
  v.template tail<3>() = v_des + Vec3<T>(e.template tail<3>());
  Mat6<T> JJt = J * J.transpose();
  for (int i = 0; i < 6; ++i) JJt(i, i) += T(options.damping * options.damping);
  const Eigen::LLT<Mat6<T>> llt(JJt);
  const Eigen::VectorXd lo = robot.LowerLimits(), hi = robot.UpperLimits();
  VecX<T> toward_mid(n);
  for (int j = 0; j < n; ++j) {
    const double mid = 0.5 * (lo(j) + hi(j)), half = 0.5 * (hi(j) - lo(j));
    toward_mid(j) = T(sigma * options.null_space_gain / (half * half)) * (T(mid) - q(j));
  }
  // J# v + (I - J# J) m with J# = J^T (J J^T + d^2 I)^-1, as one solve: in AdScalar, forming J# costs
  // six solves and a 7 x 6 x 6 product.
  const VecX<T> qd = toward_mid + J.transpose() * llt.solve(Vec6<T>(v - J * toward_mid));
  if (V_B) *V_B = -(base_reaction * qd);
  return qd;
}

TrackingResult SimulateTracking(const Scenario& scenario, const TargetMotion& target, const Eigen::VectorXd& theta1,
                                const BaseStated& base1, const std::vector<double>& sample_times,
                                const TrackingOptions& options) {
  namespace odeint = boost::numeric::odeint;
  const MultibodyModel& robot = scenario.robot;
  const int n = robot.num_joints();
  if (theta1.size() != n) throw std::invalid_argument("SimulateTracking: theta1 has wrong size");
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("SimulateTracking: " + why);
  const double t_start = scenario.phases.t0 + scenario.phases.approach;
  const double t_grasp = t_start + scenario.phases.tracking;
  const double t_end = t_grasp + scenario.phases.tracking_extension;

  MultibodyData<double> data(robot);
  ForwardKinematics(robot, data, PoseOfState<double>(base1), theta1);
  const TrackingReference<double> ref =
      MakeTrackingReference(scenario, target, FramePose(robot, data, scenario.gripper.tool_frame), t_start);

  using State = Eigen::Matrix<double, Eigen::Dynamic, 1>;
  auto rates = [&](const State& y, double t, Vector6d* V_B) {
    return TrackingJointRates<double>(scenario, target, ref, options, data, y.head(n), y.tail<7>(), t, V_B);
  };
  auto rhs = [&](const State& y, State& dy, double t) {
    dy.resize(n + 7);
    Vector6d V_B;
    dy.head(n) = rates(y, t, &V_B);
    const BaseStated xb = y.tail<7>();
    dy.segment<3>(n) = PoseOfState<double>(xb).R * V_B.tail<3>();
    dy.tail<4>() = QuatDerivative<double>(Eigen::Vector4d(xb.tail<4>()), Vector3d(V_B.head<3>()));
  };
  for (double t : sample_times)
    if (t < t_start - 1e-12 || t > t_end + 1e-12)
      throw std::invalid_argument("SimulateTracking: sample time " + std::to_string(t) + " outside the tracking phase");
  std::vector<double> times = sample_times;
  times.insert(times.begin(), t_start);
  times.push_back(t_grasp);
  times.push_back(t_end);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());

  TrackingResult result;
  State y(n + 7);
  y << theta1, base1;
  using Stepper = odeint::runge_kutta_dopri5<State, double, State, double, odeint::vector_space_algebra>;
  auto stepper = odeint::make_dense_output(options.integrator.abs_tolerance, options.integrator.rel_tolerance, Stepper());
  std::vector<TrackingSample> all;
  try {
    // A step limit between samples: a stiff or non-finite law ends with an error, not a hang.
    odeint::integrate_times(
        stepper, rhs, y, times.begin(), times.end(), 1e-3,
        [&](const State& s, double t) {
          TrackingSample ts;
          ts.t = t;
          ts.q = s.head(n);
          ts.base = s.tail<7>();
          ts.qd = rates(s, t, nullptr);
          all.push_back(ts);
        },
        odeint::max_step_checker(kMaxStepsBetweenSamples));
  } catch (const odeint::odeint_error&) {
    throw NumericalFailure(
        "SimulateTracking: step limit reached (more than " + std::to_string(kMaxStepsBetweenSamples) +
        " Dormand-Prince steps between two samples, or no step size that meets the tolerance) after t = " + std::to_string(all.empty() ? t_start : all.back().t) +
        " s (the tracking dynamics are too stiff or not finite: check the model's masses and inertias)");
  }
  for (const TrackingSample& s : all) {
    if (s.t == t_grasp) {
      result.theta_grasp = s.q;
      result.theta_dot_grasp = s.qd;
      result.base_grasp = s.base;
    }
    if (s.t == t_end) result.theta_2plus = s.q;
    if (std::binary_search(sample_times.begin(), sample_times.end(), s.t)) result.samples.push_back(s);
  }
  return result;
}

template struct TrackingReference<double>;
template struct TrackingReference<AdScalar>;
template TrackingReference<double> MakeTrackingReference(const Scenario&, const TargetMotion&, const Pose<double>&, double,
                                                         const double*);
template TrackingReference<AdScalar> MakeTrackingReference(const Scenario&, const TargetMotion&, const Pose<AdScalar>&,
                                                           double, const AdScalar*);
template VecX<double> TrackingJointRates(const Scenario&, const TargetMotion&, const TrackingReference<double>&,
                                         const TrackingOptions&, MultibodyData<double>&, const VecX<double>&,
                                         const BaseState<double>&, double, Vec6<double>*, const double*);
template VecX<AdScalar> TrackingJointRates(const Scenario&, const TargetMotion&, const TrackingReference<AdScalar>&,
                                           const TrackingOptions&, MultibodyData<AdScalar>&, const VecX<AdScalar>&,
                                           const BaseState<AdScalar>&, double, Vec6<AdScalar>*, const AdScalar*);

}  // namespace spingrasp
