// Signed distance between two convex collision shapes (boxes, capsules) at given poses in O, with
// witness points and a unit normal. The production path is closed-form: capsule-capsule by
// segment-segment closest points, pairs with a box by the separating-axis test (exact penetration
// depth) and closed-form separated distances (box_distance.h says why not fcl::distance). FCL's
// GJK/EPA (GST_LIBCCD, signed distance on) remains available as an independent cross-check.
//
// Convention for every result (A = first shape, B = second):
//   distance  d > 0 separated, d = 0 touching, d < 0 penetration depth (minimum translation);
//   p_Oa, p_Ob witness points on A and on B, in O. Separated: the closest points. Penetrating: the
//              point of A deepest inside B and the point of B deepest inside A;
//   nhat_AB_O  unit normal, the direction in which moving B (or -nhat moving A) increases d fastest:
//              separated it is (p_Ob - p_Oa) / |p_Ob - p_Oa| (from A towards B), penetrating
//              (p_Oa - p_Ob) / |...|. Always p_Ob - p_Oa = d nhat (to 1e-9 m where the points
//              nearly coincide), and for small motions of the witness points with their bodies
//              dd = nhat . (dp_Ob - dp_Oa).
//   (with n = -nhat the same rule reads dd = n . (da - db).)
// Where the witness points coincide (touching) the normal still comes from the geometry: the
// separating axis for pairs with a box, the segments' direction for capsule pairs (their common
// perpendicular when the core segments cross, signed towards B's centre). Where the witness points
// are not unique (parallel faces or segments) one pair of them is returned; d is not differentiable
// with respect to rotation there.
#pragma once

#include "planner/dynamics/spatial.h"
#include "planner/model/scenario.h"

namespace spingrasp {

struct ShapeDistance {
  double distance = 0.0;                  ///< signed distance [m]
  Vector3d p_Oa = Vector3d::Zero();       ///< witness point on A, in O [m]
  Vector3d p_Ob = Vector3d::Zero();       ///< witness point on B, in O [m]
  Vector3d nhat_AB_O = Vector3d::UnitZ(); ///< unit normal, see the file comment
};

enum class DistanceMethod {
  /// Closed forms (the production path): exact, never aborts.
  kAuto,
  /// fcl::distance (GST_LIBCCD, signed distance and nearest points on) on the true shapes: for
  /// cross-checks only. FCL 0.7.0 is wrong for aligned boxes (issue #508) and its EPA can fail an
  /// assertion and abort the process on shallow penetration of rounded shapes (seen for capsules).
  kFcl,
};

/// Closest points of segments [p0, p1] and [q0, q1] (either may be a point): fills s, t in [0, 1] with
/// closest points p0 + s (p1 - p0) and q0 + t (q1 - q0); returns their distance.
double SegmentSegmentClosestPoints(const Vector3d& p0, const Vector3d& p1, const Vector3d& q0, const Vector3d& q1,
                                   double* s, double* t);

/// Analytic signed distance of two capsules (radius, cylinder length along the local z axis of the
/// pose, centred at its origin), exact also under penetration: d = |segment distance| - r_a - r_b.
ShapeDistance CapsuleCapsuleDistance(double radius_a, double length_a, const Posed& X_OA, double radius_b,
                                     double length_b, const Posed& X_OB);

/// Signed distance of two shapes whose frames are at X_OA and X_OB. tolerance: FCL's GJK/EPA
/// termination tolerance [m] (kFcl only). Throws std::invalid_argument for a shape with non-positive
/// sizes; with kFcl, std::runtime_error if FCL throws at this configuration even after a 1e-10 m nudge.
ShapeDistance ComputeShapeDistance(const CollisionShape& a, const Posed& X_OA, const CollisionShape& b,
                                   const Posed& X_OB, DistanceMethod method = DistanceMethod::kAuto,
                                   double tolerance = 1e-9);

/// Throws std::invalid_argument naming `what` unless the shape's sizes are finite and positive
/// (box sides > 0, capsule radius > 0, capsule length >= 0).
void CheckCollisionShape(const CollisionShape& shape, const std::string& what);

}  // namespace spingrasp
