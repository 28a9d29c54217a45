// Initial guesses for the approach NLP. The paper draws a random arm configuration and takes the
// straight-line spline to it. Beyond the paper, the random configuration can first be moved onto the
// pre-grasp pose by a short damped-Newton inverse kinematics (base held at its start pose, so only
// approximately: the NLP then accounts for the base reaction), which keeps the diversity of the
// random draw but starts the NLP near its equality manifold.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "planner/model/scenario.h"
#include "planner/problem/approach_problem.h"
#include "planner/target/target_motion.h"

namespace spingrasp {

struct PreGraspIkResult {
  Eigen::VectorXd theta;   ///< clamped to the approach range
  double residual = 0.0;   ///< norm of the 5 pre-grasp equalities at theta (base at its start pose)
  int iterations = 0;
};

/// Moves theta_seed towards the pre-grasp pose at the end of the approach (t0 + t_f1): the point
/// d_pre ahead of the tool along z_E at the grasp point, x_E parallel to the ring tangent, with the
/// base held at X_OB (its start pose by default; the global search passes the base pose that the
/// approach to the previous guess ends in, since the base drifts in reaction to the arm).
PreGraspIkResult ProjectOntoPreGrasp(const Scenario& scenario, const TargetMotion& target,
                                     const Eigen::VectorXd& theta_seed, int max_iterations = 100,
                                     const Posed& X_OB = Posed::Identity());

/// One start's initial guess for the approach NLP.
struct ApproachStartGuess {
  Eigen::VectorXd theta;     ///< the configuration the straight line goes to
  Eigen::VectorXd x;         ///< its straight-line spline parameters, inside the variable bounds
  double residual = 0.0;     ///< norm of the pre-grasp equalities (rows 0-4) at x, base motion included
};

/// The global search's guess for the start seeded `seed`: a random configuration inside the approach
/// range (std::mt19937_64 and our own uniform map, not std::uniform_real_distribution, whose output is
/// library-specific, so it is reproducible everywhere); with `project`, moved onto the pre-grasp pose
/// with the base at its start pose and then `base_aware_passes` times with the base at the pose the
/// straight-line approach to the current guess ends in (one value evaluation of `approach` each).
/// `approach` must be an ApproachProblem of the grid point (its tracking block is not needed).
ApproachStartGuess MakeApproachStartGuess(const Scenario& scenario, ApproachProblem& approach, std::uint64_t seed,
                                          bool project, int base_aware_passes);

}  // namespace spingrasp
