// reach_scan: the reach geometry of grasp tasks, no solves. For each key (phi1 phi2 phi3 spin, degrees
// and deg/s) it prints the grasp frame G in O at the pre-grasp time (t0 + approach) and at the grasp,
// G's distance from the shoulder (arm_joint_2's origin with the base at rest, taken from the model),
// and the range of distances from the shoulder to the wrist centres the approach cone allows
// (wrist centre = G - (d_pre + tool length) along an approach axis rotated about x_G within the
// scenario's approach_cone_deg, 5 deg steps). The stretched arm reaches its wrist centre at ~1.55 m
// (scenarios/reference/README.md). Base recoil is ignored: a necessary condition only.
//
//   build/bin/reach_scan [--scenario F] [--tool-length L (0.25 m)] phi1 phi2 phi3 spin [...]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "planner/model/scenario.h"
#include "planner/problem/grasp_task.h"

using namespace spingrasp;

int main(int argc, char** argv) {
  std::string scenario_path = "scenarios/reference/scenario.yaml";
  double tool_length = 0.25;
  std::vector<double> keys;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--scenario") && i + 1 < argc) {
      scenario_path = argv[++i];
    } else if (!std::strcmp(argv[i], "--tool-length") && i + 1 < argc) {
      tool_length = std::atof(argv[++i]);
    } else {
      char* end = nullptr;
      keys.push_back(std::strtod(argv[i], &end));
      if (end == argv[i] || *end != '\0') {
        std::fprintf(stderr, "reach_scan: '%s' is not a number\nusage: reach_scan [--scenario F] [--tool-length L] phi1 phi2 phi3 spin [...]\n", argv[i]);
        return 2;
      }
    }
  }
  if (keys.empty() || keys.size() % 4 != 0) {
    std::fprintf(stderr, "usage: reach_scan [--scenario F] [--tool-length L] phi1 phi2 phi3 spin [...] (groups of 4)\n");
    return 2;
  }
  const Scenario s = LoadScenario(scenario_path);
  // Shoulder: arm_joint_2's origin in O with the base at its initial pose (identity) and q = 0.
  const MultibodyModel& model = s.robot;
  int shoulder_body = -1;
  for (int b = 1; b < model.num_bodies(); ++b)
    if (model.body(b).joint_name == "arm_joint_2") shoulder_body = b;
  if (shoulder_body < 0) {
    std::fprintf(stderr, "reach_scan: no joint named arm_joint_2 in the model\n");
    return 2;
  }
  // At q = 0 every joint's frame is its X_PJ; chain them from the shoulder up to the base.
  Posed X = model.body(shoulder_body).X_PJ;
  for (int p = model.body(shoulder_body).parent; p > 0; p = model.body(p).parent) X = model.body(p).X_PJ * X;
  const Vector3d shoulder = X.p;
  const double behind = s.gripper.d_pre + tool_length;
  const double cone = s.gripper.approach_cone_deg;
  std::printf("# reach_scan: %s, shoulder (arm_joint_2) at (%.3f %.3f %.3f) m, wrist centre %.2f m behind G, cone +-%.0f deg\n",
              scenario_path.c_str(), shoulder(0), shoulder(1), shoulder(2), behind, cone);
  const double t_pre = s.phases.t0 + s.phases.approach, t_grasp = s.phases.GraspTime();
  for (size_t k = 0; k < keys.size(); k += 4) {
    const GraspTask task = GraspTask::FromDegrees(keys[k], keys[k + 1], keys[k + 2], keys[k + 3]);
    const TargetMotion motion = MakeTargetMotion(s, task);
    for (const double t : {t_pre, t_grasp}) {
      const Posed G = motion.GraspFramePose(t);
      const Vector3d x = G.R.col(0), z = G.R.col(2);
      double near = INFINITY, far = 0.0;
      for (double a = -cone; a <= cone + 1e-9; a += 5.0) {
        const double r = a * M_PI / 180.0;
        const Vector3d approach = std::cos(r) * z + std::sin(r) * x.cross(z);
        const double d = (G.p - behind * approach - shoulder).norm();
        near = std::min(near, d);
        far = std::max(far, d);
      }
      std::printf("(%g, %g, %g, %+g) t=%5.2f s  G=(%.2f %.2f %.2f)  x_G=(%.2f %.2f %.2f)  z_G=(%.2f %.2f %.2f)  |G-shoulder|=%.2f m  wrist centre %.2f..%.2f m\n",
                  keys[k], keys[k + 1], keys[k + 2], keys[k + 3], t, G.p(0), G.p(1), G.p(2), x(0), x(1), x(2), z(0), z(1),
                  z(2), (G.p - shoulder).norm(), near, far);
    }
  }
  return 0;
}
