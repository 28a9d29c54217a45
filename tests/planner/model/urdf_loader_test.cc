// URDF -> MultibodyModel mapping on a small hand-written tree: body order (parents first, then file
// order), fixed-joint merging (inertia and poses checked against hand computation), continuous joints,
// axis normalisation, collision bodies moved onto the merged body.
#include "planner/model/urdf_loader.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace spingrasp {
namespace {

constexpr double kHalfPi = 1.5707963267948966;

// j2 is listed first but hangs from link `a`, which j1 only creates later.
const char* kTree = R"(<?xml version="1.0"?>
<robot name="tree">
  <link name="base">
    <inertial><mass value="10"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision name="base_box"><geometry><box size="1 1 1"/></geometry></collision>
  </link>
  <joint name="j2" type="revolute">
    <parent link="a"/><child link="c"/><origin xyz="0 0 1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="a"/><origin xyz="1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <joint name="fix" type="fixed">
    <parent link="a"/><child link="a_tool"/><origin xyz="0 0 0.5" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="j3" type="continuous">
    <parent link="a_tool"/><child link="d"/><origin xyz="0.2 0 0" rpy="0 0 0"/><axis xyz="2 0 0"/>
    <limit effort="5" velocity="2"/>
  </joint>
  <link name="a">
    <inertial><origin xyz="0 0 0.25"/><mass value="2"/><inertia ixx="0.1" iyy="0.1" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="a_tool">
    <inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision name="tool_capsule"><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.03" length="0.1"/></geometry></collision>
    <collision name="tool_ball"><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
  <link name="c">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="d">
    <inertial><mass value="0.5"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
</robot>
)";

TEST(UrdfLoader, BodyOrderParentsFirstThenFileOrder) {
  const UrdfRobot r = ParseUrdf(kTree, "tree.urdf");
  const MultibodyModel& m = r.model;
  ASSERT_EQ(m.num_bodies(), 4);
  EXPECT_EQ(m.body(0).name, "base");
  // First pass in file order: j2 waits (parent `a` not there yet), j1 -> a, fix merges a_tool, j3 -> d;
  // second pass: j2 -> c.
  EXPECT_EQ(m.body(1).name, "a");
  EXPECT_EQ(m.body(2).name, "d");
  EXPECT_EQ(m.body(3).name, "c");
  EXPECT_EQ(m.body(1).parent, 0);
  EXPECT_EQ(m.body(2).parent, 1);
  EXPECT_EQ(m.body(3).parent, 1);
  EXPECT_EQ(m.body(3).joint_name, "j2");
}

TEST(UrdfLoader, FixedJointMergedIntoItsParentBody) {
  const UrdfRobot r = ParseUrdf(kTree, "tree.urdf");
  const Body& a = r.model.body(1);
  // By hand: a_tool's com (0.1, 0, 0) seen from `a` through Rz(90 deg) and +0.5 z is (0, 0.1, 0.5).
  EXPECT_NEAR(a.inertia.mass, 3.0, 1e-12);
  EXPECT_LT((a.inertia.com - Vector3d(0, 0.1 / 3, (2 * 0.25 + 0.5) / 3)).norm(), 1e-12);
  // Rotational inertia about the merged com, by the parallel-axis theorem per part.
  const Vector3d c = a.inertia.com;
  auto shift = [&](double mass, const Vector3d& p) {
    const Vector3d d = p - c;
    return Matrix3d(mass * (d.squaredNorm() * Matrix3d::Identity() - d * d.transpose()));
  };
  Matrix3d expected = Vector3d(0.1, 0.1, 0.02).asDiagonal();
  expected += shift(2.0, Vector3d(0, 0, 0.25));
  expected += Matrix3d(Vector3d(0.02, 0.01, 0.02).asDiagonal());  // a_tool's x and y swap under Rz(90)
  expected += shift(1.0, Vector3d(0, 0.1, 0.5));
  EXPECT_LT((a.inertia.inertia_com - expected).norm(), 1e-12);

  // The merged link is a frame of `a`; the joint below it composes through it.
  const Frame& f = r.model.frame(r.model.FrameIndex("a_tool"));
  EXPECT_EQ(f.body, 1);
  EXPECT_LT((f.X_BF.p - Vector3d(0, 0, 0.5)).norm(), 1e-12);
  EXPECT_LT((f.X_BF.R.col(0) - Vector3d::UnitY()).norm(), 1e-12);
  const Body& d = r.model.body(2);
  EXPECT_LT((d.X_PJ.p - Vector3d(0, 0.2, 0.5)).norm(), 1e-12);
}

TEST(UrdfLoader, ContinuousJointAndAxisNormalisation) {
  const UrdfRobot r = ParseUrdf(kTree, "tree.urdf");
  const Body& d = r.model.body(2);
  EXPECT_EQ(d.joint_name, "j3");
  EXPECT_EQ(d.axis, Vector3d::UnitX());
  EXPECT_EQ(d.lower, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(d.upper, std::numeric_limits<double>::infinity());
  EXPECT_EQ(d.velocity_limit, 2.0);
  EXPECT_EQ(d.effort_limit, 5.0);
  const Body& a = r.model.body(1);
  EXPECT_EQ(a.lower, -2.0);
  EXPECT_EQ(a.upper, 2.0);
}

TEST(UrdfLoader, CollisionBodiesOnTheMergedBody) {
  const UrdfRobot r = ParseUrdf(kTree, "tree.urdf");
  ASSERT_EQ(r.collision_bodies.size(), 3u);
  EXPECT_EQ(r.collision_bodies[0].name, "base_box");
  EXPECT_EQ(r.collision_bodies[0].robot_body, 0);
  const CollisionBody& cap = r.collision_bodies[1];
  EXPECT_EQ(cap.name, "tool_capsule");
  EXPECT_FALSE(cap.on_target);
  EXPECT_EQ(cap.robot_body, 1);
  EXPECT_EQ(cap.shape.kind, CollisionShape::Kind::kCapsule);
  EXPECT_EQ(cap.shape.radius, 0.03);
  EXPECT_EQ(cap.shape.length, 0.1) << "cylinder length = capsule length without caps";
  EXPECT_LT((cap.X_BG.p - Vector3d(0, 0, 0.55)).norm(), 1e-12);
  const CollisionBody& ball = r.collision_bodies[2];
  EXPECT_EQ(ball.shape.kind, CollisionShape::Kind::kCapsule);
  EXPECT_EQ(ball.shape.length, 0.0) << "a sphere is a capsule of length 0";
}

TEST(UrdfLoader, RotationFromRpyIsZYX) {
  const Vector3d rpy(0.3, -0.2, 1.1);
  const Matrix3d R = RotationFromRpy(rpy);
  const Matrix3d expected = Eigen::AngleAxisd(1.1, Vector3d::UnitZ()).toRotationMatrix() *
                            Eigen::AngleAxisd(-0.2, Vector3d::UnitY()).toRotationMatrix() *
                            Eigen::AngleAxisd(0.3, Vector3d::UnitX()).toRotationMatrix();
  EXPECT_LT((R - expected).norm(), 1e-15);
  EXPECT_LT((RotationFromRpy(Vector3d(0, kHalfPi, 0)) * Vector3d::UnitZ() - Vector3d::UnitX()).norm(), 1e-15);
}

TEST(UrdfLoader, RejectsFloatingJointAndMesh) {
  std::string floating = kTree;
  floating.replace(floating.find("type=\"continuous\""), 17, "type=\"floating\"");
  EXPECT_THROW(ParseUrdf(floating, "tree.urdf"), ScenarioError);
  std::string mesh = kTree;
  mesh.replace(mesh.find("<sphere radius=\"0.02\"/>"), 23, "<mesh filename=\"x.stl\"/>");
  try {
    ParseUrdf(mesh, "tree.urdf");
    ADD_FAILURE() << "mesh accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), "tree.urdf");
    EXPECT_NE(e.field().find("tool_ball"), std::string::npos) << e.what();
  }
}

TEST(UrdfLoader, MasslessRevoluteLinkFailsValidation) {
  std::string massless = kTree;
  const std::size_t at = massless.find("<link name=\"c\">");
  const std::size_t end = massless.find("</link>", at);
  massless.replace(at, end - at, "<link name=\"c\">");
  try {
    ParseUrdf(massless, "tree.urdf");
    ADD_FAILURE() << "massless body accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.field(), "model");
    EXPECT_NE(std::string(e.what()).find("'c'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace spingrasp
