// The stabilisation NLP (phase 3, paper eqs. 8-12): from the grasp on, the Target is
// rigidly held by the gripper and rides on the tool body as a payload; the compound (Servicer + Target)
// keeps the momentum it had at the grasp (the Servicer's, zero, plus the Target's). Variables p3: the
// interior control points of the stabilisation splines (JointSplineLayout::Stabilisation), which start
// at the tracking end state (theta, theta_dot) and end at theta_2+ at rest by construction.
//
// Constraints (see ConstraintName), at the k via points t_g + T3 k / K (k = 1..K) unless said:
//  * joint speed: velocity control points (linear in p3, hold for all t) or via-point rows;
//  * joint position within stabilisation_range_fraction of the range: variable bounds on the interior
//    control points (convex hull; the fixed c_1 = theta0 + theta_dot0 h is not p3's to move) or
//    via-point rows;
//  * signed distance >= margin for the stabilisation pairs (StabilisationPairs): every Target body
//    against every Servicer body that is not on the holding body (the gripper holds the Target:
//    their relative pose is frozen, the ring is in contact); one row per pair and via point, or one
//    per pair over the via points (distance_aggregation, the default), after the wrench rows;
//  * gripper wrench, at k = 0..K (the grasp instant included: the start acceleration is p3's):
//    (|f| / max_force)^2 <= 1 and (|n| / max_torque)^2 <= 1, see CompoundDynamics.
// Cost: Gamma_energy of the phase, integral of (tau . theta_dot)^2, Gauss-Legendre per knot span, plus
// a smoothing term: f = cost_scale (Gamma / Gamma_0 + w A / A_0), A = integral |theta_ddot|^2 dt, both
// normalised by their values at InitialGuess (fixed by the start state, so the same for every solver
// start), w = acceleration_weight.
// Why the smoothing term: with no external forces and the base unactuated, tau . theta_dot is the rate
// of the compound's kinetic energy E, whose end values are fixed (theta_dot(t_g), and rest at
// theta_2+), so Gamma_energy = integral (dE/dt)^2 depends on p3 only through the scalar E(t) and has a
// continuum of minimisers; with Gamma alone Ipopt wandered along them (reference scenario: no
// convergence in 300 iterations) towards jerky motions (about 10x the gripper force of the smoothed
// optimum). Why normalised: Gamma grows like theta_dot^4 and A like theta_dot^2, so a fixed weight
// would be strong for slow grasps and vanish for fast ones. Why w = 1 (the two normalised terms weigh
// the same): measured with w = 0.1 / 1 / 3, a hand-made grasp took 28 / 17 / 16 iterations (Gamma
// +12% / +23% over w = 0.1), a solved approach's grasp 150+ / 46 / 25.
//
// Derivatives are exact, as in the approach problem: forward-mode AD through the spline, the
// frozen-step Dormand-Prince replay of the base motion with the compound's non-zero momentum (the
// base twist then depends on the base attitude, so the integrator steps to every via point AND every
// quadrature node), kinematics, floating-base inverse dynamics and the witness points; the Target's
// witness points move with the holding body.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "planner/integration/base_motion.h"
#include "planner/model/scenario.h"
#include "planner/problem/row_layout.h"
#include "planner/solver/nlp.h"
#include "planner/spline/joint_spline_layout.h"

namespace spingrasp {

class CollisionWorld;

/// The state at the grasp time t_g = t0 + t_f1 + t_f2 that the stabilisation starts from.
struct StabilisationStart {
  double t_grasp = 0.0;             ///< absolute time [s]
  Eigen::VectorXd theta;            ///< joints at the grasp [rad]
  Eigen::VectorXd theta_dot;        ///< joint rates at the grasp [rad/s] (the tracking law's)
  BaseStated base;                  ///< base pose state at the grasp
  Posed X_OT;                       ///< Target body frame (origin = its centre of mass) at the grasp
  Vector3d omega_T_O = Vector3d::Zero();  ///< Target angular velocity, O axes [rad/s]
  Vector3d v_T_O = Vector3d::Zero();      ///< Target centre-of-mass velocity, O axes (flat spin: 0)
  /// The Servicer's momentum about O's origin in O axes just before the grasp (phases 1-2 are
  /// zero-momentum, so zero unless a caller knows better).
  Vector6d servicer_momentum_O = Vector6d::Zero();
  Eigen::VectorXd theta_end;        ///< theta_2+, the end configuration (at rest) [rad]

  /// Throws std::invalid_argument naming the field on wrong sizes, non-finite values, a base
  /// quaternion that is not unit or an X_OT that is not a rotation.
  void Check(int num_joints) const;
};

/// The Servicer with the Target rigidly attached to the holding body, and the conserved momentum.
struct CompoundSystem {
  MultibodyModel model;             ///< robot.WithPayload(body, Target inertia, X_BT)
  int body = -1;                    ///< holding body (the tool frame's body)
  Posed X_BT;                       ///< Target frame in the holding body's frame
  Posed X_BE;                       ///< tool frame in the holding body's frame
  Matrix6d target_inertia_B;        ///< the Target's spatial inertia about the body origin, body axes
  /// Compound momentum about O's origin in O axes: the Servicer's plus the Target's,
  /// [p_c x m v_c + R_OT I_T R_OT^T omega; m v_c].
  Vector6d h_O = Vector6d::Zero();
};

/// X_BT from the grasp state (gripper body pose from theta and base, Target pose X_OT) and h_O.
CompoundSystem MakeCompoundSystem(const Scenario& scenario, const StabilisationStart& start);

/// The stabilisation pairs: every Target collision body against every Servicer collision body not on
/// the holding body; the margin is the scenario's where it lists the pair, else 0.
std::vector<CollisionPair> StabilisationPairs(const Scenario& scenario);

/// The compound's instantaneous dynamics: base twist from momentum, floating-base inverse dynamics
/// (joint torques, base acceleration), and the wrench the gripper applies to the held Target.
template <typename T>
struct CompoundInstant {
  Vec6<T> V_B;       ///< base twist, base coordinates
  Vec6<T> A_B;       ///< base spatial acceleration, base coordinates
  VecX<T> tau;       ///< joint torques [N m]
  /// Wrench on the Target from the gripper at the tool-frame origin E, E axes: the Target's rate of
  /// change of spatial momentum (Newton-Euler of the Target alone), f = m a_com,
  /// n = I alpha + omega x I omega + (p_com - p_E) x f.
  Vec3<T> force_E, torque_E;
};

/// At joints `joints` and base pose X_OB. After the call data.X_base and data.v hold this instant, and
/// data.tau the joint torques.
template <typename T>
CompoundInstant<T> CompoundDynamics(const CompoundSystem& system, MultibodyData<T>& data, const JointSample<T>& joints,
                                    const Pose<T>& X_OB, const Vec6<T>& h_O) {
  const MultibodyModel& model = system.model;
  CompositeInertia(model, data, joints.q);
  CompoundInstant<T> out;
  const Eigen::LLT<Mat6<T>> I_C(data.I_C);
  out.V_B = I_C.solve(Vec6<T>(X_OB.ApplyInverseForce(h_O) - data.H_bm * joints.qd));
  // Floating-base inverse dynamics (as FloatingBaseInverseDynamics, reusing this composite inertia):
  // RNEA at zero base acceleration, then the A_B that zeroes the base wrench (RNEA is affine in A_B).
  const Vec6<T> w0 = RneaAfterKinematics(model, data, out.V_B, joints.qd, Vec6<T>::Zero(), joints.qdd);
  out.A_B = -I_C.solve(w0);
  out.tau = data.tau + data.H_bm.transpose() * out.A_B;
  data.tau = out.tau;
  // Body accelerations are affine in A_B too: the holding body's is the RNEA's plus A_B carried to it.
  const int b = system.body;
  const Vec6<T> a = data.a[b] + data.X_base[b].ApplyInverseMotion(out.A_B);
  const Vec6<T>& v = data.v[b];
  const Mat6<T> I = system.target_inertia_B.cast<T>();
  const Vec6<T> W_B = I * a + CrossForce<T>(v, Vec6<T>(I * v));
  const Vec6<T> W_E = system.X_BE.Cast<T>().ApplyInverseForce(W_B);
  out.torque_E = W_E.template head<3>();
  out.force_E = W_E.template tail<3>();
  return out;
}

struct StabilisationOptions {
  int interior_points = 2;   ///< m3: free interior control points per joint
  int degree = 4;
  using PositionLimits = LimitPlacement;
  using SpeedLimits = LimitPlacement;
  PositionLimits position_limits = LimitPlacement::kControlPoints;
  SpeedLimits speed_limits = LimitPlacement::kControlPoints;
  /// Gauss-Legendre points per knot span. The base state at the nodes comes from the replay, which
  /// therefore steps to every node as well as to every via point.
  int quadrature_points = 4;
  BaseMotionOptions integrator;
  bool check_collisions = true;
  /// > 0: one signed-distance row per pair over the K via points instead of one per pair and point,
  /// G = sum over k of max(0, (margin + b - d_k) / b)^2 <= 1 with b this buffer [m], as the approach
  /// problem's ApproachOptions::distance_aggregation (docs/numerics.md): each via point keeps
  /// d_k >= margin exactly, and points farther than margin + b form no derivatives. 0 = per point.
  double distance_aggregation = 0.05;
  bool check_wrench = true;
  /// Scales the objective.
  double cost_scale = 1.0;
  /// w of the normalised smoothing term (file comment); 0 gives Gamma_energy alone.
  double acceleration_weight = 1.0;
  /// false with the reason in *why (if given) when a value is out of its range; what needs the
  /// scenario (via points, the gripper's limits, the AD limit) the problem's constructor checks.
  bool IsValid(std::string* why) const;
};

struct StabilisationDiagnostics {
  double gamma_energy = 0.0;           ///< [W^2 s]
  double acceleration_integral = 0.0;  ///< A = integral of |theta_ddot|^2 [rad^2 / s^3]
  double min_signed_distance = 0.0;    ///< over the via points [m]
  int min_distance_pair = -1;          ///< index into StabilisationPairs
  double max_force = 0.0, max_torque = 0.0;  ///< gripper wrench over the via points [N], [N m]
  double max_joint_speed = 0.0;        ///< over the speed rows [rad/s]
  BaseStated base_final;               ///< base state at the end of the phase
  int integrator_steps = 0;
};

class StabilisationProblem : public NlpProblem {
 public:
  /// Throws std::invalid_argument on a bad start (sizes, non-finite values) or options.
  StabilisationProblem(const Scenario& scenario, const StabilisationStart& start,
                       const StabilisationOptions& options = StabilisationOptions());
  ~StabilisationProblem() override;

  int num_variables() const override;
  int num_constraints() const override;
  void VariableBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override;
  void ConstraintBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override;
  bool Evaluate(const Eigen::VectorXd& x, bool with_derivatives, NlpEvaluation* out) override;
  std::string ConstraintName(int i) const override;

  /// Why no p3 can be feasible, from the fixed data alone (empty if none is seen): theta(t_g) or the
  /// end theta_2+ outside the stabilisation range, or |theta_dot(t_g)| above the speed limit.
  std::string FixedDataIssue() const;

  /// Interior control points on the segment from c_1 (where the start velocity points) to theta_2+, at
  /// their Greville abscissae, clipped to the variable bounds.
  Eigen::VectorXd InitialGuess() const;

  const JointSplineLayout& layout() const { return layout_; }
  const CompoundSystem& compound() const { return compound_; }
  const std::vector<CollisionPair>& pairs() const { return pairs_; }
  const std::vector<double>& via_times() const { return via_times_; }  ///< k = 0..K
  double t_start() const { return start_.t_grasp; }
  double t_end() const;
  const StabilisationDiagnostics& last_diagnostics() const { return diagnostics_; }

  /// Derivative checks: from now on every evaluation replays the step sequence of the adaptive run at
  /// x instead of choosing its own, so that finite differences see one smooth discrete map.
  /// Returns false if that run fails.
  bool FreezeStepSequence(const Eigen::VectorXd& x);
  void UnfreezeStepSequence() { frozen_steps_.clear(); }

 private:
  /// What a block of constraint rows holds, in row order: the linear rows, then per via point
  /// k = 0..K its distances (k >= 1, not aggregated) and its wrench, then the aggregated distances.
  enum class RowKind { kJointSpeed, kJointPosition, kSignedDistance, kWrench, kSignedDistanceAggregate };
  using RowBlock = RowLayout<RowKind>::Block;
  /// The blocks, from the linear rows and counts the constructor has set.
  void BuildRows(int via_distances, int wrench_rows);
  /// The adaptive run at x: its step end points and, per sample time, the step index.
  bool StepSequence(const Eigen::VectorXd& x, std::vector<double>* step_times, std::vector<int>* sample_step);
  template <typename T>
  void EvaluateNonlinear(const Eigen::VectorXd& x, const std::vector<double>& step_times,
                         const std::vector<int>& sample_step, NlpEvaluation* out);

  const Scenario& scenario_;
  StabilisationStart start_;
  StabilisationOptions options_;
  JointSplineLayout layout_;
  CompoundSystem compound_;
  std::vector<CollisionPair> pairs_;
  std::unique_ptr<CollisionWorld> world_;
  std::vector<double> via_times_;          ///< t_g + T3 k / K, k = 0..K
  std::vector<double> quad_times_, quad_weights_;
  double gamma_0_ = 1.0, acceleration_0_ = 1.0;  ///< normalisers (file comment)
  std::vector<double> sample_times_;       ///< sorted union of via_times_[1..] and quad_times_
  std::vector<int> via_sample_, quad_sample_;  ///< index into sample_times_ (via k = 0: -1, the start)
  Eigen::MatrixXd speed_rows_, position_rows_;
  Eigen::VectorXd speed_offset_, position_offset_;
  std::vector<int> speed_joint_;
  int n_pairs_ = 0;                  ///< pairs checked (0 without check_collisions)
  int n_distance_aggregates_ = 0;    ///< aggregated distance rows after the via points (0, or n_pairs_)
  RowLayout<RowKind> rows_;          ///< BuildRows
  std::vector<double> frozen_steps_;
  std::vector<int> frozen_sample_step_;
  StabilisationDiagnostics diagnostics_;
};

}  // namespace spingrasp
