// Signed distance of two convex shapes (boxes, capsules) for the independent re-check, from nothing
// but each shape's projection (closest point) and support function:
//  - separated: alternating projections a -> P_B(a) -> P_A(.) converge to a closest pair (the
//    distance |a - b| from above), and every direction n = (b - a) / |b - a| certifies the
//    separation -h_A(n) - h_B(-n) from below; the iteration stops when the two meet (1e-10 m) and
//    reports the certified lower bound (when the pair crawls without meeting, the iteration is run
//    again from B's side and the better bounds kept);
//  - overlapping (a common point found): the penetration depth is the least overlap
//    h_A(n) + h_B(-n) over unit directions, searched over a sphere of directions and refined by a
//    shrinking pattern search; every direction tried gives a value at or below the true signed
//    distance, so the answer never flatters the plan.
// The planner's own distances (planner/collision) are closed forms: segment closest points and the
// separating-axis test. Nothing is shared but the shapes.
#pragma once

#include "planner/dynamics/spatial.h"
#include "planner/model/scenario.h"

namespace spingrasp {

struct SupportDistanceResult {
  double distance = 0.0;   ///< signed distance [m]; at or below the true one
  bool overlapping = false;
  bool converged = true;   ///< separated case: upper and lower bound met within 1e-10 m
  double bound_gap = 0.0;  ///< separated case: upper minus lower bound when they did not meet [m]
  int iterations = 0;
};

SupportDistanceResult SupportDistance(const CollisionShape& a, const Posed& X_OA, const CollisionShape& b,
                                      const Posed& X_OB);

}  // namespace spingrasp
