// ApproachProblem: its options' check, the set-up of the via points, linear rows, row blocks and
// quadrature, and the evaluation's frame (base motion, linear rows); the nonlinear blocks are
// approach_evaluation.cc.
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
