// The approach NLP of one grasp task (paper eqs. 1-6; docs/numerics.md): B-spline joint parameters p1,
// base free-floating with zero momentum, constraints at k via points and the pre-grasp conditions at
// the end, cost Gamma_energy (eq. 13).
//
// Derivatives are exact: forward-mode AD (AdScalar) through the spline, the frozen-step
// Dormand-Prince replay of the base motion (planner/integration), forward kinematics, floating-base
// inverse dynamics and the signed-distance witness points. The step sequence comes from the adaptive
// Odeint run at the same x, so value and gradient belong to one discretisation.
//
// Constraint layout (RowKind, in row order; their names: ConstraintName): pre-grasp position (3
// equalities), closing axis parallel to the ring tangent (2 equalities), approach axis within the cone
// (1 inequality), joint speed at via points or control points (linear), optionally joint position at
// via points (linear), signed distance >= margin for every listed pair at every via point (or one
// aggregated row per pair: distance_aggregation), in stage 1 the tracking law's initial rates, with a
// free mating point the Servicer manoeuvre's speed and distances, the base attitude at the via points,
// and the tracking block: at every tracking step end the joint positions (full range), speeds and the
// signed distances of every pair but the grasp contact, then the grasp pose error at the end of
// tracking (position, closing axis), the extension's joints, the base attitude at the grasp, the joint
// accelerations at the step ends inside the blend from rest, and (aggregated) one distance row per
// tracking pair, and (limit_aggregation) one row per joint for its positions, speeds and accelerations
// instead of their per-step rows.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "planner/integration/base_motion.h"
#include "planner/problem/grasp_task.h"
#include "planner/problem/row_layout.h"
#include "planner/problem/tracking.h"
#include "planner/solver/nlp.h"
#include "planner/spline/joint_spline_layout.h"

namespace spingrasp {

class CollisionWorld;
class ServicerManeuverDistances;

struct ApproachOptions {
  int interior_points = 1;   ///< m: free interior control points per joint
  int degree = 4;
  /// Joint position limits (75% of the range) and speed limits: on the spline's control points or only
  /// at the via points (LimitPlacement).
  using PositionLimits = LimitPlacement;
  using SpeedLimits = LimitPlacement;
  PositionLimits position_limits = LimitPlacement::kControlPoints;
  SpeedLimits speed_limits = LimitPlacement::kControlPoints;
  int quadrature_points = 4;  ///< Gauss-Legendre points per knot span for Gamma_energy
  /// The NLP's base-motion integration. 1e-7 (abs and rel) keeps its error at the tool to micrometres,
  /// far below the validator's millimetre tolerances, and the validator re-simulates every solution at
  /// 1e-9 anyway; 1e-9 here cost ~40% more CPU per cold start for the same iterates (docs/history/2026-12-14-*).
  BaseMotionOptions integrator{1e-7, 1e-7, 1e-2};
  /// Tracking-phase constraints (joint limits, speeds, collisions at `tracking_steps` RK4 step ends,
  /// and the grasp pose at its end): the tracking motion depends on p1.
  bool constrain_tracking = true;
  int tracking_steps = 10;
  /// Without the tracking block (the global search's stage 1): > 0 bounds the tracking law's joint
  /// rates at the start of tracking by this fraction of the speed limits, so that the approach ends
  /// where the tracking can start (n extra rows). 0 = off.
  double initial_tracking_rate_fraction = 0.0;
  TrackingOptions tracking;
  /// Safety added in the NLP only, so that what the optimizer accepts at its via points and tracking
  /// steps also passes the validator's 100 Hz check: extra clearance on every pair [m], and the
  /// tracking joint limits and speeds tightened by these amounts [rad], [rad/s].
  double distance_safety = 0.01;
  double tracking_limit_safety = 0.005;
  double tracking_speed_safety = 0.02;
  /// The tracking block also bounds the joint accelerations at its step ends inside the blend from
  /// rest (phases.tracking_ramp) by the validator's limit less this [rad/s^2]; negative drops the rows.
  double tracking_acceleration_safety = 0.2;
  double base_rotation_safety_deg = 0.2;  ///< [deg] off Tolerances::max_base_rotation_deg in the NLP
  /// Diagnostic switch: false drops the signed-distance constraints (never for table generation).
  bool check_collisions = true;
  /// > 0: the signed distances enter as one row per pair over the approach's via points, and one per
  /// pair over the tracking steps, instead of one row per pair and point. The row is
  ///   G = sum over the points of max(0, (lb + b - d) / b)^2 <= 1,   lb = margin + distance_safety,
  /// with b this buffer [m]: every term is at most 1, so each point keeps d >= lb exactly as its own
  /// row would; G is once differentiable and its gradient is nonzero where it is active. Points
  /// farther than lb + b contribute nothing (no derivative work). 0 = one row per pair and point.
  /// 5 cm: over the paper-demo region (docs/history/2026-12-21-solve-time.md) it made Ipopt's iterations
  /// about 7x cheaper (1,170 -> 77 distance rows) for as many feasible starts (168 of 640 against 170).
  double distance_aggregation = 0.05;
  /// > 0: the tracking block's joint positions, speeds and accelerations enter as one row per joint and
  /// kind over the tracking steps (3 x 7 rows) instead of one per step and joint (168 with the
  /// defaults): G = sum over the steps of max(0, (v - (hi - b)) / b)^2 + max(0, ((lo + b) - v) / b)^2
  /// <= 1, with b this fraction of the row's half range ((hi - lo) / 2). Each step's value keeps its
  /// bounds exactly, as the aggregated distances do; 0 = one row per step and joint.
  double limit_aggregation = 0.0;
  /// Scales Gamma_energy [W^2 s] into the objective so that it is O(1) for typical motions.
  double cost_scale = 1.0;
  /// Phase 0 (planner/problem/servicer_maneuver.h): true makes the mating point (x, z in O) two NLP
  /// variables after the spline's, inside the scenario's box, with the Servicer manoeuvre's speed row,
  /// its collision rows and its cost term; false fixes it at `fixed_mating_point` (the scenario's
  /// Observation Point when unset: the paper's table search, the Servicer at the origin).
  bool free_mating_point = false;
  std::optional<Vector2d> fixed_mating_point;
  /// The online NLP's grasp-time variable (the paper's N = 17 counts it): the last variable, a shift
  /// s in [grasp_shift_lower, grasp_shift_upper] s of where the Target's motion is read (at t + s).
  /// The manoeuvre keeps its own clock, so a shift s is the same manoeuvre started s later: the grasp
  /// s later, at the Target's orientation then. Not together with free_mating_point (phase 0 reads
  /// the unshifted motion).
  bool free_grasp_shift = false;
  double grasp_shift_lower = 0.0, grasp_shift_upper = 0.0;
  /// false with the reason in *why (if given) when a value is out of its range or two options clash;
  /// what needs the scenario (via points, the AD limit) the problem's constructor checks.
  bool IsValid(std::string* why) const;
};

/// Everything the evaluation computes besides the NLP values, for reports and the validator.
struct ApproachDiagnostics {
  double gamma_energy = 0.0;
  double min_signed_distance = 0.0;
  int min_distance_pair = -1;
  double max_joint_speed = 0.0;
  Posed X_OB_final;           ///< base pose at the end of the approach
  int integrator_steps = 0;
};

class ApproachProblem : public NlpProblem {
 public:
  ApproachProblem(const Scenario& scenario, const GraspTask& task, const ApproachOptions& options = ApproachOptions());
  ~ApproachProblem() override;

  int num_variables() const override;
  int num_constraints() const override;
  void VariableBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override;
  void ConstraintBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override;
  bool Evaluate(const Eigen::VectorXd& x, bool with_derivatives, NlpEvaluation* out) override;
  std::string ConstraintName(int i) const override;

  /// Fixes the integrator's step sequence to the one chosen at x: later evaluations replay it instead
  /// of choosing steps adaptively, so values are a smooth function of x and finite differences of
  /// them check the exact derivatives of the same discrete map (tests). Unfreeze() undoes it.
  void FreezeStepSequence(const Eigen::VectorXd& x);
  void Unfreeze() { frozen_steps_.clear(); }

  const JointSplineLayout& layout() const { return layout_; }
  const TargetMotion& target_motion() const { return target_; }
  const std::vector<double>& via_times() const { return via_times_; }
  const ApproachDiagnostics& last_diagnostics() const { return diagnostics_; }
  /// Rows [tracking_row_begin(), num_constraints()) are the tracking block (empty without it).
  int tracking_row_begin() const { return tracking_row_begin_; }
  /// Number of spline parameters (the first variables); the mating point, when free, follows them.
  int num_spline_parameters() const { return layout_.num_params(); }
  bool free_mating_point() const { return options_.free_mating_point; }
  /// The mating point at x (its variables when free, else the fixed one).
  Vector2d MatingPointOf(const Eigen::VectorXd& x) const;
  /// The grasp-time shift at x [s] (0 unless free_grasp_shift), and the Target's motion it reads.
  double GraspShiftOf(const Eigen::VectorXd& x) const;
  TargetMotion TargetMotionAt(const Eigen::VectorXd& x) const;
  /// Variables of the straight line to a configuration (the global search's random starts), with the
  /// mating point, when free, at `mating_point` (the Observation Point if unset).
  Eigen::VectorXd StraightLineTo(const Eigen::VectorXd& theta,
                                 const std::optional<Vector2d>& mating_point = std::nullopt) const;

 private:
  /// What a block of constraint rows holds, in row order. The per-step kinds (kTrackingPosition,
  /// kTrackingSpeed, kTrackingDistance) have one block per tracking step, step after step.
  enum class RowKind {
    kPregrasp,              ///< pre-grasp position (3), closing axis (2), approach cone (1)
    kJointSpeed,            ///< linear: speed_rows_ (control points or via points)
    kJointPosition,         ///< linear: position_rows_ (via points; PositionLimits::kViaPoints only)
    kSignedDistance,        ///< per via point and pair, or one aggregate per pair
    kInitialTrackingRates,  ///< stage 1 only: the tracking law's rates at the start of tracking
    kServicerSpeed,         ///< phase 0 (free mating point): the manoeuvre's peak speed
    kServicerDistance,      ///< phase 0: its sampled signed distances
    kBaseRotation,          ///< base attitude at every via point
    kTrackingPosition,      ///< tracking block: per step, the joint positions
    kTrackingSpeed,         ///< per step, the joint speeds
    kTrackingDistance,      ///< per step, the signed distances (not aggregated)
    kGraspPose,             ///< the grasp pose at the end of tracking (position 3, closing axis 2)
    kExtension,             ///< the extension's joint positions
    kGraspBaseRotation,     ///< base attitude at the grasp
    kTrackingAcceleration,  ///< joint accelerations at the step ends inside the blend from rest
    kTrackingDistanceAggregate,  ///< aggregated: one per tracking pair
    kTrackingLimitAggregate,     ///< limit_aggregation: per joint, its positions, then speeds, then accelerations
  };
  using RowBlock = RowLayout<RowKind>::Block;
  /// The block of `kind`; of the per-step kinds, that of tracking step `step` (0-based).
  const RowBlock& Block(RowKind kind, int step = 0) const { return rows_.Get(kind, step); }
  /// The blocks in row order, from the counts and options the constructor has set: the approach's,
  /// then the tracking block's.
  void BuildRows();
  void BuildApproachRows();
  void BuildTrackingRows();
  std::string PairName(int c) const;  ///< "(body a, body b)" of Scenario::pairs[c]
  double MinHalfTurnCos2() const;     ///< the base-rotation rows' bound (cos^2 of half the allowed turn)

  /// `integrated_via_states`: the base states at the via points when the caller has just integrated
  /// them on `step_times` (values only); otherwise the frozen-step replay computes them.
  template <typename T>
  void EvaluateNonlinear(const Eigen::VectorXd& x, const std::vector<double>& step_times,
                         const std::vector<int>& via_step_index, const std::vector<BaseStated>* integrated_via_states,
                         NlpEvaluation* out);

  const Scenario& scenario_;
  GraspTask task_;
  ApproachOptions options_;
  JointSplineLayout layout_;
  TargetMotion target_;
  std::unique_ptr<CollisionWorld> collision_;
  std::vector<double> via_times_;
  Eigen::MatrixXd speed_rows_;      ///< speed rows x n_params: joint speed = rows * p + offset
  Eigen::VectorXd speed_offset_;
  std::vector<int> speed_joint_;     ///< joint of each speed row
  Eigen::MatrixXd position_rows_;   ///< same for theta (kViaPoints mode)
  Eigen::VectorXd position_offset_;
  std::vector<double> quad_times_, quad_weights_;
  int n_joints_ = 0;
  int n_acceleration_steps_ = 0;           ///< tracking step ends whose accelerations are rows
  /// The tracking block's per-step bounds (BuildRows): joint positions, speeds, accelerations.
  Eigen::VectorXd tracking_position_lower_, tracking_position_upper_, tracking_speed_limit_;
  double tracking_acceleration_limit_ = 0.0;
  RowLayout<RowKind> rows_;                ///< BuildRows
  int tracking_row_begin_ = 0;
  std::unique_ptr<ServicerManeuverDistances> servicer_distances_;
  std::vector<int> tracking_pairs_;        ///< pairs checked during tracking (not the grasp contact)
  ApproachDiagnostics diagnostics_;
  std::vector<double> frozen_steps_;
};

}  // namespace spingrasp
