// The look-up table's 4-D key (paper III-E): the Target's Cardan angles (phi1, phi2, phi3) [deg] at the
// grasp time and its spin rate [deg/s]; the weighted Euclidean metric on it with phi3 periodic; and
// nearest / k-nearest search over table entries. Entries come in as plain structs (no SQLite here).
//
// The metric, and why its weights are what they are:
//   d(a, b)^2 = w_a^2 [ (phi1_a - phi1_b)^2 + (phi2_a - phi2_b)^2 + wrap(phi3_a - phi3_b)^2 ]
//             + w_s^2 (spin_a - spin_b)^2
// with wrap() into (-180, 180] deg: phi3 is a rotation about the grasp point's position vector, so 0
// and 360 deg are the same orientation. phi1 and phi2 are not wrapped: on the Cardan branch
// (target_orientation.h) phi2 is in [-90, 90] and the table's phi1 covers the hemisphere facing the
// Servicer (|phi1| <= 90), where neither angle comes round again. (At gimbal lock, |phi2| = 90, phi1
// and phi3 trade off and the Euclidean distance overstates how far two orientations are apart; the
// demo region phi2 in [0, 45] is far from it.)
// w_a = 1 (degrees count as degrees). w_s, in degrees per (deg/s), converts a spin-rate difference
// into an orientation difference: the manoeuvre is planned for the orientation at the grasp time,
// and during the tracking phase (t_f2 = 2.5 s in the reference scenario) a spin-rate error of
// 1 deg/s puts the grasp frame 2.5 deg away from where the entry's tracking went, so w_s = 2.5. With
// the paper's grid (phi3 step 45 deg, spin +-4 deg/s) a query is then at most 22.5 deg from the
// nearest phi3 and 10 deg-equivalents from the nearer spin rate.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planner/dynamics/spatial.h"
#include "planner/problem/grasp_task.h"

namespace spingrasp {

/// One key in the user's units.
struct LookupKey {
  double phi1_deg = 0.0;
  double phi2_deg = 0.0;
  double phi3_deg = 0.0;
  double spin_deg_s = 0.0;

  static LookupKey FromTask(const GraspTask& task);
  std::string ToString() const;  ///< "(30, 0, 45, -4)"
};

struct LookupMetric {
  double angle_weight = 1.0;  ///< per degree of phi1, phi2, phi3
  double spin_weight = 2.5;   ///< degrees per deg/s of spin rate (see the header comment)
  /// false, saying why, for weights that are negative, not finite or both zero.
  bool IsValid(std::string* why) const;
};

/// An angle in degrees wrapped into (-180, 180].
double WrapDegrees(double angle_deg);

/// The metric above. Both keys must be finite (asserted only through the result being finite).
double KeyDistance(const LookupKey& a, const LookupKey& b, const LookupMetric& metric = LookupMetric());

/// One look-up table entry as the online planner uses it: a grid point and the feasible start that
/// represents it (best margin or first found, as the table reader chose).
struct TableEntry {
  LookupKey key;
  std::int64_t task_id = 0;    ///< the grid point's id in its table
  int start_index = 0;         ///< the chosen start of the global search
  double gamma_margin = 0.0;
  double gamma_energy = 0.0;
  Eigen::VectorXd p1;          ///< approach parameters (the warm start)
  Eigen::VectorXd p3;          ///< stabilisation parameters; empty when not planned
  /// Where the entry's approach starts (x, z in O) [m], when its table's search freed the mating point;
  /// unset: the scenario's Observation Point (the paper's table). p1 is the warm start for that start.
  std::optional<Vector2d> mating_point;
};

struct Neighbour {
  int index = -1;              ///< into the entries searched
  double distance = 0.0;
};

/// The k entries nearest to `query`, nearest first; ties go to the lower index (so the order is
/// deterministic). Fewer than k when there are fewer entries. Throws std::invalid_argument for k < 1,
/// an invalid metric or a non-finite query.
std::vector<Neighbour> NearestEntries(const std::vector<TableEntry>& entries, const LookupKey& query, int k,
                                      const LookupMetric& metric = LookupMetric());

/// The single nearest entry (the paper's look-up); index -1 when `entries` is empty.
Neighbour NearestEntry(const std::vector<TableEntry>& entries, const LookupKey& query,
                       const LookupMetric& metric = LookupMetric());

}  // namespace spingrasp
