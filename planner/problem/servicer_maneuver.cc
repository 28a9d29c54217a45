// Phase 0: kinematic figures, the sampled distance rows with their mating-point gradients, and the
// dense validator's check.
#include "planner/problem/servicer_maneuver.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "planner/collision/collision_world.h"
#include "planner/dynamics/algorithms.h"

namespace spingrasp {

namespace {

// Radius of the sphere about a shape's frame origin that holds the shape.
double BoundingRadius(const CollisionShape& shape) {
  return shape.kind == CollisionShape::Kind::kBox ? 0.5 * shape.box_size.norm() : 0.5 * shape.length + shape.radius;
}

}  // namespace

double TargetReach(const Scenario& s) {
  double reach = 0.0;
  for (const CollisionBody& b : s.collision_bodies) {
    if (!b.on_target) continue;
    if (b.shape.kind == CollisionShape::Kind::kBox) {
      for (int corner = 0; corner < 8; ++corner) {
        const Vector3d u((corner & 1) ? 0.5 : -0.5, (corner & 2) ? 0.5 : -0.5, (corner & 4) ? 0.5 : -0.5);
        reach = std::max(reach, (b.X_BG * Vector3d(u.cwiseProduct(b.shape.box_size))).norm());
      }
    } else {
      for (double end : {-0.5, 0.5})
        reach = std::max(reach, (b.X_BG * Vector3d(0, 0, end * b.shape.length)).norm() + b.shape.radius);
    }
  }
  return reach;
}

ServicerManeuverFigures ServicerManeuverFiguresOf(const ServicerManeuverSpec& spec, const Vector2d& mating_point) {
  ServicerManeuverFigures f;
  f.distance = (mating_point - spec.observation_point).norm();
  f.peak_speed = spec.PeakSpeedFactor() * f.distance / spec.duration;
  f.delta_v = 2.0 * f.peak_speed;
  return f;
}

ServicerManeuverDistances::ServicerManeuverDistances(const Scenario& scenario, const ServicerManeuverSpec& spec,
                                                     const CollisionWorld& world, const TargetMotion& target,
                                                     int num_samples)
    : world_(world), observation_point_(PositionOfMatingPoint(spec.observation_point)) {
  if (num_samples < 2) throw std::invalid_argument("ServicerManeuverDistances: need at least 2 samples");
  const double t_end = scenario.phases.t0, t_begin = t_end - spec.duration;
  spacing_ = spec.duration / (num_samples - 1);
  speed_bound_ = spec.max_speed + std::abs(target.spin_rate()) * TargetReach(scenario);
  for (int k = 0; k < num_samples; ++k) {
    const double u = static_cast<double>(k) / (num_samples - 1);
    times_.push_back(t_begin + u * spec.duration);
    progress_.push_back(spec.Progress(u));
  }
  // The rigid Servicer (base at the origin, identity attitude, arm at theta_in); moving it is a translation.
  MultibodyData<double> data(scenario.robot);
  ForwardKinematics(scenario.robot, data, Posed::Identity(), scenario.theta_in);
  const std::vector<CollisionBody>& bodies = world.bodies();
  X_O_robot_.resize(bodies.size());
  radius_.resize(bodies.size());
  for (size_t i = 0; i < bodies.size(); ++i) {
    radius_[i] = BoundingRadius(bodies[i].shape);
    if (!bodies[i].on_target) X_O_robot_[i] = data.X_O[bodies[i].robot_body] * bodies[i].X_BG;
  }
  X_O_target_.resize(num_samples);
  for (int k = 0; k < num_samples; ++k) {
    const Posed X_OT = target.BodyPose(times_[k]);
    X_O_target_[k].resize(bodies.size());
    for (size_t j = 0; j < bodies.size(); ++j)
      if (bodies[j].on_target) X_O_target_[k][j] = X_OT * bodies[j].X_BG;
  }
  for (size_t i = 0; i < bodies.size(); ++i) {
    if (bodies[i].on_target) continue;
    for (size_t j = 0; j < bodies.size(); ++j) {
      if (!bodies[j].on_target) continue;
      Combo c;
      c.robot = static_cast<int>(i);
      c.target = static_cast<int>(j);
      for (const CollisionPair& p : world.pairs())
        if ((p.a == c.robot && p.b == c.target) || (p.a == c.target && p.b == c.robot)) c.margin = p.margin;
      combos_.push_back(c);
    }
  }
}

std::string ServicerManeuverDistances::RowName(int row) const {
  const Combo& c = combos_.at(row);
  return "(" + world_.body(c.robot).name + ", " + world_.body(c.target).name + ")";
}

double ServicerManeuverDistances::RowMargin(int row) const { return combos_.at(row).margin; }

void ServicerManeuverDistances::Evaluate(const Vector2d& mating_point, std::vector<Row>* rows) const {
  const Vector3d& op = observation_point_;
  const Vector3d step = PositionOfMatingPoint(mating_point) - op;
  const int n = static_cast<int>(times_.size());
  rows->assign(combos_.size(), Row());
  std::vector<std::pair<double, int>> bound(n);
  for (size_t r = 0; r < combos_.size(); ++r) {
    const Combo& c = combos_[r];
    // Sphere lower bounds first: the exact distance only where it can still beat the least found.
    const Vector3d c_robot = X_O_robot_[c.robot].p;
    for (int k = 0; k < n; ++k) {
      const Vector3d offset = op + progress_[k] * step;
      bound[k] = {(c_robot + offset - X_O_target_[k][c.target].p).norm() - radius_[c.robot] - radius_[c.target], k};
    }
    std::sort(bound.begin(), bound.end());
    Row& best = (*rows)[r];
    best.distance = INFINITY;
    for (const auto& [lower, k] : bound) {
      if (lower >= best.distance) break;
      const Vector3d offset = op + progress_[k] * step;
      const Posed X_robot(X_O_robot_[c.robot].R, X_O_robot_[c.robot].p + offset);
      const ShapeDistance d = world_.BodyDistance(c.robot, X_robot, c.target, X_O_target_[k][c.target]);
      if (d.distance < best.distance) {
        best.distance = d.distance;
        best.t = times_[k];
        // The robot body is A: moving it by delta changes d by -nhat . delta; the mating point moves it
        // by progress * (dx, 0, dz).
        best.gradient = -progress_[k] * Vector2d(d.nhat_AB_O(0), d.nhat_AB_O(2));
      }
    }
  }
}

namespace {

// Phase 0's collision check (the manoeuvre `spec`: its start, duration and profile) into `check`.
void CheckPhaseZeroDistances(const Scenario& scenario, const ServicerManeuverSpec& spec, const TargetMotion& target,
                             const Vector2d& mating_point, const char* phase, ServicerManeuverCheck* check) {
  const CollisionWorld world(scenario);
  const int samples = std::max(2, static_cast<int>(std::ceil(spec.duration * spec.check_rate_hz)) + 1);
  const ServicerManeuverDistances distances(scenario, spec, world, target, samples);
  check->samples = samples;
  std::vector<ServicerManeuverDistances::Row> rows;
  distances.Evaluate(mating_point, &rows);
  check->least_margin = INFINITY;
  for (int r = 0; r < distances.num_rows(); ++r) {
    const double margin = rows[r].distance - distances.RequiredDistance(r);
    if (margin < check->least_margin) {
      check->least_margin = margin;
      check->least_pair = distances.RowName(r);
      check->least_time = rows[r].t;
    }
    if (margin < 0) {
      std::ostringstream o;
      o << "t=" << rows[r].t << " s (" << phase << "): signed distance " << rows[r].distance << " m of "
        << distances.RowName(r) << " is below the " << distances.RequiredDistance(r)
        << " m that the sampling proves safe between samples";
      check->ok = false;
      check->fired.insert(CheckKind::kServicerDistance);
      if (check->violations.size() < 8) check->violations.push_back(o.str());
    }
  }
}

}  // namespace

ServicerManeuverCheck CheckServicerManeuver(const Scenario& scenario, const TargetMotion& target,
                                            const Vector2d& mating_point) {
  const ServicerManeuverSpec& spec = scenario.servicer_maneuver;
  ServicerManeuverCheck check;
  check.mating_point = mating_point;
  check.planned = mating_point != spec.observation_point;
  check.figures = ServicerManeuverFiguresOf(spec, mating_point);
  auto fail = [&](CheckKind kind, const std::string& what) {
    check.ok = false;
    check.fired.insert(kind);
    if (check.violations.size() < 8) check.violations.push_back(what);
  };
  std::ostringstream where;
  where << "mating point (" << mating_point(0) << ", " << mating_point(1) << ") m";
  if (!mating_point.allFinite()) {
    fail(CheckKind::kServicerBox, where.str() + " is not finite");
    return check;
  }
  if (!((mating_point.array() >= spec.lower.array() - 1e-9).all() && (mating_point.array() <= spec.upper.array() + 1e-9).all()))
    fail(CheckKind::kServicerBox, where.str() + " is outside the scenario's box");
  if (check.figures.peak_speed > spec.max_speed * (1 + 1e-9))
    fail(CheckKind::kServicerSpeed, "Servicer manoeuvre peak speed " + std::to_string(check.figures.peak_speed) + " m/s exceeds " +
         std::to_string(spec.max_speed));
  if (!check.planned) return check;  // the Servicer stays put: nothing moves before t0
  CheckPhaseZeroDistances(scenario, spec, target, mating_point, "Servicer manoeuvre", &check);
  return check;
}

ServicerManeuverCheck CheckWaitAtStart(const Scenario& scenario, const TargetMotion& target,
                                       const Vector2d& start_point, double wait_s) {
  ServicerManeuverCheck check;
  check.mating_point = start_point;
  check.planned = wait_s > 0.0;
  if (!check.planned) return check;
  if (!(std::isfinite(wait_s) && start_point.allFinite()))
    throw std::invalid_argument("CheckWaitAtStart: wait " + std::to_string(wait_s) + " s or its start point is not finite");
  // Phase 0 of zero length: a Servicer manoeuvre from the start point to itself over the wait.
  ServicerManeuverSpec waiting = scenario.servicer_maneuver;
  waiting.observation_point = start_point;
  waiting.duration = wait_s;
  CheckPhaseZeroDistances(scenario, waiting, target, start_point, "wait before the approach", &check);
  return check;
}

}  // namespace spingrasp
