// A copy of a model with one joint's effort limit changed, for tests that move a torque limit beside
// a measured torque. Bodies and frames are re-added in the original order (a body's own frame is
// added with it), so every body and frame index stays what it was.
#pragma once

#include <stdexcept>
#include <string>

#include "planner/dynamics/multibody_model.h"

namespace spingrasp::testing {

inline MultibodyModel WithEffortLimit(const MultibodyModel& m, int joint, double limit) {
  MultibodyModel out;
  int next_body = 0;
  for (const Frame& f : m.frames()) {
    const bool own_frame = next_body < m.num_bodies() && f.body == next_body && f.name == m.body(next_body).name;
    if (!own_frame) {
      out.AddFrame(f);
      continue;
    }
    if (next_body == 0) {
      out.AddBase(m.body(0).name, m.body(0).inertia);
    } else {
      Body b = m.body(next_body);
      if (next_body == joint + 1) b.effort_limit = limit;
      out.AddRevoluteBody(b);
    }
    ++next_body;
  }
  if (out.num_bodies() != m.num_bodies() || out.frames().size() != m.frames().size())
    throw std::logic_error("WithEffortLimit: the copy has " + std::to_string(out.num_bodies()) + " bodies and " +
                           std::to_string(out.frames().size()) + " frames, the model " + std::to_string(m.num_bodies()) +
                           " and " + std::to_string(m.frames().size()));
  for (size_t i = 0; i < m.frames().size(); ++i)
    if (out.frames()[i].name != m.frames()[i].name) throw std::logic_error("WithEffortLimit: frame order changed");
  return out;
}

}  // namespace spingrasp::testing
