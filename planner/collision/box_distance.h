// Exact signed distance for pairs with a box, without GJK/EPA: the separating-axis test gives the
// penetration depth of two convex polytopes exactly (the minimum overlap over the face normals of
// both and the cross products of their edge directions), and separated distances come from closed
// forms (box-segment: piecewise quadratic in the segment parameter; box-box: the least of the
// vertex-box and edge-edge distances). Used instead of fcl::distance on the production path because
// FCL 0.7.0 returns wrong box-box distances for aligned boxes (FCL issue #508, reproduced here:
// offset 4 m along y gives 3.162 instead of 3) and its EPA can fail an assertion and abort the process
// (issues #578, #322). Conventions of shape_distance.h.
#pragma once

#include "planner/collision/shape_distance.h"

namespace spingrasp::internal {

/// A box with half extents `half` along the columns of R, centred at `center` (O coordinates). Zero
/// half extents are allowed: (0, 0, h) is a segment along R's z axis, (0, 0, 0) a point.
struct OrientedBox {
  Vector3d center = Vector3d::Zero();
  Matrix3d R = Matrix3d::Identity();
  Vector3d half = Vector3d::Zero();
};

/// The core polytope of a shape at pose X: the box itself, or a capsule's segment (its radius is
/// added back by the caller).
OrientedBox CorePolytope(const CollisionShape& shape, const Posed& X);

/// Signed distance of two oriented boxes (either may be degenerate, but not both segments or points:
/// use the segment code for those).
ShapeDistance OrientedBoxDistance(const OrientedBox& a, const OrientedBox& b);

}  // namespace spingrasp::internal
