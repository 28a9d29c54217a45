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
    // Where an exact gradient's time goes: the approach without the tracking block (the search's
    // stage 1), then with one part switched off at a time; the differences are the parts' costs.
    const GraspTask task = GraspTask::FromDegrees(30, 0, 0, 4);
    NlpEvaluation eval;
    auto time_gradient = [&](const char* name, const ApproachOptions& o) {
      ApproachProblem problem(scenario, task, o);
      const double value = bench::TimePerCall([&] { problem.Evaluate(p, false, &eval); }, 10, 5);
      const double gradient = bench::TimePerCall([&] { problem.Evaluate(p, true, &eval); }, 3, 5);
      std::printf("%-44s %10.3f us values, %10.3f us gradients (%.1f values)\n", name, value * 1e6, gradient * 1e6,
                  gradient / value);
      return gradient;
    };
    ApproachOptions stage1;
    stage1.constrain_tracking = false;
    const double full = time_gradient("stage 1 (no tracking block)", stage1);
    ApproachOptions no_collision = stage1;
    no_collision.check_collisions = false;
    const double without_distances = time_gradient("  without collision rows", no_collision);
    ApproachOptions one_point = stage1;
    one_point.quadrature_points = 1;
    const double one_point_quadrature = time_gradient("  with 1 quadrature point per span", one_point);
    std::printf("%-44s %10.3f us (distance rows), %.3f us (Gamma quadrature, by %d/%d of the difference)\n",
                "  gradient parts", (full - without_distances) * 1e6,
                (full - one_point_quadrature) * 1e6 * stage1.quadrature_points / (stage1.quadrature_points - 1),
                stage1.quadrature_points, stage1.quadrature_points - 1);
  }
  {
    // Gamma_energy's quadrature error: Gauss-Legendre with 1..4 points per knot span at five seeded
    // straight-line approaches, relative to 5 points per span (the most nlp_rows.h tabulates).
    std::printf("# Gamma_energy relative to 5 points per span (5 seeded approaches): points per span: worst |error|\n");
    const GraspTask task = GraspTask::FromDegrees(30, 0, 0, 4);
    std::mt19937 gamma_rng(11);
    std::vector<Eigen::VectorXd> points;
    for (int i = 0; i < 5; ++i)
      points.push_back(layout.StraightLineParameters(
          scenario.theta_in + 0.5 * Eigen::VectorXd::NullaryExpr(7, [&] { return u(gamma_rng); })));
    auto gamma_at = [&](int per_span, const Eigen::VectorXd& x) {
      ApproachOptions o;
      o.constrain_tracking = false;
      o.quadrature_points = per_span;
      ApproachProblem problem(scenario, task, o);
      NlpEvaluation eval;
      problem.Evaluate(x, false, &eval);
      return problem.last_diagnostics().gamma_energy;
    };
    std::vector<double> reference;
    for (const auto& x : points) reference.push_back(gamma_at(5, x));
    for (int per_span : {1, 2, 3, 4}) {
      double worst = 0;
      for (size_t i = 0; i < points.size(); ++i)
        worst = std::max(worst, std::abs(gamma_at(per_span, points[i]) - reference[i]) / reference[i]);
      std::printf("  %d points per span%28s %10.2e\n", per_span, "", worst);
    }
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
