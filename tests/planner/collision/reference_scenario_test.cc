// The collision model and the Target motion on the reference scenario (scenarios/reference): the
// world builds from the loaded file, the initial arm configuration clears the Servicer's own bus, every
// arm body that can reach a bus-fixed body is a checked pair, the
// distance gradients match finite differences at the initial and at random in-limit configurations,
// and the Target's major axis and Cardan placement behave as docs/requirements.md says.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "planner/collision/collision_world.h"
#include "planner/model/scenario.h"
#include "planner/target/target_motion.h"
#include "planner/target/target_orientation.h"

namespace spingrasp {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Scenario LoadReference() {
  const char* root = std::getenv("SPINGRASP_SOURCE_DIR");
  return LoadScenario(std::string(root ? root : ".") + "/scenarios/reference/scenario.yaml");
}

SignedDistanceResult Evaluate(const Scenario& s, const CollisionWorld& world, const Posed& X_OB,
                              const Eigen::VectorXd& q, const Posed& X_OT, bool gradient) {
  MultibodyData<double> data(s.robot);
  ForwardKinematics(s.robot, data, X_OB, q);
  SignedDistanceRequest request;
  request.compute_gradient = gradient;
  SignedDistanceResult result;
  ComputeSignedDistances(world, s.robot, data, X_OT, request, &result);
  return result;
}

TEST(ReferenceScenario, CollisionWorldDistancesAndGradients) {
  const Scenario s = LoadReference();
  const CollisionWorld world(s);
  ASSERT_EQ(world.num_pairs(), static_cast<int>(s.pairs.size()));
  ASSERT_EQ(world.num_coordinates(), 6 + s.robot.num_joints());

  const TargetMotion motion = TargetMotion::FromCardan(s.target, Vector3d(30 * kDeg, 0.0, 0.0), s.phases.GraspTime(),
                                                       4.0 * kDeg);
  const Posed X_OT = motion.BodyPose(s.phases.t0);
  const SignedDistanceResult at_start = Evaluate(s, world, Posed(), s.theta_in, X_OT, true);
  for (int k = 0; k < world.num_pairs(); ++k) {
    const PairSignedDistance& p = at_start.pairs[k];
    EXPECT_TRUE(p.evaluated);
    EXPECT_NEAR(p.nhat_AB_O.norm(), 1.0, 1e-12);
    EXPECT_LT((p.p_Ob - p.p_Oa - p.distance * p.nhat_AB_O).norm(), 1e-12);
    const CollisionPair& pair = world.pair(k);
    if (!world.body(pair.a).on_target && !world.body(pair.b).on_target) {
      EXPECT_GT(p.distance, 0.0) << "theta_in collides with the Servicer itself: " << world.pair_name(k);
    }
  }
  std::printf("reference, theta_in: %s\n", at_start.BriefReport(world).c_str());

  // Gradients at theta_in and at random configurations inside the joint limits.
  std::mt19937 rng(47);
  const Eigen::VectorXd lo = s.robot.LowerLimits(), hi = s.robot.UpperLimits();
  const int nx = world.num_coordinates();
  const double h = 1e-6;
  int compared = 0, skipped = 0;
  for (int trial = 0; trial < 4; ++trial) {
    Eigen::VectorXd q = s.theta_in;
    Posed X_OB;
    if (trial > 0) {
      std::uniform_real_distribution<double> u(0.0, 1.0);
      for (int j = 0; j < q.size(); ++j) q(j) = lo(j) + (0.2 + 0.6 * u(rng)) * (hi(j) - lo(j));
      X_OB = Posed(ExpSO3(Vector3d(0.05, -0.03, 0.02) * trial), Vector3d(0.3, 0.0, 0.1) * trial);
    }
    const SignedDistanceResult r = Evaluate(s, world, X_OB, q, X_OT, true);
    for (int j = 0; j < nx; ++j) {
      auto perturbed = [&](double step) {
        Eigen::VectorXd qp = q;
        Posed Xp = X_OB;
        if (j < 6) {
          Vector6d delta = Vector6d::Zero();
          delta(j) = step;
          Xp = X_OB * Posed(ExpSO3(delta.head<3>()), delta.tail<3>());
        } else {
          qp(j - 6) += step;
        }
        return Evaluate(s, world, Xp, qp, X_OT, false);
      };
      const SignedDistanceResult plus = perturbed(h), minus = perturbed(-h);
      for (int k = 0; k < world.num_pairs(); ++k) {
        if (std::abs(r.pairs[k].distance) < 1e-3) continue;
        const double forward = (plus.pairs[k].distance - r.pairs[k].distance) / h;
        const double backward = (r.pairs[k].distance - minus.pairs[k].distance) / h;
        if (std::abs(forward - backward) > 1e-4 * (1.0 + std::abs(forward))) {
          ++skipped;
          continue;
        }
        const double central = (plus.pairs[k].distance - minus.pairs[k].distance) / (2.0 * h);
        EXPECT_NEAR(r.gradient(k, j), central, 1e-5 * (1.0 + std::abs(central)))
            << world.pair_name(k) << ", coordinate " << j << ", trial " << trial;
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 10 * std::max(skipped, 1));
  std::printf("reference gradients: %d components compared, %d skipped at kinks\n", compared, skipped);
}

TEST(ReferenceScenario, TargetSpinAxisAndCardanPlacement) {
  const Scenario s = LoadReference();
  const Vector3d axis = MajorAxis(s.target.inertia.inertia_com);
  const PrincipalAxes pa = ComputePrincipalAxes(s.target.inertia.inertia_com);
  EXPECT_GT(pa.moments(2), 1.1 * pa.moments(1)) << "the spin axis must be the major axis, at least 10% above";
  const double r = s.target.X_TG.p.norm();
  for (double phi3 = 0.0; phi3 < 360.0; phi3 += 45.0) {
    const TargetMotion m = TargetMotion::FromCardan(s.target, Vector3d(0.0, 0.0, phi3 * kDeg), s.phases.GraspTime(),
                                                    -4.0 * kDeg);
    const Vector3d p = m.GraspFramePose(s.phases.GraspTime()).p - s.target.p_O_com;
    EXPECT_LT((p + r * Vector3d::UnitX()).norm(), 1e-12);
    EXPECT_LT((m.AngularVelocity_T() + 4.0 * kDeg * axis).norm(), 1e-15);
    const Vector3d phi = CardanAnglesOf(s.target, m.Orientation(s.phases.GraspTime()));
    EXPECT_LT(std::abs(std::remainder(phi(2) - phi3 * kDeg, 2.0 * 3.14159265358979323846)), 1e-9);
  }
}

// The pair list is complete for the Servicer's own bodies: every arm body that is not checked against a
// body fixed on the bus (the bus box, the solar wings) keeps a positive distance from it anywhere in the
// joint limits. The two move together with the base, so joint angles alone decide; seeded random
// configurations over the full range (the stabilisation's) stand in for the box. A pair that fails here
// must be added to scenario.yaml (build/bin/self_clearance gives the least distance of every pair).
TEST(ReferenceScenario, UncheckedArmServicerPairsCannotTouch) {
  const Scenario s = LoadReference();
  const CollisionWorld world(s);
  const Eigen::VectorXd lo = s.robot.LowerLimits(), hi = s.robot.UpperLimits();
  std::vector<std::pair<int, int>> unchecked;
  for (int a = 0; a < world.num_bodies(); ++a)
    for (int b = 0; b < world.num_bodies(); ++b) {
      const CollisionBody &arm = world.body(a), &bus = world.body(b);
      if (arm.on_target || bus.on_target || arm.robot_body <= 0 || bus.robot_body != 0) continue;
      bool checked = false;
      for (const CollisionPair& p : world.pairs()) checked |= (p.a == a && p.b == b) || (p.a == b && p.b == a);
      if (!checked) unchecked.emplace_back(a, b);
    }
  ASSERT_FALSE(unchecked.empty()) << "the first links sit on the bus face and need no pair";
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  MultibodyData<double> data(s.robot);
  std::vector<double> least(unchecked.size(), INFINITY);
  for (int k = 0; k < 20000; ++k) {
    Eigen::VectorXd q(lo.size());
    for (int j = 0; j < q.size(); ++j) q(j) = lo(j) + (hi(j) - lo(j)) * unit(rng);
    ForwardKinematics(s.robot, data, Posed::Identity(), q);
    for (std::size_t i = 0; i < unchecked.size(); ++i) {
      const CollisionBody &arm = world.body(unchecked[i].first), &bus = world.body(unchecked[i].second);
      least[i] = std::min(least[i], world.BodyDistance(unchecked[i].first, data.X_O[arm.robot_body] * arm.X_BG,
                                                       unchecked[i].second, data.X_O[bus.robot_body] * bus.X_BG)
                                        .distance);
    }
  }
  for (std::size_t i = 0; i < unchecked.size(); ++i)
    EXPECT_GT(least[i], 0.0) << world.body(unchecked[i].first).name << " - " << world.body(unchecked[i].second).name
                             << " is not a checked pair but comes within " << least[i] << " m";
}

}  // namespace
}  // namespace spingrasp
