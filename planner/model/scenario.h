// The reference scenario as the planner sees it: the Servicer (a MultibodyModel from URDF), the Target
// (inertia, grasp frame, placement, collision geometry), the checked collision pairs, phase timings
// and tolerances. Loaded from one YAML file that names the URDF (scenarios/<name>/scenario.yaml);
// see scenarios/reference/README.md for each value and why.
//
// Scenario::content, the text that is hashed and sent to workers, is a bundle of the YAML file and the
// URDF it names; its format is in planner/model/scenario_bundle.h.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "planner/dynamics/multibody_model.h"

namespace spingrasp {

/// A malformed or inconsistent scenario file. what() is "<file>: <field>: <problem>", for example
/// "scenarios/x/scenario.yaml: target.mass: must be positive, got -3".
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(const std::string& file, const std::string& field, const std::string& problem)
      : std::runtime_error(file + ": " + field + ": " + problem), file_(file), field_(field) {}
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  std::string field_;
};

/// A convex collision primitive. Capsules are a cylinder of length `length` along the local z axis
/// with hemispherical caps of radius `radius` (FCL's Capsule convention); boxes take full side lengths.
struct CollisionShape {
  enum class Kind { kBox, kCapsule };
  Kind kind = Kind::kBox;
  Vector3d box_size = Vector3d::Zero();  ///< full side lengths [m] (boxes)
  double radius = 0.0;                   ///< [m] (capsules)
  double length = 0.0;                   ///< cylinder length without caps [m] (capsules)
};

/// A collision body rigidly attached to a robot body or to the Target.
struct CollisionBody {
  std::string name;           ///< unique over robot and target
  bool on_target = false;     ///< true: attached to the Target body frame
  int robot_body = -1;        ///< index in the MultibodyModel when !on_target
  Posed X_BG;                 ///< geometry pose in its body's frame (robot body, or Target frame T)
  CollisionShape shape;
};

/// A pair whose signed distance must stay >= margin.
struct CollisionPair {
  int a = -1, b = -1;         ///< indices into Scenario::collision_bodies
  double margin = 0.0;        ///< [m]
  /// The gripper-ring contact: checked during approach, but not at the end of tracking (the grasp).
  bool is_grasp_contact = false;
};

/// The Target satellite. Its body frame T has its origin at the centre of mass.
struct TargetSpec {
  RigidInertia inertia;       ///< com is zero by construction; inertia about the com in T axes
  Posed X_TG;                 ///< grasp frame G in T: x = ring tangent, z = approach direction (into the ring)
  Vector3d p_O_com = Vector3d::Zero();  ///< centre of mass in O (fixed over the manoeuvre)
};

/// Phase timing [s] (the paper's values as defaults).
struct PhaseTimes {
  double t0 = 0.0;
  double approach = 10.0;            ///< t_f1
  double tracking = 2.5;             ///< t_f2
  double tracking_extension = 2.0;   ///< t_f2+ - t_f2
  /// The tracking law's rates are faded in over this time from the rest in which the approach ends
  /// (a quintic: rates, accelerations and jerks are zero at the boundary, as the approach spline's),
  /// so the joint rates are continuous across the approach/tracking boundary. 0 = the paper's eq. 6
  /// as it stands: the law starts at full rate and the rates step (kept for comparison only).
  double tracking_ramp = 1.0;
  double stabilisation = 10.0;       ///< t_f3
  double GraspTime() const { return t0 + approach + tracking; }
};

/// Phase 0, the Servicer's own manoeuvre before the approach (paper II-B and III-E): a rest-to-rest
/// translation in the orbital plane from the Observation Point to the mating point (x, z in O; y = 0),
/// attitude fixed, arm at theta_in, over `duration` seconds ending at t0. Off in the table search by
/// default (the Servicer then starts the approach at the Observation Point, as in the paper); switched
/// on per table, its mating point becomes two NLP variables inside [lower, upper].
struct ServicerManeuverSpec {
  enum class Profile { kQuintic, kTrapezoid };
  Vector2d observation_point = Vector2d::Zero();  ///< (x, z) in O [m]
  double duration = 200.0;                        ///< [s]
  double max_speed = 0.02;                        ///< [m/s]
  /// kQuintic: s = 10 u^3 - 15 u^4 + 6 u^5 (smooth, peak speed 1.875 d / T); kTrapezoid: constant
  /// acceleration over the first and last third (peak speed 1.5 d / T).
  Profile profile = Profile::kQuintic;
  Vector2d lower = Vector2d(-0.6, -0.6), upper = Vector2d(0.6, 0.6);  ///< mating point box (x, z) in O [m]
  int via_points = 200;        ///< NLP collision samples over the duration
  double check_rate_hz = 20.0;  ///< the dense validator's samples
  /// Weight of |mating point - observation point|^2 in the approach cost [W^2 s / m^2]: without it
  /// the optimizer would let the Servicer do the arm's work (the paper's Gamma_energy -> 0 remark).
  double cost_weight = 100.0;
  double PeakSpeedFactor() const { return profile == Profile::kQuintic ? 1.875 : 1.5; }
  /// Fraction of the way travelled at u = elapsed / duration in [0, 1], and its rate d/du.
  double Progress(double u) const;
  double ProgressRate(double u) const;
};

/// The gripper's tool frame E: z_E = approach axis, x_E = closing axis.
struct GripperSpec {
  int tool_frame = -1;              ///< index into the robot's frames
  std::string tool_frame_name;
  double d_pre = 0.10;              ///< pre-grasp distance along z_E [m]
  double approach_cone_deg = 75.0;  ///< allowed angle between z_E and z_G at pre-grasp
  double max_force = 200.0;         ///< gripper force limit on the held target [N]
  double max_torque = 50.0;         ///< gripper torque limit [N m]
};

/// Limits and tolerances of the problem and of the dense validator.
struct Tolerances {
  double approach_range_fraction = 0.75;   ///< joint range usable during approach
  double stabilisation_range_fraction = 1.0;
  double joint_speed_limit = 1.0;          ///< [rad/s], applied on top of the URDF limits
  double integrator_tolerance = 1e-9;      ///< Dormand-Prince abs/rel tolerance
  double pose_position = 1e-3;             ///< validator: pre-grasp / grasp position error [m]
  double pose_orientation_deg = 0.5;       ///< validator: orientation error [deg]
  double margin_k = 0.5;                   ///< k of Gamma_margin (eq. 14)
  /// Joint acceleration bound of the dense check over the whole manoeuvre [rad/s^2], measured as the
  /// rate change between consecutive samples over their spacing, so a rate step at a phase boundary
  /// shows as a violation.
  double joint_acceleration_limit = 2.0;
  /// The Servicer base may turn at most this far from its attitude at the start of the approach, over
  /// approach and tracking [deg] (its attitude control must keep the Target in its sensors' view and
  /// recover the compound afterwards). 0 = unbounded. An NLP row at every via point and at the grasp,
  /// and a check of the dense validator.
  double max_base_rotation_deg = 0.0;
  int via_points = 20;                     ///< k via points per phase
};

/// Terms of the approach cost besides Gamma_energy (paper eq. 13).
struct CostWeights {
  /// Weight [W^2 s] on the mean over the approach's via points of sin^2(turn / 2) of the Servicer
  /// base (turn from its start attitude; about turn^2 / 4). Gamma_energy alone is blind to the base:
  /// its optima turn the base two to three times as far as the straight-line guesses do. 0 = off.
  double base_rotation = 0.0;
};

struct Scenario {
  std::string name;
  std::string source_path;            ///< the YAML file it came from (the bundle's origin if parsed from one)
  std::string urdf_name;              ///< the URDF file name as written in the YAML (relative to it)
  std::string content;                ///< bundle text: YAML + URDF, as hashed and sent to workers
  std::string content_hash;           ///< hex SHA-256 of `content`
  MultibodyModel robot;
  Eigen::VectorXd theta_in;           ///< initial arm configuration [rad]
  TargetSpec target;
  std::vector<CollisionBody> collision_bodies;
  std::vector<CollisionPair> pairs;
  PhaseTimes phases;
  ServicerManeuverSpec servicer_maneuver;
  CostWeights costs;
  GripperSpec gripper;
  Tolerances tolerances;

  int CollisionBodyIndex(const std::string& name) const;  ///< throws std::invalid_argument
};

/// Loads a scenario YAML file and the URDF it names (relative to the YAML's folder). Throws
/// ScenarioError naming the file and the field on any missing, malformed or inconsistent value
/// (schema: scenarios/reference/README.md; robot mapping: planner/model/urdf_loader.h). Unknown keys are
/// rejected at every level. `content` is the bundle of the two files' exact bytes.
Scenario LoadScenario(const std::string& yaml_path);

/// Parses a scenario from its bundle text (as produced by LoadScenario into Scenario::content and
/// sent over DDS); `origin` names it in error messages, as "<origin>[scenario.yaml]: field: problem".
/// Gives the same Scenario as LoadScenario of the bundled files, except source_path = origin.
Scenario ParseScenarioBundle(const std::string& bundle, const std::string& origin);

}  // namespace spingrasp
