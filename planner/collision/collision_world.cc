// CollisionWorld construction and the all-pairs signed-distance query with gradients.
#include "planner/collision/collision_world.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "planner/collision/fcl_distance_internal.h"

namespace spingrasp {
namespace {

// row += scale * nhat^T J_p, J_p the point Jacobian (3 x (6+n)) of the point p_O fixed on robot body
// `body`, for xi = [delta_base (base coordinates); delta_theta] (the FrameJacobian formulas):
//   base omega: -[p - p_OB] R_OB  ->  nhat^T part = (R_OB^T ((p - p_OB) x nhat))^T
//   base v:      R_OB              ->  (R_OB^T nhat)^T
//   joint i:     axis_O x (p - p_Oi) ->  axis_O . ((p - p_Oi) x nhat)
void AddNormalPointJacobian(const MultibodyModel& robot, const MultibodyData<double>& data, int body,
                            const Vector3d& p_O, const Vector3d& nhat, double scale,
                            Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> row) {
  const Posed& X_OB = data.X_O[0];
  row.segment<3>(0) += scale * (X_OB.R.transpose() * (p_O - X_OB.p).cross(nhat)).transpose();
  row.segment<3>(3) += scale * (X_OB.R.transpose() * nhat).transpose();
  for (int i = body; i > 0; i = robot.body(i).parent) {
    const Vector3d axis_O = data.X_O[i].R * robot.body(i).axis;
    row(5 + i) += scale * axis_O.dot((p_O - data.X_O[i].p).cross(nhat));
  }
}

void Prepare(const CollisionWorld& world, const SignedDistanceRequest& request, SignedDistanceResult* result) {
  if (result == nullptr) throw std::invalid_argument("ComputeSignedDistances: result must not be null");
  std::string why;
  if (!request.IsValid(&why)) throw std::invalid_argument("SignedDistanceRequest: " + why);
  result->pairs.resize(world.num_pairs());
  for (int k = 0; k < world.num_pairs(); ++k) {
    PairSignedDistance& r = result->pairs[k];
    r = PairSignedDistance();
    r.distance = std::numeric_limits<double>::infinity();
    r.margin = world.pair(k).margin;
  }
  result->least_pair = -1;
  result->least_distance = std::numeric_limits<double>::infinity();
  result->fcl_retries = 0;
  if (request.compute_gradient) {
    result->gradient.resize(world.num_pairs(), world.num_coordinates());
    result->gradient.setZero();
  }
}

// A lower bound on pair k's signed distance: its bounding spheres' gap.
template <typename ShapePose>
double BoundingSphereGap(const CollisionWorld& world, const ShapePose& X_O_shape, const CollisionPair& pair) {
  return (X_O_shape(pair.a).p - X_O_shape(pair.b).p).norm() - world.bounding_radius(pair.a) -
         world.bounding_radius(pair.b);
}

// The least evaluated pair, the lowest index among equals (as evaluating in index order finds it).
void FindLeastPair(SignedDistanceResult* result) {
  for (int k = 0; k < static_cast<int>(result->pairs.size()); ++k) {
    const PairSignedDistance& r = result->pairs[k];
    if (r.evaluated && r.distance < result->least_distance) {
      result->least_distance = r.distance;
      result->least_pair = k;
    }
  }
}

// Evaluates every requested pair given the shape poses; fills distances and the least pair.
template <typename ShapePose>
void EvaluatePairs(const CollisionWorld& world, const ShapePose& X_O_shape, const SignedDistanceRequest& request,
                   SignedDistanceResult* result) {
  // 1e-9 m of slack in both culls: a pair at the threshold by the bound is evaluated, whatever the
  // round-off.
  std::vector<std::pair<double, int>> order;  // (bound, pair), nearest first: cull_above_least only
  auto evaluate = [&](int k) {
    const CollisionPair& pair = world.pair(k);
    PairSignedDistance& r = result->pairs[k];
    static_cast<ShapeDistance&>(r) = world.BodyDistance(pair.a, X_O_shape(pair.a), pair.b, X_O_shape(pair.b),
                                                        request.method, request.fcl_tolerance, &result->fcl_retries);
    r.evaluated = true;
    return r.distance;
  };
  for (int k = 0; k < world.num_pairs(); ++k) {
    const CollisionPair& pair = world.pair(k);
    if (request.skip_grasp_contact && pair.is_grasp_contact) continue;
    const bool bounded = std::isfinite(request.cull_beyond_margin) || request.cull_above_least;
    const double gap = bounded ? BoundingSphereGap(world, X_O_shape, pair) : 0.0;
    if (std::isfinite(request.cull_beyond_margin) && gap > pair.margin + request.cull_beyond_margin + 1e-9) continue;
    if (request.cull_above_least) {
      order.emplace_back(gap, k);
      continue;
    }
    evaluate(k);
  }
  if (request.cull_above_least) {
    std::sort(order.begin(), order.end());
    double least = std::numeric_limits<double>::infinity();
    for (const auto& [gap, k] : order) {
      const CollisionPair& pair = world.pair(k);
      // Its distance is at least `gap`: above its margin, it passes; above `least`, it is not the
      // least (and every later pair's bound is larger still, but each has its own margin).
      if (gap > pair.margin + 1e-9 && gap > least + 1e-9) continue;
      least = std::min(least, evaluate(k));
    }
  }
  FindLeastPair(result);
}

}  // namespace

bool SignedDistanceRequest::IsValid(std::string* why) const {
  if (!(fcl_tolerance > 0.0) || !(fcl_tolerance <= 1e-3)) {
    if (why) *why = "fcl_tolerance must be in (0, 1e-3] m, got " + std::to_string(fcl_tolerance);
    return false;
  }
  if (!(cull_beyond_margin >= 0.0)) {
    if (why) *why = "cull_beyond_margin must be >= 0 m (infinity: no culling), got " + std::to_string(cull_beyond_margin);
    return false;
  }
  return true;
}

CollisionWorld::CollisionWorld(const Scenario& scenario)
    : CollisionWorld(scenario.robot, scenario.collision_bodies, scenario.pairs) {}

CollisionWorld::CollisionWorld(const MultibodyModel& robot, std::vector<CollisionBody> bodies,
                               std::vector<CollisionPair> pairs)
    : num_robot_bodies_(robot.num_bodies()), bodies_(std::move(bodies)), pairs_(std::move(pairs)) {
  if (num_robot_bodies_ < 1) throw std::invalid_argument("CollisionWorld: the robot model has no bodies");
  for (int i = 0; i < num_bodies(); ++i) {
    const CollisionBody& b = bodies_[i];
    const std::string what = "collision body " + std::to_string(i) + " '" + b.name + "'";
    if (b.name.empty()) throw std::invalid_argument(what + ": empty name");
    for (int j = 0; j < i; ++j)
      if (bodies_[j].name == b.name) throw std::invalid_argument(what + ": name used twice (also body " + std::to_string(j) + ")");
    if (!b.on_target && (b.robot_body < 0 || b.robot_body >= num_robot_bodies_))
      throw std::invalid_argument(what + ": robot body index " + std::to_string(b.robot_body) +
                                  " is not a body of the robot (it has " + std::to_string(num_robot_bodies_) + ")");
    if (!b.X_BG.R.allFinite() || !b.X_BG.p.allFinite() ||
        (b.X_BG.R.transpose() * b.X_BG.R - Matrix3d::Identity()).norm() > 1e-6)
      throw std::invalid_argument(what + ": X_BG is not a finite rigid pose");
    CheckCollisionShape(b.shape, what);
    fcl_shapes_.push_back(std::make_unique<internal::FclShape>(internal::MakeFclShape(b.shape)));
    bounding_radii_.push_back(b.shape.kind == CollisionShape::Kind::kBox ? 0.5 * b.shape.box_size.norm()
                                                                         : 0.5 * b.shape.length + b.shape.radius);
  }
  for (int k = 0; k < num_pairs(); ++k) {
    const CollisionPair& p = pairs_[k];
    auto unknown = [&](int index) { return index < 0 || index >= num_bodies(); };
    if (unknown(p.a) || unknown(p.b)) {
      std::ostringstream msg;
      msg << "collision pair " << k << " (a = " << p.a << ", b = " << p.b << "): " << (unknown(p.a) ? "a" : "b")
          << " is not a collision body index (the world has " << num_bodies() << " bodies)";
      throw std::invalid_argument(msg.str());
    }
    if (p.a == p.b)
      throw std::invalid_argument("collision pair " + std::to_string(k) + " pairs body '" + bodies_[p.a].name +
                                  "' with itself");
    if (!std::isfinite(p.margin))
      throw std::invalid_argument("collision pair " + std::to_string(k) + ": margin is not finite");
    pair_names_.push_back(bodies_[p.a].name + "/" + bodies_[p.b].name);
  }
}

CollisionWorld::~CollisionWorld() = default;
CollisionWorld::CollisionWorld(CollisionWorld&&) noexcept = default;
CollisionWorld& CollisionWorld::operator=(CollisionWorld&&) noexcept = default;

int CollisionWorld::BodyIndex(const std::string& name) const {
  for (int i = 0; i < num_bodies(); ++i)
    if (bodies_[i].name == name) return i;
  throw std::invalid_argument("CollisionWorld: no collision body named '" + name + "'");
}

int CollisionWorld::PairIndex(const std::string& a, const std::string& b) const {
  const int ia = BodyIndex(a), ib = BodyIndex(b);
  for (int k = 0; k < num_pairs(); ++k)
    if ((pairs_[k].a == ia && pairs_[k].b == ib) || (pairs_[k].a == ib && pairs_[k].b == ia)) return k;
  throw std::invalid_argument("CollisionWorld: '" + a + "' and '" + b + "' are not a checked pair");
}

ShapeDistance CollisionWorld::BodyDistance(int i, const Posed& X_O_i, int j, const Posed& X_O_j, DistanceMethod method,
                                           double tolerance, int* fcl_retries) const {
  if (method == DistanceMethod::kFcl)
    return internal::FclShapeDistance(*fcl_shapes_.at(i), X_O_i, *fcl_shapes_.at(j), X_O_j, tolerance, fcl_retries);
  return internal::AnalyticShapeDistance(bodies_.at(i).shape, X_O_i, bodies_.at(j).shape, X_O_j);
}

std::string SignedDistanceResult::BriefReport(const CollisionWorld& world) const {
  int evaluated = 0;
  for (const PairSignedDistance& p : pairs) evaluated += p.evaluated ? 1 : 0;
  std::ostringstream out;
  out << evaluated << " of " << pairs.size() << " pairs evaluated";
  if (least_pair >= 0)
    out << ", least signed distance " << least_distance << " m (" << world.pair_name(least_pair) << ")";
  if (fcl_retries > 0) out << ", " << fcl_retries << " FCL retries";
  return out.str();
}

void ComputeSignedDistances(const CollisionWorld& world, const MultibodyModel& robot, const MultibodyData<double>& data,
                            const Posed& X_OT, const SignedDistanceRequest& request, SignedDistanceResult* result) {
  if (robot.num_bodies() != world.num_robot_bodies() || static_cast<int>(data.X_O.size()) != robot.num_bodies())
    throw std::invalid_argument("ComputeSignedDistances: the world was built for " +
                                std::to_string(world.num_robot_bodies()) + " robot bodies, the model has " +
                                std::to_string(robot.num_bodies()) + " and the data " +
                                std::to_string(data.X_O.size()));
  Prepare(world, request, result);
  auto frame_pose = [&](int i) -> Posed {
    const CollisionBody& b = world.body(i);
    return (b.on_target ? X_OT : data.X_O[b.robot_body]) * b.X_BG;
  };
  EvaluatePairs(world, frame_pose, request, result);
  if (!request.compute_gradient) return;
  for (int k = 0; k < world.num_pairs(); ++k) {
    const PairSignedDistance& r = result->pairs[k];
    if (!r.evaluated) continue;
    const CollisionBody& a = world.body(world.pair(k).a);
    const CollisionBody& b = world.body(world.pair(k).b);
    auto row = result->gradient.row(k);
    if (!b.on_target) AddNormalPointJacobian(robot, data, b.robot_body, r.p_Ob, r.nhat_AB_O, 1.0, row);
    if (!a.on_target) AddNormalPointJacobian(robot, data, a.robot_body, r.p_Oa, r.nhat_AB_O, -1.0, row);
  }
}

void ComputeSignedDistances(const CollisionWorld& world, const std::vector<Posed>& X_O_shapes,
                            const SignedDistanceRequest& request, SignedDistanceResult* result) {
  if (static_cast<int>(X_O_shapes.size()) != world.num_bodies())
    throw std::invalid_argument("ComputeSignedDistances: " + std::to_string(X_O_shapes.size()) +
                                " shape poses given, the world has " + std::to_string(world.num_bodies()) + " bodies");
  if (request.compute_gradient)
    throw std::invalid_argument("ComputeSignedDistances: gradients need the robot configuration (MultibodyData overload)");
  Prepare(world, request, result);
  EvaluatePairs(world, [&](int i) -> const Posed& { return X_O_shapes[i]; }, request, result);
}

}  // namespace spingrasp
