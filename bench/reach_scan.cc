// reach_scan: the reach geometry of grasp tasks, no solves. For each key (phi1 phi2 phi3 spin, degrees
// and deg/s) it prints the grasp frame G in O at the pre-grasp time (t0 + approach) and at the grasp,
// G's distance from the shoulder (arm_joint_2's origin with the base at rest, taken from the model),
// and the range of distances from the shoulder to the wrist centres the approach cone allows
// (wrist centre = G - (d_pre + tool length) along an approach axis rotated about x_G within the
// scenario's approach_cone_deg, 5 deg steps). The stretched arm reaches its wrist centre at ~1.55 m
// (scenarios/reference/README.md). Base recoil is ignored: a necessary condition only.
//
// With --ik N it also solves the pre-grasp pose itself, from N random configurations inside the
// approach range (the global search's draw, then its damped-Newton projection, base held at rest):
// how many reach the 5 pre-grasp equalities, how many of those keep the approach axis inside the
// cone, and how many of those are collision-free at that instant, with the pair that stops the rest.
// A key where none survives is out of reach for any trajectory the NLP could find (base recoil
// aside); a key where many do but the global search finds nothing is limited by the path, not the
// end pose. For the clear poses it also runs the straight-line approach to them (the global
// search's initial guess, base free-floating) and prints the median base rotation and translation it
// ends with and how far the pre-grasp point then is from G: the recoil the NLP has to absorb. The
// same for the pre-grasp pose nearest theta_in (the projection seeded with theta_in itself), the
// smallest swing the arm can make.
//
//   build/bin/reach_scan [--scenario F] [--tool-length L (0.25 m)] [--ik N] phi1 phi2 phi3 spin [...]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "planner/collision/collision_world.h"
#include "planner/dynamics/algorithms.h"
#include "planner/model/scenario.h"
#include "planner/problem/approach_problem.h"
#include "planner/problem/grasp_task.h"
#include "planner/problem/servicer_maneuver.h"
#include "planner/search/global_search.h"
#include "planner/search/initial_guess.h"

using namespace spingrasp;

namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The --ik part (file comment): pre-grasp poses from the global search's random draws (table seed 1).
void ScanPreGraspPoses(const Scenario& s, const GraspTask& task, const TargetMotion& motion, const CollisionWorld& world,
                       int samples) {
  const MultibodyModel& robot = s.robot;
  const int n = robot.num_joints();
  const double t_pre = s.phases.t0 + s.phases.approach;
  const Posed X_OG = motion.GraspFramePose(t_pre), X_OT = motion.BodyPose(t_pre);
  const Eigen::VectorXd lo = robot.LowerLimits(), hi = robot.UpperLimits();
  const double f = s.tolerances.approach_range_fraction, cos_cone = std::cos(s.gripper.approach_cone_deg * M_PI / 180.0);
  MultibodyData<double> data(robot);
  SignedDistanceRequest request;
  SignedDistanceResult distances;
  int reached = 0, in_cone = 0, clear = 0;
  std::map<std::string, int> blocking;  // least pair of the reached, in-cone poses that collide
  std::vector<int> at_bound(n, 0);      // joints on the approach-range bound in poses that did not reach
  ApproachOptions approach_options;
  approach_options.constrain_tracking = false;
  ApproachProblem approach(s, task, approach_options);
  Eigen::VectorXd xl, xu;
  approach.VariableBounds(&xl, &xu);
  NlpEvaluation eval;
  std::vector<double> base_turn_deg, base_shift_m, pre_grasp_miss_m;
  // cos of the angle between the tool's approach axis and z_G at theta (base at rest); leaves the
  // configuration in `data` for least_distance_there().
  auto approach_cos_at = [&](const Eigen::VectorXd& theta) {
    ForwardKinematics(robot, data, Posed::Identity(), theta);
    return FramePose(robot, data, s.gripper.tool_frame).R.col(2).dot(X_OG.R.col(2));
  };
  auto least_distance_there = [&] {
    ComputeSignedDistances(world, robot, data, X_OT, request, &distances);
    return distances.least_distance;
  };
  // Base rotation [deg] and pre-grasp miss [m] at the end of the straight-line approach to theta.
  auto recoil = [&](const Eigen::VectorXd& theta, double* turn_deg, double* miss_m) {
    if (!approach.Evaluate(approach.StraightLineTo(theta).cwiseMax(xl).cwiseMin(xu), false, &eval)) return false;
    *turn_deg = Eigen::AngleAxisd(approach.last_diagnostics().X_OB_final.R).angle() * 180.0 / M_PI;
    *miss_m = eval.g.head<3>().norm();
    return true;
  };
  {
    const PreGraspIkResult nearest = ProjectOntoPreGrasp(s, motion, s.theta_in, 300);
    const double cone_deg = std::acos(std::clamp(approach_cos_at(nearest.theta), -1.0, 1.0)) * 180.0 / M_PI;
    const double least_distance = least_distance_there();
    double turn = NAN, miss = NAN;
    recoil(nearest.theta, &turn, &miss);
    std::printf("    pre-grasp pose nearest theta_in: residual %.2g, approach axis %.0f deg off z_G, least distance %.3f m; straight line to it turns the base %.1f deg, pre-grasp point %.3f m off G\n",
                nearest.residual, cone_deg, least_distance, turn, miss);
  }
  for (int k = 0; k < samples; ++k) {
    const Eigen::VectorXd seed = MakeApproachStartGuess(s, approach, StartSeed(1, task, k), false, 0).theta;
    const PreGraspIkResult ik = ProjectOntoPreGrasp(s, motion, seed, 300);
    if (ik.residual > 1e-4) {
      for (int j = 0; j < n; ++j) {
        const double mid = 0.5 * (lo(j) + hi(j)), bound = f * 0.5 * (hi(j) - lo(j));
        if (std::abs(std::abs(ik.theta(j) - mid) - bound) < 1e-6) ++at_bound[j];
      }
      continue;
    }
    ++reached;
    if (approach_cos_at(ik.theta) < cos_cone) continue;
    ++in_cone;
    if (least_distance_there() >= 0.0) {
      ++clear;
      double turn = 0.0, miss = 0.0;
      if (!recoil(ik.theta, &turn, &miss)) continue;
      base_turn_deg.push_back(turn);
      base_shift_m.push_back(approach.last_diagnostics().X_OB_final.p.norm());
      pre_grasp_miss_m.push_back(miss);
    } else {
      ++blocking[world.pair_name(distances.least_pair)];
    }
  }
  std::printf("    pre-grasp IK from %d approach-range samples (base at rest): %d reach it, %d of those inside the cone, %d of those collision-free",
              samples, reached, in_cone, clear);
  if (!blocking.empty()) {
    std::printf("; blocked by");
    for (const auto& [pair, count] : blocking) std::printf(" %s x%d", pair.c_str(), count);
  }
  if (!base_turn_deg.empty())
    std::printf("\n    straight-line approach to the clear poses (base free): base turned %.1f deg, moved %.3f m, pre-grasp point %.3f m off G (medians)",
                Median(base_turn_deg), Median(base_shift_m), Median(pre_grasp_miss_m));
  std::printf("\n    not reached: joints at their approach-range bound");
  for (int j = 0; j < n; ++j) std::printf(" %d:%d", j + 1, at_bound[j]);
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenario_path = "scenarios/reference/scenario.yaml";
  double tool_length = 0.25;
  int ik_samples = 0;
  std::vector<double> keys;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--scenario") && i + 1 < argc) {
      scenario_path = argv[++i];
    } else if (!std::strcmp(argv[i], "--tool-length") && i + 1 < argc) {
      tool_length = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--ik") && i + 1 < argc) {
      ik_samples = std::atoi(argv[++i]);
      if (ik_samples < 1) {
        std::fprintf(stderr, "reach_scan: --ik needs a positive number of samples, got '%s'\n", argv[i]);
        return 2;
      }
    } else {
      char* end = nullptr;
      keys.push_back(std::strtod(argv[i], &end));
      if (end == argv[i] || *end != '\0') {
        std::fprintf(stderr, "reach_scan: '%s' is not a number\nusage: reach_scan [--scenario F] [--tool-length L] [--ik N] phi1 phi2 phi3 spin [...]\n", argv[i]);
        return 2;
      }
    }
  }
  if (keys.empty() || keys.size() % 4 != 0) {
    std::fprintf(stderr, "usage: reach_scan [--scenario F] [--tool-length L] [--ik N] phi1 phi2 phi3 spin [...] (groups of 4)\n");
    return 2;
  }
  const Scenario s = LoadScenario(scenario_path);
  const CollisionWorld world(s);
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
  {
    MultibodyData<double> data(model);
    ForwardKinematics(model, data, Posed::Identity(), s.theta_in);
    const Vector3d tool = FramePose(model, data, s.gripper.tool_frame).p;
    std::printf("# at theta_in (base at rest) the tool point is at (%.2f %.2f %.2f) m\n", tool(0), tool(1), tool(2));
    // The sphere about the Target's com that its bodies sweep in any attitude, and how far the arm's
    // bodies at theta_in stay outside it: a start that is safe whatever the Target's attitude at t0.
    const double sweep = TargetReach(s);
    double clearance = INFINITY;
    std::string closest;
    for (const CollisionBody& b : s.collision_bodies) {
      if (b.on_target) continue;
      const Posed X_OG = data.X_O[b.robot_body] * b.X_BG;
      const Vector3d c = X_OG.Inverse() * s.target.p_O_com;  // the com in the geometry's frame
      double d = 0.0;
      if (b.shape.kind == CollisionShape::Kind::kBox) {
        const Vector3d h = 0.5 * b.shape.box_size;
        d = (c - c.cwiseMax(-h).cwiseMin(h)).norm();
      } else {
        const double z = std::clamp(c(2), -0.5 * b.shape.length, 0.5 * b.shape.length);
        d = (c - Vector3d(0, 0, z)).norm() - b.shape.radius;
      }
      if (d - sweep < clearance) {
        clearance = d - sweep;
        closest = b.name;
      }
    }
    std::printf("# at theta_in the robot's bodies clear the Target's swept sphere (radius %.2f m about its com) by %.3f m (%s)\n",
                sweep, clearance, closest.c_str());
  }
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
    {
      // The arm held at theta_in over the approach's first second: the Target must not sweep into it
      // before the arm can move (the approach starts at theta_in whatever the optimizer does).
      MultibodyData<double> data(model);
      ForwardKinematics(model, data, Posed::Identity(), s.theta_in);
      SignedDistanceRequest request;
      SignedDistanceResult distances;
      double least = INFINITY;
      std::string pair;
      for (double t = s.phases.t0; t <= s.phases.t0 + 1.0 + 1e-9; t += 0.1) {
        ComputeSignedDistances(world, model, data, motion.BodyPose(t), request, &distances);
        if (distances.least_distance < least) {
          least = distances.least_distance;
          pair = world.pair_name(distances.least_pair);
        }
      }
      std::printf("    arm at theta_in over [t0, t0 + 1 s]: least distance %.3f m (%s)\n", least, pair.c_str());
    }
    if (ik_samples > 0) ScanPreGraspPoses(s, task, motion, world, ik_samples);
  }
  return 0;
}
