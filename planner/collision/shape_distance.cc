// Signed distance between boxes and capsules: closed forms (capsule pairs here, pairs with a box in
// box_distance.cc) and the FCL GJK/EPA cross-check path. Conventions in shape_distance.h.
#include "planner/collision/shape_distance.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/narrowphase/distance.h>

#include "planner/collision/box_distance.h"
#include "planner/collision/fcl_distance_internal.h"

namespace spingrasp {
namespace {

// Witness points closer than this give no usable direction; the normal then comes from geometry.
constexpr double kCoincident = 1e-9;

double Clamp01(double x) { return std::min(1.0, std::max(0.0, x)); }

std::string Describe(const CollisionShape& s, const Posed& X) {
  std::ostringstream out;
  if (s.kind == CollisionShape::Kind::kBox)
    out << "box " << s.box_size.transpose();
  else
    out << "capsule r " << s.radius << " length " << s.length;
  out << " at p " << X.p.transpose() << " q " << RotationToQuat(X.R).transpose();
  return out.str();
}

fcl::Transform3d ToFcl(const Posed& X) {
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear() = X.R;
  tf.translation() = X.p;
  return tf;
}

// The normal where the witness points (nearly) coincide: A's outward normal at a, else B's inward
// normal at b, else the direction between the frame origins.
Vector3d GeometricNormal(const CollisionShape& sa, const Posed& X_OA, const Vector3d& a, const CollisionShape& sb,
                         const Posed& X_OB, const Vector3d& b) {
  Vector3d n = internal::OutwardNormal(sa, X_OA, a);
  if (n.squaredNorm() > 0.0) return n;
  n = -internal::OutwardNormal(sb, X_OB, b);
  if (n.squaredNorm() > 0.0) return n;
  const Vector3d c = X_OB.p - X_OA.p;
  return c.norm() > 1e-12 ? Vector3d(c.normalized()) : Vector3d(Vector3d::UnitZ());
}

// One fcl::distance call; false if FCL threw or returned an inconsistent result (EPA failures come
// back as d = -1 with zero witness points).
bool TryFcl(const internal::FclShape& a, const Posed& X_OA, const internal::FclShape& b, const Posed& X_OB,
            double tolerance, double* d, Vector3d* pa, Vector3d* pb, std::string* why) {
  fcl::DistanceRequestd request;
  request.enable_nearest_points = true;
  request.enable_signed_distance = true;
  request.gjk_solver_type = fcl::GST_LIBCCD;  // FCL 0.7: GST_INDEP with signed distance aborts
  request.distance_tolerance = tolerance;
  fcl::DistanceResultd result;  // fresh per query: FCL keeps the minimum over calls
  try {
    fcl::distance(a.geometry.get(), ToFcl(X_OA), b.geometry.get(), ToFcl(X_OB), request, result);
  } catch (const std::exception& e) {
    *why = e.what();
    return false;
  }
  *d = result.min_distance;
  *pa = result.nearest_points[0];
  *pb = result.nearest_points[1];
  const double gap = (*pb - *pa).norm();
  if (!std::isfinite(*d) || !pa->allFinite() || !pb->allFinite() ||
      std::abs(gap - std::abs(*d)) > 1e-6 * (1.0 + std::abs(*d))) {
    std::ostringstream msg;
    msg << "inconsistent result d = " << *d << " with |p_b - p_a| = " << gap;
    *why = msg.str();
    return false;
  }
  return true;
}

}  // namespace

void CheckCollisionShape(const CollisionShape& s, const std::string& what) {
  if (s.kind == CollisionShape::Kind::kBox) {
    if (s.box_size.allFinite() && s.box_size.minCoeff() > 0.0) return;
    std::ostringstream msg;
    msg << what << ": box sides must be positive and finite, got (" << s.box_size.transpose() << ") m";
    throw std::invalid_argument(msg.str());
  }
  if (std::isfinite(s.radius) && s.radius > 0.0 && std::isfinite(s.length) && s.length >= 0.0) return;
  std::ostringstream msg;
  msg << what << ": capsule needs radius > 0 and length >= 0, got radius " << s.radius << " m, length " << s.length
      << " m";
  throw std::invalid_argument(msg.str());
}

double SegmentSegmentClosestPoints(const Vector3d& p0, const Vector3d& p1, const Vector3d& q0, const Vector3d& q1,
                                   double* s_out, double* t_out) {
  // Ericson, Real-Time Collision Detection, 5.1.9, with a relative test for parallel segments.
  constexpr double kTiny = 1e-24;  // squared length [m^2] below which a segment is a point
  const Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= kTiny && e <= kTiny) {
    s = t = 0.0;
  } else if (a <= kTiny) {
    t = Clamp01(f / e);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = Clamp01(-c / a);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > 1e-14 * a * e ? Clamp01((b * f - c * e) / denom) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = Clamp01(-c / a);
      } else if (t > 1.0) {
        t = 1.0;
        s = Clamp01((b - c) / a);
      }
    }
  }
  *s_out = s;
  *t_out = t;
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

ShapeDistance CapsuleCapsuleDistance(double radius_a, double length_a, const Posed& X_OA, double radius_b,
                                     double length_b, const Posed& X_OB) {
  const Vector3d ha = 0.5 * length_a * X_OA.R.col(2), hb = 0.5 * length_b * X_OB.R.col(2);
  const Vector3d a0 = X_OA.p - ha, a1 = X_OA.p + ha, b0 = X_OB.p - hb, b1 = X_OB.p + hb;
  double s = 0.0, t = 0.0;
  const double core = SegmentSegmentClosestPoints(a0, a1, b0, b1, &s, &t);
  const Vector3d ca = a0 + s * (a1 - a0), cb = b0 + t * (b1 - b0);
  Vector3d n;
  if (core > 1e-12) {
    n = (cb - ca) / core;
  } else {
    // The core segments cross: any direction perpendicular to both separates equally fast. Take
    // their common perpendicular (or, if parallel, the perpendicular nearest to z), signed towards B.
    n = X_OA.R.col(2).cross(X_OB.R.col(2));
    if (n.norm() < 1e-9) {
      const Vector3d u = X_OA.R.col(2);
      n = Vector3d::UnitZ() - u.z() * u;
      if (n.norm() < 1e-9) n = Vector3d::UnitX() - u.x() * u;
    }
    n.normalize();
    if (n.dot(X_OB.p - X_OA.p) < 0.0) n = -n;
  }
  ShapeDistance out;
  out.distance = core - radius_a - radius_b;
  out.p_Oa = ca + radius_a * n;
  out.p_Ob = cb - radius_b * n;
  out.nhat_AB_O = n;
  return out;
}

ShapeDistance ComputeShapeDistance(const CollisionShape& a, const Posed& X_OA, const CollisionShape& b,
                                   const Posed& X_OB, DistanceMethod method, double tolerance) {
  CheckCollisionShape(a, "shape A");
  CheckCollisionShape(b, "shape B");
  if (method == DistanceMethod::kFcl)
    return internal::FclShapeDistance(internal::MakeFclShape(a), X_OA, internal::MakeFclShape(b), X_OB, tolerance,
                                      nullptr);
  return internal::AnalyticShapeDistance(a, X_OA, b, X_OB);
}

namespace internal {

ShapeDistance AnalyticShapeDistance(const CollisionShape& a, const Posed& X_OA, const CollisionShape& b,
                                    const Posed& X_OB) {
  using Kind = CollisionShape::Kind;
  if (a.kind == Kind::kCapsule && b.kind == Kind::kCapsule)
    return CapsuleCapsuleDistance(a.radius, a.length, X_OA, b.radius, b.length, X_OB);
  // A capsule is its core segment grown by its radius: the distance drops by the radius, exactly,
  // penetrating or not, along the same normal.
  ShapeDistance out = OrientedBoxDistance(CorePolytope(a, X_OA), CorePolytope(b, X_OB));
  const double ra = a.kind == Kind::kCapsule ? a.radius : 0.0;
  const double rb = b.kind == Kind::kCapsule ? b.radius : 0.0;
  out.distance -= ra + rb;
  out.p_Oa += ra * out.nhat_AB_O;
  out.p_Ob -= rb * out.nhat_AB_O;
  return out;
}

FclShape MakeFclShape(const CollisionShape& shape) {
  FclShape out;
  out.shape = shape;
  if (shape.kind == CollisionShape::Kind::kBox)
    out.geometry = std::make_shared<fcl::Boxd>(shape.box_size);  // full side lengths
  else
    out.geometry = std::make_shared<fcl::Capsuled>(shape.radius, shape.length);  // lz: cylinder length only
  return out;
}

Vector3d OutwardNormal(const CollisionShape& shape, const Posed& X_OS, const Vector3d& p_O) {
  const Vector3d p = X_OS.R.transpose() * (p_O - X_OS.p);
  if (shape.kind == CollisionShape::Kind::kBox) {
    Eigen::Index k = 0;
    p.cwiseQuotient(0.5 * shape.box_size).cwiseAbs().maxCoeff(&k);
    return p(k) < 0.0 ? Vector3d(-X_OS.R.col(k)) : Vector3d(X_OS.R.col(k));
  }
  const double h = 0.5 * shape.length;
  const Vector3d radial = p - Vector3d(0.0, 0.0, std::min(h, std::max(-h, p.z())));
  if (radial.norm() < 1e-12) return Vector3d::Zero();
  return X_OS.R * radial.normalized();
}

ShapeDistance FclShapeDistance(const FclShape& a, const Posed& X_OA, const FclShape& b, const Posed& X_OB,
                               double tolerance, int* retries) {
  double d = 0.0;
  Vector3d pa, pb;
  std::string why;
  if (!TryFcl(a, X_OA, b, X_OB, tolerance, &d, &pa, &pb, &why)) {
    // Degenerate contacts (exactly touching faces, coplanar features) can make EPA fail; a nudge of
    // B far below every tolerance of the problem moves the configuration off the degeneracy.
    const Vector3d nudge = 1e-10 * Vector3d(1.0, 2.0, 3.0).normalized();
    const Posed X_nudged(X_OB.R, X_OB.p + nudge);
    std::string why2;
    if (!TryFcl(a, X_OA, b, X_nudged, tolerance, &d, &pa, &pb, &why2))
      throw std::runtime_error("FCL signed distance failed between " + Describe(a.shape, X_OA) + " and " +
                               Describe(b.shape, X_OB) + ": " + why + "; after a 1e-10 m nudge: " + why2);
    pb -= nudge;
    if (retries) ++*retries;
  }
  // d = nhat . (pb - pa) holds for both signs with this normal.
  const Vector3d gap = pb - pa;
  const double gap_norm = gap.norm();
  const Vector3d n = gap_norm > kCoincident ? Vector3d((d >= 0.0 ? 1.0 : -1.0) * gap / gap_norm)
                                      : GeometricNormal(a.shape, X_OA, pa, b.shape, X_OB, pb);
  ShapeDistance out;
  out.distance = d;
  out.p_Oa = pa;
  out.p_Ob = pb;
  out.nhat_AB_O = n;
  return out;
}

}  // namespace internal
}  // namespace spingrasp
