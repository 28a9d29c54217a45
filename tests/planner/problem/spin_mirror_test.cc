// The spin-sign symmetry of the planner's physics.
//
// Mirror the whole scene through the orbital plane (O's x-z plane; M = diag(1, -1, 1)) and the Target
// through its x_T-z_T plane (M_T = diag(1, -1, 1) in T). The spin axis z_T lies in that plane, so the
// spin, a pseudovector, reverses: +w becomes -w. The Servicer (bus, wings, arm at theta_in, joint axes
// and limits) and the Target's bodies are their own mirror images; the grasp point on the ring's +y
// rim is not: it becomes the -y rim point. So the reference at (phi1, phi2, phi3, +w) and the scenario
// with the grasp point on the -y rim (mirrored_grasp/scenario.yaml) at (-phi1, phi2, -phi3, -w) are
// mirror images, and with mirrored joint parameters every simulated quantity must be the mirror image
// of the other: joint angles (sign flipped on the joints whose axes lie in the mirror plane), tool,
// base and grasp-frame poses, every signed distance (the +y and -y panels trading places), the
// validator's figures and the approach NLP's rows and cost.
//
// With the grasp point on the ring's +z rim instead (scenarios/rim-top), the grasp point lies on the
// Target's mirror plane and its frame maps onto itself up to a half turn about its approach axis, which
// the grasp task does not see: that scenario is its own mirror image, so its (phi1, phi2, phi3, +w) and
// (-phi1, phi2, -phi3, -w) problems are mirror images of each other. The same tests run on that pair.
// scenarios/rim-top-rolled holds the arm's ready pose rolled about joint 1, whose axis lies in the
// mirror plane: its image is the pose rolled the other way (rolled_mirror/scenario.yaml), and the same
// tests run on that pair too.
//
// These tests check that the code respects the mirror (a term with a hard-coded axis or a handedness
// slip breaks it); a sign error applied consistently to both spins (a spin reversed everywhere) is a
// matter for the finite-difference checks (target_motion_test, tracking_sign_test).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "planner/dynamics/algorithms.h"
#include "planner/model/scenario.h"
#include "planner/problem/approach_problem.h"
#include "planner/problem/grasp_task.h"
#include "planner/problem/stabilisation_phase.h"
#include "planner/search/initial_guess.h"
#include "planner/spline/joint_spline_layout.h"
#include "planner/target/target_orientation.h"
#include "planner/validation/maneuver.h"

namespace spingrasp {
namespace {

std::string SourceDir() {
  const char* root = std::getenv("SPINGRASP_SOURCE_DIR");
  if (root == nullptr) throw std::runtime_error("SPINGRASP_SOURCE_DIR is not set (run the test through ctest)");
  return root;
}
std::string ReferencePath() { return SourceDir() + "/scenarios/reference/scenario.yaml"; }
std::string MirroredPath() { return SourceDir() + "/tests/planner/problem/mirrored_grasp/scenario.yaml"; }
std::string RimTopPath() { return SourceDir() + "/scenarios/rim-top/scenario.yaml"; }
std::string RolledPath() { return SourceDir() + "/scenarios/rim-top-rolled/scenario.yaml"; }
std::string RolledMirrorPath() { return SourceDir() + "/tests/planner/problem/rolled_mirror/scenario.yaml"; }

// Each scenario file loaded once per test process.
template <std::string (*path)()>
const Scenario& LoadedOnce() {
  static const Scenario s = LoadScenario(path());
  return s;
}
const Scenario& Reference() { return LoadedOnce<ReferencePath>(); }
const Scenario& Mirrored() { return LoadedOnce<MirroredPath>(); }
const Scenario& RimTop() { return LoadedOnce<RimTopPath>(); }
const Scenario& Rolled() { return LoadedOnce<RolledPath>(); }
const Scenario& RolledMirror() { return LoadedOnce<RolledMirrorPath>(); }

// A scenario and the scenario holding its mirror image.
struct MirrorPairOfScenarios {
  const char* name;
  const Scenario& (*scenario)();
  const Scenario& (*image)();
};
const MirrorPairOfScenarios kScenarioPairs[] = {
    {"reference", Reference, Mirrored}, {"rim-top", RimTop, RimTop}, {"rim-top-rolled", Rolled, RolledMirror}};
const MirrorPairOfScenarios& PairNamed(const std::string& name) {
  for (const MirrorPairOfScenarios& p : kScenarioPairs)
    if (name == p.name) return p;
  throw std::invalid_argument("no scenario pair '" + name + "'");
}

const Matrix3d kM = Vector3d(1.0, -1.0, 1.0).asDiagonal();  // O's (and B's, T's, each body's) y flipped

// Mirroring a rotation about axis a by angle q gives the rotation about -M a (a pseudovector) by q:
// a joint whose axis (at q = 0) is along y keeps its angle (+1); one whose axis lies in the mirror
// plane changes its sign (-1). Any other axis makes the arm its own mirror image for no q: 0.
Eigen::VectorXd JointSigns(const Scenario& s) {
  const MultibodyModel& robot = s.robot;
  MultibodyData<double> data(robot);
  ForwardKinematics(robot, data, Posed::Identity(), Eigen::VectorXd::Zero(robot.num_joints()));
  Eigen::VectorXd sign(robot.num_joints());
  for (int j = 0; j < robot.num_joints(); ++j) {
    const Vector3d a = data.X_O[j + 1].R * robot.body(j + 1).axis;
    const Vector3d image = -(kM * a);
    sign(j) = (image - a).norm() < 1e-12 ? 1.0 : (image + a).norm() < 1e-12 ? -1.0 : 0.0;
  }
  return sign;
}

// The mirrored spline parameters: each joint's parameters times its sign (rest at theta_in, its own
// mirror image, is built into the layout).
Eigen::VectorXd MirrorParameters(const Scenario& s, const Eigen::VectorXd& p) {
  const Eigen::VectorXd sign = JointSigns(s);
  const int per_joint = static_cast<int>(p.size()) / s.robot.num_joints();
  Eigen::VectorXd out = p;
  for (int j = 0; j < s.robot.num_joints(); ++j) out.segment(j * per_joint, per_joint) *= sign(j);
  return out;
}

GraspTask MirrorTask(const GraspTask& t) {
  GraspTask m = t;
  m.phi = Vector3d(-t.phi(0), t.phi(1), -t.phi(2));
  m.spin_rate = -t.spin_rate;
  return m;
}

// The collision body whose geometry is the mirror image of body i (same shape, pose mirrored in its
// body frame, the same robot body or the Target); -1 if there is none.
int MirrorBody(const Scenario& s, int i) {
  const CollisionBody& b = s.collision_bodies[i];
  for (int k = 0; k < static_cast<int>(s.collision_bodies.size()); ++k) {
    const CollisionBody& c = s.collision_bodies[k];
    if (c.on_target != b.on_target || c.robot_body != b.robot_body || c.shape.kind != b.shape.kind) continue;
    if ((c.shape.box_size - b.shape.box_size).norm() > 1e-12 || std::abs(c.shape.radius - b.shape.radius) > 1e-12 ||
        std::abs(c.shape.length - b.shape.length) > 1e-12)
      continue;
    if ((c.X_BG.p - kM * b.X_BG.p).norm() > 1e-12) continue;
    // Boxes and capsules are symmetric about their own axes: the mirrored orientation may differ from
    // c's by flips of those axes (a diagonal of +-1).
    const Matrix3d D = c.X_BG.R.transpose() * kM * b.X_BG.R * kM;
    if ((D.cwiseAbs() - Matrix3d::Identity()).norm() > 1e-12) continue;
    return k;
  }
  return -1;
}

// The index of the pair between the mirror images of pair k's bodies; -1 if none.
int MirrorPair(const Scenario& s, int k) {
  const int a = MirrorBody(s, s.pairs[k].a), b = MirrorBody(s, s.pairs[k].b);
  for (int i = 0; i < static_cast<int>(s.pairs.size()); ++i)
    if ((s.pairs[i].a == a && s.pairs[i].b == b) || (s.pairs[i].a == b && s.pairs[i].b == a)) return i;
  return -1;
}

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// `path` is `base_path` line for line but for `marked` lines whose comment starts with `marker`, after
// a header of comment lines.
void ExpectTheFileButForItsMarkedLines(const std::string& base_path, const std::string& path,
                                       const std::string& marker, int marked_lines) {
  const std::vector<std::string> ref = Lines(base_path), mir = Lines(path);
  ASSERT_GT(ref.size(), 50u);
  ASSERT_GE(mir.size(), ref.size());
  const size_t header = mir.size() - ref.size();
  for (size_t i = 0; i < header; ++i) EXPECT_EQ(mir[i].rfind('#', 0), 0u) << "header line " << i << ": " << mir[i];
  int marked = 0;
  for (size_t i = 0; i < ref.size(); ++i) {
    const std::string& m = mir[header + i];
    if (m.find("# " + marker) != std::string::npos) {
      ++marked;
      continue;
    }
    EXPECT_EQ(m, ref[i]) << path << ": line " << i + 1 << " of " << base_path;
  }
  EXPECT_EQ(marked, marked_lines) << path;
}

TEST(SpinMirror, TheMirroredFileIsTheReferenceButForItsMarkedLines) {
  ExpectTheFileButForItsMarkedLines(ReferencePath(), MirroredPath(), "mirror:", 3);  // the name, the URDF path, the grasp frame
}

TEST(SpinMirror, TheRimTopScenarioIsTheReferenceButForItsMarkedLines) {
  ExpectTheFileButForItsMarkedLines(ReferencePath(), RimTopPath(), "rim-top:", 3);  // the name, the URDF path, the grasp frame
}

TEST(SpinMirror, TheRolledScenarioIsRimTopButForItsMarkedLines) {
  ExpectTheFileButForItsMarkedLines(RimTopPath(), RolledPath(), "rim-top-rolled:", 2);  // the name, theta_in
}

TEST(SpinMirror, TheRolledMirrorFileIsTheRolledScenarioButForItsMarkedLines) {
  ExpectTheFileButForItsMarkedLines(RolledPath(), RolledMirrorPath(), "mirror:", 3);  // the name, the URDF, theta_in
}

// The rolled ready pose is not its own mirror image (joint 1's axis lies in the mirror plane): its image
// is the pose rolled the other way, which is what the mirror file holds.
TEST(SpinMirror, TheRolledReadyPosesImageIsTheMirrorFilesReadyPose) {
  const Eigen::VectorXd sign = JointSigns(Rolled());
  EXPECT_GT((sign.cwiseProduct(Rolled().theta_in) - Rolled().theta_in).cwiseAbs().maxCoeff(), 1.0);
  EXPECT_LT((sign.cwiseProduct(Rolled().theta_in) - RolledMirror().theta_in).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(SpinMirror, TheServicerAndTheTargetsBodiesAreTheirOwnMirrorImages) {
  const Scenario& s = Reference();
  const MultibodyModel& robot = s.robot;
  const int n = robot.num_joints();
  const Eigen::VectorXd sign = JointSigns(s);
  for (int j = 0; j < n; ++j) ASSERT_NE(sign(j), 0.0) << "joint " << j + 1 << "'s axis is neither along y nor in the x-z plane";
  // Joint limits and theta_in map onto themselves.
  for (int j = 0; j < n; ++j) {
    const double lo = robot.body(j + 1).lower, hi = robot.body(j + 1).upper;
    if (sign(j) < 0) {
      EXPECT_NEAR(lo, -hi, 1e-12) << "joint " << j + 1;
    }
    EXPECT_NEAR(sign(j) * s.theta_in(j), s.theta_in(j), 1e-12) << "theta_in of joint " << j + 1;
  }
  // Every body's mass properties are symmetric in its own frame.
  for (int b = 0; b < robot.num_bodies(); ++b) {
    const RigidInertia& I = robot.body(b).inertia;
    EXPECT_LT((kM * I.com - I.com).norm(), 1e-12) << robot.body(b).name;
    EXPECT_LT((kM * I.inertia_com * kM - I.inertia_com).norm(), 1e-9) << robot.body(b).name;
  }
  // Forward kinematics commutes with the mirror at random configurations: body b at s*q is the mirror
  // image of body b at q (position M p, orientation M R M), and so is the tool frame.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MultibodyData<double> d1(robot), d2(robot);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q(n);
    for (int j = 0; j < n; ++j) q(j) = u(rng) * robot.body(j + 1).upper;
    const Eigen::VectorXd qm = sign.cwiseProduct(q);
    ForwardKinematics(robot, d1, Posed::Identity(), q);
    ForwardKinematics(robot, d2, Posed::Identity(), qm);
    for (int b = 0; b < robot.num_bodies(); ++b) {
      EXPECT_LT((d2.X_O[b].p - kM * d1.X_O[b].p).norm(), 1e-12) << robot.body(b).name;
      EXPECT_LT((d2.X_O[b].R - kM * d1.X_O[b].R * kM).norm(), 1e-12) << robot.body(b).name;
    }
  }
  // Every collision body has a mirror image: itself for the Servicer's and the Target's bus and ring,
  // the other panel for a Target panel.
  for (int i = 0; i < static_cast<int>(s.collision_bodies.size()); ++i) {
    const int k = MirrorBody(s, i);
    ASSERT_GE(k, 0) << s.collision_bodies[i].name << " has no mirror image";
    const std::string& a = s.collision_bodies[i].name;
    const std::string& b = s.collision_bodies[k].name;
    const std::string expected = a == "target_panel_pos"   ? "target_panel_neg"
                                 : a == "target_panel_neg" ? "target_panel_pos"
                                                           : a;
    EXPECT_EQ(b, expected);
  }
  for (int k = 0; k < static_cast<int>(s.pairs.size()); ++k) EXPECT_GE(MirrorPair(s, k), 0) << "pair " << k;
  // The Target's inertia is symmetric; its spin axis lies in the mirror plane, so the mirror reverses
  // the spin.
  EXPECT_LT((kM * s.target.inertia.inertia_com * kM - s.target.inertia.inertia_com).norm(), 1e-9);
  const Vector3d axis = MajorAxis(s.target.inertia.inertia_com);
  EXPECT_LT((kM * axis - axis).norm(), 1e-12);
  // The mating-point box and the Observation Point live in the orbital plane (x, z): nothing to mirror.
}

TEST(SpinMirror, TheGraspFrameIsWhatBreaksTheSymmetry) {
  const TargetSpec& ref = Reference().target;
  const TargetSpec& mir = Mirrored().target;
  // The reference's grasp point is off the Target's mirror plane ...
  EXPECT_GT((kM * ref.X_TG.p - ref.X_TG.p).norm(), 0.5);
  // ... and the mirrored file holds its mirror image: position M_T p, axes M_T R diag(1, -1, 1) (the
  // mirrored frame made right-handed again by flipping y).
  EXPECT_LT((mir.X_TG.p - kM * ref.X_TG.p).norm(), 1e-12);
  EXPECT_LT((mir.X_TG.R - kM * ref.X_TG.R * kM).norm(), 1e-12);
  // Everything else of the Target is the same.
  EXPECT_LT((mir.p_O_com - ref.p_O_com).norm(), 1e-15);
  EXPECT_LT((mir.inertia.inertia_com - ref.inertia.inertia_com).norm(), 1e-15);
}

TEST(SpinMirror, TheRimTopGraspFrameIsItsOwnMirrorImageUpToAHalfTurnAboutItsApproachAxis) {
  const TargetSpec& top = RimTop().target;
  const TargetSpec& ref = Reference().target;
  // On the mirror plane, 0.35 m along the spin axis from the panels' plane, as far from the com as the
  // ring's rim allows ...
  EXPECT_LT((kM * top.X_TG.p - top.X_TG.p).norm(), 1e-12);
  EXPECT_NEAR(top.X_TG.p.z(), 0.35, 1e-12);
  // ... its approach axis the reference's (into the ring, +x_T), its closing axis the ring's tangent
  // there (along y_T) ...
  EXPECT_LT((top.X_TG.R.col(2) - ref.X_TG.R.col(2)).norm(), 1e-12);
  EXPECT_LT(std::abs(top.X_TG.R.col(0).dot(Vector3d::UnitY())) - 1.0, 1e-12);
  // ... and its mirror image (M_T R diag(1, -1, 1), right-handed again) the same frame turned by a half
  // turn about z_G.
  const Matrix3d half_turn_z = Vector3d(-1.0, -1.0, 1.0).asDiagonal();
  EXPECT_LT((kM * top.X_TG.R * kM - top.X_TG.R * half_turn_z).norm(), 1e-12);
}

TEST(SpinMirror, TheTargetsMotionAtTheMirroredKeyIsTheMirrorImage) {
  for (const MirrorPairOfScenarios& pair : kScenarioPairs) {
    SCOPED_TRACE(pair.name);
    const Scenario& s = pair.scenario();
    const Scenario& m = pair.image();
    // The image's grasp frame is the mirror image of the scenario's, up to a roll about its approach
    // axis (none for the mirrored file, a half turn for rim-top): C, diagonal, C(2, 2) = 1.
    const Matrix3d C = (kM * s.target.X_TG.R * kM).transpose() * m.target.X_TG.R;
    ASSERT_LT((C.cwiseAbs() - Matrix3d::Identity()).norm(), 1e-12);
    ASSERT_NEAR(C(2, 2), 1.0, 1e-12);
    for (const GraspTask& task : {GraspTask::FromDegrees(30, 0, 45, 4), GraspTask::FromDegrees(50, 30, 15, -2),
                                  GraspTask::FromDegrees(60, 45, 0, 4)}) {
      const TargetMotion a = MakeTargetMotion(s, task);
      const TargetMotion b = MakeTargetMotion(m, MirrorTask(task));
      EXPECT_NEAR(b.spin_rate(), -a.spin_rate(), 1e-15);
      for (double t : {0.0, 4.0, 10.0, 12.5, 14.5}) {
        const Posed Ta = a.BodyPose(t), Tb = b.BodyPose(t);
        EXPECT_LT((Tb.R - kM * Ta.R * kM).norm(), 1e-12) << task.ToString() << " t " << t;
        const Posed Ga = a.GraspFramePose(t), Gb = b.GraspFramePose(t);
        EXPECT_LT((Gb.p - kM * Ga.p).norm(), 1e-12) << task.ToString() << " t " << t;
        EXPECT_LT((Gb.R - kM * Ga.R * kM * C).norm(), 1e-12) << task.ToString() << " t " << t;
        const Vector6d Va = a.GraspFrameTwist(t), Vb = b.GraspFrameTwist(t);
        EXPECT_LT((Vector3d(Vb.head<3>()) + kM * Va.head<3>()).norm(), 1e-15);  // angular: a pseudovector
        EXPECT_LT((Vector3d(Vb.tail<3>()) - kM * Va.tail<3>()).norm(), 1e-15);
      }
    }
  }
}

// A manoeuvre near the pre-grasp manifold (so the tracking law works in its useful regime), off the
// straight line: a random configuration projected onto the pre-grasp pose, then the interior control
// points perturbed.
Eigen::VectorXd TestApproach(const Scenario& s, const GraspTask& task, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const TargetMotion target = MakeTargetMotion(s, task);
  Eigen::VectorXd theta = s.theta_in + 0.5 * Eigen::VectorXd::NullaryExpr(7, [&] { return u(rng); });
  theta = ProjectOntoPreGrasp(s, target, theta).theta;
  const JointSplineLayout layout = JointSplineLayout::Approach(
      ApproachLayoutSpec{s.phases.approach, s.theta_in, 1, 4, s.robot.num_joints()});
  Eigen::VectorXd p = layout.StraightLineParameters(theta);
  for (int i = 0; i < p.size(); ++i) p(i) += 0.03 * u(rng);
  return p;
}

Eigen::Vector4d MirrorQuaternion(const Eigen::Vector4d& q) { return Eigen::Vector4d(q(0), -q(1), q(2), -q(3)); }

class MirrorManeuverTest
    : public ::testing::TestWithParam<std::tuple<std::string, double, double, double, double, unsigned>> {};

TEST_P(MirrorManeuverTest, EverySampleAndEveryFigureOfTheValidatorIsMirrored) {
  const auto [pair, phi1, phi2, phi3, spin, seed] = GetParam();
  const Scenario& s = PairNamed(pair).scenario();
  const Scenario& m = PairNamed(pair).image();
  const Eigen::VectorXd sign = JointSigns(s);
  ManeuverParameters pa;
  pa.task = GraspTask::FromDegrees(phi1, phi2, phi3, spin);
  pa.p1 = TestApproach(s, pa.task, seed);
  ManeuverParameters pb = pa;
  pb.task = MirrorTask(pa.task);
  pb.p1 = MirrorParameters(s, pa.p1);
  // Every pair's distance: they are compared pair by pair with their images.
  SimulationOptions every_pair;
  every_pair.every_pair_distance = true;
  ManeuverTrajectory ta = SimulateManeuver(s, pa, every_pair), tb = SimulateManeuver(m, pb, every_pair);
  // The stabilisation from its own initial guess: a motion that brings the compound to rest.
  const StabilisationStart sa = MakeStabilisationStart(s, MakeTargetMotion(s, pa.task), ta.theta_grasp,
                                                       ta.theta_dot_grasp, ta.base_grasp, ta.theta_2plus);
  const StabilisationStart sb = MakeStabilisationStart(m, MakeTargetMotion(m, pb.task), tb.theta_grasp,
                                                       tb.theta_dot_grasp, tb.base_grasp, tb.theta_2plus);
  pa.p3 = StabilisationProblem(s, sa).InitialGuess();
  pb.p3 = StabilisationProblem(m, sb).InitialGuess();
  EXPECT_LT((pb.p3 - MirrorParameters(s, pa.p3)).cwiseAbs().maxCoeff(), 1e-8);
  AppendStabilisation(s, pa, every_pair, &ta);
  AppendStabilisation(m, pb, every_pair, &tb);
  // The compound's momentum: angular part a pseudovector, linear part a vector.
  EXPECT_LT((Vector3d(sb.omega_T_O) + kM * sa.omega_T_O).norm(), 1e-12);
  const Vector6d ha = MakeCompoundSystem(s, sa).h_O, hb = MakeCompoundSystem(m, sb).h_O;
  EXPECT_LT((Vector3d(hb.head<3>()) + kM * ha.head<3>()).norm(), 1e-8 * (1.0 + ha.norm()));
  EXPECT_LT((Vector3d(hb.tail<3>()) - kM * ha.tail<3>()).norm(), 1e-8 * (1.0 + ha.norm()));

  ASSERT_EQ(ta.samples.size(), tb.samples.size());
  std::vector<int> pair_image(s.pairs.size());
  for (int k = 0; k < static_cast<int>(s.pairs.size()); ++k) pair_image[k] = MirrorPair(s, k);
  int with_distances = 0;
  double worst_q = 0, worst_p = 0, worst_d = 0;
  for (size_t i = 0; i < ta.samples.size(); ++i) {
    const ManeuverSample& a = ta.samples[i];
    const ManeuverSample& b = tb.samples[i];
    ASSERT_EQ(a.t, b.t);
    ASSERT_EQ(a.phase, b.phase);
    worst_q = std::max(worst_q, (b.q - sign.cwiseProduct(a.q)).cwiseAbs().maxCoeff());
    worst_q = std::max(worst_q, (b.qd - sign.cwiseProduct(a.qd)).cwiseAbs().maxCoeff());
    worst_p = std::max(worst_p, (b.base.head<3>() - kM * a.base.head<3>()).norm());
    worst_p = std::max(worst_p, (b.base.tail<4>() - MirrorQuaternion(a.base.tail<4>())).norm());
    worst_p = std::max(worst_p, (b.X_OE.p - kM * a.X_OE.p).norm());
    worst_p = std::max(worst_p, (b.X_OE.R - kM * a.X_OE.R * kM).norm());
    worst_p = std::max(worst_p, (b.X_OG.p - kM * a.X_OG.p).norm());
    if (!a.pair_distances.empty() && a.phase != Phase::kStabilisation) {
      ASSERT_EQ(a.pair_distances.size(), s.pairs.size());
      ++with_distances;
      for (size_t k = 0; k < s.pairs.size(); ++k)
        worst_d = std::max(worst_d, std::abs(b.pair_distances[pair_image[k]] - a.pair_distances[k]));
    }
  }
  // Two integrations of mirrored inputs: equal to the integrator's round-off, far below its tolerance.
  EXPECT_LT(worst_q, 1e-7);
  EXPECT_LT(worst_p, 1e-7);
  EXPECT_LT(worst_d, 1e-7);
  EXPECT_GT(with_distances, 100);

  const ValidationReport ra = ValidateTrajectory(s, ta), rb = ValidateTrajectory(m, tb);
  EXPECT_EQ(ra.feasible, rb.feasible);
  EXPECT_EQ(ra.approach_ok, rb.approach_ok);
  EXPECT_EQ(ra.tracking_ok, rb.tracking_ok);
  EXPECT_EQ(ra.stabilisation_ok, rb.stabilisation_ok);
  EXPECT_NEAR(ra.pregrasp_position_error, rb.pregrasp_position_error, 1e-8);
  EXPECT_NEAR(ra.grasp_position_error, rb.grasp_position_error, 1e-7);
  EXPECT_NEAR(ra.grasp_orientation_error_deg, rb.grasp_orientation_error_deg, 1e-5);
  EXPECT_NEAR(ra.least_distance, rb.least_distance, 1e-7);
  EXPECT_NEAR(ra.max_joint_speed, rb.max_joint_speed, 1e-7);
  EXPECT_NEAR(ra.max_base_rotation_deg, rb.max_base_rotation_deg, 1e-5);
  EXPECT_NEAR(ra.gamma_margin, rb.gamma_margin, 1e-7);
  EXPECT_NEAR(ra.worst_violation, rb.worst_violation, 1e-6 * (1.0 + ra.worst_violation));
}

// Keys inside and outside the protocol's region, both spins; the stabilisation phase included.
INSTANTIATE_TEST_SUITE_P(Keys, MirrorManeuverTest,
                         ::testing::Values(std::make_tuple("reference", 30.0, 0.0, 45.0, 4.0, 1u),
                                           std::make_tuple("reference", 45.0, 15.0, 0.0, -4.0, 2u),
                                           std::make_tuple("reference", 60.0, 30.0, 30.0, 2.0, 3u),
                                           std::make_tuple("rim-top", 30.0, 0.0, 45.0, 4.0, 1u),
                                           std::make_tuple("rim-top", 50.0, 30.0, 15.0, -3.0, 2u),
                                           std::make_tuple("rim-top-rolled", 40.0, 15.0, 30.0, -4.0, 4u),
                                           std::make_tuple("rim-top-rolled", 60.0, 45.0, 0.0, 3.0, 5u)));

// Row i of `a` and its image in `b`, found by name with the two panels' names swapped: |g| equal.
// Returns how many rows changed sign (the mirror flips some; a relabelling of the Target others).
int ExpectRowsMatchWithThePanelsSwapped(ApproachProblem& a, const Eigen::VectorXd& xa, ApproachProblem& b,
                                        const Eigen::VectorXd& xb) {
  EXPECT_EQ(a.num_constraints(), b.num_constraints());
  NlpEvaluation ea, eb;
  EXPECT_TRUE(a.Evaluate(xa, false, &ea));
  EXPECT_TRUE(b.Evaluate(xb, false, &eb));
  EXPECT_NEAR(ea.f, eb.f, 1e-9 * (1.0 + std::abs(ea.f)));
  auto image_name = [](std::string name) {
    const std::string p = "target_panel_pos", q = "target_panel_neg";
    for (size_t at = 0; (at = name.find("target_panel_", at)) != std::string::npos; at += p.size())
      name.replace(at, p.size(), name.compare(at, p.size(), p) == 0 ? q : p);
    return name;
  };
  std::map<std::string, int> rows_b;
  for (int i = 0; i < b.num_constraints(); ++i) rows_b[b.ConstraintName(i)] = i;
  EXPECT_EQ(rows_b.size(), static_cast<size_t>(b.num_constraints())) << "row names are not unique";
  int compared = 0, signed_rows = 0, panel_rows = 0;
  for (int i = 0; i < a.num_constraints(); ++i) {
    const std::string name = a.ConstraintName(i);
    const auto it = rows_b.find(image_name(name));
    if (it == rows_b.end()) {
      ADD_FAILURE() << name << " has no image row";
      continue;
    }
    const double ga = ea.g(i), gb = eb.g(it->second);
    EXPECT_NEAR(std::abs(ga), std::abs(gb), 1e-8 * (1.0 + std::abs(ga))) << name;
    ++compared;
    if (std::abs(ga) > 1e-6 && ga * gb < 0) ++signed_rows;
    if (name.find("target_panel_") != std::string::npos) ++panel_rows;
  }
  EXPECT_EQ(compared, a.num_constraints());
  EXPECT_GT(panel_rows, 0);
  return signed_rows;
}

// The approach NLP at mirrored variables: the same cost, and every row the same up to the mirror (the
// pre-grasp and grasp positions' y rows and the closing axis's y_G row change sign; distances trade
// the panels).
TEST(SpinMirror, TheApproachNlpsRowsAndCostAreMirrored) {
  for (const MirrorPairOfScenarios& pair : kScenarioPairs) {
    SCOPED_TRACE(pair.name);
    const Scenario& s = pair.scenario();
    const Scenario& m = pair.image();
    for (const auto& [task, seed] : {std::make_pair(GraspTask::FromDegrees(40, 15, 30, -4), 4u),
                                     std::make_pair(GraspTask::FromDegrees(30, 45, 15, 4), 5u)}) {
      ApproachProblem a(s, task), b(m, MirrorTask(task));
      const Eigen::VectorXd xa = TestApproach(s, task, seed);
      // The mirror does flip some rows: the comparison is not of a row with itself.
      EXPECT_GT(ExpectRowsMatchWithThePanelsSwapped(a, xa, b, MirrorParameters(s, xa)), 0);
    }
  }
}

// Without a mirror: the Target's half turn about x_T (its ring's axis) maps its bodies onto themselves
// (the panels swapped) and the +y rim point onto the -y one, and turns z_T into -z_T. So a spin -w
// with the grasp on the +y rim is the very same motion as a spin +w with the grasp on the -y rim, at
// the key whose phi3 is 180 deg more (the grasp frame rolled by a half turn about its approach axis,
// which the grasp task does not see: the closing axis need only be parallel to the ring's tangent).
TEST(SpinMirror, ANegativeSpinIsTheOtherRimPointsPositiveSpinAtPhi3PlusAHalfTurn) {
  const Scenario& s = Reference();
  const Scenario& m = Mirrored();
  const Matrix3d half_turn_x = Vector3d(1.0, -1.0, -1.0).asDiagonal();
  const Matrix3d half_turn_z = Vector3d(-1.0, -1.0, 1.0).asDiagonal();
  for (const auto& [phi1, phi2, phi3, seed] : {std::make_tuple(30.0, 0.0, 0.0, 6u), std::make_tuple(50.0, 30.0, 45.0, 7u)}) {
    const GraspTask negative = GraspTask::FromDegrees(phi1, phi2, phi3, -4);
    const GraspTask other_rim = GraspTask::FromDegrees(phi1, phi2, phi3 + 180.0, 4);
    const TargetMotion a = MakeTargetMotion(s, negative), b = MakeTargetMotion(m, other_rim);
    for (double t : {0.0, 5.0, 12.5, 14.5}) {
      EXPECT_LT((b.Orientation(t) - a.Orientation(t) * half_turn_x).norm(), 1e-12) << t;
      EXPECT_LT((b.GraspFramePose(t).p - a.GraspFramePose(t).p).norm(), 1e-12) << t;
      EXPECT_LT((b.GraspFramePose(t).R - a.GraspFramePose(t).R * half_turn_z).norm(), 1e-12) << t;
      EXPECT_LT((b.AngularVelocity_O() - a.AngularVelocity_O()).norm(), 1e-15);
    }
    ApproachProblem pa(s, negative), pb(m, other_rim);
    const Eigen::VectorXd x = TestApproach(s, negative, seed);
    ExpectRowsMatchWithThePanelsSwapped(pa, x, pb, x);
  }
}

}  // namespace
}  // namespace spingrasp
