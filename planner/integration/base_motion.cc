// Base-motion integration: the Odeint route and the frozen-step Dormand-Prince replay.
#include "planner/integration/base_motion.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <boost/numeric/odeint.hpp>
#include <boost/numeric/odeint/external/eigen/eigen.hpp>

#include "planner/dynamics/autodiff.h"
#include "planner/dynamics/base_twist_sensitivity.h"
#include "planner/dynamics/numerical_failure.h"

#include <memory>

namespace spingrasp {

namespace odeint = boost::numeric::odeint;

namespace {

// Steps (accepted and rejected) one integration may take beyond one per sample: the reference
// manoeuvres take tens to hundreds, so 1e5 is far above any plausible motion; dynamics that need more
// (a link of 1e308 kg, a non-finite rate) used to run for ever with memory growing, and now stop
// with an error naming where they stalled.
constexpr long kMaxExtraSteps = 100000;

[[noreturn]] void StepLimitReached(long limit, double t0, double t_end, double t, double h) {
  std::ostringstream err;
  err << "IntegrateBaseMotion: step limit reached: " << limit << " Dormand-Prince steps over [" << t0 << ", "
      << t_end << "] s stopped at t = " << t << " s with step " << h
      << " s (the base dynamics are too stiff or not finite: check the masses and inertias of the model "
         "and the joint trajectory)";
  throw NumericalFailure(err.str());
}

}  // namespace

bool BaseMotionOptions::IsValid(std::string* why) const {
  std::ostringstream err;
  if (!(abs_tolerance > 0.0) || !(rel_tolerance >= 0.0) || !std::isfinite(abs_tolerance) ||
      !std::isfinite(rel_tolerance))
    err << "integrator tolerances must be positive and finite (abs " << abs_tolerance << ", rel " << rel_tolerance << ")";
  else if (!(initial_step > 0.0))
    err << "initial step must be positive, got " << initial_step;
  if (why) *why = err.str();
  return err.str().empty();
}

BaseMotionResult IntegrateBaseMotion(const MultibodyModel& model, const JointTrajectoryFn<double>& joints,
                                     const BaseStated& x0, const Vector6d& h_O, double t0, double t_end,
                                     const std::vector<double>& sample_times, SampleMode mode,
                                     const BaseMotionOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("IntegrateBaseMotion: " + why);
  if (!(t_end > t0)) throw std::invalid_argument("IntegrateBaseMotion: t_end must exceed t0");
  if (!x0.allFinite() || !h_O.allFinite()) throw std::invalid_argument("IntegrateBaseMotion: non-finite initial state or momentum");
  for (size_t i = 0; i < sample_times.size(); ++i) {
    if (sample_times[i] < t0 - 1e-12 || sample_times[i] > t_end + 1e-12 ||
        (i > 0 && sample_times[i] < sample_times[i - 1]))
      throw std::invalid_argument("IntegrateBaseMotion: sample times must be sorted and inside [t0, t_end]");
  }

  MultibodyData<double> data(model);
  JointSample<double> js;
  BaseMotionResult result;
  result.sample_times = sample_times;
  auto rhs = [&](const BaseStated& x, BaseStated& dx, double t) {
    joints(t, js);
    dx = BasePoseRate(model, data, js, x, h_O);
    ++result.rhs_evaluations;
  };
  using Stepper = odeint::runge_kutta_dopri5<BaseStated, double, BaseStated, double, odeint::vector_space_algebra>;
  BaseStated x = x0;
  result.step_times.push_back(t0);
  const long max_steps = kMaxExtraSteps + 4 * static_cast<long>(sample_times.size());
  long steps = 0;

  if (mode == SampleMode::kStepToSamples) {
    auto stepper = odeint::make_controlled(options.abs_tolerance, options.rel_tolerance, Stepper());
    double t = t0;
    size_t next = 0;
    while (next < sample_times.size() && sample_times[next] <= t0) {
      result.samples.push_back(x);
      ++next;
    }
    std::vector<double> ends(sample_times.begin() + next, sample_times.end());
    if (ends.empty() || ends.back() < t_end) ends.push_back(t_end);
    double dt = options.initial_step;
    for (double t_seg : ends) {
      // Segment-wise so that each sample is a step end point; the natural step size carries over.
      while (t < t_seg) {
        if (++steps > max_steps) StepLimitReached(max_steps, t0, t_end, t, dt);
        const bool truncated = dt >= t_seg - t;
        double h = truncated ? t_seg - t : dt;
        if (stepper.try_step(rhs, x, t, h) == odeint::success) {
          if (truncated) t = t_seg;
          result.step_times.push_back(t);
          if (!truncated || h < dt) dt = h;
        } else {
          dt = h;
        }
      }
      while (next < sample_times.size() && sample_times[next] <= t + 1e-12) {
        result.samples.push_back(x);
        ++next;
      }
    }
  } else {
    auto stepper = odeint::make_dense_output(options.abs_tolerance, options.rel_tolerance, Stepper());
    stepper.initialize(x, t0, options.initial_step);
    size_t next = 0;
    BaseStated xs;
    while (true) {
      while (next < sample_times.size() && sample_times[next] <= stepper.current_time()) {
        stepper.calc_state(sample_times[next], xs);
        result.samples.push_back(next == 0 && sample_times[0] <= t0 ? x0 : xs);
        ++next;
      }
      if (stepper.current_time() >= t_end) break;
      // Never step past t_end: the joint trajectory may not be defined beyond it.
      const double remaining = t_end - stepper.current_time();
      if (stepper.current_time_step() > remaining)
        stepper.initialize(stepper.current_state(), stepper.current_time(), remaining);
      if (++steps > max_steps) StepLimitReached(max_steps, t0, t_end, stepper.current_time(), stepper.current_time_step());
      try {
        stepper.do_step(rhs);  // retries a rejected step itself, up to Odeint's own limit of 500
      } catch (const odeint::step_adjustment_error&) {
        StepLimitReached(steps, t0, t_end, stepper.current_time(), stepper.current_time_step());
      }
      result.step_times.push_back(stepper.current_time());
    }
  }
  if (result.samples.size() != sample_times.size())
    throw std::logic_error("IntegrateBaseMotion: internal sampling error");
  return result;
}

template <>
BaseState<AdScalar> BasePoseRate<AdScalar>(const MultibodyModel& model, MultibodyData<AdScalar>&,
                                           const JointSample<AdScalar>& joints, const BaseState<AdScalar>& x,
                                           const Vec6<AdScalar>& h_O, Vec6<AdScalar>* V_B_out) {
  const int n = model.num_joints();
  constexpr int nd = kMaxAdDirections;
  Eigen::VectorXd q(n), qd(n);
  Eigen::Matrix<double, Eigen::Dynamic, nd> dq(n, nd), dqd(n, nd);
  for (int i = 0; i < n; ++i) {
    q(i) = joints.q(i).value();
    qd(i) = joints.qd(i).value();
    dq.row(i) = joints.q(i).derivatives().transpose();
    dqd.row(i) = joints.qd(i).derivatives().transpose();
  }
  // h_B from the state (AD in all directions: cheap, 6 numbers).
  const Pose<AdScalar> X_OB = PoseOfState(x);
  const Vec6<AdScalar> h_B = X_OB.ApplyInverseForce(h_O);
  Vector6d h_val;
  Eigen::Matrix<double, 6, nd> dh;
  for (int i = 0; i < 6; ++i) {
    h_val(i) = h_B(i).value();
    dh.row(i) = h_B(i).derivatives().transpose();
  }
  // V_B = I_C^-1 (h_B - H qd): its joint-angle derivatives in closed form, chained with dq/dp; the
  // rate and momentum terms are linear.
  MultibodyData<double>& data = ThreadWorkspace<double>(model);
  BaseTwistSensitivity sensitivity;
  BaseTwistJointSensitivity(model, data, q, qd, h_val, &sensitivity);
  const Eigen::LLT<Matrix6d>& llt = sensitivity.I_C_llt;
  const Eigen::Matrix<double, 6, nd> dV =
      sensitivity.dV_dq * dq - llt.solve(data.H_bm) * dqd + llt.solve(dh);
  Vec6<AdScalar> V_B;
  for (int i = 0; i < 6; ++i) V_B(i) = AdScalar(sensitivity.V_B(i), dV.row(i).transpose());
  if (V_B_out) *V_B_out = V_B;
  BaseState<AdScalar> dx;
  dx.template head<3>() = X_OB.R * V_B.template tail<3>();
  dx.template tail<4>() = QuatDerivative<AdScalar>(Vec4<AdScalar>(x.template tail<4>()), Vec3<AdScalar>(V_B.template head<3>()));
  return dx;
}

namespace {
// Dormand-Prince 5(4) coefficients (Hairer, Norsett, Wanner, Table II.5.2); the 5th-order solution
// propagates, as in Odeint.
constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
constexpr double a21 = 1.0 / 5;
constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                 a65 = -5103.0 / 18656;
constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784, b6 = 11.0 / 84;
}  // namespace

template <typename T>
std::vector<BaseState<T>> ReplayBaseMotion(const MultibodyModel& model, MultibodyData<T>& data,
                                           const JointTrajectoryFn<T>& joints, const BaseState<T>& x0,
                                           const Vec6<T>& h_O, const std::vector<double>& step_times) {
  if (step_times.empty()) throw std::invalid_argument("ReplayBaseMotion: empty step sequence");
  std::vector<BaseState<T>> out;
  out.reserve(step_times.size());
  out.push_back(x0);
  JointSample<T> js;
  auto f = [&](double t, const BaseState<T>& x) {
    joints(t, js);
    return BasePoseRate(model, data, js, x, h_O);
  };
  BaseState<T> x = x0;
  BaseState<T> k1 = f(step_times[0], x);
  for (size_t i = 1; i < step_times.size(); ++i) {
    const double t = step_times[i - 1], h = step_times[i] - t;
    const T H(h);
    const BaseState<T> k2 = f(t + c2 * h, BaseState<T>(x + H * (T(a21) * k1)));
    const BaseState<T> k3 = f(t + c3 * h, BaseState<T>(x + H * (T(a31) * k1 + T(a32) * k2)));
    const BaseState<T> k4 = f(t + c4 * h, BaseState<T>(x + H * (T(a41) * k1 + T(a42) * k2 + T(a43) * k3)));
    const BaseState<T> k5 =
        f(t + c5 * h, BaseState<T>(x + H * (T(a51) * k1 + T(a52) * k2 + T(a53) * k3 + T(a54) * k4)));
    const BaseState<T> k6 = f(step_times[i], BaseState<T>(x + H * (T(a61) * k1 + T(a62) * k2 + T(a63) * k3 +
                                                                   T(a64) * k4 + T(a65) * k5)));
    x = BaseState<T>(x + H * (T(b1) * k1 + T(b3) * k3 + T(b4) * k4 + T(b5) * k5 + T(b6) * k6));
    out.push_back(x);
    k1 = f(step_times[i], x);  // FSAL: k7 of this step is k1 of the next
  }
  return out;
}

template std::vector<BaseState<double>> ReplayBaseMotion<double>(const MultibodyModel&, MultibodyData<double>&,
                                                                 const JointTrajectoryFn<double>&,
                                                                 const BaseState<double>&, const Vec6<double>&,
                                                                 const std::vector<double>&);
template std::vector<BaseState<AdScalar>> ReplayBaseMotion<AdScalar>(const MultibodyModel&, MultibodyData<AdScalar>&,
                                                                     const JointTrajectoryFn<AdScalar>&,
                                                                     const BaseState<AdScalar>&,
                                                                     const Vec6<AdScalar>&, const std::vector<double>&);

}  // namespace spingrasp
