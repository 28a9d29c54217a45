// URDF (urdfdom) -> MultibodyModel + collision bodies, the robot half of a scenario.
//
// Mapping:
// - the root link is the floating base (body 0); every revolute or continuous joint makes a body whose
//   frame is the joint frame (X_parent_body(q) = X_PJ * Rot(axis, q)); its axis is normalised;
//   continuous joints get limits of -inf/+inf;
// - a fixed joint merges its child link into the body it hangs from: inertia combined
//   (RigidInertia::Combined), the link kept as a Frame of that body, its collision elements moved onto it
//   with the composed pose; every link name is a frame name;
// - prismatic, floating and planar joints are rejected, and so are joints that close a loop (a link its
//   own ancestor; urdfdom would leak the links of the loop);
// - body order is deterministic: parents first, otherwise the order of the <joint> elements in the file
//   (urdfdom itself keeps joints in a name-sorted map, so the file order is read with TinyXML);
// - every <collision> needs a unique `name` attribute (the collision body name). <box> -> box;
//   <cylinder> -> CAPSULE (length = cylinder part without caps, radius, axis local z); <sphere> -> capsule
//   of length 0; meshes are rejected.
#pragma once

#include <string>
#include <vector>

#include "planner/model/scenario.h"

namespace spingrasp {

struct UrdfRobot {
  MultibodyModel model;                         ///< validated (MultibodyModel::Validate)
  std::vector<CollisionBody> collision_bodies;  ///< on_target = false, in body order then file order
};

/// Parses URDF text. `label` (usually the file path) names the file in ScenarioError messages; the field
/// names the element, e.g. "link 'arm_link_3' inertial mass". Errors that urdfdom reports through
/// console_bridge are captured into the message (parsing is serialised by a mutex for that reason).
UrdfRobot ParseUrdf(const std::string& urdf_text, const std::string& label);

/// Empty if I is a physically valid rotational inertia (finite, symmetric, positive definite, principal
/// moments satisfying the triangle inequality); otherwise what is wrong, with the principal moments.
std::string InertiaProblem(const Matrix3d& I);

/// R = Rz(rpy.z) * Ry(rpy.y) * Rx(rpy.x), radians (the URDF roll-pitch-yaw convention).
Matrix3d RotationFromRpy(const Vector3d& rpy);

}  // namespace spingrasp
