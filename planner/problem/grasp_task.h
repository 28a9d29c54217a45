// One planning task: the Target's orientation at the grasp time (Cardan angles, paper eq. 7)
// and its spin rate. A grid point of the look-up table is one GraspTask.
#pragma once

#include <string>

#include "planner/model/scenario.h"
#include "planner/target/target_motion.h"

namespace spingrasp {

struct GraspTask {
  Vector3d phi = Vector3d::Zero();  ///< Cardan angles (phi1, phi2, phi3) at the grasp time [rad]
  double spin_rate = 0.0;           ///< about the Target's major axis [rad/s]

  /// From the user's units: degrees and degrees per second. Throws std::invalid_argument on
  /// non-finite values or |spin| > 90 deg/s (far outside any flat-spin scenario).
  static GraspTask FromDegrees(double phi1_deg, double phi2_deg, double phi3_deg, double spin_deg_s);
  std::string ToString() const;  ///< "phi=(30, 0, 45) deg, spin=4 deg/s"
};

/// The Target's motion for a task: orientation given at the scenario's grasp time.
inline TargetMotion MakeTargetMotion(const Scenario& scenario, const GraspTask& task) {
  return TargetMotion::FromCardan(scenario.target, task.phi, scenario.phases.GraspTime(), task.spin_rate);
}

}  // namespace spingrasp
