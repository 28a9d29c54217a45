// Tests of the pairwise signed distance: hand-computed separated, touching and penetrating
// configurations of box-box, box-capsule and capsule-capsule; the closed forms against FCL's GJK/EPA
// (an independent implementation) on random configurations; penetration depths against the
// support-function minimum over sampled directions; and the invariants every result must satisfy
// (unit normal, p_b - p_a = d n, witness points on the surfaces).
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "planner/collision/shape_distance.h"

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

Posed At(double x, double y, double z, const Matrix3d& R = Matrix3d::Identity()) { return Posed(R, Vector3d(x, y, z)); }

// Rotation taking the local z axis (a capsule's axis) onto y.
const Matrix3d kZToY = Eigen::AngleAxisd(-0.5 * kPi, Vector3d::UnitX()).toRotationMatrix();

Matrix3d RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

// Signed distance of point p from the surface of `s` at X (negative inside), computed directly.
double PointSurfaceDistance(const CollisionShape& s, const Posed& X, const Vector3d& p_O) {
  const Vector3d p = X.R.transpose() * (p_O - X.p);
  if (s.kind == CollisionShape::Kind::kCapsule) {
    const double h = 0.5 * s.length;
    return (p - Vector3d(0, 0, std::clamp(p.z(), -h, h))).norm() - s.radius;
  }
  const Vector3d q = p.cwiseAbs() - 0.5 * s.box_size;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

void ExpectInvariants(const ShapeDistance& r, const CollisionShape& a, const Posed& Xa, const CollisionShape& b,
                      const Posed& Xb, double tol) {
  EXPECT_NEAR(r.nhat_AB_O.norm(), 1.0, 1e-12);
  EXPECT_NEAR(r.nhat_AB_O.dot(r.p_Ob - r.p_Oa), r.distance, tol);
  EXPECT_NEAR(PointSurfaceDistance(a, Xa, r.p_Oa), 0.0, tol) << "witness a is not on A's surface";
  EXPECT_NEAR(PointSurfaceDistance(b, Xb, r.p_Ob), 0.0, tol) << "witness b is not on B's surface";
  if (r.distance > tol) {
    EXPECT_NEAR((r.p_Ob - r.p_Oa).norm(), r.distance, tol);
  }
}

TEST(ShapeDistance, BoxBoxSeparatedTouchingPenetrating) {
  const CollisionShape unit = Box(1, 1, 1);
  for (DistanceMethod m : {DistanceMethod::kAuto, DistanceMethod::kFcl}) {
    // Two unit boxes with centres 3 m apart on x: faces 2 m apart.
    ShapeDistance r = ComputeShapeDistance(unit, At(0, 0, 0), unit, At(3, 0.2, -0.1), m);
    EXPECT_NEAR(r.distance, 2.0, 1e-12);
    EXPECT_LT((r.nhat_AB_O - Vector3d::UnitX()).norm(), 1e-12);
    EXPECT_NEAR(r.p_Oa.x(), 0.5, 1e-12);
    EXPECT_NEAR(r.p_Ob.x(), 2.5, 1e-12);
    // Touching faces: witness points coincide, the normal comes from A's face.
    r = ComputeShapeDistance(unit, At(0, 0, 0), unit, At(1, 0.2, -0.1), m);
    EXPECT_NEAR(r.distance, 0.0, 1e-12);
    EXPECT_LT((r.nhat_AB_O - Vector3d::UnitX()).norm(), 1e-12);
    // Overlap of 0.2 m along x (the smallest direction: 0.8 and 0.9 on y and z).
    r = ComputeShapeDistance(unit, At(0, 0, 0), unit, At(0.8, 0.1, -0.1), m);
    EXPECT_NEAR(r.distance, -0.2, 1e-12);
    EXPECT_LT((r.nhat_AB_O - Vector3d::UnitX()).norm(), 1e-12);
    // Swapping the bodies keeps d and flips the normal.
    r = ComputeShapeDistance(unit, At(0.8, 0.1, -0.1), unit, At(0, 0, 0), m);
    EXPECT_NEAR(r.distance, -0.2, 1e-12);
    EXPECT_LT((r.nhat_AB_O + Vector3d::UnitX()).norm(), 1e-12);
    // B turned 45 deg about z: its edge reaches sqrt(2)/2 towards A.
    const Matrix3d Rz45 = Eigen::AngleAxisd(0.25 * kPi, Vector3d::UnitZ()).toRotationMatrix();
    r = ComputeShapeDistance(unit, At(0, 0, 0), unit, At(2, 0.1, 0.05, Rz45), m);
    EXPECT_NEAR(r.distance, 2.0 - 0.5 - std::sqrt(0.5), 1e-12);
  }
}

TEST(ShapeDistance, BoxCapsuleSeparatedTouchingPenetrating) {
  const CollisionShape box = Box(1, 1, 1);
  for (DistanceMethod m : {DistanceMethod::kAuto, DistanceMethod::kFcl}) {
    const double tol = m == DistanceMethod::kAuto ? 1e-12 : 1e-8;
    const CollisionShape cap = Capsule(0.2, 1.0);
    // Capsule along y, axis 1.2 m from the box centre: 1.2 - 0.5 - 0.2.
    ShapeDistance r = ComputeShapeDistance(box, At(0, 0, 0), cap, At(1.2, 0.1, 0.05, kZToY), m);
    EXPECT_NEAR(r.distance, 0.5, tol);
    EXPECT_LT((r.nhat_AB_O - Vector3d::UnitX()).norm(), 1e-6);
    // Touching the +x face.
    r = ComputeShapeDistance(box, At(0, 0, 0), cap, At(0.7, 0.1, 0.05, kZToY), m);
    EXPECT_NEAR(r.distance, 0.0, tol);
    EXPECT_LT((r.nhat_AB_O - Vector3d::UnitX()).norm(), 1e-6);
    // A 2 m capsule through the box, its axis at x = 0.3: it leaves fastest along +x, by
    // 0.5 - 0.3 + 0.2 = 0.4 (along z it would need 0.7, along -x 1.0).
    const CollisionShape rod = Capsule(0.2, 2.0);
    r = ComputeShapeDistance(box, At(0, 0, 0), rod, At(0.3, 0.0, 0.0, kZToY), m);
    EXPECT_NEAR(r.distance, -0.4, tol);
    EXPECT_LT((r.nhat_AB_O - Vector3d::UnitX()).norm(), 1e-6);
    EXPECT_NEAR(r.p_Oa.x(), 0.5, 1e-6);
    EXPECT_NEAR(r.p_Ob.x(), 0.1, 1e-6);
    // The same with the capsule first: the normal flips.
    r = ComputeShapeDistance(rod, At(0.3, 0.0, 0.0, kZToY), box, At(0, 0, 0), m);
    EXPECT_NEAR(r.distance, -0.4, tol);
    EXPECT_LT((r.nhat_AB_O + Vector3d::UnitX()).norm(), 1e-6);
    // A small capsule wholly inside a 2 m box: 1 - 0.3 + 0.1 = 0.8 to get out along +x.
    r = ComputeShapeDistance(Box(2, 2, 2), At(0, 0, 0), Capsule(0.1, 0.4), At(0.3, 0.0, 0.1), m);
    EXPECT_NEAR(r.distance, -0.8, tol);
    EXPECT_LT((r.nhat_AB_O - Vector3d::UnitX()).norm(), 1e-6);
  }
}

TEST(ShapeDistance, CapsuleCapsuleKnownConfigurations) {
  // Parallel, 1 m apart: 1 - 0.2 - 0.3.
  ShapeDistance r = CapsuleCapsuleDistance(0.2, 1.0, At(0, 0, 0), 0.3, 0.6, At(1, 0, 0.1));
  EXPECT_NEAR(r.distance, 0.5, 1e-15);
  EXPECT_LT((r.nhat_AB_O - Vector3d::UnitX()).norm(), 1e-15);
  // End to end on z: 2 - 0.5 - 0.5 - 0.3 - 0.3.
  r = CapsuleCapsuleDistance(0.3, 1.0, At(0, 0, 0), 0.3, 1.0, At(0, 0, 2));
  EXPECT_NEAR(r.distance, 0.4, 1e-15);
  EXPECT_LT((r.nhat_AB_O - Vector3d::UnitZ()).norm(), 1e-15);
  // Touching: end-to-end at zero gap, the normal stays defined by the segments.
  r = CapsuleCapsuleDistance(0.3, 1.0, At(0, 0, 0), 0.3, 1.0, At(0, 0, 1.6));
  EXPECT_NEAR(r.distance, 0.0, 1e-15);
  EXPECT_LT((r.nhat_AB_O - Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_LT((r.p_Oa - r.p_Ob).norm(), 1e-15);
  // Crossing at right angles with axes 0.4 m apart: 0.4 - 0.25 - 0.25.
  r = CapsuleCapsuleDistance(0.25, 2.0, At(0, 0, 0), 0.25, 2.0, At(0.4, 0, 0, kZToY));
  EXPECT_NEAR(r.distance, -0.1, 1e-15);
  EXPECT_LT((r.nhat_AB_O - Vector3d::UnitX()).norm(), 1e-15);
  // Axes intersecting: depth r_a + r_b, normal along the common perpendicular, signed towards B.
  r = CapsuleCapsuleDistance(0.25, 2.0, At(0, 0, 0), 0.15, 2.0, At(0, 0, 0.2, kZToY));
  EXPECT_NEAR(r.distance, -0.4, 1e-15);
  EXPECT_NEAR(std::abs(r.nhat_AB_O.x()), 1.0, 1e-15);
  EXPECT_NEAR(r.nhat_AB_O.dot(r.p_Ob - r.p_Oa), r.distance, 1e-15);
  // Zero-length capsules are spheres.
  r = CapsuleCapsuleDistance(0.5, 0.0, At(0, 0, 0), 0.25, 0.0, At(1, 1, 1));
  EXPECT_NEAR(r.distance, std::sqrt(3.0) - 0.75, 1e-15);
}

// FCL's EPA can abort the process on shallow penetration of rounded shapes (an assertion in
// gjk_libccd-inl.h), so FCL is asked about capsules only where they are clearly apart; penetration is
// checked against the support-function minimum below instead.
TEST(ShapeDistance, AnalyticCapsulesAgreeWithFclWhereSeparated) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> pos(-0.8, 0.8), radius(0.05, 0.3), length(0.0, 1.0);
  int compared = 0;
  for (int i = 0; i < 300; ++i) {
    const CollisionShape a = Capsule(radius(rng), length(rng)), b = Capsule(radius(rng), length(rng));
    const Posed Xa(RandomRotation(rng), Vector3d(pos(rng), pos(rng), pos(rng)));
    const Posed Xb(RandomRotation(rng), Vector3d(pos(rng), pos(rng), pos(rng)));
    const ShapeDistance analytic = ComputeShapeDistance(a, Xa, b, Xb, DistanceMethod::kAuto);
    ExpectInvariants(analytic, a, Xa, b, Xb, 1e-12);
    if (analytic.distance < 1e-3) continue;
    const ShapeDistance fcl = ComputeShapeDistance(a, Xa, b, Xb, DistanceMethod::kFcl);
    EXPECT_NEAR(analytic.distance, fcl.distance, 1e-6) << "configuration " << i;
    EXPECT_LT((analytic.p_Oa - fcl.p_Oa).norm(), 1e-4) << "configuration " << i;
    ExpectInvariants(fcl, a, Xa, b, Xb, 1e-6);
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

TEST(ShapeDistance, BoxPairsAgreeWithFclOnRandomConfigurations) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> pos(-0.9, 0.9), size(0.1, 1.0), radius(0.05, 0.3), length(0.0, 1.0);
  int penetrating = 0, compared = 0;
  for (int i = 0; i < 400; ++i) {
    const bool capsule = i % 2;
    const CollisionShape a = Box(size(rng), size(rng), size(rng));
    const CollisionShape b = capsule ? Capsule(radius(rng), length(rng)) : Box(size(rng), size(rng), size(rng));
    const Posed Xa(RandomRotation(rng), Vector3d(pos(rng), pos(rng), pos(rng)));
    const Posed Xb(RandomRotation(rng), Vector3d(pos(rng), pos(rng), pos(rng)));
    const ShapeDistance analytic = ComputeShapeDistance(a, Xa, b, Xb, DistanceMethod::kAuto);
    ExpectInvariants(analytic, a, Xa, b, Xb, 1e-12);
    const ShapeDistance swapped = ComputeShapeDistance(b, Xb, a, Xa, DistanceMethod::kAuto);
    EXPECT_NEAR(swapped.distance, analytic.distance, 1e-12);
    penetrating += analytic.distance < 0.0 ? 1 : 0;
    if (capsule && analytic.distance < 1e-3) continue;  // see above
    const ShapeDistance fcl = ComputeShapeDistance(a, Xa, b, Xb, DistanceMethod::kFcl);
    EXPECT_NEAR(analytic.distance, fcl.distance, 1e-6) << "configuration " << i;
    ExpectInvariants(fcl, a, Xa, b, Xb, 1e-6);
    ++compared;
  }
  EXPECT_GT(penetrating, 40);
  EXPECT_GT(compared, 250);
}

// Support function of a shape along unit n: max over the shape of n.x.
double Support(const CollisionShape& s, const Posed& X, const Vector3d& n) {
  const Vector3d m = X.R.transpose() * n;
  if (s.kind == CollisionShape::Kind::kBox) return n.dot(X.p) + 0.5 * s.box_size.dot(m.cwiseAbs());
  return n.dot(X.p) + 0.5 * s.length * std::abs(m.z()) + s.radius;
}

TEST(ShapeDistance, PenetrationDepthIsTheLeastOverlapOverAllDirections) {
  // For overlapping convex A and B the depth is min over unit n of h_A(n) + h_B(-n) (the Minkowski
  // difference's support function): no sampled direction may beat ours, and ours attains it.
  std::mt19937 rng(27);
  std::uniform_real_distribution<double> pos(-0.4, 0.4), size(0.2, 1.0), radius(0.05, 0.3), length(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Vector3d> directions;
  for (int k = 0; k < 20000; ++k) directions.push_back(Vector3d(g(rng), g(rng), g(rng)).normalized());
  int tested = 0;
  for (int i = 0; i < 60; ++i) {
    const CollisionShape a = Box(size(rng), size(rng), size(rng));
    const CollisionShape b = i % 2 ? Capsule(radius(rng), length(rng)) : Box(size(rng), size(rng), size(rng));
    const Posed Xa(RandomRotation(rng), Vector3d(pos(rng), pos(rng), pos(rng)));
    const Posed Xb(RandomRotation(rng), Vector3d(pos(rng), pos(rng), pos(rng)));
    const ShapeDistance r = ComputeShapeDistance(a, Xa, b, Xb);
    if (r.distance >= 0.0) continue;
    ++tested;
    const double depth = -r.distance;
    auto overlap = [&](const Vector3d& n) { return Support(a, Xa, n) + Support(b, Xb, -n); };
    EXPECT_NEAR(overlap(r.nhat_AB_O), depth, 1e-12);
    double sampled = INFINITY;
    for (const Vector3d& n : directions) sampled = std::min(sampled, overlap(n));
    EXPECT_GE(sampled, depth - 1e-12) << "configuration " << i;
    EXPECT_LE(sampled, depth + 0.05) << "configuration " << i;
  }
  EXPECT_GT(tested, 30);
}

TEST(ShapeDistance, AlignedBoxesAreExact) {
  // FCL 0.7.0 gets this wrong (issue #508: 3.162 instead of 3); the closed forms do not.
  for (int axis = 0; axis < 3; ++axis) {
    Vector3d p = Vector3d::Zero();
    p(axis) = 4.0;
    const ShapeDistance r = ComputeShapeDistance(Box(1, 1, 1), At(0, 0, 0), Box(1, 1, 1), Posed(Matrix3d::Identity(), p));
    EXPECT_NEAR(r.distance, 3.0, 1e-15) << "axis " << axis;
    EXPECT_NEAR(r.nhat_AB_O(axis), 1.0, 1e-15);
  }
}

TEST(ShapeDistance, SegmentClosestPointsAgreeWithDenseSampling) {
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    const Vector3d p0(u(rng), u(rng), u(rng)), p1(u(rng), u(rng), u(rng));
    const Vector3d q0(u(rng), u(rng), u(rng));
    // Every fifth pair parallel, to exercise that branch.
    const Vector3d q1 = i % 5 ? Vector3d(u(rng), u(rng), u(rng)) : Vector3d(q0 + 0.7 * (p1 - p0));
    double s = 0, t = 0;
    const double d = SegmentSegmentClosestPoints(p0, p1, q0, q1, &s, &t);
    double best = 1e9;
    const int n = 400;
    for (int a = 0; a <= n; ++a)
      for (int b = 0; b <= n; ++b)
        best = std::min(best, ((p0 + (a / double(n)) * (p1 - p0)) - (q0 + (b / double(n)) * (q1 - q0))).norm());
    EXPECT_LE(d, best + 1e-12);
    EXPECT_GT(d, best - 1e-2);  // the grid's own resolution
    EXPECT_NEAR(((p0 + s * (p1 - p0)) - (q0 + t * (q1 - q0))).norm(), d, 1e-15);
  }
}

TEST(ShapeDistance, BadShapesAreRejected) {
  EXPECT_THROW(ComputeShapeDistance(Capsule(0.0, 1.0), At(0, 0, 0), Box(1, 1, 1), At(2, 0, 0)), std::invalid_argument);
  EXPECT_THROW(ComputeShapeDistance(Box(1, -1, 1), At(0, 0, 0), Box(1, 1, 1), At(2, 0, 0)), std::invalid_argument);
  EXPECT_THROW(ComputeShapeDistance(Capsule(0.1, -0.5), At(0, 0, 0), Box(1, 1, 1), At(2, 0, 0)), std::invalid_argument);
}

}  // namespace
}  // namespace spingrasp
