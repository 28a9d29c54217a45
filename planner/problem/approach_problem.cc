// ApproachProblem: its options' check, the set-up of the via points, linear rows, row blocks and
// quadrature; the templated nonlinear evaluation that runs on double (values) and AdScalar (values
// and exact derivatives).
#include "planner/problem/approach_problem.h"

#include "planner/dynamics/angles.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <functional>
#include <sstream>
#include <stdexcept>

#include "planner/collision/collision_world.h"
#include "planner/dynamics/autodiff.h"
#include "planner/dynamics/joint_power.h"
#include "planner/dynamics/numerical_failure.h"
#include "planner/problem/nlp_rows.h"
#include "planner/problem/servicer_maneuver.h"
#include "planner/problem/spline_trajectory.h"

namespace spingrasp {

namespace {

using problem_internal::AggregationTerm;
using problem_internal::InAggregationBuffer;
using problem_internal::Lift;
using problem_internal::Store;

}  // namespace

bool ApproachOptions::IsValid(std::string* why) const {
  std::ostringstream e;
  std::string sub;
  if (quadrature_points < 1 || quadrature_points > 5) e << "quadrature_points must be 1..5, got " << quadrature_points;
  else if (!integrator.IsValid(&sub)) e << "integrator: " << sub;
  else if (!tracking.IsValid(&sub)) e << "tracking: " << sub;
  else if (!(limit_aggregation >= 0.0 && limit_aggregation < 1.0))
    e << "limit_aggregation must be in [0, 1) (a fraction of the half range), got " << limit_aggregation;
  else if (!(distance_aggregation >= 0.0 && distance_aggregation <= 1.0))
    e << "distance_aggregation must be in [0, 1] m, got " << distance_aggregation;
  else if (constrain_tracking && tracking_steps < 1) e << "tracking_steps must be >= 1, got " << tracking_steps;
  else if (!constrain_tracking && initial_tracking_rate_fraction > 1)
    e << "initial_tracking_rate_fraction must be in (0, 1], got " << initial_tracking_rate_fraction;
  else if (!(std::isfinite(cost_scale) && cost_scale > 0)) e << "cost_scale must be positive, got " << cost_scale;
  else if (free_grasp_shift && free_mating_point)
    e << "free_grasp_shift with free_mating_point is not implemented (the Servicer manoeuvre's rows read the "
         "unshifted Target motion)";
  else if (free_grasp_shift && !(std::isfinite(grasp_shift_lower) && std::isfinite(grasp_shift_upper) &&
                                 grasp_shift_lower <= grasp_shift_upper))
    e << "grasp shift bounds must be finite with lower <= upper, got [" << grasp_shift_lower << ", "
      << grasp_shift_upper << "]";
  if (why) *why = e.str();
  return e.str().empty();
}

ApproachProblem::ApproachProblem(const Scenario& scenario, const GraspTask& task, const ApproachOptions& options)
    : scenario_(scenario),
      task_(task),
      options_(options),
      layout_(JointSplineLayout::Approach(ApproachLayoutSpec{scenario.phases.approach, scenario.theta_in,
                                                            options.interior_points, options.degree,
                                                            scenario.robot.num_joints()})),
      target_(MakeTargetMotion(scenario, task)),
      collision_(std::make_unique<CollisionWorld>(scenario)) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("ApproachProblem: " + why);
  if (layout_.num_params() > kMaxAdDirections)
    throw std::invalid_argument("ApproachProblem: " + std::to_string(layout_.num_params()) +
                                " parameters exceed the AD limit of " + std::to_string(kMaxAdDirections));
  const int K = scenario.tolerances.via_points;
  if (K < 1) throw std::invalid_argument("ApproachProblem: via_points must be >= 1");
  const double t0 = scenario.phases.t0, T1 = scenario.phases.approach;
  for (int k = 1; k <= K; ++k) via_times_.push_back(t0 + T1 * k / K);

  const int n = layout_.num_joints(), np = layout_.num_params();
  n_joints_ = n;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(np);
  Eigen::MatrixXd derivs(n, 4);
  speed_rows_.resize(K * n, np);
  speed_offset_.resize(K * n);
  position_rows_.resize(K * n, np);
  position_offset_.resize(K * n);
  for (int k = 0; k < K; ++k) {
    const double tl = via_times_[k] - t0;
    layout_.Evaluate(zero, tl, derivs);
    speed_rows_.middleRows(k * n, n) = layout_.ParameterJacobian(tl, 1);
    speed_offset_.segment(k * n, n) = derivs.col(1);
    position_rows_.middleRows(k * n, n) = layout_.ParameterJacobian(tl, 0);
    position_offset_.segment(k * n, n) = derivs.col(0);
  }
  if (options_.speed_limits == ApproachOptions::SpeedLimits::kControlPoints) {
    // Velocity control points d (c_{j+1} - c_j) / (knot span); rows that p1 cannot change (between
    // the repeated start points) are dropped.
    AffineRows rows = problem_internal::MovableVelocityControlPointRows(layout_);
    speed_rows_ = std::move(rows.matrix);
    speed_offset_ = std::move(rows.offset);
    speed_joint_ = std::move(rows.joint);
  } else {
    speed_joint_.clear();
    for (int k = 0; k < K; ++k)
      for (int j = 0; j < n; ++j) speed_joint_.push_back(j);
  }
  for (int c = 0; c < static_cast<int>(scenario.pairs.size()); ++c)
    if (!scenario.pairs[c].is_grasp_contact && options_.check_collisions) tracking_pairs_.push_back(c);
  if (options_.constrain_tracking) {
    // Joint accelerations at the step ends up to the end of the blend from rest, where
    // the law's rates grow fastest: the dense validator bounds them, the speed rows alone do not.
    const double h = scenario.phases.tracking / options_.tracking_steps;
    n_acceleration_steps_ = 0;
    if (options_.tracking_acceleration_safety >= 0 && scenario.tolerances.joint_acceleration_limit > 0)
      while (n_acceleration_steps_ < options_.tracking_steps &&
             n_acceleration_steps_ * h < scenario.phases.tracking_ramp - 1e-9)
        ++n_acceleration_steps_;
  }
  if (options_.free_mating_point) {
    servicer_distances_ = std::make_unique<ServicerManeuverDistances>(scenario, *collision_, target_,
                                                                      scenario.servicer_maneuver.via_points);
  }
  BuildRows();
  if (num_variables() > kMaxAdDirections)
    throw std::invalid_argument("ApproachProblem: " + std::to_string(num_variables()) +
                                " variables exceed the AD limit of " + std::to_string(kMaxAdDirections));

  problem_internal::KnotSpanQuadrature(layout_.spline().knots(), options_.quadrature_points, t0, &quad_times_,
                                       &quad_weights_);
}

ApproachProblem::~ApproachProblem() = default;

int ApproachProblem::num_variables() const {
  return layout_.num_params() + (options_.free_mating_point ? 2 : 0) + (options_.free_grasp_shift ? 1 : 0);
}

double ApproachProblem::GraspShiftOf(const Eigen::VectorXd& x) const {
  if (!options_.free_grasp_shift) return 0.0;
  if (x.size() != num_variables())
    throw std::invalid_argument("ApproachProblem::GraspShiftOf: x has size " + std::to_string(x.size()) +
                                ", expected " + std::to_string(num_variables()));
  return x(num_variables() - 1);
}

TargetMotion ApproachProblem::TargetMotionAt(const Eigen::VectorXd& x) const {
  const double shift = GraspShiftOf(x);
  return TargetMotion(scenario_.target, target_.Orientation(target_.t_ref() + shift), target_.t_ref(),
                      target_.spin_rate());
}
int ApproachProblem::num_constraints() const { return rows_.size(); }

Vector2d ApproachProblem::MatingPointOf(const Eigen::VectorXd& x) const {
  if (options_.free_mating_point) {
    if (x.size() != num_variables())
      throw std::invalid_argument("ApproachProblem::MatingPointOf: x has size " + std::to_string(x.size()) +
                                  ", expected " + std::to_string(num_variables()));
    return x.segment<2>(layout_.num_params());
  }
  return options_.fixed_mating_point.value_or(scenario_.servicer_maneuver.observation_point);
}

Eigen::VectorXd ApproachProblem::StraightLineTo(const Eigen::VectorXd& theta,
                                                const std::optional<Vector2d>& mating_point) const {
  const Eigen::VectorXd p = layout_.StraightLineParameters(theta);
  Eigen::VectorXd x(num_variables());
  x.head(p.size()) = p;
  if (options_.free_mating_point)
    x.segment<2>(p.size()) = mating_point.value_or(scenario_.servicer_maneuver.observation_point);
  if (options_.free_grasp_shift)
    x(num_variables() - 1) = std::clamp(0.0, options_.grasp_shift_lower, options_.grasp_shift_upper);
  return x;
}

void ApproachProblem::VariableBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const {
  // In the approach layout every parameter is a control point of its joint (the final position or
  // an interior point), so control-point bounds are variable bounds.
  const Eigen::VectorXd lo = scenario_.robot.LowerLimits(), hi = scenario_.robot.UpperLimits();
  const double f = options_.position_limits == ApproachOptions::PositionLimits::kControlPoints
                       ? scenario_.tolerances.approach_range_fraction
                       : 1.0;
  lower->resize(num_variables());
  upper->resize(num_variables());
  for (int j = 0; j < layout_.num_joints(); ++j) {
    const double mid = 0.5 * (lo(j) + hi(j)), half = 0.5 * (hi(j) - lo(j));
    for (int i = 0; i < layout_.num_params_per_joint(); ++i) {
      (*lower)(layout_.ParameterOffset(j) + i) = mid - f * half;
      (*upper)(layout_.ParameterOffset(j) + i) = mid + f * half;
    }
  }
  if (options_.free_mating_point) {
    lower->segment<2>(layout_.num_params()) = scenario_.servicer_maneuver.lower;
    upper->segment<2>(layout_.num_params()) = scenario_.servicer_maneuver.upper;
  }
  if (options_.free_grasp_shift) {
    (*lower)(num_variables() - 1) = options_.grasp_shift_lower;
    (*upper)(num_variables() - 1) = options_.grasp_shift_upper;
  }
}

namespace {
Eigen::VectorXd Constant(int count, double value) { return Eigen::VectorXd::Constant(count, value); }
}  // namespace

std::string ApproachProblem::PairName(int c) const {
  return "(" + scenario_.collision_bodies[scenario_.pairs[c].a].name + ", " +
         scenario_.collision_bodies[scenario_.pairs[c].b].name + ")";
}

double ApproachProblem::MinHalfTurnCos2() const {
  // Base attitude: cos^2 of half the turn from the start, q_w^2 / |q|^2 >= cos^2(max / 2), with a
  // little safety for the turn between via points (the validator checks every 100 Hz sample).
  const double half_turn =
      0.5 * std::max(0.0, scenario_.tolerances.max_base_rotation_deg - options_.base_rotation_safety_deg) * kDegToRad;
  return std::cos(half_turn) * std::cos(half_turn);
}

void ApproachProblem::BuildRows() {
  BuildApproachRows();
  tracking_row_begin_ = rows_.size();
  if (options_.constrain_tracking) BuildTrackingRows();
}

void ApproachProblem::BuildApproachRows() {
  const int n = layout_.num_joints(), K = static_cast<int>(via_times_.size());
  const int n_pairs = static_cast<int>(scenario_.pairs.size());
  const bool aggregate = options_.distance_aggregation > 0.0;
  const Eigen::VectorXd vmax = scenario_.robot.VelocityLimits().cwiseMin(scenario_.tolerances.joint_speed_limit);
  const auto constant = Constant;
  const auto pair_name = [this](int c) { return PairName(c); };
  const double min_half_turn_cos2 = MinHalfTurnCos2();
  const bool base_rotation = scenario_.tolerances.max_base_rotation_deg > 0;
  {
    static const char* pregrasp[] = {"pregrasp_position_x", "pregrasp_position_y", "pregrasp_position_z",
                                     "closing_axis_dot_y_G", "closing_axis_dot_z_G", "approach_cone"};
    Eigen::VectorXd upper = constant(6, 0.0);
    upper(5) = INFINITY;  // z_E . z_G - cos(cone) >= 0
    rows_.Add(RowKind::kPregrasp, constant(6, 0.0), upper, [](int i) { return std::string(pregrasp[i]); });
  }
  {
    const int count = static_cast<int>(speed_rows_.rows());
    Eigen::VectorXd lower(count), upper(count);
    for (int i = 0; i < count; ++i) {
      lower(i) = -vmax(speed_joint_[i]);
      upper(i) = vmax(speed_joint_[i]);
    }
    const char* prefix = options_.speed_limits == ApproachOptions::SpeedLimits::kControlPoints
                             ? "joint_speed[control point row "
                             : "joint_speed[via row ";
    rows_.Add(RowKind::kJointSpeed, lower, upper, [this, prefix](int i) {
      return prefix + std::to_string(i) + "][joint " + std::to_string(speed_joint_[i] + 1) + "]";
    });
  }
  {
    const int via_points = options_.position_limits == ApproachOptions::PositionLimits::kViaPoints ? K : 0;
    Eigen::VectorXd lower(via_points * n), upper(via_points * n), l, u;
    problem_internal::JointRange(scenario_.robot, scenario_.tolerances.approach_range_fraction, &l, &u);
    for (int k = 0; k < via_points; ++k) {
      lower.segment(k * n, n) = l;
      upper.segment(k * n, n) = u;
    }
    rows_.Add(RowKind::kJointPosition, lower, upper, [n](int i) {
      return "joint_position[via " + std::to_string(i / n + 1) + "][joint " + std::to_string(i % n + 1) + "]";
    });
  }
  {
    const int points = options_.check_collisions ? (aggregate ? 1 : K) : 0;
    Eigen::VectorXd lower(points * n_pairs), upper(points * n_pairs);
    for (int k = 0; k < points; ++k)
      for (int c = 0; c < n_pairs; ++c) {
        lower(k * n_pairs + c) = aggregate ? -INFINITY : scenario_.pairs[c].margin + options_.distance_safety;
        upper(k * n_pairs + c) = aggregate ? 1.0 : INFINITY;
      }
    rows_.Add(RowKind::kSignedDistance, lower, upper, [aggregate, n_pairs, pair_name](int i) {
      if (aggregate) return "signed_distance_aggregate" + pair_name(i);
      return "signed_distance[via " + std::to_string(i / n_pairs + 1) + "]" + pair_name(i % n_pairs);
    });
  }
  {
    const int count = !options_.constrain_tracking && options_.initial_tracking_rate_fraction > 0 ? n : 0;
    Eigen::VectorXd bound(count);
    for (int j = 0; j < count; ++j)
      bound(j) = options_.initial_tracking_rate_fraction * (vmax(j) - options_.tracking_speed_safety);
    rows_.Add(RowKind::kInitialTrackingRates, -bound, bound, [](int j) {
      return "initial_tracking_joint_speed[joint " + std::to_string(j + 1) + "]";
    });
  }
  {
    // |MP - OP|^2 <= (v_max T / c)^2: the profile's peak speed c |MP - OP| / T within the limit.
    const int count = options_.free_mating_point ? 1 : 0;
    const ServicerManeuverSpec& m = scenario_.servicer_maneuver;
    const double reach = m.max_speed * m.duration / m.PeakSpeedFactor();
    rows_.Add(RowKind::kServicerSpeed, constant(count, -INFINITY), constant(count, reach * reach),
            [](int) { return std::string("servicer_maneuver_speed"); });
  }
  {
    const int count = options_.free_mating_point ? servicer_distances_->num_rows() : 0;
    Eigen::VectorXd lower(count);
    for (int r = 0; r < count; ++r) lower(r) = servicer_distances_->RequiredDistance(r) + options_.distance_safety;
    rows_.Add(RowKind::kServicerDistance, lower, constant(count, INFINITY),
            [this](int r) { return "servicer_maneuver_signed_distance" + servicer_distances_->RowName(r); });
  }
  {
    const int count = base_rotation ? K : 0;
    rows_.Add(RowKind::kBaseRotation, constant(count, min_half_turn_cos2), constant(count, INFINITY),
            [](int k) { return "base_rotation[via " + std::to_string(k + 1) + "]"; });
  }
}

void ApproachProblem::BuildTrackingRows() {
  const int n = layout_.num_joints();
  const bool aggregate = options_.distance_aggregation > 0.0;
  const Eigen::VectorXd vmax = scenario_.robot.VelocityLimits().cwiseMin(scenario_.tolerances.joint_speed_limit);
  const auto constant = Constant;
  const auto pair_name = [this](int c) { return PairName(c); };
  const double min_half_turn_cos2 = MinHalfTurnCos2();
  const bool base_rotation = scenario_.tolerances.max_base_rotation_deg > 0;

  Eigen::VectorXd joint_lower, joint_upper;
  problem_internal::JointRange(scenario_.robot, scenario_.tolerances.stabilisation_range_fraction, &joint_lower,
                               &joint_upper);
  joint_lower.array() += options_.tracking_limit_safety;
  joint_upper.array() -= options_.tracking_limit_safety;
  const Eigen::VectorXd speed = vmax.array() - options_.tracking_speed_safety;
  tracking_position_lower_ = joint_lower;
  tracking_position_upper_ = joint_upper;
  tracking_speed_limit_ = speed;
  tracking_acceleration_limit_ = scenario_.tolerances.joint_acceleration_limit - options_.tracking_acceleration_safety;
  const bool aggregate_limits = options_.limit_aggregation > 0.0;
  const int step_limits = aggregate_limits ? 0 : n;
  const int step_distances = aggregate ? 0 : static_cast<int>(tracking_pairs_.size());
  Eigen::VectorXd distance_lower(step_distances);
  for (int i = 0; i < step_distances; ++i)
    distance_lower(i) = scenario_.pairs[tracking_pairs_[i]].margin + options_.distance_safety;
  for (int k = 0; k < options_.tracking_steps; ++k) {
    const std::string at = "[tracking step " + std::to_string(k + 1) + "]";
    rows_.Add(RowKind::kTrackingPosition, joint_lower.head(step_limits), joint_upper.head(step_limits),
            [at](int j) { return "tracking_joint_position" + at + "[joint " + std::to_string(j + 1) + "]"; });
    rows_.Add(RowKind::kTrackingSpeed, -speed.head(step_limits), speed.head(step_limits),
            [at](int j) { return "tracking_joint_speed" + at + "[joint " + std::to_string(j + 1) + "]"; });
    rows_.Add(RowKind::kTrackingDistance, distance_lower, constant(step_distances, INFINITY),
            [this, at, pair_name](int i) { return "tracking_signed_distance" + at + pair_name(tracking_pairs_[i]); });
  }
  {
    // Grasp pose: half the validator's tolerances, so that the adaptive re-simulation passes too.
    static const char* grasp[] = {"grasp_position_x", "grasp_position_y", "grasp_position_z", "grasp_closing_dot_y_G",
                                  "grasp_closing_dot_z_G"};
    const double pos = 0.5 * scenario_.tolerances.pose_position;
    const double ang = std::sin(0.5 * scenario_.tolerances.pose_orientation_deg * kDegToRad);
    Eigen::VectorXd bound(5);
    bound << pos, pos, pos, ang, ang;
    rows_.Add(RowKind::kGraspPose, -bound, bound, [](int i) { return std::string(grasp[i]); });
  }
  // theta_2+ (the stabilisation's end) extrapolated from the grasp state must stay in range.
  rows_.Add(RowKind::kExtension, joint_lower, joint_upper,
          [](int j) { return "extension_joint_position[joint " + std::to_string(j + 1) + "]"; });
  {
    const int count = base_rotation ? 1 : 0;
    rows_.Add(RowKind::kGraspBaseRotation, constant(count, min_half_turn_cos2), constant(count, INFINITY),
            [](int) { return std::string("grasp_base_rotation"); });
  }
  {
    const double a_max = tracking_acceleration_limit_;
    const int count = aggregate_limits ? 0 : n_acceleration_steps_ * n;
    rows_.Add(RowKind::kTrackingAcceleration, constant(count, -a_max), constant(count, a_max), [n](int a) {
      return "tracking_joint_acceleration[tracking step " + std::to_string(a / n + 1) + "][joint " +
             std::to_string(a % n + 1) + "]";
    });
  }
  {
    const int count = aggregate ? static_cast<int>(tracking_pairs_.size()) : 0;
    rows_.Add(RowKind::kTrackingDistanceAggregate, constant(count, -INFINITY), constant(count, 1.0),
            [this, pair_name](int i) { return "tracking_signed_distance_aggregate" + pair_name(tracking_pairs_[i]); });
  }
  {
    const int count = aggregate_limits ? (n_acceleration_steps_ > 0 ? 3 : 2) * n : 0;
    rows_.Add(RowKind::kTrackingLimitAggregate, constant(count, -INFINITY), constant(count, 1.0), [n](int i) {
      static const char* kinds[] = {"position", "speed", "acceleration"};
      return std::string("tracking_joint_") + kinds[i / n] + "_aggregate[joint " + std::to_string(i % n + 1) + "]";
    });
  }
}

void ApproachProblem::ConstraintBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const {
  rows_.Bounds(lower, upper);
}

std::string ApproachProblem::ConstraintName(int i) const { return rows_.Name(i); }

void ApproachProblem::FreezeStepSequence(const Eigen::VectorXd& x) {
  frozen_steps_.clear();
  SplineTrajectory traj(layout_, x.head(layout_.num_params()), scenario_.phases.t0);
  const Posed X_OB0(Matrix3d::Identity(), PositionOfMatingPoint(MatingPointOf(x)));
  frozen_steps_ = IntegrateBaseMotion(scenario_.robot, traj.AsFunction(), StateOfPose(X_OB0), Vector6d::Zero(),
                                      scenario_.phases.t0, scenario_.phases.t0 + scenario_.phases.approach, via_times_,
                                      SampleMode::kStepToSamples, options_.integrator)
                      .step_times;
}

bool ApproachProblem::Evaluate(const Eigen::VectorXd& x, bool with_derivatives, NlpEvaluation* out) {
  if (x.size() != num_variables())
    throw std::invalid_argument("ApproachProblem::Evaluate: x has size " + std::to_string(x.size()) + ", expected " +
                                std::to_string(num_variables()));
  if (!x.allFinite()) return false;
  const int n_spline = layout_.num_params();
  SplineTrajectory traj(layout_, x.head(n_spline), scenario_.phases.t0);
  const Posed X_OB0(Matrix3d::Identity(), PositionOfMatingPoint(MatingPointOf(x)));
  BaseMotionResult nominal;
  if (!frozen_steps_.empty()) {
    nominal.step_times = frozen_steps_;
  } else {
    try {
      nominal = IntegrateBaseMotion(scenario_.robot, traj.AsFunction(), StateOfPose(X_OB0), Vector6d::Zero(), scenario_.phases.t0,
                                    scenario_.phases.t0 + scenario_.phases.approach, via_times_,
                                    SampleMode::kStepToSamples, options_.integrator);
    } catch (const NumericalFailure&) {
      return false;
    }
  }
  std::vector<int> via_index;
  for (size_t i = 0, k = 0; i < nominal.step_times.size() && k < via_times_.size(); ++i)
    if (std::abs(nominal.step_times[i] - via_times_[k]) < 1e-12) {
      via_index.push_back(static_cast<int>(i));
      ++k;
    }
  if (via_index.size() != via_times_.size()) return false;
  diagnostics_ = ApproachDiagnostics();
  diagnostics_.integrator_steps = static_cast<int>(nominal.step_times.size()) - 1;

  const int m = num_constraints(), np = num_variables();
  out->g.resize(m);
  out->has_derivatives = with_derivatives;
  if (with_derivatives) {
    out->jac_g.setZero(m, np);
    out->grad_f.resize(np);
  }
  // Linear rows: exact by construction.
  const RowBlock& speed = Block(RowKind::kJointSpeed);
  out->g.segment(speed.offset, speed.count) = speed_rows_ * x.head(n_spline) + speed_offset_;
  if (with_derivatives) out->jac_g.block(speed.offset, 0, speed.count, n_spline) = speed_rows_;
  diagnostics_.max_joint_speed = out->g.segment(speed.offset, speed.count).cwiseAbs().maxCoeff();
  const RowBlock& position = Block(RowKind::kJointPosition);
  if (position.count > 0) {
    out->g.segment(position.offset, position.count) = position_rows_ * x.head(n_spline) + position_offset_;
    if (with_derivatives) out->jac_g.block(position.offset, 0, position.count, n_spline) = position_rows_;
  }
  try {
    if (with_derivatives) {
      EvaluateNonlinear<AdScalar>(x, nominal.step_times, via_index, nullptr, out);
    } else {
      // The adaptive run just computed the via-point states on these very steps with the same
      // tableau: replaying them would double a value evaluation's base-motion work.
      const bool integrated = frozen_steps_.empty() && nominal.samples.size() == via_times_.size();
      EvaluateNonlinear<double>(x, nominal.step_times, via_index, integrated ? &nominal.samples : nullptr, out);
    }
  } catch (const NumericalFailure&) {
    return false;
  }
  return std::isfinite(out->f) && out->g.allFinite();
}

template <typename T>
void ApproachProblem::EvaluateNonlinear(const Eigen::VectorXd& x, const std::vector<double>& step_times,
                                        const std::vector<int>& via_index,
                                        const std::vector<BaseStated>* integrated_via_states, NlpEvaluation* out) {
  constexpr bool kAd = !std::is_same_v<T, double>;
  const MultibodyModel& robot = scenario_.robot;
  const int nd = num_variables(), n_spline = layout_.num_params();
  SplineTrajectory traj(layout_, x.head(n_spline), scenario_.phases.t0);
  const Vector2d mating_point = MatingPointOf(x);
  // The grasp-time shift: the Target's motion is read at t + shift (null: no shift variable).
  const int shift_index = options_.free_grasp_shift ? nd - 1 : -1;
  const double shift_value = GraspShiftOf(x);
  T shift_variable = Lift<T>(shift_value, nd);
  if constexpr (kAd) {
    if (shift_index >= 0) shift_variable = AdVariable(shift_value, nd, shift_index);
  }
  const T* shift = shift_index >= 0 ? &shift_variable : nullptr;
  MultibodyData<T> data(robot);
  JointSample<T> js;
  auto sample = [&](double t) {
    if constexpr (kAd) traj.Sample(t, js, nd); else traj.Sample(t, js);
  };

  // Base states at the via points, by the frozen-step replay (exact derivatives through it).
  std::vector<BaseState<T>> via_states;
  if constexpr (!kAd) {
    if (integrated_via_states) via_states = *integrated_via_states;
  }
  if (via_states.empty()) {
    BaseState<T> x0;
    const BaseStated x0d = StateOfPose(Posed(Matrix3d::Identity(), PositionOfMatingPoint(mating_point)));
    for (int i = 0; i < 7; ++i) x0(i) = Lift<T>(x0d(i), nd);
    if constexpr (kAd) {
      // The base starts at the mating point: its x and z are the last two variables when free.
      if (options_.free_mating_point) {
        x0(0).derivatives()(n_spline) = 1.0;
        x0(2).derivatives()(n_spline + 1) = 1.0;
      }
    }
    Vec6<T> h0;
    for (int i = 0; i < 6; ++i) h0(i) = Lift<T>(0.0, nd);
    JointTrajectoryFn<T> fn = [&](double t, JointSample<T>& s) {
      if constexpr (kAd) traj.Sample(t, s, nd); else traj.Sample(t, s);
    };
    const auto states = ReplayBaseMotion<T>(robot, data, fn, x0, h0, step_times);
    for (int idx : via_index) via_states.push_back(states[idx]);
  }

  // Signed distances at every via point; derivatives through the witness points fixed on their bodies.
  const int n_pairs = static_cast<int>(scenario_.pairs.size());
  const RowBlock& distance_rows = Block(RowKind::kSignedDistance);
  int row = distance_rows.offset;
  std::vector<Posed> X_O_bodies(robot.num_bodies());
  MultibodyData<double> data_values(robot);
  SignedDistanceResult distances;
  SignedDistanceRequest request;
  diagnostics_.min_signed_distance = INFINITY;
  // d = nhat . (p_b - p_a) to first order; the witness points move with their bodies (Target bodies
  // do not depend on x). `point_derivatives` gives a robot point's derivatives (3 x directions) from
  // its body and position in O at the configuration the distance was computed at.
  using PointDerivatives = Eigen::Matrix<double, 3, kMaxAdDirections>;
  const double buffer = options_.distance_aggregation;
  // Aggregated rows take a term only from points inside the buffer (d < margin + safety + buffer):
  // pairs whose bounding spheres are farther apart are not computed (the rows are bit for bit the
  // same; diagnostics_.min_signed_distance then covers the pairs computed).
  if (buffer > 0.0) request.cull_beyond_margin = options_.distance_safety + buffer;
  auto DistanceOf = [&](int c, const PairSignedDistance& d,
                        const std::function<PointDerivatives(int, const Vector3d&)>& point_derivatives) -> T {
    if constexpr (kAd) {
      AdScalar value = AdConstant(d.distance, nd);
      const CollisionPair& pair = scenario_.pairs[c];
      auto moving = [&](int body_index, const Vector3d& p_world) -> PointDerivatives {
        const CollisionBody& cb = scenario_.collision_bodies[body_index];
        if (!cb.on_target) return point_derivatives(cb.robot_body, p_world);
        // A Target point moves only with the grasp-time shift: it turns about the fixed centre of
        // mass at the constant angular velocity, d p / d shift = omega x (p - p_com).
        PointDerivatives target_point = PointDerivatives::Zero();
        if (shift_index >= 0)
          target_point.col(shift_index) = target_.AngularVelocity_O().cross(Vector3d(p_world - target_.p_O_com()));
        return target_point;
      };
      value.derivatives() = (d.nhat_AB_O.transpose() * (moving(pair.b, d.p_Ob) - moving(pair.a, d.p_Oa))).transpose();
      return value;
    } else {
      return d.distance;
    }
  };
  // One row per pair and point (aggregate null: stored at *row, which advances), or the point's term
  // added to the pair's aggregated row; a point outside the buffer adds nothing, and its
  // witness-point derivatives are not formed.
  auto StoreDistance = [&](int c, const PairSignedDistance& d, T* aggregate, int* row,
                           const std::function<PointDerivatives(int, const Vector3d&)>& point_derivatives) {
    if (d.distance < diagnostics_.min_signed_distance) {
      diagnostics_.min_signed_distance = d.distance;
      diagnostics_.min_distance_pair = c;
    }
    if (aggregate == nullptr) {
      Store(DistanceOf(c, d, point_derivatives), (*row)++, out);
      return;
    }
    const double lb = scenario_.pairs[c].margin + options_.distance_safety;
    if (!InAggregationBuffer(d.distance, lb, buffer)) return;
    *aggregate += AggregationTerm(DistanceOf(c, d, point_derivatives), lb, buffer);
  };
  std::vector<T> aggregates(buffer > 0.0 ? n_pairs : 0, Lift<T>(0.0, nd));
  // Through a body pose held in AdScalar (the tracking law's data.X_O).
  auto derivatives_through_ad_poses = [&](int robot_body, const Vector3d& p_world) -> PointDerivatives {
    PointDerivatives out_d = PointDerivatives::Zero();
    if constexpr (kAd) {
      const Vector3d p_local = X_O_bodies[robot_body].Inverse() * p_world;
      const Vec3<AdScalar> p = data.X_O[robot_body] * p_local.cast<AdScalar>();
      for (int i = 0; i < 3; ++i) out_d.row(i) = p(i).derivatives().transpose();
    }
    return out_d;
  };
  // At a via point the configuration is the base state (AdScalar from the replay) and the spline's
  // joint angles: kinematics in double, and the point's derivatives in closed form,
  //   dp = dp_OB + dR_OB p_B + sum over the joints k below the body of (a_k x (p - o_k)) dtheta_k,
  // a_k and o_k joint k's axis and origin in O. An AdScalar forward kinematics at every via point
  // cost a fifth of the stage-1 gradient.
  PointDerivatives dp_OB = PointDerivatives::Zero();
  std::array<PointDerivatives, 3> dR_OB_cols;  // column c: derivatives of R_OB's column c
  Eigen::Matrix<double, Eigen::Dynamic, kMaxAdDirections> dq(robot.num_joints(), kMaxAdDirections);
  Posed X_OB_value;
  auto derivatives_at_via_point = [&](int robot_body, const Vector3d& p_world) -> PointDerivatives {
    const Vector3d p_B = X_OB_value.R.transpose() * (p_world - X_OB_value.p);
    PointDerivatives out_d = dp_OB;
    for (int col = 0; col < 3; ++col) out_d += p_B(col) * dR_OB_cols[col];
    for (int i = robot_body; i > 0; i = robot.body(i).parent) {
      const Vector3d axis_O = X_O_bodies[i].R * robot.body(i).axis;
      out_d += axis_O.cross(Vector3d(p_world - X_O_bodies[i].p)) * dq.row(i - 1);
    }
    return out_d;
  };
  for (size_t k = 0; k < via_times_.size() && distance_rows.count > 0; ++k) {
    sample(via_times_[k]);
    const Pose<T> X_OB = PoseOfState<T>(via_states[k]);
    X_OB_value = Posed(X_OB.R.unaryExpr([](const T& v) { return ValueOf(v); }),
                       X_OB.p.unaryExpr([](const T& v) { return ValueOf(v); }));
    const Eigen::VectorXd q_value = js.q.unaryExpr([](const T& v) { return ValueOf(v); });
    if constexpr (kAd) {
      for (int i = 0; i < 3; ++i) {
        dp_OB.row(i) = X_OB.p(i).derivatives().transpose();
        for (int col = 0; col < 3; ++col) dR_OB_cols[col].row(i) = X_OB.R(i, col).derivatives().transpose();
      }
      for (int j = 0; j < robot.num_joints(); ++j) dq.row(j) = js.q(j).derivatives().transpose();
    }
    ForwardKinematics(robot, data_values, X_OB_value, q_value);
    X_O_bodies = data_values.X_O;
    const Posed X_OT = target_.BodyPose(via_times_[k] + shift_value);
    ComputeSignedDistances(*collision_, robot, data_values, X_OT, request, &distances);
    for (int c = 0; c < n_pairs; ++c)
      StoreDistance(c, distances.pairs[c], aggregates.empty() ? nullptr : &aggregates[c], &row,
                    derivatives_at_via_point);
  }
  if (distance_rows.count > 0)
    for (const T& g : aggregates) Store(g, row++, out);
  assert(row == distance_rows.end());

  // Pre-grasp at the end of the approach: the point d_pre ahead of the tool along z_E is the grasp
  // point, x_E is parallel to the ring tangent x_G, and z_E is within the cone about z_G.
  const double tf = via_times_.back();
  sample(tf);
  const VecX<T> q_final = js.q;
  const BaseState<T> base_final = via_states.back();
  ForwardKinematics(robot, data, PoseOfState<T>(base_final), js.q);
  const Pose<T> X_OE_final = FramePose(robot, data, scenario_.gripper.tool_frame);
  {
    const Pose<T> X_OG = GraspFrameAt(target_, tf, shift);
    const Vec3<T> z_E = X_OE_final.R.col(2), x_E = X_OE_final.R.col(0);
    const Vec3<T> p_pre = X_OE_final.p + T(scenario_.gripper.d_pre) * z_E;
    const int pre = Block(RowKind::kPregrasp).offset;
    for (int i = 0; i < 3; ++i) Store(T(p_pre(i) - X_OG.p(i)), pre + i, out);
    Store(T(x_E.dot(Vec3<T>(X_OG.R.col(1)))), pre + 3, out);
    Store(T(x_E.dot(Vec3<T>(X_OG.R.col(2)))), pre + 4, out);
    Store(T(z_E.dot(Vec3<T>(X_OG.R.col(2))) - T(std::cos(scenario_.gripper.approach_cone_deg * kDegToRad))), pre + 5,
          out);
    const Pose<T> X_OB = PoseOfState<T>(base_final);
    diagnostics_.X_OB_final = Posed(X_OB.R.unaryExpr([](const T& v) { return ValueOf(v); }),
                                    X_OB.p.unaryExpr([](const T& v) { return ValueOf(v); }));
  }

  if (const RowBlock& rates = Block(RowKind::kInitialTrackingRates); rates.count > 0) {
    // The rates the law fades in to: bounding them keeps the approach's end where tracking can start.
    TrackingReference<T> ref = MakeTrackingReference(scenario_, target_, X_OE_final, tf, shift);
    ref.fade_in = false;
    const VecX<T> qd =
        TrackingJointRates<T>(scenario_, target_, ref, options_.tracking, data, q_final, base_final, tf, nullptr, shift);
    for (int j = 0; j < rates.count; ++j) Store(qd(j), rates.offset + j, out);
  }

  // Phase 0: the Servicer manoeuvre's speed and its sampled distances, functions of the mating point only.
  if (const RowBlock& servicer_speed = Block(RowKind::kServicerSpeed); servicer_speed.count > 0) {
    const Vector2d d = mating_point - scenario_.servicer_maneuver.observation_point;
    row = servicer_speed.offset;
    out->g(row) = d.squaredNorm();
    if constexpr (kAd) out->jac_g.block<1, 2>(row, n_spline) = 2.0 * d.transpose();
    std::vector<ServicerManeuverDistances::Row> rows;
    servicer_distances_->Evaluate(mating_point, &rows);
    row = Block(RowKind::kServicerDistance).offset;
    for (const ServicerManeuverDistances::Row& r : rows) {
      out->g(row) = r.distance;
      if constexpr (kAd) out->jac_g.block<1, 2>(row, n_spline) = r.gradient.transpose();
      ++row;
    }
    assert(row == Block(RowKind::kServicerDistance).end());
  }

  // Base attitude at the via points (start attitude: identity), cos^2 of half its turn.
  auto half_turn_cos2 = [](const BaseState<T>& xb) {
    const Vec4<T> q = xb.template tail<4>();
    return T(q(0) * q(0) / q.squaredNorm());
  };
  const RowBlock& base_rotation = Block(RowKind::kBaseRotation);
  for (int k = 0; k < base_rotation.count; ++k) Store(half_turn_cos2(via_states[k]), base_rotation.offset + k, out);

  // Tracking: the IK law integrated with fixed-step RK4 from the end of the approach; constraints at
  // every step end, and the grasp pose at the end.
  if (options_.constrain_tracking) {
    const int n = robot.num_joints();
    const TrackingReference<T> ref = MakeTrackingReference(scenario_, target_, X_OE_final, tf, shift);
    using State = Eigen::Matrix<T, Eigen::Dynamic, 1>;
    auto f = [&](double t, const State& y) {
      Vec6<T> V_B;
      const BaseState<T> xb = y.template tail<7>();
      const VecX<T> qd = TrackingJointRates<T>(scenario_, target_, ref, options_.tracking, data, VecX<T>(y.head(n)), xb, t, &V_B,
                                                shift);
      State dy(n + 7);
      dy.head(n) = qd;
      dy.template segment<3>(n) = PoseOfState<T>(xb).R * Vec3<T>(V_B.template tail<3>());
      dy.template tail<4>() = QuatDerivative<T>(Vec4<T>(xb.template tail<4>()), Vec3<T>(V_B.template head<3>()));
      return dy;
    };
    State y(n + 7);
    y << q_final, base_final;
    const double h = scenario_.phases.tracking / options_.tracking_steps;
    // The rates at a step end are the next step's first stage: one evaluation serves both.
    State k1 = f(tf, y);
    // Accelerations as the rates' change along the flow over 10 ms, (f(t + d, y + d f) - f) / d: the
    // validator's own measure (rate change between 100 Hz samples). A much shorter d would divide the
    // AD path's round-off (its closed-form partials are not bit-identical to the value path) by d.
    // Stored after the whole block, behind the grasp rows.
    constexpr double kAccelerationDt = 1e-2;
    std::vector<T> accelerations;
    accelerations.reserve(n_acceleration_steps_ * n);
    const RowBlock& aggregate_rows = Block(RowKind::kTrackingDistanceAggregate);
    std::vector<T> tracking_aggregates(aggregate_rows.count, Lift<T>(0.0, nd));
    // limit_aggregation: per joint, the terms of its positions, speeds and accelerations.
    const RowBlock& limit_rows = Block(RowKind::kTrackingLimitAggregate);
    std::vector<T> limit_aggregates(limit_rows.count, Lift<T>(0.0, nd));
    auto AddLimitTerm = [&](const T& v, double lo, double hi, T* aggregate) {
      const double buffer = options_.limit_aggregation * 0.5 * (hi - lo);
      if (problem_internal::InLimitBuffer(ValueOf(v), lo, hi, buffer))
        *aggregate += problem_internal::LimitAggregationTerm(v, lo, hi, buffer);
    };
    for (int k = 0; k < options_.tracking_steps; ++k) {
      const double t = tf + k * h;
      const State k2 = f(t + 0.5 * h, State(y + T(0.5 * h) * k1));
      const State k3 = f(t + 0.5 * h, State(y + T(0.5 * h) * k2));
      const State k4 = f(t + h, State(y + T(h) * k3));
      y = State(y + T(h / 6.0) * (k1 + T(2.0) * k2 + T(2.0) * k3 + k4));
      const double t_next = tf + (k + 1) * h;
      const VecX<T> q = y.head(n);
      k1 = f(t_next, y);
      const VecX<T> qd = k1.head(n);
      if (limit_aggregates.empty()) {
        const int position_row = Block(RowKind::kTrackingPosition, k).offset;
        const int speed_row = Block(RowKind::kTrackingSpeed, k).offset;
        for (int j = 0; j < n; ++j) Store(q(j), position_row + j, out);
        for (int j = 0; j < n; ++j) Store(qd(j), speed_row + j, out);
      } else {
        for (int j = 0; j < n; ++j) {
          AddLimitTerm(q(j), tracking_position_lower_(j), tracking_position_upper_(j), &limit_aggregates[j]);
          AddLimitTerm(qd(j), -tracking_speed_limit_(j), tracking_speed_limit_(j), &limit_aggregates[n + j]);
        }
      }
      // TrackingJointRates left data.X_O at this state: distances and their gradients from it.
      for (int b = 0; b < robot.num_bodies(); ++b)
        X_O_bodies[b] = Posed(data.X_O[b].R.unaryExpr([](const T& v) { return ValueOf(v); }),
                              data.X_O[b].p.unaryExpr([](const T& v) { return ValueOf(v); }));
      const RowBlock& step_distances = Block(RowKind::kTrackingDistance, k);
      row = step_distances.offset;
      if (!tracking_pairs_.empty()) {
        data_values.X_O = X_O_bodies;
        request.skip_grasp_contact = true;
        ComputeSignedDistances(*collision_, robot, data_values, target_.BodyPose(t_next + shift_value), request,
                               &distances);
        for (size_t i = 0; i < tracking_pairs_.size(); ++i)
          StoreDistance(tracking_pairs_[i], distances.pairs[tracking_pairs_[i]],
                        tracking_aggregates.empty() ? nullptr : &tracking_aggregates[i], &row,
                        derivatives_through_ad_poses);
      }
      assert(row == step_distances.end());
      if (k + 1 == options_.tracking_steps) {
        const Pose<T> X_OE = FramePose(robot, data, scenario_.gripper.tool_frame);
        const Pose<T> X_OG = GraspFrameAt(target_, t_next, shift);
        const int grasp_row = Block(RowKind::kGraspPose).offset;
        for (int i = 0; i < 3; ++i) Store(T(X_OE.p(i) - X_OG.p(i)), grasp_row + i, out);
        const Vec3<T> x_E = X_OE.R.col(0);
        Store(T(x_E.dot(Vec3<T>(X_OG.R.col(1)))), grasp_row + 3, out);
        Store(T(x_E.dot(Vec3<T>(X_OG.R.col(2)))), grasp_row + 4, out);
        // The extension keeps following the Target for tracking_extension seconds: its end, to first
        // order, must leave the stabilisation a reachable goal.
        const int extension_row = Block(RowKind::kExtension).offset;
        for (int j = 0; j < n; ++j)
          Store(T(q(j) + T(scenario_.phases.tracking_extension) * qd(j)), extension_row + j, out);
        if (const RowBlock& grasp_rotation = Block(RowKind::kGraspBaseRotation); grasp_rotation.count > 0)
          Store(half_turn_cos2(BaseState<T>(y.template tail<7>())), grasp_rotation.offset, out);
      }
      // After the grasp rows: evaluating the law ahead leaves `data` at the state 10 ms on, which the
      // grasp rows' tool pose must not see (with few steps the last step end is inside the blend).
      if (k < n_acceleration_steps_) {
        const State ahead = f(t_next + kAccelerationDt, State(y + T(kAccelerationDt) * k1));
        for (int j = 0; j < n; ++j) {
          const T a = (ahead(j) - k1(j)) / T(kAccelerationDt);
          if (limit_aggregates.empty())
            accelerations.push_back(a);
          else
            AddLimitTerm(a, -tracking_acceleration_limit_, tracking_acceleration_limit_, &limit_aggregates[2 * n + j]);
        }
      }
    }
    row = Block(RowKind::kTrackingAcceleration).offset;
    for (const T& a : accelerations) Store(a, row++, out);
    assert(row == Block(RowKind::kTrackingAcceleration).end());
    row = aggregate_rows.offset;
    for (const T& g : tracking_aggregates) Store(g, row++, out);
    assert(row == aggregate_rows.end());
    row = limit_rows.offset;
    for (const T& g : limit_aggregates) Store(g, row++, out);
    assert(row == limit_rows.end());
  }

  // Gamma_energy = integral of (tau . theta_dot)^2, Gauss-Legendre per knot span (smooth inside). The
  // joint power and its partials in (q, qd, qdd) in closed form (planner/dynamics/joint_power.h),
  // chained with the spline's derivatives: the same P as tau . qd from the inverse dynamics, whose
  // 16-direction AD was half of a stage-1 gradient.
  T gamma = Lift<T>(0.0, nd);
  for (size_t i = 0; i < quad_times_.size(); ++i) {
    sample(quad_times_[i]);
    const Eigen::VectorXd q = js.q.unaryExpr([](const T& v) { return ValueOf(v); });
    const Eigen::VectorXd qd = js.qd.unaryExpr([](const T& v) { return ValueOf(v); });
    const Eigen::VectorXd qdd = js.qdd.unaryExpr([](const T& v) { return ValueOf(v); });
    T power;
    if constexpr (kAd) {
      const JointPower jp = FreeFloatingJointPower(robot, q, qd, qdd);
      AdDerivatives d = AdZeroDerivatives();
      for (int j = 0; j < robot.num_joints(); ++j)
        d += jp.d_q(j) * js.q(j).derivatives() + jp.d_qd(j) * js.qd(j).derivatives() +
             jp.d_qdd(j) * js.qdd(j).derivatives();
      power = AdScalar(jp.power, d);
    } else {
      power = FreeFloatingJointPowerValue(robot, data_values, q, qd, qdd);
    }
    gamma += T(quad_weights_[i]) * power * power;
  }
  diagnostics_.gamma_energy = ValueOf(gamma);
  T f = T(options_.cost_scale) * gamma;
  if (scenario_.costs.base_rotation > 0) {
    // Mean over the via points of sin^2(turn / 2) = 1 - q_w^2 / |q|^2 (start attitude: identity).
    T turn = Lift<T>(0.0, nd);
    for (const BaseState<T>& xb : via_states) {
      const Vec4<T> q = xb.template tail<4>();
      turn += T(1.0) - q(0) * q(0) / q.squaredNorm();
    }
    f += T(options_.cost_scale * scenario_.costs.base_rotation / static_cast<double>(via_states.size())) * turn;
  }
  if (options_.free_mating_point) {
    // The Servicer manoeuvre's cost (ServicerManeuverSpec::cost_weight): without it the optimizer
    // would move the Servicer instead of the arm.
    const double w = options_.cost_scale * scenario_.servicer_maneuver.cost_weight;
    const Vector2d d = mating_point - scenario_.servicer_maneuver.observation_point;
    T term = Lift<T>(w * d.squaredNorm(), nd);
    if constexpr (kAd) {
      term.derivatives()(n_spline) = 2.0 * w * d(0);
      term.derivatives()(n_spline + 1) = 2.0 * w * d(1);
    }
    f += term;
  }
  out->f = ValueOf(f);
  if constexpr (kAd) {
    out->grad_f = f.derivatives().head(nd);
  }
}

template void ApproachProblem::EvaluateNonlinear<double>(const Eigen::VectorXd&, const std::vector<double>&,
                                                         const std::vector<int>&, const std::vector<BaseStated>*,
                                                         NlpEvaluation*);
template void ApproachProblem::EvaluateNonlinear<AdScalar>(const Eigen::VectorXd&, const std::vector<double>&,
                                                           const std::vector<int>&, const std::vector<BaseStated>*,
                                                           NlpEvaluation*);

GraspTask GraspTask::FromDegrees(double phi1, double phi2, double phi3, double spin) {
  for (double v : {phi1, phi2, phi3, spin})
    if (!std::isfinite(v)) throw std::invalid_argument("GraspTask: non-finite angle or spin rate");
  if (std::abs(spin) > 90.0)
    throw std::invalid_argument("GraspTask: spin rate " + std::to_string(spin) + " deg/s is outside [-90, 90]");
  GraspTask t;
  t.phi = Vector3d(phi1, phi2, phi3) * kDegToRad;
  t.spin_rate = spin * kDegToRad;
  return t;
}

std::string GraspTask::ToString() const {
  std::ostringstream o;
  o << "phi=(" << phi(0) / kDegToRad << ", " << phi(1) / kDegToRad << ", " << phi(2) / kDegToRad
    << ") deg, spin=" << spin_rate / kDegToRad << " deg/s";
  return o.str();
}

}  // namespace spingrasp
