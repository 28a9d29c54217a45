// Scenario loading: the YAML file (yaml-cpp) and the URDF it names (urdf_loader) -> Scenario, with every
// value checked and every error naming the file and the field; and the bundle round trip. The YAML schema
// is documented, value by value, in scenarios/reference/README.md.
#include "planner/model/scenario.h"

#include "planner/dynamics/angles.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <yaml-cpp/yaml.h>

#include "planner/model/scenario_bundle.h"
#include "planner/model/sha256.h"
#include "planner/model/urdf_loader.h"
#include "runtime/strict_yaml.h"
#include "runtime/text_format.h"

namespace spingrasp {
namespace {

// Slack when comparing degrees from the YAML with radians from the URDF, so that a value written exactly
// at a limit in both files is accepted despite rounding.
constexpr double kLimitSlack = 1e-9;

// Upper bounds of the scenario's values (scenarios/reference/README.md, "Bounds"): each far above any
// real Servicer/Target pair, low enough that no value makes a solve, a simulation or the coordinator's
// bundle run for hours or exhaust memory (1e7 s of approach, 1e8 via points, 1e308 kg did).
constexpr double kMaxMass = 1e5;           // [kg]
constexpr double kMaxInertia = 1e7;        // [kg m^2] every component
constexpr double kMaxDistance = 100.0;     // [m] positions of frames and bodies, com_distance
constexpr double kMaxSize = 20.0;          // [m] box sides, capsule lengths; radii half of it
constexpr double kMaxMargin = 1.0;         // [m] collision pair margin
constexpr double kMaxAngleDeg = 360.0;     // [deg] rpy, theta_in
constexpr double kMaxPhase = 1000.0;       // [s] approach, stabilisation (x 100 Hz validation samples)
constexpr double kMaxTracking = 100.0;     // [s] tracking, its extension and ramp
constexpr double kMaxT0 = 1e6;             // [s] |t0|
constexpr int kMaxViaPoints = 1000;        // per phase (NLP rows per via point)
constexpr int kMaxCollisionBodies = 64;    // target bodies (the URDF's are bounded by urdf_loader)
constexpr int kMaxPairs = 1024;
constexpr double kMaxForce = 1e5;          // [N], [N m]
constexpr double kMaxWeight = 1e9;         // cost weights
constexpr std::size_t kMaxFileBytes = 16u << 20;  // YAML, URDF

using runtime::General;
using runtime::YamlFieldError;
using runtime::YamlMap;
using runtime::YamlValue;

const std::vector<std::string> kRootKeys = {"name",    "urdf",       "theta_in_deg", "target",
                                            "phases",  "gripper",    "tolerances",   "collision_pairs",
                                            "servicer_maneuver", "costs"};

YAML::Node ParseYamlText(const std::string& text, const std::string& label) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(label, "YAML", "line " + std::to_string(e.mark.line + 1) + ", column " +
                                           std::to_string(e.mark.column + 1) + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(label, "YAML", e.what());
  }
}

std::string UrdfName(const YamlMap& root) {
  const YamlValue v = root.Required("urdf");
  const std::string name = v.String();
  for (unsigned char c : name)
    if (std::isspace(c) || std::iscntrl(c)) v.Fail("the file name must not contain whitespace");
  return name;
}

Vector3d ReadVector3(const YamlValue& v, const std::string& what, double bound) {
  const std::vector<YamlValue> items = v.Items(3, what);
  return Vector3d(items[0].Bounded(bound), items[1].Bounded(bound), items[2].Bounded(bound));
}

Posed ReadPose(const YamlMap& map, bool rpy_required) {
  Posed X;
  X.p = ReadVector3(map.Required("xyz"), "x y z in metres", kMaxDistance);
  std::optional<YamlValue> rpy = rpy_required ? std::optional<YamlValue>(map.Required("rpy_deg")) : map.Optional("rpy_deg");
  if (rpy) X.R = RotationFromRpy(ReadVector3(*rpy, "roll pitch yaw in degrees", kMaxAngleDeg) * kDegToRad);
  return X;
}

void ReadTolerances(const YamlValue& v, Tolerances* t) {
  const YamlMap m = v.Map({"approach_range_fraction", "stabilisation_range_fraction", "joint_speed_limit",
                           "integrator_tolerance", "pose_position", "pose_orientation_deg", "margin_k", "via_points",
                           "joint_acceleration_limit", "max_base_rotation_deg"});
  if (auto x = m.Optional("approach_range_fraction")) t->approach_range_fraction = x->InRange(0.0, true, 1.0);
  if (auto x = m.Optional("stabilisation_range_fraction")) t->stabilisation_range_fraction = x->InRange(0.0, true, 1.0);
  if (auto x = m.Optional("joint_speed_limit")) t->joint_speed_limit = x->Positive(100.0);
  // Below 1e-13 the error control asks for steps under the round-off of the state.
  if (auto x = m.Optional("integrator_tolerance")) t->integrator_tolerance = x->InRange(1e-13, false, 1e-2);
  if (auto x = m.Optional("pose_position")) t->pose_position = x->Positive(1.0);
  if (auto x = m.Optional("pose_orientation_deg")) t->pose_orientation_deg = x->InRange(0.0, true, 180.0);
  if (auto x = m.Optional("margin_k")) t->margin_k = x->InRange(0.0, false, 1.0);
  if (auto x = m.Optional("joint_acceleration_limit")) t->joint_acceleration_limit = x->Positive(1e4);
  if (auto x = m.Optional("max_base_rotation_deg")) t->max_base_rotation_deg = x->InRange(0.0, false, 180.0);
  if (auto x = m.Optional("via_points")) t->via_points = x->Integer(2, kMaxViaPoints);
}

void ReadPhases(const YamlValue& v, PhaseTimes* p) {
  const YamlMap m = v.Map({"t0", "approach", "tracking", "tracking_extension", "tracking_ramp", "stabilisation"});
  if (auto x = m.Optional("t0")) p->t0 = x->Bounded(kMaxT0);
  if (auto x = m.Optional("approach")) p->approach = x->Positive(kMaxPhase);
  if (auto x = m.Optional("tracking")) p->tracking = x->Positive(kMaxTracking);
  if (auto x = m.Optional("tracking_extension")) p->tracking_extension = x->NonNegative(kMaxTracking);
  if (auto x = m.Optional("stabilisation")) p->stabilisation = x->Positive(kMaxPhase);
  if (auto x = m.Optional("tracking_ramp")) {
    p->tracking_ramp = x->NonNegative(kMaxTracking);
    // The law must be at full rate before the grasp, or the homing's last part is not tracked.
    if (p->tracking_ramp > 0.8 * p->tracking)
      x->Fail("must be at most 80% of phases.tracking (" + General(p->tracking) + " s), got " + General(p->tracking_ramp));
  }
}

Vector2d ReadXz(const YamlValue& v, const std::string& what) {
  const std::vector<YamlValue> items = v.Items(2, what);
  return Vector2d(items[0].Bounded(1000.0), items[1].Bounded(1000.0));
}

void ReadServicerManeuver(const YamlValue& v, ServicerManeuverSpec* m) {
  const YamlMap map = v.Map({"observation_point", "duration", "max_speed", "profile", "mating_point_lower",
                             "mating_point_upper", "via_points", "check_rate_hz", "cost_weight"});
  if (auto x = map.Optional("observation_point")) m->observation_point = ReadXz(*x, "x z in metres (orbital plane)");
  if (auto x = map.Optional("duration")) m->duration = x->InRange(0.0, true, 3600.0);
  if (auto x = map.Optional("max_speed")) m->max_speed = x->InRange(0.0, true, 10.0);
  if (auto x = map.Optional("profile")) {
    const std::string p = x->String();
    if (p == "quintic") m->profile = ServicerManeuverSpec::Profile::kQuintic;
    else if (p == "trapezoid") m->profile = ServicerManeuverSpec::Profile::kTrapezoid;
    else x->Fail("must be quintic or trapezoid, got '" + p + "'");
  }
  if (auto x = map.Optional("mating_point_lower")) m->lower = ReadXz(*x, "x z in metres (orbital plane)");
  if (auto x = map.Optional("mating_point_upper")) {
    m->upper = ReadXz(*x, "x z in metres (orbital plane)");
    if (!(m->upper.array() > m->lower.array()).all())
      x->Fail("must exceed mating_point_lower in x and in z");
  }
  if (!((m->observation_point.array() >= m->lower.array()).all() &&
        (m->observation_point.array() <= m->upper.array()).all()))
    v.Fail("observation_point must lie inside [mating_point_lower, mating_point_upper] (staying put is a mating point)");
  if (auto x = map.Optional("via_points")) {
    m->via_points = x->Integer();
    if (m->via_points < 2 || m->via_points > 5000) x->Fail("must be in 2..5000, got " + std::to_string(m->via_points));
  }
  if (auto x = map.Optional("check_rate_hz")) m->check_rate_hz = x->InRange(0.0, true, 100.0);
  if (auto x = map.Optional("cost_weight")) m->cost_weight = x->NonNegative(kMaxWeight);
}

void ReadGripper(const YamlValue& v, const MultibodyModel& robot, const std::string& urdf_name, GripperSpec* g) {
  const YamlMap m = v.Map({"tool_frame", "d_pre", "approach_cone_deg", "max_force", "max_torque"});
  const YamlValue tool = m.Required("tool_frame");
  g->tool_frame_name = tool.String();
  if (!robot.HasFrame(g->tool_frame_name)) {
    std::string frames;
    for (const Frame& f : robot.frames()) frames += (frames.empty() ? "" : ", ") + f.name;
    tool.Fail("no frame '" + g->tool_frame_name + "' in " + urdf_name + " (frames: " + frames + ")");
  }
  g->tool_frame = robot.FrameIndex(g->tool_frame_name);
  if (auto x = m.Optional("d_pre")) g->d_pre = x->Positive(1.0);
  if (auto x = m.Optional("approach_cone_deg")) g->approach_cone_deg = x->InRange(0.0, true, 180.0);
  if (auto x = m.Optional("max_force")) g->max_force = x->Positive(kMaxForce);
  if (auto x = m.Optional("max_torque")) g->max_torque = x->Positive(kMaxForce);
}

Eigen::VectorXd ReadThetaIn(const YamlValue& v, const MultibodyModel& robot, const std::string& urdf_name,
                            const Tolerances& tol) {
  const int n = robot.num_joints();
  const std::vector<YamlValue> items =
      v.Items(static_cast<std::size_t>(n), "one per revolute joint of " + urdf_name + ", in degrees");
  Eigen::VectorXd theta(n);
  for (int j = 0; j < n; ++j) {
    const double deg = items[j].Bounded(kMaxAngleDeg);
    const double rad = deg * kDegToRad;
    const Body& b = robot.body(j + 1);
    const std::string joint = "joint '" + b.joint_name + "': " + General(deg) + " deg";
    if (rad < b.lower - kLimitSlack || rad > b.upper + kLimitSlack)
      items[j].Fail(joint + " is outside the joint limits [" + General(b.lower / kDegToRad) + ", " +
                    General(b.upper / kDegToRad) + "] deg");
    if (std::isfinite(b.lower) && std::isfinite(b.upper)) {
      // The approach starts at theta_in, so it must lie inside the approach's reduced range too.
      const double mid = 0.5 * (b.lower + b.upper), half = 0.5 * (b.upper - b.lower) * tol.approach_range_fraction;
      if (rad < mid - half - kLimitSlack || rad > mid + half + kLimitSlack)
        items[j].Fail(joint + " is outside the approach range [" + General((mid - half) / kDegToRad) + ", " +
                      General((mid + half) / kDegToRad) + "] deg (tolerances.approach_range_fraction " +
                      General(tol.approach_range_fraction) + " of the joint range)");
    }
    theta(j) = rad;
  }
  return theta;
}

void ReadTarget(const YamlValue& v, const std::string& urdf_name, TargetSpec* target,
                std::vector<CollisionBody>* bodies) {
  const YamlMap m = v.Map({"mass", "inertia", "com_distance", "grasp_frame", "collision"});
  target->inertia.mass = m.Required("mass").Positive(kMaxMass);
  target->inertia.com = Vector3d::Zero();
  const YamlValue inertia_value = m.Required("inertia");
  const YamlMap im = inertia_value.Map({"ixx", "iyy", "izz", "ixy", "ixz", "iyz"});
  const double ixx = im.Required("ixx").Bounded(kMaxInertia), iyy = im.Required("iyy").Bounded(kMaxInertia),
               izz = im.Required("izz").Bounded(kMaxInertia);
  const double ixy = im.Required("ixy").Bounded(kMaxInertia), ixz = im.Required("ixz").Bounded(kMaxInertia),
               iyz = im.Required("iyz").Bounded(kMaxInertia);
  Matrix3d I;
  I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
  const std::string problem = InertiaProblem(I);
  if (!problem.empty()) inertia_value.Fail(problem);
  const Vector3d moments = Eigen::SelfAdjointEigenSolver<Matrix3d>(I).eigenvalues();  // ascending
  if (!(moments(2) > moments(1) * (1.0 + 1e-6)))
    inertia_value.Fail("the major principal axis (the flat-spin axis) must be unique; principal moments " +
                       General(moments(0)) + ", " + General(moments(1)) + ", " + General(moments(2)));
  target->inertia.inertia_com = I;
  target->p_O_com = Vector3d(m.Required("com_distance").Positive(kMaxDistance), 0.0, 0.0);

  const YamlValue grasp = m.Required("grasp_frame");
  target->X_TG = ReadPose(grasp.Map({"xyz", "rpy_deg"}), /*rpy_required=*/true);
  if (!(target->X_TG.p.norm() > 1e-6))
    grasp.Fail("the grasp point must not be at the centre of mass (its direction defines the Cardan angles)");

  const YamlValue collision = m.Required("collision");
  const std::vector<YamlValue> items = collision.Items();
  if (items.size() > static_cast<std::size_t>(kMaxCollisionBodies))
    collision.Fail("at most " + std::to_string(kMaxCollisionBodies) + " bodies, got " + std::to_string(items.size()));
  for (const YamlValue& item : items) {
    const YamlMap cm = item.Map({"name", "box", "capsule", "xyz", "rpy_deg"});
    CollisionBody cb;
    const YamlValue name = cm.Required("name");
    cb.name = name.String();
    for (const CollisionBody& other : *bodies)
      if (other.name == cb.name)
        name.Fail("duplicate collision body name '" + cb.name + "' (also " +
                  (other.on_target ? std::string("a target body") : "in " + urdf_name) + ")");
    cb.on_target = true;
    cb.robot_body = -1;
    cb.X_BG = ReadPose(cm, /*rpy_required=*/false);
    if (cm.Has("box") == cm.Has("capsule")) item.Fail("give exactly one of box: [x, y, z] or capsule: {radius, length}");
    if (auto box = cm.Optional("box")) {
      cb.shape.kind = CollisionShape::Kind::kBox;
      const std::vector<YamlValue> sides = box->Items(3, "full side lengths in metres");
      cb.shape.box_size = Vector3d(sides[0].Positive(kMaxSize), sides[1].Positive(kMaxSize), sides[2].Positive(kMaxSize));
    } else {
      const YamlMap cap = cm.Required("capsule").Map({"radius", "length"});
      cb.shape.kind = CollisionShape::Kind::kCapsule;
      cb.shape.radius = cap.Required("radius").Positive(kMaxSize / 2);
      cb.shape.length = cap.Required("length").NonNegative(kMaxSize);
    }
    bodies->push_back(cb);
  }
}

void ReadPairs(const YamlValue& v, Scenario* s) {
  const std::vector<YamlValue> items = v.Items();
  if (items.size() > static_cast<std::size_t>(kMaxPairs))
    v.Fail("at most " + std::to_string(kMaxPairs) + " pairs, got " + std::to_string(items.size()));
  for (std::size_t i = 0; i < items.size(); ++i) {
    const YamlValue& item = items[i];
    CollisionPair pair;
    std::vector<YamlValue> names;
    if (item.IsSequence()) {
      names = item.Items();
      if (names.size() == 3) pair.margin = names[2].NonNegative(kMaxMargin);
      if (names.size() != 2 && names.size() != 3)
        item.Fail("expected [a, b] or [a, b, margin], got " + std::to_string(names.size()) + " values");
      names.erase(names.begin() + 2, names.end());
    } else if (item.IsMap()) {
      const YamlMap pm = item.Map({"pair", "margin", "grasp_contact"});
      names = pm.Required("pair").Items(2, "two collision body names");
      if (auto x = pm.Optional("margin")) pair.margin = x->NonNegative(kMaxMargin);
      if (auto x = pm.Optional("grasp_contact")) pair.is_grasp_contact = x->Boolean();
    } else {
      item.Fail("expected [a, b], [a, b, margin] or {pair: [a, b], margin: m, grasp_contact: true}");
    }
    int index[2];
    for (int k = 0; k < 2; ++k) {
      const std::string name = names[k].String();
      index[k] = -1;
      for (std::size_t c = 0; c < s->collision_bodies.size(); ++c)
        if (s->collision_bodies[c].name == name) index[k] = static_cast<int>(c);
      if (index[k] < 0) {
        std::string known;
        for (const CollisionBody& cb : s->collision_bodies) known += (known.empty() ? "" : ", ") + cb.name;
        item.Fail("unknown collision body '" + name + "' (known: " + known + ")");
      }
    }
    const CollisionBody& a = s->collision_bodies[index[0]];
    const CollisionBody& b = s->collision_bodies[index[1]];
    if (a.on_target == b.on_target && a.robot_body == b.robot_body)
      item.Fail("'" + a.name + "' and '" + b.name + "' are on the same rigid body, so their distance never changes");
    for (std::size_t k = 0; k < s->pairs.size(); ++k) {
      const CollisionPair& o = s->pairs[k];
      if ((o.a == index[0] && o.b == index[1]) || (o.a == index[1] && o.b == index[0]))
        item.Fail("pair [" + a.name + ", " + b.name + "] is listed twice (also collision_pairs[" +
                  std::to_string(k) + "])");
    }
    if (pair.is_grasp_contact && a.on_target == b.on_target)
      item.Fail("a grasp_contact pair must join a robot body and a target body");
    pair.a = index[0];
    pair.b = index[1];
    s->pairs.push_back(pair);
  }
}

// Everything but content, content_hash and source_path, from the texts.
Scenario BuildChecked(const YAML::Node& doc, const std::string& urdf_text, const std::string& urdf_label) {
  const YamlMap root(doc, "", kRootKeys);
  Scenario s;
  s.name = root.Required("name").String();
  s.urdf_name = UrdfName(root);
  UrdfRobot robot = ParseUrdf(urdf_text, urdf_label);
  s.robot = std::move(robot.model);
  s.collision_bodies = std::move(robot.collision_bodies);
  if (auto t = root.Optional("tolerances")) ReadTolerances(*t, &s.tolerances);
  if (auto p = root.Optional("phases")) ReadPhases(*p, &s.phases);
  if (auto m = root.Optional("servicer_maneuver")) ReadServicerManeuver(*m, &s.servicer_maneuver);
  if (auto c = root.Optional("costs")) {
    const YamlMap m = c->Map({"base_rotation_weight"});
    if (auto x = m.Optional("base_rotation_weight")) s.costs.base_rotation = x->NonNegative(kMaxWeight);
  }
  ReadGripper(root.Required("gripper"), s.robot, s.urdf_name, &s.gripper);
  s.theta_in = ReadThetaIn(root.Required("theta_in_deg"), s.robot, s.urdf_name, s.tolerances);
  ReadTarget(root.Required("target"), s.urdf_name, &s.target, &s.collision_bodies);
  ReadPairs(root.Required("collision_pairs"), &s);
  return s;
}

// The reader's errors as ScenarioErrors naming the YAML file (the URDF's are ScenarioErrors already).
template <typename Read>
auto ReadYaml(const std::string& yaml_label, Read read) -> decltype(read()) {
  try {
    return read();
  } catch (const YamlFieldError& e) {
    throw ScenarioError(yaml_label, e.field(), e.problem_at_line());
  }
}

Scenario Build(const YAML::Node& doc, const std::string& yaml_label, const std::string& urdf_text,
               const std::string& urdf_label) {
  return ReadYaml(yaml_label, [&] { return BuildChecked(doc, urdf_text, urdf_label); });
}

std::string UrdfNameOf(const YAML::Node& doc, const std::string& yaml_label) {
  return ReadYaml(yaml_label, [&] { return UrdfName(YamlMap(doc, "", kRootKeys)); });
}

std::string ReadFile(const std::string& path, const std::string& error_file, const std::string& error_field) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(error_file, error_field, "cannot open '" + path + "'");
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) throw ScenarioError(error_file, error_field, "error reading '" + path + "'");
  if (os.str().size() > kMaxFileBytes)
    throw ScenarioError(error_file, error_field, "'" + path + "' has " + std::to_string(os.str().size()) +
                                                     " bytes, more than the " + std::to_string(kMaxFileBytes) + " allowed");
  return os.str();
}

}  // namespace

int Scenario::CollisionBodyIndex(const std::string& body_name) const {
  for (std::size_t i = 0; i < collision_bodies.size(); ++i)
    if (collision_bodies[i].name == body_name) return static_cast<int>(i);
  throw std::invalid_argument("Scenario '" + name + "': no collision body named '" + body_name + "'");
}

Scenario LoadScenario(const std::string& yaml_path) {
  const std::string yaml_text = ReadFile(yaml_path, yaml_path, "file");
  const YAML::Node doc = ParseYamlText(yaml_text, yaml_path);
  const std::string urdf_name = UrdfNameOf(doc, yaml_path);
  const std::filesystem::path yaml_fs(yaml_path);
  const std::string urdf_path = (yaml_fs.parent_path() / urdf_name).string();
  const std::string urdf_text = ReadFile(urdf_path, yaml_path, "urdf");

  Scenario s = Build(doc, yaml_path, urdf_text, urdf_path);
  s.source_path = yaml_path;
  try {
    s.content = MakeScenarioBundle({{yaml_fs.filename().string(), yaml_text}, {urdf_name, urdf_text}});
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(yaml_path, "file", e.what());
  }
  s.content_hash = Sha256Hex(s.content);
  return s;
}

Scenario ParseScenarioBundle(const std::string& bundle, const std::string& origin) {
  if (bundle.size() > 2 * kMaxFileBytes)
    throw ScenarioError(origin, "bundle", std::to_string(bundle.size()) + " bytes, more than the " +
                                              std::to_string(2 * kMaxFileBytes) + " allowed");
  const std::vector<BundleFile> files = SplitScenarioBundle(bundle, origin);
  const BundleFile& yaml = files[0];
  const std::string yaml_label = origin + "[" + yaml.name + "]";
  const YAML::Node doc = ParseYamlText(yaml.text, yaml_label);
  const std::string urdf_name = UrdfNameOf(doc, yaml_label);
  const BundleFile* urdf = nullptr;
  for (std::size_t i = 1; i < files.size(); ++i) {
    if (files[i].name == urdf_name)
      urdf = &files[i];
    else
      throw ScenarioError(origin, "bundle", "file '" + files[i].name + "' is not named by " + yaml.name);
  }
  if (!urdf) throw ScenarioError(yaml_label, "urdf", "the bundle has no file '" + urdf_name + "'");

  Scenario s = Build(doc, yaml_label, urdf->text, origin + "[" + urdf->name + "]");
  s.source_path = origin;
  s.content = MakeScenarioBundle(files);
  s.content_hash = Sha256Hex(s.content);
  return s;
}

double ServicerManeuverSpec::Progress(double u) const {
  u = std::clamp(u, 0.0, 1.0);
  if (profile == Profile::kQuintic) return u * u * u * (10 - 15 * u + 6 * u * u);
  // Constant acceleration a over [0, 1/3], cruise, deceleration over [2/3, 1]; a = 4.5 (in units of
  // the distance per duration^2) puts the end at 1.
  if (u < 1.0 / 3) return 2.25 * u * u;
  if (u < 2.0 / 3) return 0.25 + 1.5 * (u - 1.0 / 3);
  return 1.0 - 2.25 * (1 - u) * (1 - u);
}

double ServicerManeuverSpec::ProgressRate(double u) const {
  if (u <= 0.0 || u >= 1.0) return 0.0;
  if (profile == Profile::kQuintic) return 30 * u * u * (1 - u) * (1 - u);
  if (u < 1.0 / 3) return 4.5 * u;
  if (u < 2.0 / 3) return 1.5;
  return 4.5 * (1 - u);
}

}  // namespace spingrasp
