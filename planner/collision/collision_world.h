// The collision model of a scenario: boxes and capsules on the Servicer's bodies and on the Target,
// the checked pairs, and the query that returns every pair's signed distance with witness points,
// normal (conventions in shape_distance.h) and, on request, its gradient with respect to the
// generalised coordinates xi = [delta_base (6); delta_theta (n)]:
//   delta_base = [omega; v], a base perturbation in base coordinates, X_OB -> X_OB * Exp(delta_base)
//   (the same convention as the base twist V_B of FrameJacobian); delta_theta: joint angles.
// Row k of the gradient is dd_k/dxi = nhat^T (J_b - J_a), with J_a, J_b the point Jacobians
// (3 x (6+n)) of the witness points held fixed on their bodies; a Target body contributes zero (the
// Target's motion does not depend on xi). The problem layer chains this with dxi/dp (base-pose
// sensitivities and spline parameters). The gradient jumps where the witness points jump.
//
// The world is built once and is immutable (share it between threads); each caller owns its
// SignedDistanceResult, which is sized on first use and reused afterwards: the default (closed-form)
// path then does not touch the heap; the kFcl cross-check path allocates inside FCL.
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "planner/collision/shape_distance.h"
#include "planner/dynamics/algorithms.h"
#include "planner/model/scenario.h"

namespace spingrasp {

namespace internal {
struct FclShape;
}

class CollisionWorld {
 public:
  /// From a loaded scenario (its robot, collision bodies and pairs).
  explicit CollisionWorld(const Scenario& scenario);
  /// From parts; the robot fixes the body indices and the number of joints.
  /// Throws std::invalid_argument naming the body or pair on an unknown robot body, a bad shape, a
  /// duplicate body name, or a pair whose index is not a collision body (or pairs a body with itself).
  CollisionWorld(const MultibodyModel& robot, std::vector<CollisionBody> bodies, std::vector<CollisionPair> pairs);
  ~CollisionWorld();
  CollisionWorld(CollisionWorld&&) noexcept;
  CollisionWorld& operator=(CollisionWorld&&) noexcept;

  int num_bodies() const { return static_cast<int>(bodies_.size()); }
  int num_pairs() const { return static_cast<int>(pairs_.size()); }
  /// Number of bodies of the robot model the world was built for (base included).
  int num_robot_bodies() const { return num_robot_bodies_; }
  /// Columns of the gradient: 6 + number of joints.
  int num_coordinates() const { return 6 + num_robot_bodies_ - 1; }
  const std::vector<CollisionBody>& bodies() const { return bodies_; }
  const std::vector<CollisionPair>& pairs() const { return pairs_; }
  const CollisionBody& body(int i) const { return bodies_.at(i); }
  const CollisionPair& pair(int k) const { return pairs_.at(k); }
  /// "bodyA/bodyB".
  const std::string& pair_name(int k) const { return pair_names_.at(k); }
  /// Index of a collision body by name; throws std::invalid_argument naming it if unknown.
  int BodyIndex(const std::string& name) const;
  /// A pair index by body names (either order); throws std::invalid_argument if not a checked pair.
  int PairIndex(const std::string& a, const std::string& b) const;

  /// Radius about body i's shape frame origin that holds its whole shape (boxes: half the diagonal;
  /// capsules: half the length plus the radius): |p_i - p_j| - r_i - r_j bounds the pair's distance.
  double bounding_radius(int i) const { return bounding_radii_.at(i); }
  /// Signed distance between collision bodies i and j whose shape frames are at X_O_i and X_O_j.
  ShapeDistance BodyDistance(int i, const Posed& X_O_i, int j, const Posed& X_O_j,
                             DistanceMethod method = DistanceMethod::kAuto, double tolerance = 1e-9,
                             int* fcl_retries = nullptr) const;

 private:
  int num_robot_bodies_ = 0;
  std::vector<CollisionBody> bodies_;
  std::vector<CollisionPair> pairs_;
  std::vector<std::string> pair_names_;
  std::vector<double> bounding_radii_;
  std::vector<std::unique_ptr<internal::FclShape>> fcl_shapes_;  ///< for DistanceMethod::kFcl
};

/// What to compute: the options of ComputeSignedDistances (checked by IsValid).
struct SignedDistanceRequest {
  /// Fill SignedDistanceResult::gradient (only with the MultibodyData overload).
  bool compute_gradient = false;
  /// Leave the pairs flagged CollisionPair::is_grasp_contact unevaluated (at and after the grasp).
  bool skip_grasp_contact = false;
  DistanceMethod method = DistanceMethod::kAuto;
  /// FCL GJK/EPA termination tolerance [m] (kFcl only). FCL's own default (1e-6) leaves errors near
  /// 1e-8 m on rounded shapes.
  double fcl_tolerance = 1e-9;
  /// A pair whose bounding spheres (CollisionWorld::bounding_radius) are at least its margin plus
  /// this apart is left unevaluated (distance +infinity, no gradient row): for callers to which a
  /// distance beyond it adds nothing, as the NLPs' aggregated distance rows (a point outside their
  /// buffer adds no term). Infinity (the default): every pair is evaluated. >= 0.
  double cull_beyond_margin = std::numeric_limits<double>::infinity();
  /// Leave unevaluated (distance +infinity) every pair whose bounding spheres put it farther apart
  /// than its margin and than the least distance found among the pairs nearer by that bound (pairs
  /// are taken nearest bound first). The least distance and pair, and every pair's verdict against
  /// its margin, are those of evaluating every pair: for the dense validator's samples, where most
  /// pairs are far apart and only the least distance and the margins are read.
  bool cull_above_least = false;
  /// False (with the reason) if a field is out of range.
  bool IsValid(std::string* why) const;
};

/// One pair's answer. Unevaluated pairs keep distance = +infinity.
struct PairSignedDistance : ShapeDistance {
  bool evaluated = false;
  double margin = 0.0;  ///< the pair's required clearance [m], copied from the world
  /// distance - margin: the constraint value (>= 0 feasible).
  double slack() const { return distance - margin; }
};

struct SignedDistanceResult {
  std::vector<PairSignedDistance> pairs;  ///< one per world pair, in the world's order
  int least_pair = -1;                    ///< evaluated pair with the smallest distance; -1 if none
  double least_distance = std::numeric_limits<double>::infinity();
  /// num_pairs x (6+n), row k = dd_k/dxi (file comment); zero rows for unevaluated pairs. Sized only
  /// when the request asks for gradients.
  Eigen::MatrixXd gradient;
  int fcl_retries = 0;  ///< pairs for which FCL needed the 1e-10 m nudge (kFcl diagnostics)

  /// One line: the number of pairs, the least distance and its pair.
  std::string BriefReport(const CollisionWorld& world) const;
};

/// Distances for the robot at the configuration in `data` (ForwardKinematics must have run at the
/// base pose and joint angles of interest: data.X_O) and the Target body frame at X_OT.
/// Throws std::invalid_argument if the model does not match the world or the request is invalid.
void ComputeSignedDistances(const CollisionWorld& world, const MultibodyModel& robot, const MultibodyData<double>& data,
                            const Posed& X_OT, const SignedDistanceRequest& request, SignedDistanceResult* result);

/// Distances for given poses in O of every collision body's shape frame (X_O_shapes[i] for body i,
/// i.e. body pose * X_BG). No gradients: request.compute_gradient must be false.
void ComputeSignedDistances(const CollisionWorld& world, const std::vector<Posed>& X_O_shapes,
                            const SignedDistanceRequest& request, SignedDistanceResult* result);

}  // namespace spingrasp
