// A seeded random free-floating chain for tests that must not depend on the reference scenario:
// random joint placements, unit axes and physically valid inertias.
#pragma once

#include <random>

#include "planner/dynamics/multibody_model.h"

namespace spingrasp::testing {

inline RigidInertia RandomInertia(std::mt19937& rng, double mass) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RigidInertia I;
  I.mass = mass;
  I.com = 0.2 * Vector3d(u(rng), u(rng), u(rng));
  // Principal moments from a random box keep the triangle inequality.
  const Vector3d s(0.3 + 0.5 * std::abs(u(rng)), 0.3 + 0.5 * std::abs(u(rng)), 0.3 + 0.5 * std::abs(u(rng)));
  const Vector3d d(mass / 12 * (s.y() * s.y() + s.z() * s.z()), mass / 12 * (s.x() * s.x() + s.z() * s.z()),
                   mass / 12 * (s.x() * s.x() + s.y() * s.y()));
  const Matrix3d R = ExpSO3(Vector3d(u(rng), u(rng), u(rng)));
  I.inertia_com = R * d.asDiagonal() * R.transpose();
  return I;
}

/// Base of mass `base_mass` plus n revolute links of a few kg each in a chain.
inline MultibodyModel RandomChain(unsigned seed, int n = 7, double base_mass = 200.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MultibodyModel model;
  model.AddBase("base", RandomInertia(rng, base_mass));
  for (int i = 1; i <= n; ++i) {
    Body b;
    b.name = "link" + std::to_string(i);
    b.joint_name = "joint" + std::to_string(i);
    b.parent = i - 1;
    b.X_PJ = Posed(ExpSO3(Vector3d(u(rng), u(rng), u(rng))), Vector3d(0.1 * u(rng), 0.1 * u(rng), 0.3 + 0.1 * u(rng)));
    b.axis = Vector3d(u(rng), u(rng), u(rng)).normalized();
    b.inertia = RandomInertia(rng, 3.0 + 2.0 * std::abs(u(rng)));
    b.lower = -2.9;
    b.upper = 2.9;
    b.velocity_limit = 1.0;
    b.effort_limit = 100.0;
    model.AddRevoluteBody(b);
  }
  model.AddFrame(Frame{"tool", n, Posed(ExpSO3(Vector3d(0.2, -0.1, 0.3)), Vector3d(0.05, 0.0, 0.15))});
  model.Validate();
  return model;
}

}  // namespace spingrasp::testing
