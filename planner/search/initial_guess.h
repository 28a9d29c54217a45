// Initial guesses for the approach NLP. The paper draws a random arm configuration and takes the
// straight-line spline to it. Beyond the paper, the random configuration can first be moved onto the
// pre-grasp pose by a short damped-Newton inverse kinematics (base held at its start pose, so only
// approximately: the NLP then accounts for the base reaction), which keeps the diversity of the
// random draw but starts the NLP near its equality manifold.
#pragma once

#include <Eigen/Core>

#include "planner/model/scenario.h"
#include "planner/target/target_motion.h"

namespace spingrasp {

struct PreGraspIkResult {
  Eigen::VectorXd theta;   ///< clamped to the approach range
  double residual = 0.0;   ///< norm of the 5 pre-grasp equalities at theta (base at its start pose)
  int iterations = 0;
};

/// Moves theta_seed towards the pre-grasp pose at the end of the approach (t0 + t_f1): the point
/// d_pre ahead of the tool along z_E at the grasp point, x_E parallel to the ring tangent.
PreGraspIkResult ProjectOntoPreGrasp(const Scenario& scenario, const TargetMotion& target,
                                     const Eigen::VectorXd& theta_seed, int max_iterations = 100);

}  // namespace spingrasp
