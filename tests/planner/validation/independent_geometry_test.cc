// The independent re-check's own geometry against the planner's: de Boor's recursion against the
// basis-matrix evaluation of the same control points (positions, rates, accelerations), and the
// distances by projections and support functions against the closed forms (segment closest points,
// separating axes) on random boxes and capsules, separated and overlapping. Both sides are
// implementations of the same definitions by different formulas, so agreement tests both.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "planner/collision/shape_distance.h"
#include "planner/spline/bspline.h"
#include "planner/validation/de_boor.h"
#include "planner/validation/support_distance.h"

namespace spingrasp {
namespace {

TEST(DeBoorCurve, AgreesWithTheBasisFunctionEvaluationAtEveryOrder) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int degree : {2, 4, 5})
    for (int points : {degree + 1, degree + 3, degree + 7}) {
      const double T = 3.7;
      const BSpline basis(degree, points, T);
      Eigen::MatrixXd C(3, points);
      for (int i = 0; i < C.size(); ++i) C(i) = u(rng);
      const DeBoorCurve curve(degree, T, C);
      Eigen::MatrixXd d(3, BSpline::kNumDerivatives);
      Eigen::VectorXd q, qd, qdd;
      for (int k = 0; k <= 200; ++k) {
        const double t = T * k / 200.0;
        basis.Evaluate(C, t, d);
        curve.Evaluate(t, &q, &qd, &qdd);
        SCOPED_TRACE("degree " + std::to_string(degree) + ", " + std::to_string(points) + " points, t " + std::to_string(t));
        EXPECT_LT((q - d.col(0)).cwiseAbs().maxCoeff(), 1e-12);
        EXPECT_LT((qd - d.col(1)).cwiseAbs().maxCoeff(), 1e-10);
        EXPECT_LT((qdd - d.col(2)).cwiseAbs().maxCoeff(), 1e-9);
      }
    }
}

TEST(DeBoorCurve, BadInputIsNamed) {
  EXPECT_THROW(DeBoorCurve(1, 1.0, Eigen::MatrixXd::Zero(1, 4)), std::invalid_argument);
  EXPECT_THROW(DeBoorCurve(4, 1.0, Eigen::MatrixXd::Zero(1, 4)), std::invalid_argument);
  EXPECT_THROW(DeBoorCurve(4, 0.0, Eigen::MatrixXd::Zero(1, 6)), std::invalid_argument);
}

CollisionShape RandomShape(std::mt19937& rng, bool box) {
  std::uniform_real_distribution<double> size(0.05, 0.8);
  CollisionShape s;
  if (box) {
    s.kind = CollisionShape::Kind::kBox;
    s.box_size = Vector3d(size(rng), size(rng), 0.2 * size(rng));  // panels are thin
  } else {
    s.kind = CollisionShape::Kind::kCapsule;
    s.radius = 0.25 * size(rng);
    s.length = size(rng);
  }
  return s;
}

Posed RandomPose(std::mt19937& rng, double spread) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(-spread, spread);
  return Posed(Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix(),
               Vector3d(u(rng), u(rng), u(rng)));
}

// Separated pairs to 1e-9 m (1e-8 m for the few whose bounds have not met); overlapping ones at or below the closed form's signed distance (never
// flattering), and within 1e-6 m of it when shallow (less than 1 cm deep, where a verdict against a
// margin can turn; deeper ones fail any margin by far). Shallow overlaps and near touches are made by
// moving a random separated pair together along the closed form's normal.
TEST(SupportDistance, AgreesWithTheClosedFormsOnRandomBoxesAndCapsules) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> shallow(-2e-3, 2e-5);
  int separated = 0, overlapping = 0, near_touch = 0, unconverged = 0;
  double worst_separated = 0.0, worst_shallow = 0.0;
  for (int trial = 0; trial < 4000; ++trial) {
    const CollisionShape a = RandomShape(rng, trial % 3 != 0), b = RandomShape(rng, trial % 2 == 0);
    const Posed Xa = RandomPose(rng, 0.6);
    Posed Xb = RandomPose(rng, 0.6);
    if (trial % 2 == 1) {
      const ShapeDistance d = ComputeShapeDistance(a, Xa, b, Xb);
      if (d.distance > 0.0) Xb.p += (shallow(rng) - d.distance) * d.nhat_AB_O;
    }
    const double exact = ComputeShapeDistance(a, Xa, b, Xb).distance;
    const SupportDistanceResult ours = SupportDistance(a, Xa, b, Xb);
    SCOPED_TRACE("trial " + std::to_string(trial) + ": closed form " + std::to_string(exact));
    EXPECT_LE(ours.distance, exact + 1e-9);
    if (std::abs(exact) < 2e-5) ++near_touch;
    if (exact > 1e-9) {
      ++separated;
      unconverged += ours.converged ? 0 : 1;  // then its certified lower bound, still close
      EXPECT_NEAR(ours.distance, exact, ours.converged ? 1e-9 : 1e-8);
      worst_separated = std::max(worst_separated, std::abs(ours.distance - exact));
    } else if (exact < -1e-9) {
      ++overlapping;
      if (exact > -0.01) {
        EXPECT_NEAR(ours.distance, exact, 1e-6);
        worst_shallow = std::max(worst_shallow, std::abs(ours.distance - exact));
      }
    }
  }
  EXPECT_GT(separated, 1000);
  EXPECT_GT(overlapping, 1000);
  EXPECT_GT(near_touch, 20);
  EXPECT_LE(unconverged, separated / 100);
  std::cout << "[ figures  ] " << separated << " separated (worst gap " << worst_separated << " m), " << overlapping
            << " overlapping (worst gap when shallow " << worst_shallow << " m), " << near_touch << " within 20 um of a touch, " << unconverged << " separated at their lower bound\n";
}

// Just touching: a box face and a capsule side 1e-7 m apart and 1e-7 m into each other.
TEST(SupportDistance, NearTouchingPairsKeepTheirSign) {
  CollisionShape box;
  box.kind = CollisionShape::Kind::kBox;
  box.box_size = Vector3d(1.0, 1.0, 0.04);
  CollisionShape cap;
  cap.kind = CollisionShape::Kind::kCapsule;
  cap.radius = 0.05;
  cap.length = 0.3;
  const Matrix3d lying = Eigen::AngleAxisd(0.5 * 3.14159265358979323846, Vector3d::UnitX()).toRotationMatrix();
  for (double gap : {1e-7, -1e-7, 1e-4, -1e-4}) {
    const Posed Xb(lying, Vector3d(0.1, 0.2, 0.02 + 0.05 + gap));
    const SupportDistanceResult r = SupportDistance(box, Posed::Identity(), cap, Xb);
    EXPECT_NEAR(r.distance, gap, 1e-9) << "gap " << gap;
    EXPECT_LE(r.distance, gap + 1e-12) << "gap " << gap;
  }
}

}  // namespace
}  // namespace spingrasp
