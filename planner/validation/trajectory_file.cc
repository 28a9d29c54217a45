// CSV writer for manoeuvre trajectories.
#include "planner/validation/trajectory_file.h"

#include <algorithm>
#include <iomanip>
#include <sstream>

namespace spingrasp {

std::string TrajectoryCsvHeader(int n) {
  std::ostringstream o;
  o << "t,phase,base_px,base_py,base_pz,base_qw,base_qx,base_qy,base_qz";
  for (const char* name : {"theta", "theta_dot", "tau"})
    for (int j = 1; j <= n; ++j) o << ',' << name << j;
  o << ",ee_px,ee_py,ee_pz,ee_qw,ee_qx,ee_qy,ee_qz,grasp_px,grasp_py,grasp_pz,grasp_qw,grasp_qx,grasp_qy,grasp_qz"
    << ",least_distance,least_pair";
  return o.str();
}

void WriteTrajectoryCsv(std::ostream& out, const Scenario& scenario, const ManeuverTrajectory& trajectory,
                        const std::string& comment) {
  const int n = scenario.robot.num_joints();
  out << "# spingrasp trajectory v1; units: s, m, rad, rad/s, N m; quaternions w,x,y,z; frame O\n";
  out << "# scenario: " << scenario.name << " (" << scenario.content_hash << ")\n";
  for (std::size_t from = 0; from < comment.size();) {
    const std::size_t end = std::min(comment.find('\n', from), comment.size());
    out << "# " << comment.substr(from, end - from) << "\n";
    from = end + 1;
  }
  const ServicerManeuverCheck& phase0 = trajectory.servicer_maneuver;
  if (phase0.planned) {
    const Vector2d& op = scenario.servicer_maneuver.observation_point;
    out << "# servicer manoeuvre: from the Observation Point (" << op.x() << ", " << op.y() << ") to the mating point ("
        << phase0.mating_point.x() << ", " << phase0.mating_point.y() << ") m (x, z in O) over "
        << scenario.servicer_maneuver.duration << " s ending at t0; not sampled here\n";
  }
  out << TrajectoryCsvHeader(n) << "\n" << std::setprecision(12);
  // A stabilisation row's pair is one of the held Target's (StabilisationTrajectory::pairs, named "a/b"),
  // not of Scenario::pairs: its stabilisation sample is the next one after the grasp instant, which is
  // the tracking's last row.
  const StabilisationTrajectory& stabilisation = trajectory.stabilisation;
  std::size_t stabilisation_sample = 0;
  for (const ManeuverSample& s : trajectory.samples) {
    out << s.t << ',' << static_cast<int>(s.phase);
    for (int i = 0; i < 7; ++i) out << ',' << s.base(i);
    for (const Eigen::VectorXd* v : {&s.q, &s.qd, &s.tau})
      for (int j = 0; j < n; ++j) out << ',' << (*v)(j);
    for (const Posed* X : {&s.X_OE, &s.X_OG}) {
      const Eigen::Vector4d q = RotationToQuat(X->R);
      out << ',' << X->p.x() << ',' << X->p.y() << ',' << X->p.z() << ',' << q(0) << ',' << q(1) << ',' << q(2) << ','
          << q(3);
    }
    out << ',' << s.least_distance << ',';
    if (s.least_pair >= 0) {
      const CollisionPair& p = scenario.pairs[s.least_pair];
      out << scenario.collision_bodies[p.a].name << '-' << scenario.collision_bodies[p.b].name;
    } else if (s.phase == Phase::kStabilisation && ++stabilisation_sample < stabilisation.samples.size()) {
      const int k = stabilisation.samples[stabilisation_sample].least_pair;
      if (k >= 0 && static_cast<std::size_t>(k) < stabilisation.pair_names.size()) {
        std::string name = stabilisation.pair_names[static_cast<std::size_t>(k)];
        const std::size_t slash = name.find('/');
        if (slash != std::string::npos) name[slash] = '-';
        out << name;
      }
    }
    out << '\n';
  }
}

}  // namespace spingrasp
