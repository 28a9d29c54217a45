// Separating-axis penetration depth and closed-form separated distances for boxes and segments
// (see box_distance.h for why these replace fcl::distance on the production path).
#include "planner/collision/box_distance.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

namespace spingrasp::internal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

int NumExtents(const OrientedBox& b) {
  return (b.half.array() > 0.0).count();
}

// Support radius of b along unit n: max over b of n.(x - center).
double Radius(const OrientedBox& b, const Vector3d& n) {
  return b.half.dot((b.R.transpose() * n).cwiseAbs());
}

// The centre of b's support feature in direction n (a vertex, or the midpoint of an edge or face when
// n is perpendicular to some axes). Axis `free_axis` (if >= 0) is left at the centre.
Vector3d Support(const OrientedBox& b, const Vector3d& n, int free_axis = -1) {
  Vector3d p = b.center;
  for (int k = 0; k < 3; ++k) {
    if (k == free_axis || b.half(k) == 0.0) continue;
    const double c = n.dot(b.R.col(k));
    if (std::abs(c) > 1e-12) p += (c > 0.0 ? b.half(k) : -b.half(k)) * b.R.col(k);
  }
  return p;
}

// The least-overlap axis of the separating-axis test. overlap > 0: penetration depth; overlap < 0:
// a lower bound on the separation. n points from a towards b.
struct Sat {
  double overlap = kInf;
  Vector3d n = Vector3d::UnitZ();
  enum class Kind { kFaceA, kFaceB, kEdges } kind = Kind::kFaceA;
  int i = -1, j = -1;  // face axis, or the edge axes of a and b
};

Sat SeparatingAxisTest(const OrientedBox& a, const OrientedBox& b) {
  const Vector3d c = b.center - a.center;
  Sat best;
  auto consider = [&](Vector3d n, Sat::Kind kind, int i, int j) {
    double s = n.dot(c);
    if (s < 0.0) {
      n = -n;
      s = -s;
    }
    const double overlap = Radius(a, n) + Radius(b, n) - s;
    if (overlap < best.overlap) best = Sat{overlap, n, kind, i, j};
  };
  // A face axis needs extent on both other axes: boxes have three, segments and points none.
  auto has_face = [](const OrientedBox& x, int k) { return x.half((k + 1) % 3) > 0.0 && x.half((k + 2) % 3) > 0.0; };
  for (int k = 0; k < 3; ++k)
    if (has_face(a, k)) consider(a.R.col(k), Sat::Kind::kFaceA, k, -1);
  for (int k = 0; k < 3; ++k)
    if (has_face(b, k)) consider(b.R.col(k), Sat::Kind::kFaceB, k, -1);
  for (int i = 0; i < 3; ++i) {
    if (a.half(i) == 0.0) continue;
    for (int j = 0; j < 3; ++j) {
      if (b.half(j) == 0.0) continue;
      const Vector3d n = a.R.col(i).cross(b.R.col(j));
      const double len = n.norm();
      // Nearly parallel edges: the direction would be noise; the face axes bound that case to ~1e-8 m.
      if (len > 1e-8) consider(n / len, Sat::Kind::kEdges, i, j);
    }
  }
  return best;
}

// Witness points for the separating-axis result, with d = -overlap and p_b - p_a = d n.
ShapeDistance SatWitness(const OrientedBox& a, const OrientedBox& b, const Sat& sat) {
  ShapeDistance out;
  out.distance = -sat.overlap;
  out.nhat_AB_O = sat.n;
  const Vector3d& n = sat.n;
  const double d = out.distance;
  switch (sat.kind) {
    case Sat::Kind::kFaceA:
      out.p_Ob = Support(b, -n);
      out.p_Oa = out.p_Ob - d * n;
      break;
    case Sat::Kind::kFaceB:
      out.p_Oa = Support(a, n);
      out.p_Ob = out.p_Oa + d * n;
      break;
    case Sat::Kind::kEdges: {
      const Vector3d ma = Support(a, n, sat.i), mb = Support(b, -n, sat.j);
      const Vector3d ea = a.half(sat.i) * a.R.col(sat.i), eb = b.half(sat.j) * b.R.col(sat.j);
      double s = 0.0, t = 0.0;
      SegmentSegmentClosestPoints(ma - ea, ma + ea, mb - eb, mb + eb, &s, &t);
      const Vector3d m = 0.5 * ((ma - ea + 2.0 * s * ea) + (mb - eb + 2.0 * t * eb));
      out.p_Oa = m - 0.5 * d * n;
      out.p_Ob = m + 0.5 * d * n;
      break;
    }
  }
  return out;
}

// Closest point of box b to p.
Vector3d ClosestPointOnBox(const OrientedBox& b, const Vector3d& p) {
  const Vector3d local = b.R.transpose() * (p - b.center);
  return b.center + b.R * local.cwiseMax(-b.half).cwiseMin(b.half);
}

// Distance from a full box to the segment [p0, p1]: the squared distance is convex and piecewise
// quadratic in the segment parameter, with pieces split where the segment crosses a slab plane.
// Returns the distance and the closest points on the box and on the segment.
double BoxSegmentDistance(const OrientedBox& box, const Vector3d& p0_O, const Vector3d& p1_O, Vector3d* on_box,
                          Vector3d* on_segment) {
  const Vector3d p0 = box.R.transpose() * (p0_O - box.center);
  const Vector3d dp = box.R.transpose() * (p1_O - p0_O);
  std::array<double, 8> cuts;
  int n_cuts = 0;
  cuts[n_cuts++] = 0.0;
  cuts[n_cuts++] = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (dp(k) == 0.0) continue;
    for (double plane : {-box.half(k), box.half(k)}) {
      const double t = (plane - p0(k)) / dp(k);
      if (t > 0.0 && t < 1.0) cuts[n_cuts++] = t;
    }
  }
  for (int i = 1; i < n_cuts; ++i)  // insertion sort of at most 8 values
    for (int j = i; j > 0 && cuts[j] < cuts[j - 1]; --j) std::swap(cuts[j], cuts[j - 1]);
  auto dist2 = [&](double t) {
    const Vector3d p = p0 + t * dp;
    return (p - p.cwiseMax(-box.half).cwiseMin(box.half)).squaredNorm();
  };
  double best_t = 0.0, best = dist2(0.0);
  for (int c = 0; c + 1 < n_cuts; ++c) {
    const double t0 = cuts[c], t1 = cuts[c + 1];
    if (!(t1 > t0)) continue;
    // Inside the piece each axis is below, inside or above its slab: dist2 = A t^2 + B t + C.
    const Vector3d pm = p0 + 0.5 * (t0 + t1) * dp;
    double A = 0.0, B = 0.0;
    for (int k = 0; k < 3; ++k) {
      double offset;
      if (pm(k) < -box.half(k))
        offset = p0(k) + box.half(k);
      else if (pm(k) > box.half(k))
        offset = p0(k) - box.half(k);
      else
        continue;
      A += dp(k) * dp(k);
      B += 2.0 * dp(k) * offset;
    }
    const double t = A > 0.0 ? std::min(t1, std::max(t0, -B / (2.0 * A))) : t1;
    for (double candidate : {t, t1}) {
      const double v = dist2(candidate);
      if (v < best) {
        best = v;
        best_t = candidate;
      }
    }
  }
  *on_segment = p0_O + best_t * (p1_O - p0_O);
  *on_box = ClosestPointOnBox(box, *on_segment);
  return std::sqrt(best);
}

// Distance between two separated full boxes. The closest pair involves a vertex of one box (its
// distance to the other box) or the interiors of an edge of each; in the latter case the direction w
// between the points is perpendicular to both edges and lies in the normal cone of A's edge (and -w
// in B's), which picks one edge per axis of each box and sign of w. Near-parallel axis pairs, where
// that direction is ill-defined, try all 16 edge pairs.
double BoxBoxSeparatedDistance(const OrientedBox& a, const OrientedBox& b, Vector3d* pa, Vector3d* pb) {
  double best = kInf;
  for (int v = 0; v < 8; ++v) {
    const Vector3d s((v & 1) ? 1.0 : -1.0, (v & 2) ? 1.0 : -1.0, (v & 4) ? 1.0 : -1.0);
    const Vector3d va = a.center + a.R * s.cwiseProduct(a.half);
    const Vector3d on_b = ClosestPointOnBox(b, va);
    const double d = (on_b - va).norm();
    if (d < best) {
      best = d;
      *pa = va;
      *pb = on_b;
    }
    const Vector3d vb = b.center + b.R * s.cwiseProduct(b.half);
    const Vector3d on_a = ClosestPointOnBox(a, vb);
    const double e = (on_a - vb).norm();
    if (e < best) {
      best = e;
      *pa = on_a;
      *pb = vb;
    }
  }
  // Edge of box x along axis k whose other two coordinates have signs (s1, s2), as endpoints.
  auto edge = [](const OrientedBox& x, int k, double s1, double s2, Vector3d* e0, Vector3d* e1) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const Vector3d mid = x.center + s1 * x.half(i) * x.R.col(i) + s2 * x.half(j) * x.R.col(j);
    *e0 = mid - x.half(k) * x.R.col(k);
    *e1 = mid + x.half(k) * x.R.col(k);
  };
  auto try_edges = [&](int ka, double sa1, double sa2, int kb, double sb1, double sb2) {
    Vector3d a0, a1, b0, b1;
    edge(a, ka, sa1, sa2, &a0, &a1);
    edge(b, kb, sb1, sb2, &b0, &b1);
    // Bounding spheres of the two edges: no closer pair than this lower bound.
    if (0.5 * (a0 + a1 - b0 - b1).norm() - a.half(ka) - b.half(kb) >= best) return;
    double s = 0.0, t = 0.0;
    const double d = SegmentSegmentClosestPoints(a0, a1, b0, b1, &s, &t);
    if (d < best) {
      best = d;
      *pa = a0 + s * (a1 - a0);
      *pb = b0 + t * (b1 - b0);
    }
  };
  // Signs of the edge (along axis k of x) whose normal cone holds w: one per axis, both on a tie.
  auto signs = [](const OrientedBox& x, int k, const Vector3d& w, int axis_offset, double out[2]) {
    const double c = w.dot(x.R.col((k + axis_offset) % 3));
    if (std::abs(c) <= 1e-9) {
      out[0] = -1.0;
      out[1] = 1.0;
      return 2;
    }
    out[0] = c > 0.0 ? 1.0 : -1.0;
    return 1;
  };
  static constexpr double kAll[2] = {-1.0, 1.0};
  for (int ka = 0; ka < 3; ++ka)
    for (int kb = 0; kb < 3; ++kb) {
      const Vector3d c = a.R.col(ka).cross(b.R.col(kb));
      const double len = c.norm();
      if (len < 1e-6) {
        for (double sa1 : kAll)
          for (double sa2 : kAll)
            for (double sb1 : kAll)
              for (double sb2 : kAll) try_edges(ka, sa1, sa2, kb, sb1, sb2);
        continue;
      }
      for (double sign : kAll) {
        const Vector3d w = (sign / len) * c;
        double sa1[2], sa2[2], sb1[2], sb2[2];
        const int na1 = signs(a, ka, w, 1, sa1), na2 = signs(a, ka, w, 2, sa2);
        const int nb1 = signs(b, kb, -w, 1, sb1), nb2 = signs(b, kb, -w, 2, sb2);
        for (int i1 = 0; i1 < na1; ++i1)
          for (int i2 = 0; i2 < na2; ++i2)
            for (int j1 = 0; j1 < nb1; ++j1)
              for (int j2 = 0; j2 < nb2; ++j2) try_edges(ka, sa1[i1], sa2[i2], kb, sb1[j1], sb2[j2]);
      }
    }
  return best;
}

}  // namespace

OrientedBox CorePolytope(const CollisionShape& shape, const Posed& X) {
  OrientedBox b;
  b.center = X.p;
  b.R = X.R;
  b.half = shape.kind == CollisionShape::Kind::kBox ? Vector3d(0.5 * shape.box_size)
                                                     : Vector3d(0.0, 0.0, 0.5 * shape.length);
  return b;
}

ShapeDistance OrientedBoxDistance(const OrientedBox& a, const OrientedBox& b) {
  const bool a_full = NumExtents(a) == 3, b_full = NumExtents(b) == 3;
  assert((a_full || b_full) && "OrientedBoxDistance needs at least one full box");
  const Sat sat = SeparatingAxisTest(a, b);
  // Touching or overlapping: the separating-axis result is exact.
  if (sat.overlap >= 0.0) return SatWitness(a, b, sat);

  ShapeDistance out;
  double d;
  if (a_full && b_full) {
    d = BoxBoxSeparatedDistance(a, b, &out.p_Oa, &out.p_Ob);
  } else if (a_full) {
    const Vector3d e = b.half(2) * b.R.col(2);
    d = BoxSegmentDistance(a, b.center - e, b.center + e, &out.p_Oa, &out.p_Ob);
  } else {
    const Vector3d e = a.half(2) * a.R.col(2);
    d = BoxSegmentDistance(b, a.center - e, a.center + e, &out.p_Ob, &out.p_Oa);
  }
  out.distance = d;
  // Below 1e-9 m the direction between the points is noise; the separating axis is not.
  out.nhat_AB_O = d > 1e-9 ? Vector3d((out.p_Ob - out.p_Oa) / d) : sat.n;
  return out;
}

}  // namespace spingrasp::internal
