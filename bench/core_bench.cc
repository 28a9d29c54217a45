// Planning core I benchmark: time per rigid-body algorithm, per simulated approach (with integrator
// steps), per all-pairs signed distance, and per evaluation of the approach constraints at the via
// points (values only, and with exact AD derivatives). Prints figures; asserts nothing.
//   build/bin/core_bench [scenario.yaml]
#include <algorithm>
#include <cstdio>
#include <random>

#include "bench/bench_util.h"
#include "planner/collision/collision_world.h"
#include "planner/dynamics/algorithms.h"
#include "planner/model/scenario.h"
#include "planner/problem/approach_problem.h"
#include "planner/problem/spline_trajectory.h"

using namespace spingrasp;

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : "scenarios/reference/scenario.yaml";
  const Scenario scenario = LoadScenario(path);
  const MultibodyModel& robot = scenario.robot;
  bench::PrintMachine("core_bench: planning core I");
  std::printf("# scenario %s: %d joints, %zu collision bodies, %zu pairs, via points %d, integrator tol %g\n",
              scenario.name.c_str(), robot.num_joints(), scenario.collision_bodies.size(), scenario.pairs.size(),
              scenario.tolerances.via_points, scenario.tolerances.integrator_tolerance);
  MultibodyData<double> data(robot);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::VectorXd q = scenario.theta_in + 0.3 * Eigen::VectorXd::NullaryExpr(7, [&] { return u(rng); });
  const Eigen::VectorXd qd = 0.3 * Eigen::VectorXd::NullaryExpr(7, [&] { return u(rng); });
  const Eigen::VectorXd qdd = 0.3 * Eigen::VectorXd::NullaryExpr(7, [&] { return u(rng); });
  const Vector6d V = Vector6d::Constant(0.01);
  volatile double sink = 0;
  auto report = [](const char* name, double s) { std::printf("%-44s %10.3f us\n", name, s * 1e6); };
  report("forward kinematics (all bodies, in O)",
         bench::TimePerCall([&] { ForwardKinematics(robot, data, Posed::Identity(), q); sink = data.X_O[7].p(0); }, 20000));
  report("composite inertia (CRBA: I_C, H_bm, H_m)",
         bench::TimePerCall([&] { CompositeInertia(robot, data, q); sink = data.I_C(0, 0); }, 20000));
  report("RNEA (floating base)", bench::TimePerCall([&] { sink = Rnea(robot, data, q, V, qd, V, qdd)(0); }, 20000));
  report("floating-base inverse dynamics",
         bench::TimePerCall([&] { sink = FloatingBaseInverseDynamics(robot, data, q, V, qd, qdd).tau(0); }, 20000));
  {
    MultibodyData<AdScalar> ad(robot);
    VecX<AdScalar> qa(7);
    for (int i = 0; i < 7; ++i) qa(i) = AdVariable(q(i), 14, i);
    report("composite inertia, AdScalar (14 directions)",
           bench::TimePerCall([&] { CompositeInertia(robot, ad, qa); sink = ad.I_C(0, 0).value(); }, 2000));
  }
  // A straight-line approach to a perturbed configuration.
  const JointSplineLayout layout =
      JointSplineLayout::Approach(ApproachLayoutSpec{scenario.phases.approach, scenario.theta_in, 1, 4, 7});
  const Eigen::VectorXd p = layout.StraightLineParameters(q);
  SplineTrajectory traj(layout, p, scenario.phases.t0);
  BaseMotionOptions opt;
  opt.abs_tolerance = opt.rel_tolerance = scenario.tolerances.integrator_tolerance;
  int steps = 0, rhs = 0;
  report("simulated approach (Odeint dopri5, 10 s)", bench::TimePerCall([&] {
           const auto r = IntegrateBaseMotion(robot, traj.AsFunction(), StateOfPose(Posed::Identity()), Vector6d::Zero(),
                                              0.0, scenario.phases.approach, {}, SampleMode::kDenseOutput, opt);
           steps = static_cast<int>(r.step_times.size()) - 1;
           rhs = r.rhs_evaluations;
         }, 20, 5));
  std::printf("%-44s %10d steps, %d RHS evaluations\n", "  integrator work at tol 1e-9", steps, rhs);
  {
    CollisionWorld world(scenario);
    ForwardKinematics(robot, data, Posed::Identity(), q);
    SignedDistanceRequest req;
    SignedDistanceResult res;
    const Posed X_OT(Matrix3d::Identity(), scenario.target.p_O_com);
    report("all pairs' signed distances (one config)",
           bench::TimePerCall([&] { ComputeSignedDistances(world, robot, data, X_OT, req, &res); sink = res.least_distance; }, 2000));
  }
  {
    ApproachProblem problem(scenario, GraspTask::FromDegrees(30, 0, 0, 4));
    NlpEvaluation eval;
    report("approach constraints + cost, values", bench::TimePerCall([&] { problem.Evaluate(p, false, &eval); }, 10, 5));
    report("approach constraints + cost, exact gradients", bench::TimePerCall([&] { problem.Evaluate(p, true, &eval); }, 3, 5));
    std::printf("%-44s %10d variables, %d constraints, %d integrator steps\n", "  problem size", problem.num_variables(),
                problem.num_constraints(), problem.last_diagnostics().integrator_steps);
  }
  return sink > 1e300 ? 1 : 0;
}
