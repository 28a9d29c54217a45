// Internal to planner/collision: the FCL path of the signed distance (DistanceMethod::kFcl: geometry
// objects, one call of fcl::distance with GST_LIBCCD and signed distance on, normal and failure
// handling). Not a public header: FCL types stay out of the planner's interface.
#pragma once

#include <memory>

#include <fcl/geometry/collision_geometry.h>

#include "planner/collision/shape_distance.h"

namespace spingrasp::internal {

/// An FCL geometry (Boxd or Capsuled) for a collision shape.
struct FclShape {
  CollisionShape shape;
  std::shared_ptr<const fcl::CollisionGeometry<double>> geometry;
};

FclShape MakeFclShape(const CollisionShape& shape);

/// The production path (DistanceMethod::kAuto): analytic capsule-capsule, box_distance.h otherwise.
ShapeDistance AnalyticShapeDistance(const CollisionShape& a, const Posed& X_OA, const CollisionShape& b,
                                    const Posed& X_OB);

/// Signed distance through FCL (conventions of shape_distance.h). `retries` (may be null) is
/// incremented when FCL needed the 1e-10 m nudge; throws std::runtime_error if that fails too.
ShapeDistance FclShapeDistance(const FclShape& a, const Posed& X_OA, const FclShape& b, const Posed& X_OB,
                               double tolerance, int* retries);

/// Outward unit normal of `shape` (frame at X_OS) at a point p_O on or near its surface; zero if
/// undefined (a capsule point on its core segment).
Vector3d OutwardNormal(const CollisionShape& shape, const Posed& X_OS, const Vector3d& p_O);

}  // namespace spingrasp::internal
