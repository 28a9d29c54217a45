// StabilisationProblem: the compound model, pairs, via points, linear rows and quadrature; the
// templated nonlinear evaluation on double (values) and AdScalar (values and exact derivatives).
#include "planner/problem/stabilisation_problem.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "planner/collision/collision_world.h"
#include "planner/dynamics/autodiff.h"
#include "planner/dynamics/numerical_failure.h"
#include "planner/problem/nlp_rows.h"
#include "planner/problem/spline_trajectory.h"

namespace spingrasp {

namespace {

using problem_internal::AggregationTerm;
using problem_internal::InAggregationBuffer;
using problem_internal::Lift;
using problem_internal::Store;

void CheckFinite(const Eigen::Ref<const Eigen::MatrixXd>& v, const char* name) {
  if (!v.allFinite()) throw std::invalid_argument(std::string("StabilisationStart: ") + name + " is not finite");
}

void CheckSize(const Eigen::VectorXd& v, int n, const char* name) {
  if (v.size() != n)
    throw std::invalid_argument(std::string("StabilisationStart: ") + name + " has size " + std::to_string(v.size()) +
                                ", expected " + std::to_string(n) + " (one per joint)");
  CheckFinite(v, name);
}

}  // namespace

void StabilisationStart::Check(int num_joints) const {
  if (!std::isfinite(t_grasp)) throw std::invalid_argument("StabilisationStart: t_grasp is not finite");
  CheckSize(theta, num_joints, "theta");
  CheckSize(theta_dot, num_joints, "theta_dot");
  CheckSize(theta_end, num_joints, "theta_end");
  CheckFinite(base, "base");
  if (std::abs(base.tail<4>().norm() - 1.0) > 1e-6)
    throw std::invalid_argument("StabilisationStart: base quaternion norm is " + std::to_string(base.tail<4>().norm()) +
                                ", expected 1");
  CheckFinite(X_OT.R, "X_OT.R");
  CheckFinite(X_OT.p, "X_OT.p");
  if ((X_OT.R.transpose() * X_OT.R - Matrix3d::Identity()).norm() > 1e-6 || X_OT.R.determinant() < 0)
    throw std::invalid_argument("StabilisationStart: X_OT.R is not a rotation");
  CheckFinite(omega_T_O, "omega_T_O");
  CheckFinite(v_T_O, "v_T_O");
  CheckFinite(servicer_momentum_O, "servicer_momentum_O");
}

CompoundSystem MakeCompoundSystem(const Scenario& scenario, const StabilisationStart& start) {
  const MultibodyModel& robot = scenario.robot;
  start.Check(robot.num_joints());
  const Frame& tool = robot.frame(scenario.gripper.tool_frame);
  CompoundSystem sys;
  sys.body = tool.body;
  sys.X_BE = tool.X_BF;
  MultibodyData<double> data(robot);
  ForwardKinematics(robot, data, PoseOfState<double>(start.base), start.theta);
  sys.X_BT = data.X_O[sys.body].Inverse() * start.X_OT;
  const RigidInertia& I_T = scenario.target.inertia;  // about the com (= T's origin), T axes
  sys.model = robot.WithPayload(sys.body, I_T, sys.X_BT);
  RigidInertia in_body;
  in_body.mass = I_T.mass;
  in_body.com = sys.X_BT * I_T.com;
  in_body.inertia_com = sys.X_BT.R * I_T.inertia_com * sys.X_BT.R.transpose();
  sys.target_inertia_B = in_body.SpatialMatrix();
  // The Target's momentum about O's origin: L_com + p_com x P, P = m v_com.
  const Vector3d p_com = start.X_OT * I_T.com;
  const Vector3d P = I_T.mass * start.v_T_O;
  const Matrix3d I_O = start.X_OT.R * I_T.inertia_com * start.X_OT.R.transpose();
  Vector6d h_target;
  h_target << I_O * start.omega_T_O + p_com.cross(P), P;
  sys.h_O = start.servicer_momentum_O + h_target;
  return sys;
}

std::vector<CollisionPair> StabilisationPairs(const Scenario& scenario) {
  const int holding = scenario.robot.frame(scenario.gripper.tool_frame).body;
  std::vector<CollisionPair> pairs;
  const auto& bodies = scenario.collision_bodies;
  for (int t = 0; t < static_cast<int>(bodies.size()); ++t) {
    if (!bodies[t].on_target) continue;
    for (int r = 0; r < static_cast<int>(bodies.size()); ++r) {
      if (bodies[r].on_target || bodies[r].robot_body == holding) continue;
      CollisionPair p;
      p.a = r;
      p.b = t;
      for (const CollisionPair& s : scenario.pairs)
        if ((s.a == r && s.b == t) || (s.a == t && s.b == r)) p.margin = s.margin;
      pairs.push_back(p);
    }
  }
  return pairs;
}

bool StabilisationOptions::IsValid(std::string* why) const {
  std::ostringstream e;
  std::string sub;
  if (quadrature_points < 1 || quadrature_points > 5) e << "quadrature_points must be 1..5, got " << quadrature_points;
  else if (!integrator.IsValid(&sub)) e << sub;
  else if (!(cost_scale > 0.0) || !std::isfinite(cost_scale)) e << "cost_scale must be positive, got " << cost_scale;
  else if (!(acceleration_weight >= 0.0) || !std::isfinite(acceleration_weight))
    e << "acceleration_weight must be >= 0, got " << acceleration_weight;
  else if (!(distance_aggregation >= 0.0 && distance_aggregation <= 1.0))
    e << "distance_aggregation must be in [0, 1] m, got " << distance_aggregation;
  if (why) *why = e.str();
  return e.str().empty();
}

StabilisationProblem::StabilisationProblem(const Scenario& scenario, const StabilisationStart& start,
                                           const StabilisationOptions& options)
    : scenario_(scenario),
      start_(start),
      options_(options),
      layout_(JointSplineLayout::Stabilisation(StabilisationLayoutSpec{
          scenario.phases.stabilisation, start.theta, start.theta_dot, start.theta_end, options.interior_points,
          options.degree, scenario.robot.num_joints()})),
      compound_(MakeCompoundSystem(scenario, start)),
      pairs_(StabilisationPairs(scenario)),
      world_(std::make_unique<CollisionWorld>(scenario.robot, scenario.collision_bodies, pairs_)) {
  if (layout_.num_params() > kMaxAdDirections)
    throw std::invalid_argument("StabilisationProblem: " + std::to_string(layout_.num_params()) +
                                " parameters exceed the AD limit of " + std::to_string(kMaxAdDirections));
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("StabilisationProblem: " + why);
  if (!(scenario.gripper.max_force > 0.0) || !(scenario.gripper.max_torque > 0.0))
    throw std::invalid_argument("StabilisationProblem: gripper max_force and max_torque must be positive");
  const int K = scenario.tolerances.via_points;
  if (K < 1) throw std::invalid_argument("StabilisationProblem: via_points must be >= 1");
  const double t0 = start_.t_grasp, T3 = scenario.phases.stabilisation;
  for (int k = 0; k <= K; ++k) via_times_.push_back(t0 + T3 * k / K);

  const int n = layout_.num_joints(), np = layout_.num_params();
  if (options_.speed_limits == LimitPlacement::kControlPoints) {
    // Rows p3 cannot move (the fixed first velocity control point theta_dot0, the rest at the end)
    // are dropped: they are data, checked by the dense validator.
    AffineRows rows = problem_internal::MovableVelocityControlPointRows(layout_);
    speed_rows_ = std::move(rows.matrix);
    speed_offset_ = std::move(rows.offset);
    speed_joint_ = std::move(rows.joint);
  } else {
    speed_rows_.resize(K * n, np);
    speed_offset_.resize(K * n);
    Eigen::MatrixXd derivs(n, 4);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(np);
    for (int k = 1; k <= K; ++k) {
      const double tl = via_times_[k] - t0;
      layout_.Evaluate(zero, tl, derivs);
      speed_rows_.middleRows((k - 1) * n, n) = layout_.ParameterJacobian(tl, 1);
      speed_offset_.segment((k - 1) * n, n) = derivs.col(1);
      for (int j = 0; j < n; ++j) speed_joint_.push_back(j);
    }
  }
  if (options_.position_limits == LimitPlacement::kViaPoints) {
    position_rows_.resize(K * n, np);
    position_offset_.resize(K * n);
    Eigen::MatrixXd derivs(n, 4);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(np);
    for (int k = 1; k <= K; ++k) {
      const double tl = via_times_[k] - t0;
      layout_.Evaluate(zero, tl, derivs);
      position_rows_.middleRows((k - 1) * n, n) = layout_.ParameterJacobian(tl, 0);
      position_offset_.segment((k - 1) * n, n) = derivs.col(0);
    }
  }
  n_pairs_ = options_.check_collisions ? static_cast<int>(pairs_.size()) : 0;
  const bool aggregate = options_.distance_aggregation > 0.0;
  n_distance_aggregates_ = aggregate ? n_pairs_ : 0;
  BuildRows(aggregate ? 0 : n_pairs_, options_.check_wrench ? 2 : 0);

  problem_internal::KnotSpanQuadrature(layout_.spline().knots(), options_.quadrature_points, t0, &quad_times_,
                                       &quad_weights_);
  // The base twist depends on the base attitude (non-zero momentum): every time at which the
  // evaluation needs the base state is a step end of the integration.
  sample_times_.assign(via_times_.begin() + 1, via_times_.end());
  sample_times_.insert(sample_times_.end(), quad_times_.begin(), quad_times_.end());
  std::sort(sample_times_.begin(), sample_times_.end());
  std::vector<double> unique;
  for (double t : sample_times_)
    if (unique.empty() || t - unique.back() > 1e-9) unique.push_back(t);
  sample_times_ = unique;
  auto index_of = [&](double t) {
    int best = 0;
    for (int i = 0; i < static_cast<int>(sample_times_.size()); ++i)
      if (std::abs(sample_times_[i] - t) < std::abs(sample_times_[best] - t)) best = i;
    return best;
  };
  via_sample_.push_back(-1);
  for (int k = 1; k <= K; ++k) via_sample_.push_back(index_of(via_times_[k]));
  for (double t : quad_times_) quad_sample_.push_back(index_of(t));

  // Normalisers from the initial guess; floors keep a start at rest (both zero) well defined.
  NlpEvaluation eval;
  if (Evaluate(InitialGuess(), false, &eval)) {
    gamma_0_ = std::max(diagnostics_.gamma_energy, 1e-9);
    acceleration_0_ = std::max(diagnostics_.acceleration_integral, 1e-9);
  }
}

StabilisationProblem::~StabilisationProblem() = default;

double StabilisationProblem::t_end() const { return start_.t_grasp + scenario_.phases.stabilisation; }

int StabilisationProblem::num_variables() const { return layout_.num_params(); }

int StabilisationProblem::num_constraints() const { return rows_.size(); }

void StabilisationProblem::VariableBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const {
  // Every parameter is an interior control point of its joint: control-point bounds are variable bounds.
  const Eigen::VectorXd lo = scenario_.robot.LowerLimits(), hi = scenario_.robot.UpperLimits();
  const double f = scenario_.tolerances.stabilisation_range_fraction;
  lower->resize(num_variables());
  upper->resize(num_variables());
  for (int j = 0; j < layout_.num_joints(); ++j) {
    const double mid = 0.5 * (lo(j) + hi(j)), half = 0.5 * (hi(j) - lo(j));
    // In kViaPoints mode the curve, not its hull, is limited; the true range still bounds the points.
    const double fj = options_.position_limits == LimitPlacement::kControlPoints ? f : 1.0;
    for (int i = 0; i < layout_.num_params_per_joint(); ++i) {
      (*lower)(layout_.ParameterOffset(j) + i) = mid - fj * half;
      (*upper)(layout_.ParameterOffset(j) + i) = mid + fj * half;
    }
  }
}

void StabilisationProblem::BuildRows(int via_distances, int wrench_rows) {
  const int n = layout_.num_joints();
  const auto constant = [](int count, double value) { return Eigen::VectorXd::Constant(count, value); };
  {
    const Eigen::VectorXd vmax = scenario_.robot.VelocityLimits().cwiseMin(scenario_.tolerances.joint_speed_limit);
    const int count = static_cast<int>(speed_rows_.rows());
    Eigen::VectorXd lower(count), upper(count);
    for (int i = 0; i < count; ++i) {
      lower(i) = -vmax(speed_joint_[i]);
      upper(i) = vmax(speed_joint_[i]);
    }
    const char* prefix = options_.speed_limits == LimitPlacement::kControlPoints
                             ? "stabilisation_joint_speed[control point row "
                             : "stabilisation_joint_speed[via row ";
    rows_.Add(RowKind::kJointSpeed, lower, upper, [this, prefix](int i) {
      return prefix + std::to_string(i) + "][joint " + std::to_string(speed_joint_[i] + 1) + "]";
    });
  }
  {
    const int count = static_cast<int>(position_rows_.rows());
    Eigen::VectorXd lower(count), upper(count), l, u;
    problem_internal::JointRange(scenario_.robot, scenario_.tolerances.stabilisation_range_fraction, &l, &u);
    for (int i = 0; i < count; ++i) {
      lower(i) = l(i % n);
      upper(i) = u(i % n);
    }
    rows_.Add(RowKind::kJointPosition, lower, upper, [n](int i) {
      return "stabilisation_joint_position[via " + std::to_string(i / n + 1) + "][joint " + std::to_string(i % n + 1) +
             "]";
    });
  }
  const auto pair_name = [this](int c) {
    return "(" + scenario_.collision_bodies[pairs_[c].a].name + ", " + scenario_.collision_bodies[pairs_[c].b].name + ")";
  };
  // Per via point k = 0..K: its distances (from k = 1: the start pose is data), then its wrench.
  for (size_t k = 0; k < via_times_.size(); ++k) {
    const std::string at = "[via " + std::to_string(k) + "]";
    if (k > 0) {
      Eigen::VectorXd lower(via_distances);
      for (int c = 0; c < via_distances; ++c) lower(c) = pairs_[c].margin;
      rows_.Add(RowKind::kSignedDistance, lower, constant(via_distances, INFINITY),
                [at, pair_name](int c) { return "stabilisation_signed_distance" + at + pair_name(c); });
    }
    rows_.Add(RowKind::kWrench, constant(wrench_rows, -INFINITY), constant(wrench_rows, 1.0), [at](int w) {
      return (w == 0 ? "gripper_force_ratio_squared" : "gripper_torque_ratio_squared") + at;
    });
  }
  rows_.Add(RowKind::kSignedDistanceAggregate, constant(n_distance_aggregates_, -INFINITY),
            constant(n_distance_aggregates_, 1.0),
            [pair_name](int c) { return "stabilisation_signed_distance_aggregate" + pair_name(c); });
}

void StabilisationProblem::ConstraintBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const {
  rows_.Bounds(lower, upper);
}

std::string StabilisationProblem::ConstraintName(int i) const { return rows_.Name(i); }

std::string StabilisationProblem::FixedDataIssue() const {
  const Eigen::VectorXd lo = scenario_.robot.LowerLimits(), hi = scenario_.robot.UpperLimits();
  const Eigen::VectorXd vmax = scenario_.robot.VelocityLimits().cwiseMin(scenario_.tolerances.joint_speed_limit);
  const double f = scenario_.tolerances.stabilisation_range_fraction;
  std::ostringstream o;
  for (int j = 0; j < layout_.num_joints(); ++j) {
    const double mid = 0.5 * (lo(j) + hi(j)), half = f * 0.5 * (hi(j) - lo(j));
    if (std::abs(start_.theta(j) - mid) > half)
      o << "joint " << j + 1 << " at the grasp (" << start_.theta(j) << " rad) is outside [" << mid - half << ", "
        << mid + half << "]; ";
    if (std::abs(start_.theta_end(j) - mid) > half)
      o << "joint " << j + 1 << " of theta_2+ (" << start_.theta_end(j) << " rad) is outside [" << mid - half << ", "
        << mid + half << "]; ";
    if (std::abs(start_.theta_dot(j)) > vmax(j))
      o << "joint " << j + 1 << " rate at the grasp (" << start_.theta_dot(j) << " rad/s) exceeds " << vmax(j) << "; ";
  }
  std::string issue = o.str();
  if (!issue.empty()) issue.resize(issue.size() - 2);
  return issue;
}

Eigen::VectorXd StabilisationProblem::InitialGuess() const {
  const int n = layout_.num_joints(), m = layout_.num_params_per_joint();
  const Eigen::VectorXd g = layout_.spline().GrevilleAbscissae();
  const Eigen::MatrixXd C = layout_.ControlPoints(Eigen::VectorXd::Zero(layout_.num_params()));
  const int last_fixed = layout_.num_control_points() - 4;  // first of the rest points at theta_end
  Eigen::VectorXd p(layout_.num_params()), lo, hi;
  VariableBounds(&lo, &hi);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < m; ++i) {
      const double s = (g(2 + i) - g(1)) / (g(last_fixed) - g(1));
      p(layout_.ParameterOffset(j) + i) = C(j, 1) + s * (start_.theta_end(j) - C(j, 1));
    }
  return p.cwiseMax(lo).cwiseMin(hi);
}

bool StabilisationProblem::StepSequence(const Eigen::VectorXd& x, std::vector<double>* step_times,
                                        std::vector<int>* sample_step) {
  SplineTrajectory traj(layout_, x, start_.t_grasp);
  BaseMotionResult nominal;
  try {
    nominal = IntegrateBaseMotion(compound_.model, traj.AsFunction(), start_.base, compound_.h_O, start_.t_grasp,
                                  t_end(), sample_times_, SampleMode::kStepToSamples, options_.integrator);
  } catch (const NumericalFailure&) {
    return false;
  }
  sample_step->clear();
  for (size_t i = 0, k = 0; i < nominal.step_times.size() && k < sample_times_.size(); ++i)
    if (std::abs(nominal.step_times[i] - sample_times_[k]) < 1e-12) {
      sample_step->push_back(static_cast<int>(i));
      ++k;
    }
  if (sample_step->size() != sample_times_.size()) return false;
  *step_times = std::move(nominal.step_times);
  return true;
}

bool StabilisationProblem::FreezeStepSequence(const Eigen::VectorXd& x) {
  if (x.size() != num_variables())
    throw std::invalid_argument("StabilisationProblem::FreezeStepSequence: x has size " + std::to_string(x.size()) +
                                ", expected " + std::to_string(num_variables()));
  frozen_steps_.clear();
  std::vector<double> steps;
  std::vector<int> sample_step;
  if (!StepSequence(x, &steps, &sample_step)) return false;
  frozen_steps_ = std::move(steps);
  frozen_sample_step_ = std::move(sample_step);
  return true;
}

bool StabilisationProblem::Evaluate(const Eigen::VectorXd& x, bool with_derivatives, NlpEvaluation* out) {
  if (x.size() != num_variables())
    throw std::invalid_argument("StabilisationProblem::Evaluate: x has size " + std::to_string(x.size()) +
                                ", expected " + std::to_string(num_variables()));
  if (out == nullptr) throw std::invalid_argument("StabilisationProblem::Evaluate: out must not be null");
  if (!x.allFinite()) return false;
  std::vector<double> step_times;
  std::vector<int> sample_step;
  if (!frozen_steps_.empty()) {
    step_times = frozen_steps_;
    sample_step = frozen_sample_step_;
  } else if (!StepSequence(x, &step_times, &sample_step)) {
    return false;
  }
  diagnostics_ = StabilisationDiagnostics();
  diagnostics_.integrator_steps = static_cast<int>(step_times.size()) - 1;

  const int m = num_constraints(), np = num_variables();
  out->g.resize(m);
  out->has_derivatives = with_derivatives;
  if (with_derivatives) {
    out->jac_g.setZero(m, np);
    out->grad_f.resize(np);
  }
  // Linear rows: exact by construction.
  if (const RowBlock& speed = rows_.Get(RowKind::kJointSpeed); speed.count > 0) {
    out->g.segment(speed.offset, speed.count) = speed_rows_ * x + speed_offset_;
    if (with_derivatives) out->jac_g.middleRows(speed.offset, speed.count) = speed_rows_;
    diagnostics_.max_joint_speed = out->g.segment(speed.offset, speed.count).cwiseAbs().maxCoeff();
  }
  if (const RowBlock& position = rows_.Get(RowKind::kJointPosition); position.count > 0) {
    out->g.segment(position.offset, position.count) = position_rows_ * x + position_offset_;
    if (with_derivatives) out->jac_g.middleRows(position.offset, position.count) = position_rows_;
  }
  try {
    if (with_derivatives) EvaluateNonlinear<AdScalar>(x, step_times, sample_step, out);
    else EvaluateNonlinear<double>(x, step_times, sample_step, out);
  } catch (const NumericalFailure&) {
    return false;
  }
  return std::isfinite(out->f) && out->g.allFinite() && (!with_derivatives || (out->jac_g.allFinite() && out->grad_f.allFinite()));
}

template <typename T>
void StabilisationProblem::EvaluateNonlinear(const Eigen::VectorXd& x, const std::vector<double>& step_times,
                                             const std::vector<int>& sample_step, NlpEvaluation* out) {
  constexpr bool kAd = !std::is_same_v<T, double>;
  const MultibodyModel& model = compound_.model;
  const int nd = num_variables();
  SplineTrajectory traj(layout_, x, start_.t_grasp);
  MultibodyData<T> data(model);
  JointSample<T> js;
  auto sample = [&](double t) {
    if constexpr (kAd) traj.Sample(t, js, nd); else traj.Sample(t, js);
  };
  Vec6<T> h_O;
  for (int i = 0; i < 6; ++i) h_O(i) = Lift<T>(compound_.h_O(i), nd);
  BaseState<T> x0;
  for (int i = 0; i < 7; ++i) x0(i) = Lift<T>(start_.base(i), nd);

  // Base states at every sample time, by the frozen-step replay (exact derivatives through it).
  std::vector<BaseState<T>> states;
  {
    JointTrajectoryFn<T> fn = [&](double t, JointSample<T>& s) {
      if constexpr (kAd) traj.Sample(t, s, nd); else traj.Sample(t, s);
    };
    states = ReplayBaseMotion<T>(model, data, fn, x0, h_O, step_times);
  }
  auto base_at_sample = [&](int s) -> const BaseState<T>& { return s < 0 ? x0 : states[sample_step[s]]; };
  diagnostics_.base_final = ValuesOf(states.back());

  const Pose<T> X_BT = compound_.X_BT.Cast<T>();
  std::vector<Posed> X_O_bodies(model.num_bodies());
  MultibodyData<double> data_values(model);
  SignedDistanceRequest request;
  SignedDistanceResult distances;
  diagnostics_.min_signed_distance = INFINITY;
  const double inv_f2 = 1.0 / (scenario_.gripper.max_force * scenario_.gripper.max_force);
  const double inv_n2 = 1.0 / (scenario_.gripper.max_torque * scenario_.gripper.max_torque);
  const double buffer = options_.distance_aggregation;
  const bool aggregate = n_distance_aggregates_ > 0;
  // As the approach's: pairs farther apart than the buffer add no term, so they are not computed.
  if (aggregate) request.cull_beyond_margin = buffer;
  std::vector<T> aggregates(n_distance_aggregates_, Lift<T>(0.0, nd));
  for (size_t k = 0; k < via_times_.size(); ++k) {
    sample(via_times_[k]);
    const Pose<T> X_OB = PoseOfState<T>(base_at_sample(via_sample_[k]));
    if (k > 0 && n_pairs_ > 0) {
      int row = rows_.Get(RowKind::kSignedDistance, static_cast<int>(k) - 1).offset;
      ForwardKinematics(model, data, X_OB, js.q);
      for (int b = 0; b < model.num_bodies(); ++b) X_O_bodies[b] = PoseValueOf(data.X_O[b]);
      // During the hold the Target rides on the holding body.
      const Pose<T> X_OT = data.X_O[compound_.body] * X_BT;
      const Posed X_OT_value = PoseValueOf(X_OT);
      data_values.X_O = X_O_bodies;
      ComputeSignedDistances(*world_, model, data_values, X_OT_value, request, &distances);
      for (int c = 0; c < n_pairs_; ++c) {
        const PairSignedDistance& d = distances.pairs[c];
        if (d.distance < diagnostics_.min_signed_distance) {
          diagnostics_.min_signed_distance = d.distance;
          diagnostics_.min_distance_pair = c;
        }
        const double lb = pairs_[c].margin;
        if (aggregate && !InAggregationBuffer(d.distance, lb, buffer)) continue;  // no term: no derivatives
        T distance;
        if constexpr (kAd) {
          // d = nhat . (b - a) to first order, the witness points fixed on their bodies.
          auto moving_point = [&](int body_index, const Vector3d& p_world) -> Vec3<AdScalar> {
            const CollisionBody& cb = scenario_.collision_bodies[body_index];
            const Posed& X_value = cb.on_target ? X_OT_value : X_O_bodies[cb.robot_body];
            const Vector3d p_local = X_value.Inverse() * p_world;
            return (cb.on_target ? X_OT : data.X_O[cb.robot_body]) * Vec3<AdScalar>(p_local.cast<AdScalar>());
          };
          const Vec3<AdScalar> a = moving_point(pairs_[c].a, d.p_Oa), b = moving_point(pairs_[c].b, d.p_Ob);
          AdDerivatives grad = AdZeroDerivatives();
          for (int i = 0; i < 3; ++i) {
            grad += d.nhat_AB_O(i) * b(i).derivatives();
            grad -= d.nhat_AB_O(i) * a(i).derivatives();
          }
          distance = AdScalar(d.distance, grad);
        } else {
          distance = d.distance;
        }
        if (aggregate) {
          aggregates[c] += AggregationTerm(distance, lb, buffer);
        } else {
          Store(distance, row++, out);
        }
      }
    }
    if (const RowBlock& wrench = rows_.Get(RowKind::kWrench, static_cast<int>(k)); wrench.count > 0) {
      int row = wrench.offset;
      const CompoundInstant<T> c = CompoundDynamics<T>(compound_, data, js, X_OB, h_O);
      const T f2 = c.force_E.squaredNorm(), n2 = c.torque_E.squaredNorm();
      diagnostics_.max_force = std::max(diagnostics_.max_force, std::sqrt(ValueOf(f2)));
      diagnostics_.max_torque = std::max(diagnostics_.max_torque, std::sqrt(ValueOf(n2)));
      Store(T(f2 * T(inv_f2)), row++, out);
      Store(T(n2 * T(inv_n2)), row++, out);
    }
  }
  int row = rows_.Get(RowKind::kSignedDistanceAggregate).offset;
  for (const T& g : aggregates) Store(g, row++, out);

  // Gamma_energy and A, Gauss-Legendre per knot span (the integrands are smooth inside a span).
  T gamma = Lift<T>(0.0, nd), acceleration = Lift<T>(0.0, nd);
  for (size_t i = 0; i < quad_times_.size(); ++i) {
    sample(quad_times_[i]);
    const Pose<T> X_OB = PoseOfState<T>(base_at_sample(quad_sample_[i]));
    const CompoundInstant<T> c = CompoundDynamics<T>(compound_, data, js, X_OB, h_O);
    const T power = c.tau.dot(js.qd);
    gamma += T(quad_weights_[i]) * power * power;
    acceleration += T(quad_weights_[i]) * js.qdd.squaredNorm();
  }
  diagnostics_.gamma_energy = ValueOf(gamma);
  diagnostics_.acceleration_integral = ValueOf(acceleration);
  const T f = T(options_.cost_scale) *
              (gamma * T(1.0 / gamma_0_) + T(options_.acceleration_weight / acceleration_0_) * acceleration);
  out->f = ValueOf(f);
  if constexpr (kAd) {
    out->grad_f = f.derivatives().head(nd);
  }
}

template void StabilisationProblem::EvaluateNonlinear<double>(const Eigen::VectorXd&, const std::vector<double>&,
                                                              const std::vector<int>&, NlpEvaluation*);
template void StabilisationProblem::EvaluateNonlinear<AdScalar>(const Eigen::VectorXd&, const std::vector<double>&,
                                                                const std::vector<int>&, NlpEvaluation*);

}  // namespace spingrasp
