// ApproachProblem's templated nonlinear evaluation, on double (values) and AdScalar (values and exact
// derivatives): one evaluator per row block (via-point distances, pre-grasp, stage 1's tracking
// rates, the Servicer's phase 0, base attitude, the tracking block) and the cost, over the state one
// evaluation shares (the spline, the base states at the via points, the kinematics buffers).
#include <array>
#include <cassert>
#include <cmath>
#include <functional>

#include "planner/collision/collision_world.h"
#include "planner/dynamics/angles.h"
#include "planner/dynamics/autodiff.h"
#include "planner/dynamics/joint_power.h"
#include "planner/problem/approach_problem.h"
#include "planner/problem/nlp_rows.h"
#include "planner/problem/servicer_maneuver.h"
#include "planner/problem/spline_trajectory.h"

namespace spingrasp {

using problem_internal::AggregationTerm;
using problem_internal::InAggregationBuffer;
using problem_internal::Lift;
using problem_internal::Store;

template <typename T>
struct ApproachProblem::Evaluation {
  static constexpr bool kAd = !std::is_same_v<T, double>;
  /// A robot point's derivatives (3 x directions), from its body and position in O.
  using PointDerivatives = Eigen::Matrix<double, 3, kMaxAdDirections>;
  using PointDerivativesFn = std::function<PointDerivatives(int, const Vector3d&)>;
  using State = Eigen::Matrix<T, Eigen::Dynamic, 1>;

  Evaluation(ApproachProblem& problem, const Eigen::VectorXd& x, NlpEvaluation* out)
      : p(problem),
        robot(problem.scenario_.robot),
        out(out),
        nd(problem.num_variables()),
        n_spline(problem.layout_.num_params()),
        traj(problem.layout_, x.head(n_spline), problem.scenario_.phases.t0),
        mating_point(problem.MatingPointOf(x)),
        shift_index(problem.options_.free_grasp_shift ? nd - 1 : -1),
        shift_value(problem.GraspShiftOf(x)),
        shift_variable(Lift<T>(shift_value, nd)),
        data(robot),
        X_O_bodies(robot.num_bodies()),
        data_values(robot),
        buffer(problem.options_.distance_aggregation),
        dq(robot.num_joints(), kMaxAdDirections) {
    if constexpr (kAd) {
      if (shift_index >= 0) shift_variable = AdVariable(shift_value, nd, shift_index);
    }
    shift = shift_index >= 0 ? &shift_variable : nullptr;
    dp_OB.setZero();
  }

  void Sample(double t) {
    if constexpr (kAd) traj.Sample(t, js, nd); else traj.Sample(t, js);
  }
  static Posed ValuePose(const Pose<T>& X) {
    return Posed(X.R.unaryExpr([](const T& v) { return ValueOf(v); }), X.p.unaryExpr([](const T& v) { return ValueOf(v); }));
  }
  /// cos^2 of half the base's turn from its start attitude (identity).
  static T HalfTurnCos2(const BaseState<T>& xb) {
    const Vec4<T> q = xb.template tail<4>();
    return T(q(0) * q(0) / q.squaredNorm());
  }

  void ViaStates(const std::vector<double>& step_times, const std::vector<int>& via_index,
                 const std::vector<BaseStated>* integrated_via_states);
  T DistanceOf(int c, const PairSignedDistance& d, const PointDerivativesFn& point_derivatives) const;
  void StoreDistance(int c, const PairSignedDistance& d, T* aggregate, int* row,
                     const PointDerivativesFn& point_derivatives);
  PointDerivatives DerivativesThroughAdPoses(int robot_body, const Vector3d& p_world) const;
  PointDerivatives DerivativesAtViaPoint(int robot_body, const Vector3d& p_world) const;
  void ViaPointDistances();
  void PregraspRows();
  void InitialTrackingRates();
  void ServicerRows();
  void BaseRotationRows();
  State TrackingRates(const TrackingReference<T>& ref, double t, const State& y);
  void AddLimitTerm(const T& v, double lo, double hi, T* aggregate) const;
  void TrackingRows();
  void TrackingStepDistances(int k, double t_next, std::vector<T>* tracking_aggregates);
  void GraspRows(double t_next, const State& y, const VecX<T>& q, const VecX<T>& qd);
  void Cost();

  ApproachProblem& p;
  const MultibodyModel& robot;
  NlpEvaluation* out;
  const int nd, n_spline;
  SplineTrajectory traj;
  const Vector2d mating_point;
  /// The grasp-time shift: the Target's motion is read at t + shift (null: no shift variable).
  const int shift_index;
  const double shift_value;
  T shift_variable;
  const T* shift = nullptr;
  MultibodyData<T> data;
  JointSample<T> js;
  std::vector<BaseState<T>> via_states;  ///< base states at the via points
  std::vector<Posed> X_O_bodies;
  MultibodyData<double> data_values;
  SignedDistanceResult distances;
  SignedDistanceRequest request;
  const double buffer;                   ///< distance_aggregation
  // The configuration of the via point being evaluated, for DerivativesAtViaPoint.
  PointDerivatives dp_OB;
  std::array<PointDerivatives, 3> dR_OB_cols;  ///< column c: derivatives of R_OB's column c
  Eigen::Matrix<double, Eigen::Dynamic, kMaxAdDirections> dq;
  Posed X_OB_value;
  // The end of the approach (PregraspRows), where tracking starts.
  double tf = 0.0;
  VecX<T> q_final;
  BaseState<T> base_final;
  Pose<T> X_OE_final;
};

// Base states at the via points, by the frozen-step replay (exact derivatives through it).
template <typename T>
void ApproachProblem::Evaluation<T>::ViaStates(const std::vector<double>& step_times, const std::vector<int>& via_index,
                                               const std::vector<BaseStated>* integrated_via_states) {
  if constexpr (!kAd) {
    if (integrated_via_states) via_states = *integrated_via_states;
  }
  if (!via_states.empty()) return;
  BaseState<T> x0;
  const BaseStated x0d = StateOfPose(Posed(Matrix3d::Identity(), PositionOfMatingPoint(mating_point)));
  for (int i = 0; i < 7; ++i) x0(i) = Lift<T>(x0d(i), nd);
  if constexpr (kAd) {
    // The base starts at the mating point: its x and z are the last two variables when free.
    if (p.options_.free_mating_point) {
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

// d = nhat . (p_b - p_a) to first order; the witness points move with their bodies (Target bodies do
// not depend on x, except through the grasp-time shift).
template <typename T>
T ApproachProblem::Evaluation<T>::DistanceOf(int c, const PairSignedDistance& d,
                                             const PointDerivativesFn& point_derivatives) const {
  if constexpr (kAd) {
    AdScalar value = AdConstant(d.distance, nd);
    const CollisionPair& pair = p.scenario_.pairs[c];
    auto moving = [&](int body_index, const Vector3d& p_world) -> PointDerivatives {
      const CollisionBody& cb = p.scenario_.collision_bodies[body_index];
      if (!cb.on_target) return point_derivatives(cb.robot_body, p_world);
      // A Target point moves only with the grasp-time shift: it turns about the fixed centre of
      // mass at the constant angular velocity, d p / d shift = omega x (p - p_com).
      PointDerivatives target_point = PointDerivatives::Zero();
      if (shift_index >= 0)
        target_point.col(shift_index) = p.target_.AngularVelocity_O().cross(Vector3d(p_world - p.target_.p_O_com()));
      return target_point;
    };
    value.derivatives() = (d.nhat_AB_O.transpose() * (moving(pair.b, d.p_Ob) - moving(pair.a, d.p_Oa))).transpose();
    return value;
  } else {
    return d.distance;
  }
}

// One row per pair and point (aggregate null: stored at *row, which advances), or the point's term
// added to the pair's aggregated row; a point outside the buffer adds nothing, and its witness-point
// derivatives are not formed.
template <typename T>
void ApproachProblem::Evaluation<T>::StoreDistance(int c, const PairSignedDistance& d, T* aggregate, int* row,
                                                   const PointDerivativesFn& point_derivatives) {
  if (d.distance < p.diagnostics_.min_signed_distance) {
    p.diagnostics_.min_signed_distance = d.distance;
    p.diagnostics_.min_distance_pair = c;
  }
  if (aggregate == nullptr) {
    Store(DistanceOf(c, d, point_derivatives), (*row)++, out);
    return;
  }
  const double lb = p.scenario_.pairs[c].margin + p.options_.distance_safety;
  if (!InAggregationBuffer(d.distance, lb, buffer)) return;
  *aggregate += AggregationTerm(DistanceOf(c, d, point_derivatives), lb, buffer);
}

// Through a body pose held in AdScalar (the tracking law's data.X_O).
template <typename T>
typename ApproachProblem::Evaluation<T>::PointDerivatives ApproachProblem::Evaluation<T>::DerivativesThroughAdPoses(
    int robot_body, const Vector3d& p_world) const {
  PointDerivatives out_d = PointDerivatives::Zero();
  if constexpr (kAd) {
    const Vector3d p_local = X_O_bodies[robot_body].Inverse() * p_world;
    const Vec3<AdScalar> point = data.X_O[robot_body] * p_local.cast<AdScalar>();
    for (int i = 0; i < 3; ++i) out_d.row(i) = point(i).derivatives().transpose();
  }
  return out_d;
}

// At a via point the configuration is the base state (AdScalar from the replay) and the spline's
// joint angles: kinematics in double, and the point's derivatives in closed form,
//   dp = dp_OB + dR_OB p_B + sum over the joints k below the body of (a_k x (p - o_k)) dtheta_k,
// a_k and o_k joint k's axis and origin in O. An AdScalar forward kinematics at every via point cost
// a fifth of the stage-1 gradient.
template <typename T>
typename ApproachProblem::Evaluation<T>::PointDerivatives ApproachProblem::Evaluation<T>::DerivativesAtViaPoint(
    int robot_body, const Vector3d& p_world) const {
  const Vector3d p_B = X_OB_value.R.transpose() * (p_world - X_OB_value.p);
  PointDerivatives out_d = dp_OB;
  for (int col = 0; col < 3; ++col) out_d += p_B(col) * dR_OB_cols[col];
  for (int i = robot_body; i > 0; i = robot.body(i).parent) {
    const Vector3d axis_O = X_O_bodies[i].R * robot.body(i).axis;
    out_d += axis_O.cross(Vector3d(p_world - X_O_bodies[i].p)) * dq.row(i - 1);
  }
  return out_d;
}

// Signed distances at every via point; derivatives through the witness points fixed on their bodies.
template <typename T>
void ApproachProblem::Evaluation<T>::ViaPointDistances() {
  const int n_pairs = static_cast<int>(p.scenario_.pairs.size());
  const RowBlock& distance_rows = p.Block(RowKind::kSignedDistance);
  int row = distance_rows.offset;
  p.diagnostics_.min_signed_distance = INFINITY;
  // Aggregated rows take a term only from points inside the buffer (d < margin + safety + buffer):
  // pairs whose bounding spheres are farther apart are not computed (the rows are bit for bit the
  // same; diagnostics_.min_signed_distance then covers the pairs computed).
  if (buffer > 0.0) request.cull_beyond_margin = p.options_.distance_safety + buffer;
  std::vector<T> aggregates(buffer > 0.0 ? n_pairs : 0, Lift<T>(0.0, nd));
  const PointDerivativesFn at_via_point = [this](int body, const Vector3d& p_world) {
    return DerivativesAtViaPoint(body, p_world);
  };
  for (size_t k = 0; k < p.via_times_.size() && distance_rows.count > 0; ++k) {
    Sample(p.via_times_[k]);
    const Pose<T> X_OB = PoseOfState<T>(via_states[k]);
    X_OB_value = ValuePose(X_OB);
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
    const Posed X_OT = p.target_.BodyPose(p.via_times_[k] + shift_value);
    ComputeSignedDistances(*p.collision_, robot, data_values, X_OT, request, &distances);
    for (int c = 0; c < n_pairs; ++c)
      StoreDistance(c, distances.pairs[c], aggregates.empty() ? nullptr : &aggregates[c], &row, at_via_point);
  }
  if (distance_rows.count > 0)
    for (const T& g : aggregates) Store(g, row++, out);
  assert(row == distance_rows.end());
}

// Pre-grasp at the end of the approach: the point d_pre ahead of the tool along z_E is the grasp
// point, x_E is parallel to the ring tangent x_G, and z_E is within the cone about z_G.
template <typename T>
void ApproachProblem::Evaluation<T>::PregraspRows() {
  const Scenario& scenario = p.scenario_;
  tf = p.via_times_.back();
  Sample(tf);
  q_final = js.q;
  base_final = via_states.back();
  ForwardKinematics(robot, data, PoseOfState<T>(base_final), js.q);
  X_OE_final = FramePose(robot, data, scenario.gripper.tool_frame);
  const Pose<T> X_OG = GraspFrameAt(p.target_, tf, shift);
  const Vec3<T> z_E = X_OE_final.R.col(2), x_E = X_OE_final.R.col(0);
  const Vec3<T> p_pre = X_OE_final.p + T(scenario.gripper.d_pre) * z_E;
  const int pre = p.Block(RowKind::kPregrasp).offset;
  for (int i = 0; i < 3; ++i) Store(T(p_pre(i) - X_OG.p(i)), pre + i, out);
  Store(T(x_E.dot(Vec3<T>(X_OG.R.col(1)))), pre + 3, out);
  Store(T(x_E.dot(Vec3<T>(X_OG.R.col(2)))), pre + 4, out);
  Store(T(z_E.dot(Vec3<T>(X_OG.R.col(2))) - T(std::cos(scenario.gripper.approach_cone_deg * kDegToRad))), pre + 5,
        out);
  p.diagnostics_.X_OB_final = ValuePose(PoseOfState<T>(base_final));
}

// Stage 1: the rates the law fades in to; bounding them keeps the approach's end where tracking can start.
template <typename T>
void ApproachProblem::Evaluation<T>::InitialTrackingRates() {
  const RowBlock& rates = p.Block(RowKind::kInitialTrackingRates);
  if (rates.count == 0) return;
  TrackingReference<T> ref = MakeTrackingReference(p.scenario_, p.target_, X_OE_final, tf, shift);
  ref.fade_in = false;
  const VecX<T> qd = TrackingJointRates<T>(p.scenario_, p.target_, ref, p.options_.tracking, data, q_final, base_final,
                                           tf, nullptr, shift);
  for (int j = 0; j < rates.count; ++j) Store(qd(j), rates.offset + j, out);
}

// Phase 0: the Servicer manoeuvre's speed and its sampled distances, functions of the mating point only.
template <typename T>
void ApproachProblem::Evaluation<T>::ServicerRows() {
  const RowBlock& servicer_speed = p.Block(RowKind::kServicerSpeed);
  if (servicer_speed.count == 0) return;
  const Vector2d d = mating_point - p.scenario_.servicer_maneuver.observation_point;
  int row = servicer_speed.offset;
  out->g(row) = d.squaredNorm();
  if constexpr (kAd) out->jac_g.template block<1, 2>(row, n_spline) = 2.0 * d.transpose();
  std::vector<ServicerManeuverDistances::Row> rows;
  p.servicer_distances_->Evaluate(mating_point, &rows);
  row = p.Block(RowKind::kServicerDistance).offset;
  for (const ServicerManeuverDistances::Row& r : rows) {
    out->g(row) = r.distance;
    if constexpr (kAd) out->jac_g.template block<1, 2>(row, n_spline) = r.gradient.transpose();
    ++row;
  }
  assert(row == p.Block(RowKind::kServicerDistance).end());
}

// Base attitude at the via points (start attitude: identity), cos^2 of half its turn.
template <typename T>
void ApproachProblem::Evaluation<T>::BaseRotationRows() {
  const RowBlock& base_rotation = p.Block(RowKind::kBaseRotation);
  for (int k = 0; k < base_rotation.count; ++k) Store(HalfTurnCos2(via_states[k]), base_rotation.offset + k, out);
}

// The tracking law's joint rates and the base's rates at (t, y), y = (q, base state).
template <typename T>
typename ApproachProblem::Evaluation<T>::State ApproachProblem::Evaluation<T>::TrackingRates(
    const TrackingReference<T>& ref, double t, const State& y) {
  const int n = robot.num_joints();
  Vec6<T> V_B;
  const BaseState<T> xb = y.template tail<7>();
  const VecX<T> qd = TrackingJointRates<T>(p.scenario_, p.target_, ref, p.options_.tracking, data, VecX<T>(y.head(n)),
                                           xb, t, &V_B, shift);
  State dy(n + 7);
  dy.head(n) = qd;
  dy.template segment<3>(n) = PoseOfState<T>(xb).R * Vec3<T>(V_B.template tail<3>());
  dy.template tail<4>() = QuatDerivative<T>(Vec4<T>(xb.template tail<4>()), Vec3<T>(V_B.template head<3>()));
  return dy;
}

// limit_aggregation: a value's term in its joint's row of its kind.
template <typename T>
void ApproachProblem::Evaluation<T>::AddLimitTerm(const T& v, double lo, double hi, T* aggregate) const {
  const double limit_buffer = p.options_.limit_aggregation * 0.5 * (hi - lo);
  if (problem_internal::InLimitBuffer(ValueOf(v), lo, hi, limit_buffer))
    *aggregate += problem_internal::LimitAggregationTerm(v, lo, hi, limit_buffer);
}

// The signed distances of tracking step k's end, from the poses the law left in data.X_O.
template <typename T>
void ApproachProblem::Evaluation<T>::TrackingStepDistances(int k, double t_next, std::vector<T>* tracking_aggregates) {
  for (int b = 0; b < robot.num_bodies(); ++b) X_O_bodies[b] = ValuePose(data.X_O[b]);
  const RowBlock& step_distances = p.Block(RowKind::kTrackingDistance, k);
  int row = step_distances.offset;
  if (!p.tracking_pairs_.empty()) {
    data_values.X_O = X_O_bodies;
    request.skip_grasp_contact = true;
    ComputeSignedDistances(*p.collision_, robot, data_values, p.target_.BodyPose(t_next + shift_value), request,
                           &distances);
    const PointDerivativesFn through_ad_poses = [this](int body, const Vector3d& p_world) {
      return DerivativesThroughAdPoses(body, p_world);
    };
    for (size_t i = 0; i < p.tracking_pairs_.size(); ++i)
      StoreDistance(p.tracking_pairs_[i], distances.pairs[p.tracking_pairs_[i]],
                    tracking_aggregates->empty() ? nullptr : &(*tracking_aggregates)[i], &row, through_ad_poses);
  }
  assert(row == step_distances.end());
}

// The grasp pose at the end of tracking, the extension's joints and the base attitude at the grasp.
template <typename T>
void ApproachProblem::Evaluation<T>::GraspRows(double t_next, const State& y, const VecX<T>& q, const VecX<T>& qd) {
  const int n = robot.num_joints();
  const Pose<T> X_OE = FramePose(robot, data, p.scenario_.gripper.tool_frame);
  const Pose<T> X_OG = GraspFrameAt(p.target_, t_next, shift);
  const int grasp_row = p.Block(RowKind::kGraspPose).offset;
  for (int i = 0; i < 3; ++i) Store(T(X_OE.p(i) - X_OG.p(i)), grasp_row + i, out);
  const Vec3<T> x_E = X_OE.R.col(0);
  Store(T(x_E.dot(Vec3<T>(X_OG.R.col(1)))), grasp_row + 3, out);
  Store(T(x_E.dot(Vec3<T>(X_OG.R.col(2)))), grasp_row + 4, out);
  // The extension keeps following the Target for tracking_extension seconds: its end, to first
  // order, must leave the stabilisation a reachable goal.
  const int extension_row = p.Block(RowKind::kExtension).offset;
  for (int j = 0; j < n; ++j) Store(T(q(j) + T(p.scenario_.phases.tracking_extension) * qd(j)), extension_row + j, out);
  if (const RowBlock& grasp_rotation = p.Block(RowKind::kGraspBaseRotation); grasp_rotation.count > 0)
    Store(HalfTurnCos2(BaseState<T>(y.template tail<7>())), grasp_rotation.offset, out);
}

// Tracking: the IK law integrated with fixed-step RK4 from the end of the approach; constraints at
// every step end, and the grasp pose at the end.
template <typename T>
void ApproachProblem::Evaluation<T>::TrackingRows() {
  const int n = robot.num_joints();
  const ApproachOptions& options = p.options_;
  const TrackingReference<T> ref = MakeTrackingReference(p.scenario_, p.target_, X_OE_final, tf, shift);
  State y(n + 7);
  y << q_final, base_final;
  const double h = p.scenario_.phases.tracking / options.tracking_steps;
  // The rates at a step end are the next step's first stage: one evaluation serves both.
  State k1 = TrackingRates(ref, tf, y);
  // Accelerations as the rates' change along the flow over 10 ms, (f(t + d, y + d f) - f) / d: the
  // validator's own measure (rate change between 100 Hz samples). A much shorter d would divide the
  // AD path's round-off (its closed-form partials are not bit-identical to the value path) by d.
  // Stored after the whole block, behind the grasp rows.
  constexpr double kAccelerationDt = 1e-2;
  std::vector<T> accelerations;
  accelerations.reserve(p.n_acceleration_steps_ * n);
  const RowBlock& aggregate_rows = p.Block(RowKind::kTrackingDistanceAggregate);
  std::vector<T> tracking_aggregates(aggregate_rows.count, Lift<T>(0.0, nd));
  // limit_aggregation: per joint, the terms of its positions, speeds and accelerations.
  const RowBlock& limit_rows = p.Block(RowKind::kTrackingLimitAggregate);
  std::vector<T> limit_aggregates(limit_rows.count, Lift<T>(0.0, nd));
  for (int k = 0; k < options.tracking_steps; ++k) {
    const double t = tf + k * h;
    const State k2 = TrackingRates(ref, t + 0.5 * h, State(y + T(0.5 * h) * k1));
    const State k3 = TrackingRates(ref, t + 0.5 * h, State(y + T(0.5 * h) * k2));
    const State k4 = TrackingRates(ref, t + h, State(y + T(h) * k3));
    y = State(y + T(h / 6.0) * (k1 + T(2.0) * k2 + T(2.0) * k3 + k4));
    const double t_next = tf + (k + 1) * h;
    const VecX<T> q = y.head(n);
    k1 = TrackingRates(ref, t_next, y);
    const VecX<T> qd = k1.head(n);
    if (limit_aggregates.empty()) {
      const int position_row = p.Block(RowKind::kTrackingPosition, k).offset;
      const int speed_row = p.Block(RowKind::kTrackingSpeed, k).offset;
      for (int j = 0; j < n; ++j) Store(q(j), position_row + j, out);
      for (int j = 0; j < n; ++j) Store(qd(j), speed_row + j, out);
    } else {
      for (int j = 0; j < n; ++j) {
        AddLimitTerm(q(j), p.tracking_position_lower_(j), p.tracking_position_upper_(j), &limit_aggregates[j]);
        AddLimitTerm(qd(j), -p.tracking_speed_limit_(j), p.tracking_speed_limit_(j), &limit_aggregates[n + j]);
      }
    }
    // TrackingRates left data.X_O at this state: distances and their gradients from it.
    TrackingStepDistances(k, t_next, &tracking_aggregates);
    if (k + 1 == options.tracking_steps) GraspRows(t_next, y, q, qd);
    // After the grasp rows: evaluating the law ahead leaves `data` at the state 10 ms on, which the
    // grasp rows' tool pose must not see (with few steps the last step end is inside the blend).
    if (k < p.n_acceleration_steps_) {
      const State ahead = TrackingRates(ref, t_next + kAccelerationDt, State(y + T(kAccelerationDt) * k1));
      for (int j = 0; j < n; ++j) {
        const T a = (ahead(j) - k1(j)) / T(kAccelerationDt);
        if (limit_aggregates.empty())
          accelerations.push_back(a);
        else
          AddLimitTerm(a, -p.tracking_acceleration_limit_, p.tracking_acceleration_limit_, &limit_aggregates[2 * n + j]);
      }
    }
  }
  int row = p.Block(RowKind::kTrackingAcceleration).offset;
  for (const T& a : accelerations) Store(a, row++, out);
  assert(row == p.Block(RowKind::kTrackingAcceleration).end());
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
// 16-direction AD was half of a stage-1 gradient. Then the base-rotation and Servicer cost terms.
template <typename T>
void ApproachProblem::Evaluation<T>::Cost() {
  const Scenario& scenario = p.scenario_;
  const ApproachOptions& options = p.options_;
  T gamma = Lift<T>(0.0, nd);
  for (size_t i = 0; i < p.quad_times_.size(); ++i) {
    Sample(p.quad_times_[i]);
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
    gamma += T(p.quad_weights_[i]) * power * power;
  }
  p.diagnostics_.gamma_energy = ValueOf(gamma);
  T f = T(options.cost_scale) * gamma;
  if (scenario.costs.base_rotation > 0) {
    // Mean over the via points of sin^2(turn / 2) = 1 - q_w^2 / |q|^2 (start attitude: identity).
    T turn = Lift<T>(0.0, nd);
    for (const BaseState<T>& xb : via_states) {
      const Vec4<T> q = xb.template tail<4>();
      turn += T(1.0) - q(0) * q(0) / q.squaredNorm();
    }
    f += T(options.cost_scale * scenario.costs.base_rotation / static_cast<double>(via_states.size())) * turn;
  }
  if (options.free_mating_point) {
    // The Servicer manoeuvre's cost (ServicerManeuverSpec::cost_weight): without it the optimizer
    // would move the Servicer instead of the arm.
    const double w = options.cost_scale * scenario.servicer_maneuver.cost_weight;
    const Vector2d d = mating_point - scenario.servicer_maneuver.observation_point;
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

template <typename T>
void ApproachProblem::EvaluateNonlinear(const Eigen::VectorXd& x, const std::vector<double>& step_times,
                                        const std::vector<int>& via_index,
                                        const std::vector<BaseStated>* integrated_via_states, NlpEvaluation* out) {
  Evaluation<T> e(*this, x, out);
  e.ViaStates(step_times, via_index, integrated_via_states);
  e.ViaPointDistances();
  e.PregraspRows();
  e.InitialTrackingRates();
  e.ServicerRows();
  e.BaseRotationRows();
  if (options_.constrain_tracking) e.TrackingRows();
  e.Cost();
}

template void ApproachProblem::EvaluateNonlinear<double>(const Eigen::VectorXd&, const std::vector<double>&,
                                                         const std::vector<int>&, const std::vector<BaseStated>*,
                                                         NlpEvaluation*);
template void ApproachProblem::EvaluateNonlinear<AdScalar>(const Eigen::VectorXd&, const std::vector<double>&,
                                                           const std::vector<int>&, const std::vector<BaseStated>*,
                                                           NlpEvaluation*);

}  // namespace spingrasp
