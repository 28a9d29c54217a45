// The reference scenario (scenarios/reference) against the requirements of docs/requirements.md, computed
// from its geometry with kinematics written here (independent of planner/dynamics algorithms), and the
// bundle round trip LoadScenario -> content -> ParseScenarioBundle.
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "planner/model/scenario.h"
#include "planner/model/scenario_bundle.h"
#include "planner/model/sha256.h"

namespace spingrasp {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string ReferenceDir() {
  const char* root = std::getenv("SPINGRASP_SOURCE_DIR");
  return std::string(root ? root : ".") + "/scenarios/reference";
}
std::string ReferenceYaml() { return ReferenceDir() + "/scenario.yaml"; }

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

const Scenario& Reference() {
  static const Scenario s = LoadScenario(ReferenceYaml());
  return s;
}

// Pose of every body in the base frame: X_B_i = X_B_parent * X_PJ * Rot(axis, q).
std::vector<Posed> BodyPoses(const MultibodyModel& m, const Eigen::VectorXd& q) {
  std::vector<Posed> X(m.num_bodies());
  for (int i = 1; i < m.num_bodies(); ++i) {
    const Body& b = m.body(i);
    X[i] = X[b.parent] * b.X_PJ * Posed(Eigen::AngleAxisd(q(i - 1), b.axis).toRotationMatrix(), Vector3d::Zero());
  }
  return X;
}

Posed FramePose(const MultibodyModel& m, const Eigen::VectorXd& q, int frame) {
  const Frame& f = m.frame(frame);
  return BodyPoses(m, q)[f.body] * f.X_BF;
}

// Geometric Jacobian of the tool frame (fixed base), by central differences: [omega; v] in base axes.
Eigen::MatrixXd ToolJacobian(const Scenario& s, const Eigen::VectorXd& q) {
  const int n = s.robot.num_joints();
  Eigen::MatrixXd J(6, n);
  const double h = 1e-6;
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd qp = q, qm = q;
    qp(j) += h;
    qm(j) -= h;
    const Posed Xp = FramePose(s.robot, qp, s.gripper.tool_frame), Xm = FramePose(s.robot, qm, s.gripper.tool_frame);
    J.block<3, 1>(0, j) = LogSO3(Xp.R * Xm.R.transpose()) / (2 * h);
    J.block<3, 1>(3, j) = (Xp.p - Xm.p) / (2 * h);
  }
  return J;
}

double MinSingularValue(const Eigen::MatrixXd& J) {
  return Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues().minCoeff();
}

// Distance from a point to a box (0 inside).
double PointBoxDistance(const Vector3d& p, const Posed& X_box, const Vector3d& size) {
  const Vector3d local = X_box.Inverse() * p;
  const Vector3d clamped = local.cwiseMax(-size / 2).cwiseMin(size / 2);
  return (local - clamped).norm();
}

std::vector<Vector3d> BoxCorners(const Posed& X, const Vector3d& size) {
  std::vector<Vector3d> c;
  for (int i = 0; i < 8; ++i)
    c.push_back(X * Vector3d((i & 1 ? 0.5 : -0.5) * size.x(), (i & 2 ? 0.5 : -0.5) * size.y(),
                             (i & 4 ? 0.5 : -0.5) * size.z()));
  return c;
}

const CollisionBody& BodyNamed(const Scenario& s, const std::string& name) {
  return s.collision_bodies.at(s.CollisionBodyIndex(name));
}

TEST(ReferenceScenario, LoadsASevenJointChain) {
  const Scenario& s = Reference();
  EXPECT_EQ(s.name, "reference");
  ASSERT_EQ(s.robot.num_joints(), 7);
  ASSERT_EQ(s.theta_in.size(), 7);
  for (int i = 1; i <= 7; ++i) {
    EXPECT_EQ(s.robot.body(i).parent, i - 1) << "a serial chain, parents first";
    EXPECT_EQ(s.robot.body(i).joint_name, "arm_joint_" + std::to_string(i)) << "URDF order";
    EXPECT_NEAR(s.robot.body(i).velocity_limit, 1.0, 1e-12);
  }
  // The base body is the bus and its two solar wings, merged by the loader through their fixed joints.
  EXPECT_NEAR(s.robot.body(0).inertia.mass, 230.0, 1e-9) << "bus 200 kg + two 15 kg wings";
}

// The merged base inertia against the parts computed here: the bus (a thin-walled 1.2 m box, 80 kg m^2
// about each axis) and two 15 kg plates 1.0 x 0.03 x 3.0 m centred 2.15 m along +-z (parallel axes).
// The base-turn requirement (docs/requirements.md) needs about 160 kg m^2 or more about x and y.
TEST(ReferenceScenario, BaseInertiaIsBusPlusWings) {
  const RigidInertia& base = Reference().robot.body(0).inertia;
  const double m = 15.0, a = 1.0, b = 0.03, c = 3.0, d = 2.15;
  const Vector3d plate(m / 12 * (b * b + c * c), m / 12 * (a * a + c * c), m / 12 * (a * a + b * b));
  const Vector3d expected = Vector3d::Constant(80.0) + 2 * plate + 2 * m * d * d * Vector3d(1, 1, 0);
  EXPECT_LT(base.com.norm(), 1e-12) << "the wings are symmetric about the bus centre";
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(base.inertia_com(i, i), expected(i), 1e-3) << "axis " << i;
  EXPECT_LT((base.inertia_com - Matrix3d(base.inertia_com.diagonal().asDiagonal())).norm(), 1e-9);
  EXPECT_GE(base.inertia_com(0, 0), 160.0);
  EXPECT_GE(base.inertia_com(1, 1), 160.0);
}

TEST(ReferenceScenario, SrsAxesLikeTheLightweightArm) {
  // Joint axes z y z y z y z in their joint frames; joint limits +-170 / +-120 deg alternating.
  const Scenario& s = Reference();
  for (int i = 1; i <= 7; ++i) {
    const Body& b = s.robot.body(i);
    const Vector3d expected = (i % 2 == 1) ? Vector3d::UnitZ() : Vector3d::UnitY();
    EXPECT_LT((b.axis - expected).norm(), 1e-12) << b.joint_name;
    const double limit = (i % 2 == 1 ? 170.0 : 120.0) * kPi / 180.0;
    EXPECT_NEAR(b.upper, limit, 1e-9) << b.joint_name;
    EXPECT_NEAR(b.lower, -limit, 1e-9) << b.joint_name;
    EXPECT_GT(b.effort_limit, 0.0);
  }
}

TEST(ReferenceScenario, ArmAndGripperMassAbout40Kg) {
  const Scenario& s = Reference();
  const double arm = s.robot.TotalMass() - s.robot.body(0).inertia.mass;
  EXPECT_GE(arm, 30.0);
  EXPECT_LE(arm, 50.0);
}

TEST(ReferenceScenario, ReachAbout1p8MetresAlongBusX) {
  const Scenario& s = Reference();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  const std::vector<Posed> X = BodyPoses(s.robot, zero);
  const Posed tool = FramePose(s.robot, zero, s.gripper.tool_frame);
  const Vector3d shoulder = X[2].p;  // shoulder centre: the joint-2 origin (axes 1, 2, 3 meet there)
  EXPECT_NEAR((tool.p - shoulder).norm(), 1.8, 0.05);
  // Mounted on the +x face, the first axis and the stretched arm pointing along +x of the bus.
  EXPECT_NEAR(X[1].p.x(), 0.6, 0.1);
  EXPECT_LT((X[1].R * s.robot.body(1).axis - Vector3d::UnitX()).norm(), 1e-9);
  EXPECT_LT((tool.R.col(2) - Vector3d::UnitX()).norm(), 1e-9) << "approach axis z along the arm";
  // Shoulder and wrist axes intersect (S-R-S): joints 1-3 and 5-7 pass through one point each.
  for (int i : {1, 3}) EXPECT_LT((X[i].R * s.robot.body(i).axis).cross(shoulder - X[i].p).norm(), 1e-9);
  const Vector3d wrist = X[6].p;
  for (int i : {5, 7}) EXPECT_LT((X[i].R * s.robot.body(i).axis).cross(wrist - X[i].p).norm(), 1e-9);
}

TEST(ReferenceScenario, ToolFrameOnTheGripper) {
  const Scenario& s = Reference();
  EXPECT_EQ(s.gripper.tool_frame_name, "tool");
  EXPECT_EQ(s.robot.frame(s.gripper.tool_frame).name, "tool");
  EXPECT_EQ(s.robot.frame(s.gripper.tool_frame).body, 7) << "gripper merged into the last arm body";
  // The tool point is at the gripper box's outer face centre, on its z axis.
  const CollisionBody& g = BodyNamed(s, "gripper");
  const Posed X_GT = g.X_BG.Inverse() * s.robot.frame(s.gripper.tool_frame).X_BF;
  EXPECT_NEAR(X_GT.p.z(), g.shape.box_size.z() / 2, 1e-9);
  EXPECT_NEAR(X_GT.p.head<2>().norm(), 0.0, 1e-9);
}

TEST(ReferenceScenario, CollisionModel) {
  const Scenario& s = Reference();
  int robot = 0, target = 0, capsules = 0;
  std::set<std::string> names;
  std::set<int> bodies_with_geometry;
  for (const CollisionBody& c : s.collision_bodies) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
    if (c.on_target) {
      ++target;
      EXPECT_EQ(c.robot_body, -1);
    } else {
      ++robot;
      ASSERT_GE(c.robot_body, 0);
      ASSERT_LT(c.robot_body, s.robot.num_bodies());
      bodies_with_geometry.insert(c.robot_body);
    }
    if (c.shape.kind == CollisionShape::Kind::kCapsule) {
      ++capsules;
      EXPECT_GT(c.shape.radius, 0.0);
      EXPECT_GE(c.shape.length, 0.0);
    } else {
      EXPECT_GT(c.shape.box_size.minCoeff(), 0.0);
    }
  }
  EXPECT_EQ(robot, 11) << "bus, two wings, seven links, gripper";
  EXPECT_EQ(target, 4);
  EXPECT_EQ(capsules, 7) << "one capsule per arm link";
  EXPECT_EQ(bodies_with_geometry.size(), 8u) << "every body has geometry";
  const CollisionBody& bus = BodyNamed(s, "servicer_bus");
  EXPECT_EQ(bus.robot_body, 0);
  EXPECT_NEAR(bus.shape.box_size.maxCoeff(), 1.2, 0.1);
}

TEST(ReferenceScenario, PairsResolved) {
  const Scenario& s = Reference();
  EXPECT_GE(s.pairs.size(), 13u);
  EXPECT_LE(s.pairs.size(), 40u);
  int grasp_contacts = 0;
  for (const CollisionPair& p : s.pairs) {
    ASSERT_GE(p.a, 0);
    ASSERT_GE(p.b, 0);
    ASSERT_LT(p.a, static_cast<int>(s.collision_bodies.size()));
    ASSERT_LT(p.b, static_cast<int>(s.collision_bodies.size()));
    EXPECT_NE(p.a, p.b);
    EXPECT_GE(p.margin, 0.0);
    if (p.is_grasp_contact) {
      ++grasp_contacts;
      EXPECT_EQ(s.collision_bodies[p.a].name, "gripper");
      EXPECT_EQ(s.collision_bodies[p.b].name, "target_ring");
    }
  }
  EXPECT_EQ(grasp_contacts, 1);
}

TEST(ReferenceScenario, TargetMassAndUniqueMajorAxis) {
  const Scenario& s = Reference();
  EXPECT_GE(s.target.inertia.mass, 400.0);
  EXPECT_LE(s.target.inertia.mass, 800.0);
  EXPECT_EQ(s.target.inertia.com, Vector3d::Zero());
  const Eigen::SelfAdjointEigenSolver<Matrix3d> es(s.target.inertia.inertia_com);
  const Vector3d moments = es.eigenvalues();
  EXPECT_GE(moments(2), 1.10 * moments(1)) << "major axis unique by at least 10%";
  // The major axis is the panel normal (the panels' thinnest side).
  const CollisionBody& panel = BodyNamed(s, "target_panel_pos");
  Eigen::Index thin;
  panel.shape.box_size.minCoeff(&thin);
  const Vector3d normal = panel.X_BG.R.col(thin);
  EXPECT_GT(std::abs(es.eigenvectors().col(2).dot(normal)), 0.99);
}

TEST(ReferenceScenario, PanelsSpan3p2Metres) {
  const Scenario& s = Reference();
  const CollisionBody& a = BodyNamed(s, "target_panel_pos");
  const CollisionBody& b = BodyNamed(s, "target_panel_neg");
  const Vector3d axis = (a.X_BG.p - b.X_BG.p).normalized();
  double hi = -1e9, lo = 1e9;
  for (const Vector3d& c : BoxCorners(a.X_BG, a.shape.box_size)) hi = std::max(hi, c.dot(axis));
  for (const Vector3d& c : BoxCorners(b.X_BG, b.shape.box_size)) lo = std::min(lo, c.dot(axis));
  EXPECT_NEAR(hi - lo, 3.2, 0.01);
  const CollisionBody& bus = BodyNamed(s, "target_bus");
  EXPECT_NEAR(bus.shape.box_size.maxCoeff(), 1.0, 0.15) << "target bus about 1 m";
}

TEST(ReferenceScenario, GraspFrameOnTheRingOffTheMajorAxis) {
  const Scenario& s = Reference();
  const Posed& X_TG = s.target.X_TG;
  EXPECT_LT((X_TG.R.transpose() * X_TG.R - Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(X_TG.R.determinant(), 1.0, 1e-12);
  const Eigen::SelfAdjointEigenSolver<Matrix3d> es(s.target.inertia.inertia_com);
  const Vector3d major = es.eigenvectors().col(2);
  const Vector3d r_GP = X_TG.p;
  EXPECT_GT((r_GP - r_GP.dot(major) * major).norm(), 0.3) << "grasp point well off the spin axis";
  // On the ring body, approaching into it.
  const CollisionBody& ring = BodyNamed(s, "target_ring");
  ASSERT_EQ(ring.shape.kind, CollisionShape::Kind::kBox);
  EXPECT_LT(PointBoxDistance(r_GP, ring.X_BG, ring.shape.box_size), 1e-9);
  const Vector3d z_G = X_TG.R.col(2);
  EXPECT_LT(PointBoxDistance(r_GP + 0.01 * z_G, ring.X_BG, ring.shape.box_size), 1e-12) << "z_G points into the ring";
  EXPECT_GT(PointBoxDistance(r_GP - 0.01 * z_G, ring.X_BG, ring.shape.box_size), 0.009) << "approached from outside";
  EXPECT_GT(s.target.p_O_com.x(), 0.0);
  EXPECT_EQ(s.target.p_O_com.y(), 0.0);
  EXPECT_EQ(s.target.p_O_com.z(), 0.0);
}

TEST(ReferenceScenario, ThetaInInsideTheApproachRange) {
  const Scenario& s = Reference();
  for (int j = 0; j < 7; ++j) {
    const Body& b = s.robot.body(j + 1);
    const double mid = (b.lower + b.upper) / 2, half = (b.upper - b.lower) / 2;
    EXPECT_LE(std::abs(s.theta_in(j) - mid), s.tolerances.approach_range_fraction * half) << b.joint_name;
  }
}

TEST(ReferenceScenario, ThetaInIsSingularityFree) {
  const Scenario& s = Reference();
  // The check itself: the stretched arm (all zero) is singular.
  EXPECT_LT(MinSingularValue(ToolJacobian(s, Eigen::VectorXd::Zero(7))), 1e-6);
  EXPECT_GT(MinSingularValue(ToolJacobian(s, s.theta_in)), 0.1);
}

TEST(ReferenceScenario, ThetaInClearOfTheBusAndFoldedInFront) {
  const Scenario& s = Reference();
  const std::vector<Posed> X = BodyPoses(s.robot, s.theta_in);
  const CollisionBody& bus = BodyNamed(s, "servicer_bus");
  const Posed X_bus = X[bus.robot_body] * bus.X_BG;
  for (const CollisionBody& c : s.collision_bodies) {
    if (c.on_target || c.robot_body < 2) continue;  // the first link is mounted on the bus
    const Posed X_c = X[c.robot_body] * c.X_BG;
    double clearance = 1e9;
    if (c.shape.kind == CollisionShape::Kind::kCapsule) {
      for (int k = 0; k <= 200; ++k) {
        const Vector3d p = X_c * Vector3d(0, 0, (k / 200.0 - 0.5) * c.shape.length);
        clearance = std::min(clearance, PointBoxDistance(p, X_bus, bus.shape.box_size) - c.shape.radius);
      }
    } else {
      for (int k = 0; k < 1331; ++k) {
        const Vector3d f((k % 11) / 10.0 - 0.5, (k / 11 % 11) / 10.0 - 0.5, (k / 121) / 10.0 - 0.5);
        clearance = std::min(clearance, PointBoxDistance(X_c * f.cwiseProduct(c.shape.box_size), X_bus, bus.shape.box_size));
      }
    }
    EXPECT_GT(clearance, 0.1) << c.name;
  }
  // Folded: the elbow clearly bent (wrist centre well inside the shoulder-wrist reach) and in front of the
  // +x face.
  const double upper_arm = (X[4].p - X[2].p).norm(), forearm = (X[6].p - X[4].p).norm();
  EXPECT_LT((X[6].p - X[2].p).norm(), 0.9 * (upper_arm + forearm));
  EXPECT_GT(X[4].p.x(), 0.6) << "elbow in front of the +x face";
}

TEST(ReferenceScenario, PaperPhaseTimesAndTolerances) {
  const Scenario& s = Reference();
  EXPECT_EQ(s.phases.approach, 10.0);
  EXPECT_EQ(s.phases.tracking, 2.5);
  EXPECT_EQ(s.phases.tracking_extension, 2.0);
  EXPECT_EQ(s.phases.stabilisation, 10.0);
  EXPECT_EQ(s.gripper.d_pre, 0.10);
  EXPECT_EQ(s.gripper.approach_cone_deg, 75.0);
  EXPECT_EQ(s.tolerances.approach_range_fraction, 0.75);
  EXPECT_EQ(s.tolerances.integrator_tolerance, 1e-9);
  EXPECT_EQ(s.tolerances.via_points, 20);
}

TEST(ReferenceScenario, ContentIsTheFilesVerbatimAndHashed) {
  const Scenario& s = Reference();
  const std::vector<BundleFile> files = SplitScenarioBundle(s.content, "test");
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0].name, "scenario.yaml");
  EXPECT_EQ(files[0].text, ReadAll(ReferenceYaml()));
  EXPECT_EQ(files[1].name, "servicer.urdf");
  EXPECT_EQ(files[1].text, ReadAll(ReferenceDir() + "/servicer.urdf"));
  EXPECT_EQ(s.content_hash, Sha256Hex(s.content));
  EXPECT_EQ(s.content_hash.size(), 64u);
  EXPECT_EQ(LoadScenario(ReferenceYaml()).content_hash, s.content_hash) << "deterministic";
}

void ExpectPoseEq(const Posed& a, const Posed& b) {
  EXPECT_EQ(a.R, b.R);
  EXPECT_EQ(a.p, b.p);
}

TEST(ReferenceScenario, BundleRoundTripIsIdentical) {
  const Scenario& s = Reference();
  const Scenario r = ParseScenarioBundle(s.content, "dds:test-task");
  EXPECT_EQ(r.content, s.content);
  EXPECT_EQ(r.content_hash, s.content_hash);
  EXPECT_EQ(r.source_path, "dds:test-task");
  EXPECT_EQ(r.name, s.name);
  EXPECT_EQ(r.urdf_name, s.urdf_name);
  ASSERT_EQ(r.robot.num_bodies(), s.robot.num_bodies());
  for (int i = 0; i < s.robot.num_bodies(); ++i) {
    const Body &a = s.robot.body(i), &b = r.robot.body(i);
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.parent, b.parent);
    EXPECT_EQ(a.joint_name, b.joint_name);
    ExpectPoseEq(a.X_PJ, b.X_PJ);
    EXPECT_EQ(a.axis, b.axis);
    EXPECT_EQ(a.inertia.mass, b.inertia.mass);
    EXPECT_EQ(a.inertia.com, b.inertia.com);
    EXPECT_EQ(a.inertia.inertia_com, b.inertia.inertia_com);
    EXPECT_EQ(a.lower, b.lower);
    EXPECT_EQ(a.upper, b.upper);
    EXPECT_EQ(a.velocity_limit, b.velocity_limit);
    EXPECT_EQ(a.effort_limit, b.effort_limit);
  }
  ASSERT_EQ(r.robot.frames().size(), s.robot.frames().size());
  for (std::size_t i = 0; i < s.robot.frames().size(); ++i) {
    EXPECT_EQ(r.robot.frames()[i].name, s.robot.frames()[i].name);
    EXPECT_EQ(r.robot.frames()[i].body, s.robot.frames()[i].body);
    ExpectPoseEq(r.robot.frames()[i].X_BF, s.robot.frames()[i].X_BF);
  }
  EXPECT_EQ(r.theta_in, s.theta_in);
  EXPECT_EQ(r.target.inertia.mass, s.target.inertia.mass);
  EXPECT_EQ(r.target.inertia.inertia_com, s.target.inertia.inertia_com);
  ExpectPoseEq(r.target.X_TG, s.target.X_TG);
  EXPECT_EQ(r.target.p_O_com, s.target.p_O_com);
  ASSERT_EQ(r.collision_bodies.size(), s.collision_bodies.size());
  for (std::size_t i = 0; i < s.collision_bodies.size(); ++i) {
    const CollisionBody &a = s.collision_bodies[i], &b = r.collision_bodies[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.on_target, b.on_target);
    EXPECT_EQ(a.robot_body, b.robot_body);
    ExpectPoseEq(a.X_BG, b.X_BG);
    EXPECT_EQ(a.shape.kind, b.shape.kind);
    EXPECT_EQ(a.shape.box_size, b.shape.box_size);
    EXPECT_EQ(a.shape.radius, b.shape.radius);
    EXPECT_EQ(a.shape.length, b.shape.length);
  }
  ASSERT_EQ(r.pairs.size(), s.pairs.size());
  for (std::size_t i = 0; i < s.pairs.size(); ++i) {
    EXPECT_EQ(r.pairs[i].a, s.pairs[i].a);
    EXPECT_EQ(r.pairs[i].b, s.pairs[i].b);
    EXPECT_EQ(r.pairs[i].margin, s.pairs[i].margin);
    EXPECT_EQ(r.pairs[i].is_grasp_contact, s.pairs[i].is_grasp_contact);
  }
  EXPECT_EQ(r.phases.GraspTime(), s.phases.GraspTime());
  EXPECT_EQ(r.phases.tracking_extension, s.phases.tracking_extension);
  EXPECT_EQ(r.phases.stabilisation, s.phases.stabilisation);
  EXPECT_EQ(r.gripper.tool_frame, s.gripper.tool_frame);
  EXPECT_EQ(r.gripper.d_pre, s.gripper.d_pre);
  EXPECT_EQ(r.gripper.approach_cone_deg, s.gripper.approach_cone_deg);
  EXPECT_EQ(r.gripper.max_force, s.gripper.max_force);
  EXPECT_EQ(r.gripper.max_torque, s.gripper.max_torque);
  EXPECT_EQ(r.tolerances.joint_speed_limit, s.tolerances.joint_speed_limit);
  EXPECT_EQ(r.tolerances.pose_position, s.tolerances.pose_position);
  EXPECT_EQ(r.tolerances.pose_orientation_deg, s.tolerances.pose_orientation_deg);
  EXPECT_EQ(r.tolerances.margin_k, s.tolerances.margin_k);
  EXPECT_EQ(r.tolerances.stabilisation_range_fraction, s.tolerances.stabilisation_range_fraction);
}

TEST(ReferenceScenario, CollisionBodyIndexThrowsForUnknownName) {
  EXPECT_THROW(Reference().CollisionBodyIndex("no_such_body"), std::invalid_argument);
}

}  // namespace
}  // namespace spingrasp
