// Phase 0, the Servicer manoeuvre (paper II-B, III-E): the bus translates rest to rest in the orbital
// plane from the Observation Point (OP) to the mating point (MP) over the scenario's duration, ending at
// t0, attitude fixed and the arm at theta_in. Its position at t0 - T + u T is OP + s(u) (MP - OP) with
// the profile s of ServicerManeuverSpec.
//
// Collisions: the Target spins through hundreds of degrees meanwhile, so every (robot body, Target
// body) combination is checked, not only the approach's pair list. The signed distance of a
// combination changes no faster than the bound v = (Servicer speed limit) + |spin| r_T (r_T: how far
// the Target's bodies reach from its com): at samples dt apart it cannot drop more than v dt / 2 below
// the lesser neighbour. So "sampled distance >= margin + v dt / 2" proves "distance >= margin" for all
// t of the phase, at any sample spacing: the NLP (coarse samples, larger inflation) and the dense
// validator (fine samples) both rely on it.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "planner/problem/check_kind.h"

#include "planner/model/scenario.h"
#include "planner/target/target_motion.h"

namespace spingrasp {

class CollisionWorld;

/// How far the Target's collision bodies reach from its centre of mass [m]: the radius of the sphere
/// they sweep in any attitude.
double TargetReach(const Scenario& scenario);

/// Base position in O at a mating point (x, z in the orbital plane; y = 0).
inline Vector3d PositionOfMatingPoint(const Vector2d& mp) { return Vector3d(mp(0), 0.0, mp(1)); }

/// Kinematic figures of a Servicer manoeuvre to `mating_point` (no collision check).
struct ServicerManeuverFigures {
  double distance = 0.0;    ///< |MP - OP| [m]
  double peak_speed = 0.0;  ///< [m/s]
  /// Integral of |acceleration| [m/s]: twice the peak speed for these rest-to-rest profiles. The
  /// relative orbital dynamics' own terms (about n v over the manoeuvre) are left to the GNC.
  double delta_v = 0.0;
};
ServicerManeuverFigures ServicerManeuverFiguresOf(const ServicerManeuverSpec& spec, const Vector2d& mating_point);

/// Signed distances over phase 0 at `num_samples` instants equally spaced on [t0 - T, t0] (both ends
/// included), one row per (robot body, Target body) combination: the least sampled distance, where it
/// occurred and its gradient with respect to the mating point (x, z). Built once per task.
class ServicerManeuverDistances {
 public:
  ServicerManeuverDistances(const Scenario& scenario, const CollisionWorld& world, const TargetMotion& target,
                            int num_samples)
      : ServicerManeuverDistances(scenario, scenario.servicer_maneuver, world, target, num_samples) {}
  /// The same for another manoeuvre than the scenario's (its start, duration and profile): an online
  /// plan's wait at its start point is a manoeuvre from that point to itself.
  ServicerManeuverDistances(const Scenario& scenario, const ServicerManeuverSpec& spec, const CollisionWorld& world,
                            const TargetMotion& target, int num_samples);

  struct Row {
    double distance = 0.0;       ///< least sampled signed distance [m]
    double t = 0.0;              ///< its instant [s]
    Vector2d gradient = Vector2d::Zero();  ///< d distance / d (MP x, MP z) there
  };
  int num_rows() const { return static_cast<int>(combos_.size()); }
  std::string RowName(int row) const;   ///< "(robot body, target body)"
  double RowMargin(int row) const;      ///< the listed pair's margin, 0 for unlisted combinations [m]
  double SampleSpacing() const { return spacing_; }
  /// v of the file comment [m/s]: no distance changes faster.
  double SpeedBound() const { return speed_bound_; }
  /// The required least sampled distance of a row: margin + v dt / 2.
  double RequiredDistance(int row) const { return RowMargin(row) + 0.5 * speed_bound_ * spacing_; }
  void Evaluate(const Vector2d& mating_point, std::vector<Row>* rows) const;

 private:
  struct Combo {
    int robot = -1, target = -1;  ///< collision body indices
    double margin = 0.0;
  };
  const CollisionWorld& world_;
  Vector3d observation_point_;  ///< where the manoeuvre starts, in O
  std::vector<Combo> combos_;
  std::vector<double> times_, progress_;
  std::vector<Posed> X_O_robot_;             ///< robot shape frames with the base at the origin, per body
  std::vector<std::vector<Posed>> X_O_target_;  ///< [sample][body] Target shape frames
  std::vector<double> radius_;               ///< bounding-sphere radius of each body's shape (culling)
  double spacing_ = 0.0, speed_bound_ = 0.0;
};

/// The dense validator's check of phase 0 (ValidateTrajectory reports it).
struct ServicerManeuverCheck {
  bool planned = false;               ///< a mating point other than the OP was given
  Vector2d mating_point = Vector2d::Zero();
  ServicerManeuverFigures figures;
  double least_margin = 0.0;          ///< least (sampled distance - required distance) over the rows [m]
  std::string least_pair;
  double least_time = 0.0;
  int samples = 0;
  bool ok = true;
  std::vector<std::string> violations;
  std::set<CheckKind> fired;          ///< kServicerBox, kServicerSpeed, kServicerDistance
};
ServicerManeuverCheck CheckServicerManeuver(const Scenario& scenario, const TargetMotion& target,
                                            const Vector2d& mating_point);

/// The wait before the approach: an online plan that starts wait_s after its request's epoch keeps the
/// Servicer at rest at `start_point` (x, z in O), the arm at theta_in, over [t0 - wait_s, t0] while the
/// Target spins; every (robot body, Target body) combination checked as phase 0's are (sampled at the
/// scenario's check rate, inflated by the same bound). `planned` is wait_s > 0; speed and box are not
/// checked (nothing moves).
ServicerManeuverCheck CheckWaitAtStart(const Scenario& scenario, const TargetMotion& target,
                                       const Vector2d& start_point, double wait_s);

}  // namespace spingrasp
