// Tests of the collision world on a small hand-built robot (a box bus and a 3-joint chain with
// capsule links and a box gripper) near a Target (a box bus and a capsule boom): construction
// errors, the all-pairs query against the pairwise function, the least pair, skipped grasp-contact
// pairs, and the distance gradient against central finite differences in the joints and in the base
// pose (perturbed on the manifold, X_OB * Exp(h e_k)).
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "planner/collision/collision_world.h"

namespace spingrasp {
namespace {

constexpr double kPi = 3.14159265358979323846;

CollisionShape Box(double x, double y, double z) {
  CollisionShape s;
  s.kind = CollisionShape::Kind::kBox;
  s.box_size = Vector3d(x, y, z);
  return s;
}

CollisionShape Capsule(double radius, double length) {
  CollisionShape s;
  s.kind = CollisionShape::Kind::kCapsule;
  s.radius = radius;
  s.length = length;
  return s;
}

RigidInertia Inertia(double mass, double moment) {
  RigidInertia I;
  I.mass = mass;
  I.inertia_com = moment * Matrix3d::Identity();
  return I;
}

Matrix3d RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

// Base (a 1.2 m bus) and three revolute joints (z, y, y) on its +x face; links of 0.5 m along x.
MultibodyModel MakeRobot() {
  MultibodyModel m;
  m.AddBase("bus", Inertia(200.0, 40.0));
  const Vector3d axes[3] = {Vector3d::UnitZ(), Vector3d::UnitY(), Vector3d::UnitY()};
  const Vector3d offsets[3] = {Vector3d(0.6, 0.0, 0.0), Vector3d(0.0, 0.0, 0.1), Vector3d(0.5, 0.0, 0.0)};
  for (int i = 0; i < 3; ++i) {
    Body b;
    b.name = "link" + std::to_string(i + 1);
    b.joint_name = "joint" + std::to_string(i + 1);
    b.parent = i;
    b.X_PJ = Posed(Eigen::AngleAxisd(0.1 * (i + 1), Vector3d(1, 0, 0)).toRotationMatrix(), offsets[i]);
    b.axis = axes[i];
    b.inertia = Inertia(5.0, 0.1);
    b.lower = -3.0;
    b.upper = 3.0;
    b.velocity_limit = 1.0;
    m.AddRevoluteBody(b);
  }
  return m;
}

const Matrix3d kZToX = Eigen::AngleAxisd(0.5 * kPi, Vector3d::UnitY()).toRotationMatrix();
const Matrix3d kZToY = Eigen::AngleAxisd(-0.5 * kPi, Vector3d::UnitX()).toRotationMatrix();

CollisionBody RobotBody(const std::string& name, int body, const Posed& X_BG, const CollisionShape& shape) {
  return CollisionBody{name, false, body, X_BG, shape};
}
CollisionBody TargetBody(const std::string& name, const Posed& X_TG, const CollisionShape& shape) {
  return CollisionBody{name, true, -1, X_TG, shape};
}

// Collision bodies: 0 bus box, 1 link2 capsule, 2 link3 capsule, 3 gripper box (link3),
// 4 target bus box, 5 target boom capsule.
std::vector<CollisionBody> MakeBodies() {
  return {RobotBody("bus", 0, Posed(), Box(1.2, 1.2, 1.2)),
          RobotBody("link2", 2, Posed(kZToX, Vector3d(0.25, 0.0, 0.0)), Capsule(0.06, 0.4)),
          RobotBody("link3", 3, Posed(kZToX, Vector3d(0.2, 0.0, 0.0)), Capsule(0.05, 0.3)),
          RobotBody("gripper", 3, Posed(Eigen::AngleAxisd(0.3, Vector3d(0, 0, 1)).toRotationMatrix(),
                                        Vector3d(0.45, 0.0, 0.0)), Box(0.1, 0.15, 0.08)),
          TargetBody("target_bus", Posed(), Box(0.8, 0.7, 0.6)),
          TargetBody("boom", Posed(kZToY, Vector3d(0.0, 0.0, 0.2)), Capsule(0.05, 1.6))};
}

std::vector<CollisionPair> MakePairs() {
  std::vector<CollisionPair> p = {{2, 4}, {1, 4}, {3, 4}, {2, 5}, {0, 2}, {1, 5}, {3, 5}};
  p[6].is_grasp_contact = true;
  p[1].margin = 0.02;
  return p;
}

struct Configuration {
  Posed X_OB, X_OT;
  Eigen::VectorXd q;
};

Configuration RandomConfiguration(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Configuration c;
  c.X_OB = Posed(ExpSO3(0.2 * Vector3d(u(rng), u(rng), u(rng))), 0.1 * Vector3d(u(rng), u(rng), u(rng)));
  c.X_OT = Posed(RandomRotation(rng), Vector3d(1.55 + 0.2 * u(rng), 0.3 * u(rng), 0.3 * u(rng)));
  c.q = Eigen::Vector3d(1.2 * u(rng), 1.2 * u(rng), 1.5 * u(rng));
  return c;
}

SignedDistanceResult Evaluate(const CollisionWorld& world, const MultibodyModel& robot, const Configuration& c,
                              const SignedDistanceRequest& request) {
  MultibodyData<double> data(robot);
  ForwardKinematics(robot, data, c.X_OB, Eigen::VectorXd(c.q));
  SignedDistanceResult result;
  ComputeSignedDistances(world, robot, data, c.X_OT, request, &result);
  return result;
}

TEST(CollisionWorld, ConstructionErrorsNameTheCulprit) {
  const MultibodyModel robot = MakeRobot();
  auto pairs = MakePairs();
  pairs.push_back({2, 9});
  try {
    CollisionWorld(robot, MakeBodies(), pairs);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pair 7"), std::string::npos) << e.what();
  }
  pairs.back() = {-1, 2};
  EXPECT_THROW(CollisionWorld(robot, MakeBodies(), pairs), std::invalid_argument);
  pairs.back() = {2, 2};
  EXPECT_THROW(CollisionWorld(robot, MakeBodies(), pairs), std::invalid_argument);

  auto bodies = MakeBodies();
  bodies[2].robot_body = 4;  // the robot has bodies 0..3
  EXPECT_THROW(CollisionWorld(robot, bodies, MakePairs()), std::invalid_argument);
  bodies = MakeBodies();
  bodies[5].name = "link2";
  EXPECT_THROW(CollisionWorld(robot, bodies, MakePairs()), std::invalid_argument);
  bodies = MakeBodies();
  bodies[1].shape.radius = -0.1;
  EXPECT_THROW(CollisionWorld(robot, bodies, MakePairs()), std::invalid_argument);

  const CollisionWorld world(robot, MakeBodies(), MakePairs());
  EXPECT_EQ(world.BodyIndex("boom"), 5);
  EXPECT_THROW(world.BodyIndex("solar_panel"), std::invalid_argument);
  EXPECT_EQ(world.PairIndex("target_bus", "link3"), 0);
  EXPECT_THROW(world.PairIndex("bus", "boom"), std::invalid_argument);
  EXPECT_EQ(world.pair_name(3), "link3/boom");
}

TEST(CollisionWorld, AllPairsQueryMatchesPairwiseDistancesAndFindsTheLeast) {
  const MultibodyModel robot = MakeRobot();
  const CollisionWorld world(robot, MakeBodies(), MakePairs());
  std::mt19937 rng(31);
  for (int trial = 0; trial < 20; ++trial) {
    const Configuration c = RandomConfiguration(rng);
    MultibodyData<double> data(robot);
    ForwardKinematics(robot, data, c.X_OB, Eigen::VectorXd(c.q));
    SignedDistanceResult result;
    ComputeSignedDistances(world, robot, data, c.X_OT, SignedDistanceRequest(), &result);
    ASSERT_EQ(static_cast<int>(result.pairs.size()), world.num_pairs());

    std::vector<Posed> X_O_shapes;
    for (const CollisionBody& b : world.bodies())
      X_O_shapes.push_back((b.on_target ? c.X_OT : data.X_O[b.robot_body]) * b.X_BG);
    SignedDistanceResult by_pose, by_fcl;
    ComputeSignedDistances(world, X_O_shapes, SignedDistanceRequest(), &by_pose);
    SignedDistanceRequest fcl_request;
    fcl_request.method = DistanceMethod::kFcl;
    ComputeSignedDistances(world, X_O_shapes, fcl_request, &by_fcl);

    double least = INFINITY;
    for (int k = 0; k < world.num_pairs(); ++k) {
      const CollisionPair& p = world.pair(k);
      const ShapeDistance direct =
          ComputeShapeDistance(world.body(p.a).shape, X_O_shapes[p.a], world.body(p.b).shape, X_O_shapes[p.b]);
      EXPECT_TRUE(result.pairs[k].evaluated);
      EXPECT_NEAR(result.pairs[k].distance, direct.distance, 1e-12);
      EXPECT_NEAR(by_pose.pairs[k].distance, direct.distance, 1e-12);
      EXPECT_NEAR(by_fcl.pairs[k].distance, direct.distance, 1e-6);
      EXPECT_EQ(result.pairs[k].margin, p.margin);
      least = std::min(least, direct.distance);
    }
    ASSERT_GE(result.least_pair, 0);
    EXPECT_EQ(result.least_distance, result.pairs[result.least_pair].distance);
    EXPECT_NEAR(result.least_distance, least, 1e-12);
    EXPECT_EQ(result.gradient.size(), 0);
  }
  SignedDistanceRequest with_gradient;
  with_gradient.compute_gradient = true;
  SignedDistanceResult r;
  EXPECT_THROW(ComputeSignedDistances(world, std::vector<Posed>(world.num_bodies()), with_gradient, &r),
               std::invalid_argument);
  EXPECT_THROW(ComputeSignedDistances(world, std::vector<Posed>(2), SignedDistanceRequest(), &r), std::invalid_argument);
}

// cull_beyond_margin leaves a pair unevaluated only where its exact distance is at least its margin
// plus the cull (so a caller that adds nothing beyond that loses nothing), and leaves the pairs it
// evaluates exactly as without it; both kinds occur.
TEST(CollisionWorld, CulledPairsAreOnlyThoseFartherThanTheCullAndTheRestAreUnchanged) {
  const MultibodyModel robot = MakeRobot();
  const CollisionWorld world(robot, MakeBodies(), MakePairs());
  std::mt19937 rng(17);
  int culled = 0, kept = 0;
  for (double cull : {0.0, 0.05, 0.3}) {
    for (int trial = 0; trial < 40; ++trial) {
      const Configuration c = RandomConfiguration(rng);
      MultibodyData<double> data(robot);
      ForwardKinematics(robot, data, c.X_OB, Eigen::VectorXd(c.q));
      SignedDistanceRequest all, culling;
      all.compute_gradient = culling.compute_gradient = true;
      culling.cull_beyond_margin = cull;
      SignedDistanceResult every, some;
      ComputeSignedDistances(world, robot, data, c.X_OT, all, &every);
      ComputeSignedDistances(world, robot, data, c.X_OT, culling, &some);
      for (int k = 0; k < world.num_pairs(); ++k) {
        if (!some.pairs[k].evaluated) {
          ++culled;
          EXPECT_EQ(some.pairs[k].distance, INFINITY);
          EXPECT_GE(every.pairs[k].distance, world.pair(k).margin + cull) << "pair " << k;
          EXPECT_EQ(some.gradient.row(k).norm(), 0.0);
        } else {
          ++kept;
          EXPECT_EQ(some.pairs[k].distance, every.pairs[k].distance);
          EXPECT_EQ(some.gradient.row(k), every.gradient.row(k));
        }
      }
    }
  }
  EXPECT_GT(culled, 0);
  EXPECT_GT(kept, 0);
  SignedDistanceRequest negative;
  negative.cull_beyond_margin = -0.1;
  SignedDistanceResult r;
  EXPECT_THROW(ComputeSignedDistances(world, std::vector<Posed>(world.num_bodies()), negative, &r), std::invalid_argument);
}

// cull_above_least leaves a pair unevaluated only where its exact distance is above its margin and
// above the least distance, so the least distance and pair, and every margin verdict, are those of
// evaluating every pair; the pairs it evaluates are exactly as without it. Per-pair margins from 0 to
// 0.2 m, so that a pair can be culled above the least while being the tightest against its margin
// were the bound wrong. Both kinds occur.
TEST(CollisionWorld, PairsCulledAboveTheLeastCannotBeTheLeastNorBreakTheirMargin) {
  const MultibodyModel robot = MakeRobot();
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> margin(0.0, 0.2);
  int culled = 0, kept = 0;
  for (int world_draw = 0; world_draw < 4; ++world_draw) {
    std::vector<CollisionPair> pairs = MakePairs();
    for (CollisionPair& p : pairs) p.margin = world_draw == 0 ? 0.0 : margin(rng);
    const CollisionWorld world(robot, MakeBodies(), pairs);
    for (int trial = 0; trial < 60; ++trial) {
      const Configuration c = RandomConfiguration(rng);
      MultibodyData<double> data(robot);
      ForwardKinematics(robot, data, c.X_OB, Eigen::VectorXd(c.q));
      SignedDistanceRequest all, culling;
      culling.cull_above_least = true;
      all.skip_grasp_contact = culling.skip_grasp_contact = trial % 2 == 1;
      SignedDistanceResult every, some;
      ComputeSignedDistances(world, robot, data, c.X_OT, all, &every);
      ComputeSignedDistances(world, robot, data, c.X_OT, culling, &some);
      EXPECT_EQ(some.least_distance, every.least_distance) << "trial " << trial;
      EXPECT_EQ(some.least_pair, every.least_pair) << "trial " << trial;
      for (int k = 0; k < world.num_pairs(); ++k) {
        if (every.pairs[k].evaluated && !some.pairs[k].evaluated) {
          ++culled;
          EXPECT_EQ(some.pairs[k].distance, INFINITY);
          EXPECT_GT(every.pairs[k].distance, world.pair(k).margin) << "pair " << k;
          EXPECT_GT(every.pairs[k].distance, every.least_distance) << "pair " << k;
        } else {
          ++kept;
          EXPECT_EQ(some.pairs[k].evaluated, every.pairs[k].evaluated) << "pair " << k;
          EXPECT_EQ(some.pairs[k].distance, every.pairs[k].distance) << "pair " << k;
        }
      }
    }
  }
  EXPECT_GT(culled, 0);
  EXPECT_GT(kept, 0);
}

TEST(CollisionWorld, GraspContactPairsCanBeSkipped) {
  const MultibodyModel robot = MakeRobot();
  const CollisionWorld world(robot, MakeBodies(), MakePairs());
  std::mt19937 rng(37);
  SignedDistanceRequest request;
  request.skip_grasp_contact = true;
  request.compute_gradient = true;
  const SignedDistanceResult r = Evaluate(world, robot, RandomConfiguration(rng), request);
  EXPECT_FALSE(r.pairs[6].evaluated);
  EXPECT_TRUE(std::isinf(r.pairs[6].distance));
  EXPECT_NE(r.least_pair, 6);
  EXPECT_EQ(r.gradient.row(6).norm(), 0.0);
  EXPECT_NE(r.BriefReport(world).find("6 of 7 pairs"), std::string::npos) << r.BriefReport(world);
}

TEST(CollisionWorld, MismatchedModelIsRejected) {
  const MultibodyModel robot = MakeRobot();
  const CollisionWorld world(robot, MakeBodies(), MakePairs());
  MultibodyModel smaller;
  smaller.AddBase("bus", Inertia(200.0, 40.0));
  MultibodyData<double> data(smaller);
  ForwardKinematics(smaller, data, Posed(), Eigen::VectorXd());
  SignedDistanceResult r;
  EXPECT_THROW(ComputeSignedDistances(world, smaller, data, Posed(), SignedDistanceRequest(), &r),
               std::invalid_argument);
  SignedDistanceRequest bad;
  bad.fcl_tolerance = 0.0;
  MultibodyData<double> good(robot);
  ForwardKinematics(robot, good, Posed(), Eigen::VectorXd(Eigen::VectorXd::Zero(3)));
  EXPECT_THROW(ComputeSignedDistances(world, robot, good, Posed(), bad, &r), std::invalid_argument);
}

// Central differences of every pair's distance in each coordinate xi_j; a component is compared only
// where the one-sided differences agree (no witness-point jump inside [-h, h]).
TEST(CollisionWorld, GradientMatchesFiniteDifferencesInJointsAndBase) {
  const MultibodyModel robot = MakeRobot();
  const CollisionWorld world(robot, MakeBodies(), MakePairs());
  const int n = robot.num_joints(), nx = 6 + n;
  SignedDistanceRequest request;
  request.compute_gradient = true;
  std::mt19937 rng(41);
  const double h = 1e-6;
  int separated = 0, penetrating = 0, compared = 0, skipped = 0, configurations = 0;
  for (int trial = 0; trial < 400 && configurations < 16; ++trial) {
    const Configuration c = RandomConfiguration(rng);
    const SignedDistanceResult r = Evaluate(world, robot, c, request);
    // Away from touching (where the normal can flip) and with both regimes wanted.
    bool near_zero = false, any_penetration = false;
    for (const PairSignedDistance& p : r.pairs) {
      near_zero |= std::abs(p.distance) < 1e-3;
      any_penetration |= p.distance < 0.0;
    }
    if (near_zero || (any_penetration ? penetrating >= 8 : separated >= 8)) continue;
    ++(any_penetration ? penetrating : separated);
    ++configurations;

    for (int j = 0; j < nx; ++j) {
      auto perturbed = [&](double step) {
        Configuration p = c;
        if (j < 6) {
          Vector6d delta = Vector6d::Zero();
          delta(j) = step;
          p.X_OB = c.X_OB * Posed(ExpSO3(delta.head<3>()), delta.tail<3>());
        } else {
          p.q(j - 6) += step;
        }
        return Evaluate(world, robot, p, SignedDistanceRequest());
      };
      const SignedDistanceResult plus = perturbed(h), minus = perturbed(-h);
      for (int k = 0; k < world.num_pairs(); ++k) {
        const double forward = (plus.pairs[k].distance - r.pairs[k].distance) / h;
        const double backward = (r.pairs[k].distance - minus.pairs[k].distance) / h;
        if (std::abs(forward - backward) > 1e-4 * (1.0 + std::abs(forward))) {
          ++skipped;
          continue;
        }
        const double central = (plus.pairs[k].distance - minus.pairs[k].distance) / (2.0 * h);
        EXPECT_NEAR(r.gradient(k, j), central, 1e-5 * (1.0 + std::abs(central)))
            << "pair " << world.pair_name(k) << " coordinate " << j << " d = " << r.pairs[k].distance;
        ++compared;
      }
    }
  }
  EXPECT_EQ(separated, 8);
  EXPECT_EQ(penetrating, 8);
  EXPECT_GT(compared, 20 * skipped) << compared << " compared, " << skipped << " skipped at kinks";
  std::printf("%d components compared, %d skipped at kinks\n", compared, skipped);
}

TEST(CollisionWorld, TargetBodiesDoNotDependOnTheRobotCoordinates) {
  // A pair of two Target bodies (legal, if pointless) has a zero gradient row.
  const MultibodyModel robot = MakeRobot();
  auto pairs = MakePairs();
  pairs.push_back({4, 5});
  const CollisionWorld world(robot, MakeBodies(), pairs);
  SignedDistanceRequest request;
  request.compute_gradient = true;
  std::mt19937 rng(43);
  const SignedDistanceResult r = Evaluate(world, robot, RandomConfiguration(rng), request);
  EXPECT_EQ(r.gradient.row(world.num_pairs() - 1).norm(), 0.0);
}

}  // namespace
}  // namespace spingrasp
