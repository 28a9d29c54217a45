// URDF -> MultibodyModel: urdfdom for the semantics, TinyXML (urdfdom's own XML layer) for well-formedness
// messages with line numbers and for the file order of the joints; see urdf_loader.h for the mapping.
#include "planner/model/urdf_loader.h"

#include "planner/dynamics/angles.h"

#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

namespace spingrasp {
namespace {

[[noreturn]] void Fail(const std::string& file, const std::string& field, const std::string& problem) {
  throw ScenarioError(file, field, problem);
}

// Upper bounds of the URDF's values, as the scenario loader's (scenarios/reference/README.md,
// "Bounds"): far above any real arm, low enough that no value hangs an integration (a link of 1e308
// kg did) or makes the model huge.
constexpr double kMaxMass = 1e5;          // [kg]
constexpr double kMaxInertia = 1e7;       // [kg m^2] every component
constexpr double kMaxDistance = 100.0;    // [m] every origin
constexpr double kMaxSize = 20.0;         // [m] box sides, cylinder lengths; radii half of it
constexpr double kMaxJointAngle = 4 * kPi;  // [rad] |lower|, |upper|
constexpr double kMaxVelocity = 100.0;    // [rad/s]
constexpr double kMaxEffort = 1e6;        // [N m]
constexpr int kMaxBodies = 64;            // moving bodies (revolute joints + base)
constexpr int kMaxElements = 1024;        // <link> and <joint> elements, collision bodies

std::string Str(double v);

void CheckBound(const std::string& label, const std::string& field, double v, double lo, double hi) {
  if (!std::isfinite(v) || v < lo || v > hi)
    Fail(label, field, "must be in [" + Str(lo) + ", " + Str(hi) + "], got " + Str(v));
}

void CheckOrigin(const std::string& label, const std::string& field, const urdf::Pose& pose) {
  CheckBound(label, field + " x", pose.position.x, -kMaxDistance, kMaxDistance);
  CheckBound(label, field + " y", pose.position.y, -kMaxDistance, kMaxDistance);
  CheckBound(label, field + " z", pose.position.z, -kMaxDistance, kMaxDistance);
}

std::string Str(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// urdfdom reports problems through console_bridge and sometimes still returns a model (for example a
// mass that is not a number becomes 0), so every error-level message counts as a failure.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors.push_back(text);
  }
  std::vector<std::string> errors;
};

urdf::ModelInterfaceSharedPtr ParseWithUrdfdom(const std::string& text, const std::string& label) {
  // console_bridge's handler is process-global.
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  CapturingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(text);
  } catch (const std::exception& e) {
    handler.errors.push_back(e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model || !handler.errors.empty()) {
    std::string all;
    for (const std::string& e : handler.errors) all += (all.empty() ? "" : "; ") + e;
    Fail(label, "robot", "urdfdom: " + (all.empty() ? std::string("could not parse the model") : all));
  }
  return model;
}

Posed ToPose(const urdf::Pose& pose) {
  const Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  return Posed(q.normalized().toRotationMatrix(), Vector3d(pose.position.x, pose.position.y, pose.position.z));
}

// Link inertia in the link frame; a link without <inertial> is massless.
RigidInertia LinkInertia(const urdf::Link& link, const std::string& label) {
  RigidInertia out;
  if (!link.inertial) return out;
  const urdf::Inertial& in = *link.inertial;
  const std::string field = "link '" + link.name + "' inertial";
  if (!std::isfinite(in.mass) || !(in.mass > 0.0)) Fail(label, field + " mass", "must be positive, got " + Str(in.mass));
  CheckBound(label, field + " mass", in.mass, 0.0, kMaxMass);
  for (const auto& [name, v] : {std::pair<const char*, double>{"ixx", in.ixx}, {"iyy", in.iyy}, {"izz", in.izz},
                                {"ixy", in.ixy}, {"ixz", in.ixz}, {"iyz", in.iyz}})
    CheckBound(label, field + " inertia " + name, v, -kMaxInertia, kMaxInertia);
  CheckOrigin(label, field + " origin", in.origin);
  Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const std::string problem = InertiaProblem(I);
  if (!problem.empty()) Fail(label, field + " inertia", problem);
  const Posed X_LC = ToPose(in.origin);
  out.mass = in.mass;
  out.com = X_LC.p;
  out.inertia_com = X_LC.R * I * X_LC.R.transpose();
  return out;
}

// urdfdom links a parent to its children by shared_ptr (the parent by weak_ptr), so joints that close
// a loop (a link its own parent, or a longer cycle) make it leak the links of the loop, whether or not
// it then rejects the model: such files are rejected here, before urdfdom sees them.
void RejectJointLoops(const std::multimap<std::string, std::pair<std::string, std::string>>& children,
                      const std::string& label) {
  enum class Mark { kOnPath, kDone };
  std::map<std::string, Mark> mark;
  for (const auto& root : children) {
    if (mark.count(root.first)) continue;
    // Depth-first from root.first; a child already on the path closes a loop through `joint`.
    std::vector<std::pair<std::string, decltype(children.equal_range(root.first))>> path;
    path.emplace_back(root.first, children.equal_range(root.first));
    mark[root.first] = Mark::kOnPath;
    while (!path.empty()) {
      auto& [link, range] = path.back();
      if (range.first == range.second) {
        mark[link] = Mark::kDone;
        path.pop_back();
        continue;
      }
      const auto& [joint, child] = range.first->second;
      ++range.first;
      const auto it = mark.find(child);
      if (it != mark.end() && it->second == Mark::kOnPath)
        Fail(label, "joint '" + joint + "'", "closes a loop: link '" + child + "' is its own ancestor");
      if (it == mark.end()) {
        mark[child] = Mark::kOnPath;
        path.emplace_back(child, children.equal_range(child));
      }
    }
  }
}

const char* JointTypeName(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FIXED: return "fixed";
    default: return "unknown";
  }
}

class Builder {
 public:
  explicit Builder(const std::string& label) : label_(label) {}

  void AddBase(const urdf::Link& root) {
    Body base;
    base.name = root.name;
    base.inertia = LinkInertia(root, label_);
    bodies_.push_back(base);
    owner_[root.name] = Owner{0, Posed::Identity()};
    AddCollisions(root, 0, Posed::Identity());
  }

  bool IsPlaced(const std::string& link) const { return owner_.count(link) > 0; }

  void AddJoint(const urdf::Joint& joint, const urdf::Link& child) {
    const Owner parent = owner_.at(joint.parent_link_name);
    CheckOrigin(label_, "joint '" + joint.name + "' origin", joint.parent_to_joint_origin_transform);
    const Posed X_BJ = parent.X_BL * ToPose(joint.parent_to_joint_origin_transform);
    const std::string field = "joint '" + joint.name + "'";
    if (joint.type == urdf::Joint::FIXED) {
      const RigidInertia link_inertia = LinkInertia(child, label_);
      if (link_inertia.mass > 0.0)
        bodies_[parent.body].inertia = bodies_[parent.body].inertia.Combined(link_inertia, X_BJ);
      owner_[child.name] = Owner{parent.body, X_BJ};
      fixed_frames_.push_back(Frame{child.name, parent.body, X_BJ});
      AddCollisions(child, parent.body, X_BJ);
      return;
    }
    if (joint.type != urdf::Joint::REVOLUTE && joint.type != urdf::Joint::CONTINUOUS)
      Fail(label_, field, std::string("type ") + JointTypeName(joint.type) +
                              " is not supported (only revolute, continuous and fixed joints)");
    Body b;
    b.name = child.name;
    b.parent = parent.body;
    b.joint_name = joint.name;
    b.X_PJ = X_BJ;
    const Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
    if (!axis.allFinite() || !(axis.norm() > 1e-12))
      Fail(label_, field + " axis", "must be a non-zero vector, got (" + Str(axis.x()) + " " + Str(axis.y()) + " " +
                                        Str(axis.z()) + ")");
    b.axis = axis.normalized();
    b.inertia = LinkInertia(child, label_);
    if (joint.limits) {
      b.lower = joint.limits->lower;
      b.upper = joint.limits->upper;
      b.velocity_limit = joint.limits->velocity;
      b.effort_limit = joint.limits->effort;
      CheckBound(label_, field + " limit velocity", b.velocity_limit, 0.0, kMaxVelocity);
      CheckBound(label_, field + " limit effort", b.effort_limit, 0.0, kMaxEffort);
      if (joint.type == urdf::Joint::REVOLUTE) {
        CheckBound(label_, field + " limit lower", b.lower, -kMaxJointAngle, kMaxJointAngle);
        CheckBound(label_, field + " limit upper", b.upper, -kMaxJointAngle, kMaxJointAngle);
      }
    }
    if (joint.type == urdf::Joint::CONTINUOUS) {
      b.lower = -std::numeric_limits<double>::infinity();
      b.upper = std::numeric_limits<double>::infinity();
    } else if (!std::isfinite(b.lower) || !std::isfinite(b.upper)) {
      Fail(label_, field + " limit", "lower and upper must be finite for a revolute joint");
    }
    if (static_cast<int>(bodies_.size()) >= kMaxBodies)
      Fail(label_, field, "more than " + std::to_string(kMaxBodies) + " bodies (base and revolute joints)");
    bodies_.push_back(b);
    const int index = static_cast<int>(bodies_.size()) - 1;
    owner_[child.name] = Owner{index, Posed::Identity()};
    AddCollisions(child, index, Posed::Identity());
  }

  UrdfRobot Finish() {
    UrdfRobot out;
    try {
      out.model.AddBase(bodies_[0].name, bodies_[0].inertia);
      for (std::size_t i = 1; i < bodies_.size(); ++i) out.model.AddRevoluteBody(bodies_[i]);
      for (const Frame& f : fixed_frames_) out.model.AddFrame(f);
      out.model.Validate();
    } catch (const std::invalid_argument& e) {
      Fail(label_, "model", e.what());
    }
    out.collision_bodies = std::move(collisions_);
    return out;
  }

 private:
  struct Owner {
    int body;
    Posed X_BL;  // link frame in the body frame
  };

  void AddCollisions(const urdf::Link& link, int body, const Posed& X_BL) {
    for (const urdf::CollisionSharedPtr& c : link.collision_array) {
      const std::string field = "link '" + link.name + "' collision" + (c->name.empty() ? "" : " '" + c->name + "'");
      if (c->name.empty())
        Fail(label_, field, "has no name attribute (collision bodies are referred to by name in the scenario)");
      for (const CollisionBody& other : collisions_)
        if (other.name == c->name) Fail(label_, field, "duplicate collision name");
      if (!c->geometry) Fail(label_, field, "has no geometry");
      if (collisions_.size() >= static_cast<std::size_t>(kMaxElements))
        Fail(label_, field, "more than " + std::to_string(kMaxElements) + " collision bodies");
      CheckOrigin(label_, field + " origin", c->origin);
      CollisionBody cb;
      cb.name = c->name;
      cb.on_target = false;
      cb.robot_body = body;
      cb.X_BG = X_BL * ToPose(c->origin);
      switch (c->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto& box = static_cast<const urdf::Box&>(*c->geometry);
          cb.shape.kind = CollisionShape::Kind::kBox;
          cb.shape.box_size = Vector3d(box.dim.x, box.dim.y, box.dim.z);
          if (!cb.shape.box_size.allFinite() || !(cb.shape.box_size.minCoeff() > 0.0))
            Fail(label_, field + " box size", "all sides must be positive");
          if (cb.shape.box_size.maxCoeff() > kMaxSize)
            Fail(label_, field + " box size", "sides must be at most " + Str(kMaxSize) + " m, got " +
                                                  Str(cb.shape.box_size.maxCoeff()));
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& cyl = static_cast<const urdf::Cylinder&>(*c->geometry);
          cb.shape.kind = CollisionShape::Kind::kCapsule;
          cb.shape.radius = cyl.radius;
          cb.shape.length = cyl.length;
          if (!std::isfinite(cyl.radius) || !(cyl.radius > 0.0))
            Fail(label_, field + " radius", "must be positive, got " + Str(cyl.radius));
          if (!std::isfinite(cyl.length) || cyl.length < 0.0)
            Fail(label_, field + " length", "must be >= 0, got " + Str(cyl.length));
          CheckBound(label_, field + " radius", cyl.radius, 0.0, kMaxSize / 2);
          CheckBound(label_, field + " length", cyl.length, 0.0, kMaxSize);
          break;
        }
        case urdf::Geometry::SPHERE: {
          const auto& sphere = static_cast<const urdf::Sphere&>(*c->geometry);
          cb.shape.kind = CollisionShape::Kind::kCapsule;
          cb.shape.radius = sphere.radius;
          cb.shape.length = 0.0;
          if (!std::isfinite(sphere.radius) || !(sphere.radius > 0.0))
            Fail(label_, field + " radius", "must be positive, got " + Str(sphere.radius));
          CheckBound(label_, field + " radius", sphere.radius, 0.0, kMaxSize / 2);
          break;
        }
        default:
          Fail(label_, field, "only <box>, <cylinder> (a capsule) and <sphere> geometry is supported");
      }
      collisions_.push_back(cb);
    }
  }

  std::string label_;
  std::vector<Body> bodies_;
  std::vector<Frame> fixed_frames_;
  std::vector<CollisionBody> collisions_;
  std::map<std::string, Owner> owner_;
};

}  // namespace

std::string InertiaProblem(const Matrix3d& I) {
  if (!I.allFinite()) return "has non-finite entries";
  if ((I - I.transpose()).norm() > 1e-12 * (1.0 + I.norm())) return "is not symmetric";
  const Eigen::SelfAdjointEigenSolver<Matrix3d> es(I);
  const Vector3d e = es.eigenvalues();  // ascending
  std::ostringstream os;
  if (!(e(0) > 0.0)) {
    os << "is not positive definite (principal moments " << e(0) << ", " << e(1) << ", " << e(2) << ")";
    return os.str();
  }
  if (e(0) + e(1) < e(2) * (1.0 - 1e-9)) {
    os << "principal moments " << e(0) << ", " << e(1) << ", " << e(2)
       << " violate the triangle inequality (no rigid body has them)";
    return os.str();
  }
  return "";
}

Matrix3d RotationFromRpy(const Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vector3d::UnitX()))
      .toRotationMatrix();
}

UrdfRobot ParseUrdf(const std::string& urdf_text, const std::string& label) {
  TiXmlDocument doc;
  doc.Parse(urdf_text.c_str());
  if (doc.Error())
    Fail(label, "XML", "line " + std::to_string(doc.ErrorRow()) + ", column " + std::to_string(doc.ErrorCol()) +
                           ": " + doc.ErrorDesc());
  const TiXmlElement* robot = doc.RootElement();
  if (!robot || robot->ValueStr() != "robot") Fail(label, "robot", "the root element must be <robot>");
  int elements = 0;
  for (const TiXmlElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) ++elements;
  if (elements > kMaxElements)
    Fail(label, "robot", std::to_string(elements) + " elements, more than the " + std::to_string(kMaxElements) + " allowed");
  std::vector<std::string> joint_order;
  std::multimap<std::string, std::pair<std::string, std::string>> children;  // parent link -> (joint, child)
  for (const TiXmlElement* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    const char* name = e->Attribute("name");
    if (!name) Fail(label, "joint (line " + std::to_string(e->Row()) + ")", "has no name attribute");
    joint_order.push_back(name);
    const TiXmlElement* parent = e->FirstChildElement("parent");
    const TiXmlElement* child = e->FirstChildElement("child");
    if (parent && child && parent->Attribute("link") && child->Attribute("link"))
      children.emplace(parent->Attribute("link"), std::make_pair(std::string(name), child->Attribute("link")));
  }
  RejectJointLoops(children, label);

  const urdf::ModelInterfaceSharedPtr urdf = ParseWithUrdfdom(urdf_text, label);
  Builder builder(label);
  builder.AddBase(*urdf->getRoot());
  // Parents first; among joints whose parent is placed, file order.
  std::vector<bool> done(joint_order.size(), false);
  std::size_t remaining = joint_order.size();
  for (bool progress = true; remaining > 0 && progress;) {
    progress = false;
    for (std::size_t k = 0; k < joint_order.size(); ++k) {
      if (done[k]) continue;
      const urdf::JointConstSharedPtr joint = urdf->getJoint(joint_order[k]);
      if (!joint) Fail(label, "joint '" + joint_order[k] + "'", "not in the parsed model");
      if (!builder.IsPlaced(joint->parent_link_name)) continue;
      const urdf::LinkConstSharedPtr child = urdf->getLink(joint->child_link_name);
      if (!child) Fail(label, "joint '" + joint->name + "'", "unknown child link '" + joint->child_link_name + "'");
      builder.AddJoint(*joint, *child);
      done[k] = true;
      --remaining;
      progress = true;
    }
  }
  for (std::size_t k = 0; k < joint_order.size(); ++k)
    if (!done[k]) Fail(label, "joint '" + joint_order[k] + "'", "its parent link is not connected to the root");
  return builder.Finish();
}

}  // namespace spingrasp
