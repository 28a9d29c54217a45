// Signed distance by projections and support functions (support_distance.h).
#include "planner/validation/support_distance.h"

#include "planner/dynamics/angles.h"

#include <algorithm>
#include <cmath>

namespace spingrasp {
namespace {

constexpr double kGap = 1e-10;       // [m] the bounds' agreement that ends the separated case
constexpr int kMaxProjections = 20000;

// Closest point of the shape (frame at X) to p, in O.
Vector3d Project(const CollisionShape& s, const Posed& X, const Vector3d& p) {
  const Vector3d local = X.R.transpose() * (p - X.p);
  if (s.kind == CollisionShape::Kind::kBox) {
    const Vector3d h = 0.5 * s.box_size;
    return X.p + X.R * local.cwiseMax(-h).cwiseMin(h);
  }
  const Vector3d core(0.0, 0.0, std::clamp(local.z(), -0.5 * s.length, 0.5 * s.length));
  const Vector3d v = local - core;
  const double r = v.norm();
  return X.p + X.R * (r <= s.radius ? local : Vector3d(core + s.radius / r * v));
}

// max over the shape of n . x, n a unit vector in O.
double Support(const CollisionShape& s, const Posed& X, const Vector3d& n) {
  const Vector3d local = X.R.transpose() * n;
  if (s.kind == CollisionShape::Kind::kBox) return n.dot(X.p) + 0.5 * s.box_size.dot(local.cwiseAbs());
  return n.dot(X.p) + 0.5 * s.length * std::abs(local.z()) + s.radius;
}

// Separation of B from A along the unit direction n (positive: a plane normal to n separates them).
double Separation(const CollisionShape& a, const Posed& X_OA, const CollisionShape& b, const Posed& X_OB,
                  const Vector3d& n) {
  return -Support(a, X_OA, n) - Support(b, X_OB, -n);
}

// Alternating projections from the point pa of A: converges to a closest pair when the shapes are
// apart (an upper bound |pb - pa| from every pair, a lower bound from every direction). Every few
// steps the geometric trend of pa is extrapolated and the result projected back onto A (accepted only
// if it shortens the pair), which ends the slow zig-zag in a narrow wedge.
struct Projections {
  double upper = INFINITY, lower = -INFINITY;
  Vector3d n = Vector3d::UnitX();  // direction of the best lower bound
  bool common_point = false, converged = false;
  int iterations = 0;
};

Projections Alternate(const CollisionShape& a, const Posed& X_OA, const CollisionShape& b, const Posed& X_OB,
                      Vector3d pa, int max_iterations) {
  Projections r;
  Vector3d pb = Project(b, X_OB, pa);
  auto certify = [&](const Vector3d& d) {  // a lower bound from the direction d (not normalised)
    const double length = d.norm();
    if (!(length > 0.0)) return;
    const double g = Separation(a, X_OA, b, X_OB, d / length);
    if (g > r.lower) {
      r.lower = g;
      r.n = d / length;
    }
  };
  for (r.iterations = 0; r.iterations < max_iterations; ++r.iterations) {
    const Vector3d next = Project(a, X_OA, pb);
    certify(pb - next);  // A's outward normal at its projection
    const Vector3d step = next - pa;
    pa = next;
    pb = Project(b, X_OB, pa);
    const Vector3d d = pb - pa;
    const double upper = d.norm();
    if (upper < 1e-9) {  // a common point, to round-off: the depth (or a touch) from the directions
      r.common_point = true;
      r.upper = upper;
      return r;
    }
    r.upper = std::min(r.upper, upper);
    certify(d);  // B's outward normal at its projection
    if (r.upper - r.lower <= kGap) {
      r.converged = true;
      return r;
    }
    // Near a touch the pair crawls along the surfaces by steps of the order of the gap: every few
    // steps, try the trend at doubling lengths and keep the shortest pair it reaches.
    if (r.iterations % 4 == 3 && step.norm() > 0.0) {
      double best = upper;
      Vector3d best_a = pa, best_b = pb;
      for (double t = 2.0; t < 1e12; t *= 2.0) {
        const Vector3d ea = Project(a, X_OA, pa + t * step);
        const Vector3d eb = Project(b, X_OB, ea);
        const double length = (eb - ea).norm();
        if (!(length < best)) break;
        best = length;
        best_a = ea;
        best_b = eb;
      }
      pa = best_a;
      pb = best_b;
    }
  }
  return r;
}

// The largest separation over unit directions when the shapes overlap (minus the penetration depth).
// From the best of a sphere of directions u: B moved along u until clear of A, the closest pair of
// the moved shapes gives the outward normal of the Minkowski difference there, which is the next u
// (for a face of the difference it is that face's normal at once). Every u tried gives a lower bound.
double LargestSeparation(const CollisionShape& a, const Posed& X_OA, const CollisionShape& b, const Posed& X_OB,
                         int* evaluations) {
  auto g = [&](const Vector3d& n) {
    ++*evaluations;
    return Separation(a, X_OA, b, X_OB, n);
  };
  Vector3d best_n = Vector3d::UnitX();
  double best = -INFINITY;
  const Vector3d centres = X_OB.p - X_OA.p;
  if (centres.norm() > 0.0) {
    best_n = centres.normalized();
    best = g(best_n);
  }
  constexpr int kSphere = 400;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < kSphere; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / kSphere, r = std::sqrt(1.0 - z * z);
    const Vector3d n(r * std::cos(golden * i), r * std::sin(golden * i), z);
    const double v = g(n);
    if (v > best) {
      best = v;
      best_n = n;
    }
  }
  Vector3d u = best_n;
  for (int k = 0; k < 30; ++k) {
    const double clear = 1e-3 - g(u);  // moved by this along u, B is 1e-3 m clear of A along u
    const Posed X_moved(X_OB.R, X_OB.p + clear * u);
    const Projections p = Alternate(a, X_OA, b, X_moved, X_OA.p, 20000);
    *evaluations += p.iterations;
    if (p.common_point) break;
    const double v = g(p.n);
    if (v > best) {
      best = v;
      best_n = p.n;
    }
    if ((p.n - u).norm() < 1e-13) break;
    u = p.n;
  }
  return best;
}

}  // namespace

SupportDistanceResult SupportDistance(const CollisionShape& a, const Posed& X_OA, const CollisionShape& b,
                                      const Posed& X_OB) {
  SupportDistanceResult r;
  const Projections p = Alternate(a, X_OA, b, X_OB, X_OA.p, kMaxProjections);
  r.iterations = p.iterations;
  if (p.common_point) {
    r.overlapping = true;
    int evaluations = 0;
    r.distance = std::min(0.0, LargestSeparation(a, X_OA, b, X_OB, &evaluations));
    r.iterations += evaluations;
    return r;
  }
  if (p.converged) {
    r.distance = p.lower;
    return r;
  }
  // From B's side (the roles swapped, so its directions point from B to A).
  const Projections q = Alternate(b, X_OB, a, X_OA, X_OB.p, kMaxProjections);
  r.iterations += q.iterations;
  const double lower = q.common_point ? p.lower : std::max(p.lower, q.lower);
  const double upper = q.common_point ? p.upper : std::min(p.upper, q.upper);
  r.converged = upper - lower <= kGap;
  r.bound_gap = r.converged ? 0.0 : upper - lower;
  r.distance = lower;
  return r;
}

}  // namespace spingrasp
