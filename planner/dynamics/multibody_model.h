// The constant description of a free-floating multibody system: a floating base (body 0) and a tree
// of revolute joints (bodies 1..n). Built once (from URDF, see planner/model) and shared read-only by
// every algorithm and every solver instance; per-evaluation buffers live in MultibodyData.
#pragma once

#include <string>
#include <vector>

#include "planner/dynamics/spatial.h"

namespace spingrasp {

/// One rigid body. For bodies 1..n the body frame is the frame of the revolute joint that connects it
/// to its parent (URDF convention): X_parent_body(q) = X_parent_joint * Rot(axis, q).
struct Body {
  std::string name;
  int parent = -1;               ///< index of the parent body; -1 for the base (body 0)
  std::string joint_name;        ///< empty for the base
  Posed X_PJ;                    ///< joint frame in the parent's body frame, at q = 0
  Vector3d axis = Vector3d::UnitZ();  ///< unit joint axis in the joint (= body) frame
  RigidInertia inertia;          ///< includes everything rigidly attached by fixed joints
  double lower = 0.0, upper = 0.0;    ///< joint position limits [rad]
  double velocity_limit = 0.0;   ///< [rad/s]
  double effort_limit = 0.0;     ///< [N m]
};

/// A named frame rigidly attached to a body (tool frame, merged fixed-joint links, sensor frames).
struct Frame {
  std::string name;
  int body = 0;
  Posed X_BF;  ///< frame pose in its body's frame
};

class MultibodyModel {
 public:
  /// Number of joints (= bodies minus the base).
  int num_joints() const { return static_cast<int>(bodies_.size()) - 1; }
  int num_bodies() const { return static_cast<int>(bodies_.size()); }
  const std::vector<Body>& bodies() const { return bodies_; }
  const Body& body(int i) const { return bodies_.at(i); }
  const std::vector<Frame>& frames() const { return frames_; }
  /// Total mass of all bodies.
  double TotalMass() const;

  /// Index of a body or frame by name; throws std::invalid_argument naming the missing name.
  int BodyIndex(const std::string& name) const;
  int FrameIndex(const std::string& name) const;
  bool HasFrame(const std::string& name) const;
  const Frame& frame(int i) const { return frames_.at(i); }

  /// Lower/upper position limits and velocity limits of the joints, in joint order.
  Eigen::VectorXd LowerLimits() const;
  Eigen::VectorXd UpperLimits() const;
  Eigen::VectorXd VelocityLimits() const;

  /// Builders (used by the URDF loader and by tests that build small models by hand). Bodies must be
  /// added parents first; the first body added is the base.
  int AddBase(const std::string& name, const RigidInertia& inertia);
  int AddRevoluteBody(const Body& body);
  int AddFrame(const Frame& frame);
  /// Rigidly attaches a payload to body `body` (pose of the payload's frame in the body frame): its
  /// inertia joins the body's. Used for the held target during stabilisation.
  MultibodyModel WithPayload(int body, const RigidInertia& payload, const Posed& X_B_payload) const;
  /// Throws std::invalid_argument if a mass is not positive, an inertia is not positive definite or
  /// violates the triangle inequality, an axis is not unit, or limits are inconsistent.
  void Validate() const;

 private:
  std::vector<Body> bodies_;
  std::vector<Frame> frames_;
};

}  // namespace spingrasp
