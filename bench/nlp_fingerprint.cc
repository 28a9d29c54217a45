// The NLPs' values and exact derivatives at fixed points, as exact (hex) text: the approach problem in
// its option variants (stage 1 and 2, per-point and aggregated rows, limit aggregation, via-point
// limits, a free mating point, a grasp-time shift) and the stabilisation problem, each at seeded
// points near a straight-line start. A refactoring of planner/problem that must not change a bit of
// what the solvers see is checked by diffing this output before and after. Asserts nothing.
//   build/bin/nlp_fingerprint [SCENARIO_YAML (scenarios/reference/scenario.yaml)] > OUT
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "planner/model/scenario.h"
#include "planner/problem/approach_problem.h"
#include "planner/problem/stabilisation_phase.h"
#include "planner/problem/stabilisation_problem.h"
#include "planner/spline/joint_spline_layout.h"

using namespace spingrasp;

namespace {

void Print(const char* label, const Eigen::VectorXd& v) {
  std::printf("%s", label);
  for (int i = 0; i < v.size(); ++i) std::printf(" %a", v(i));
  std::printf("\n");
}

// Names, bounds, and at each point f, g, grad f and the Jacobian, and the problem's diagnostics line.
template <typename Problem, typename Diagnostics>
void Dump(const std::string& name, Problem& problem, const std::vector<Eigen::VectorXd>& points,
          const Diagnostics& diagnostics) {
  std::printf("== %s: %d variables, %d constraints\n", name.c_str(), problem.num_variables(), problem.num_constraints());
  for (int i = 0; i < problem.num_constraints(); ++i) std::printf("row %d %s\n", i, problem.ConstraintName(i).c_str());
  Eigen::VectorXd xl, xu, gl, gu;
  problem.VariableBounds(&xl, &xu);
  problem.ConstraintBounds(&gl, &gu);
  Print("xl", xl);
  Print("xu", xu);
  Print("gl", gl);
  Print("gu", gu);
  for (size_t p = 0; p < points.size(); ++p) {
    for (bool derivatives : {false, true}) {
      NlpEvaluation eval;
      const bool ok = problem.Evaluate(points[p], derivatives, &eval);
      std::printf("point %zu derivatives %d ok %d f %a\n", p, derivatives, ok, eval.f);
      Print("g", eval.g);
      if (derivatives) {
        Print("grad_f", eval.grad_f);
        for (int r = 0; r < eval.jac_g.rows(); ++r) Print("jac", eval.jac_g.row(r).transpose());
      }
      diagnostics(problem);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const Scenario scenario = LoadScenario(argc > 1 ? argv[1] : "scenarios/reference/scenario.yaml");
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.05);
  const Eigen::VectorXd lo = scenario.robot.LowerLimits(), hi = scenario.robot.UpperLimits();
  const auto approach_diagnostics = [](const ApproachProblem& p) {
    const ApproachDiagnostics& d = p.last_diagnostics();
    std::printf("diag %a %a %d %a %d\n", d.gamma_energy, d.min_signed_distance, d.min_distance_pair,
                d.max_joint_speed, d.integrator_steps);
  };
  struct Variant {
    std::string name;
    ApproachOptions options;
  };
  std::vector<Variant> variants;
  ApproachOptions o;
  variants.push_back({"stage2 default", o});
  o.constrain_tracking = false;
  o.initial_tracking_rate_fraction = 0.5;
  variants.push_back({"stage1 initial rates", o});
  o = ApproachOptions();
  o.distance_aggregation = 0.0;
  o.limit_aggregation = 0.1;
  variants.push_back({"per-point distances, aggregated limits", o});
  o = ApproachOptions();
  o.position_limits = ApproachOptions::PositionLimits::kViaPoints;
  o.speed_limits = ApproachOptions::SpeedLimits::kViaPoints;
  variants.push_back({"via-point limits", o});
  o = ApproachOptions();
  o.free_mating_point = true;
  variants.push_back({"free mating point", o});
  o = ApproachOptions();
  o.free_grasp_shift = true;
  o.grasp_shift_lower = -3.0;
  o.grasp_shift_upper = 3.0;
  variants.push_back({"grasp shift", o});
  for (const GraspTask& task : {GraspTask::FromDegrees(30, 0, 0, 4), GraspTask::FromDegrees(45, 15, 30, -2)}) {
    for (const Variant& v : variants) {
      ApproachProblem problem(scenario, task, v.options);
      std::vector<Eigen::VectorXd> points;
      for (int p = 0; p < 2; ++p) {
        Eigen::VectorXd theta(lo.size());
        for (int j = 0; j < theta.size(); ++j) theta(j) = 0.5 * (lo(j) + hi(j)) + 0.3 * (hi(j) - lo(j)) * noise(rng);
        Eigen::VectorXd x = problem.StraightLineTo(theta);
        for (int i = 0; i < x.size(); ++i) x(i) += 0.2 * noise(rng);
        points.push_back(x);
      }
      Dump(task.ToString() + " " + v.name, problem, points, approach_diagnostics);
    }
  }
  // The stabilisation from a grasp state of a straight-line approach's simulated end.
  const auto stabilisation_diagnostics = [](const StabilisationProblem& p) {
    const StabilisationDiagnostics& d = p.last_diagnostics();
    std::printf("diag %a %a %a %d %a %a %a %d\n", d.gamma_energy, d.acceleration_integral, d.min_signed_distance,
                d.min_distance_pair, d.max_force, d.max_torque, d.max_joint_speed, d.integrator_steps);
  };
  const GraspTask task = GraspTask::FromDegrees(30, 0, 0, 4);
  ApproachProblem approach(scenario, task);
  Eigen::VectorXd theta_grasp = 0.5 * (lo + hi), theta_dot = Eigen::VectorXd::Constant(lo.size(), 0.02);
  const StabilisationStart start = MakeStabilisationStart(scenario, approach.target_motion(), theta_grasp, theta_dot,
                                                          StateOfPose(Posed(Matrix3d::Identity(), Vector3d::Zero())), theta_grasp + 0.5 * theta_dot);
  for (int variant = 0; variant < 3; ++variant) {
    StabilisationOptions so;
    if (variant == 1) so.distance_aggregation = 0.0;
    if (variant == 2) {
      so.position_limits = StabilisationOptions::PositionLimits::kViaPoints;
      so.speed_limits = StabilisationOptions::SpeedLimits::kViaPoints;
    }
    StabilisationProblem problem(scenario, start, so);
    std::vector<Eigen::VectorXd> points;
    for (int p = 0; p < 2; ++p) {
      Eigen::VectorXd x = problem.InitialGuess();
      for (int i = 0; i < x.size(); ++i) x(i) += 0.1 * noise(rng);
      points.push_back(x);
    }
    Dump("stabilisation variant " + std::to_string(variant), problem, points, stabilisation_diagnostics);
  }
  return 0;
}
