// An approach solution made a validated, stabilised manoeuvre (complete_maneuver.h).
#include "planner/validation/complete_maneuver.h"

#include <algorithm>
#include <chrono>

namespace spingrasp {

namespace {
using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The stabilisation rounds after approach and tracking validated: each solve's phase appended to them
// and the whole manoeuvre checked; a quick round's failure resumes the solve from its p3.
void Stabilise(const Scenario& scenario, const TargetMotion& target_motion, const CompletionOptions& options,
               CompletedManeuver* out) {
  const auto stopped = [&] { return options.stop != nullptr && options.stop->load(); };
  const ManeuverTrajectory& simulated = out->trajectory;
  const StabilisationStart start = MakeStabilisationStart(scenario, target_motion, simulated.theta_grasp,
                                                          simulated.theta_dot_grasp, simulated.base_grasp,
                                                          simulated.theta_2plus);
  const int full_limit = options.stabilisation_solver.max_iterations;
  const int quick_limit = options.quick_iterations;
  const int rounds = quick_limit > 0 && quick_limit < full_limit ? 2 : 1;
  // The approach and tracking, validated, are kept for a second round rather than simulated again.
  const ManeuverTrajectory approach_and_tracking = rounds > 1 ? simulated : ManeuverTrajectory();
  Eigen::VectorXd p3_start = options.p3_start;
  bool stabilisation_validated = false;
  for (int round = 1; round <= rounds; ++round) {
    SolverOptions solver = options.stabilisation_solver;
    solver.max_iterations = rounds == 2 && round == 1 ? quick_limit : full_limit;
    if (options.solve_time_left) {
      const double left = options.solve_time_left();
      if (round > 1 && left <= 0.0) {
        out->out_of_time = true;
        break;
      }
      solver.max_cpu_time_s = std::max(0.05, std::min(solver.max_cpu_time_s, left) * options.cpu_scale);
    }
    if (stopped()) break;
    const auto t_stabilise = Clock::now();
    const StabilisationSolveResult stabilisation =
        SolveStabilisation(scenario, start, options.stabilisation, solver, p3_start);
    out->stabilisation_s += SecondsSince(t_stabilise);
    out->stabilisation_solves.push_back(stabilisation.solve);
    const auto t_validate = Clock::now();
    out->params.p3 = stabilisation.p3;
    if (round > 1) out->trajectory = approach_and_tracking;
    AppendStabilisation(scenario, out->params, options.simulation, &out->trajectory);
    out->report = ValidateTrajectory(scenario, out->trajectory, options.validation);
    // A validated p3 counts even if its solve was stopped (iteration limit, deadline) before it was
    // optimal.
    out->report.feasible = out->report.feasible && out->report.stabilisation_checked;
    stabilisation_validated = true;
    out->validation_s += SecondsSince(t_validate);
    if (stabilisation.solve.status == SolveStatus::kTimeLimit && !stopped()) out->out_of_time = true;
    if (out->report.feasible || out->out_of_time || stopped() || Converged(stabilisation.solve.status)) break;
    p3_start = stabilisation.p3;
  }
  // Stopped before any stabilisation was validated: approach and tracking alone are no plan.
  if (!stabilisation_validated) out->report.feasible = false;
}
}  // namespace

CompletedManeuver CompleteManeuver(const Scenario& scenario, ApproachProblem& problem,
                                   const Eigen::VectorXd& x_approach, const TargetMotion& target_motion,
                                   const ManeuverParameters& params, const CompletionOptions& options) {
  CompletedManeuver out;
  out.params = params;
  out.params.p3.resize(0);
  const auto t_validate = Clock::now();
  out.trajectory = SimulateManeuver(scenario, out.params, options.simulation);
  out.report = ValidateTrajectory(scenario, out.trajectory, options.validation);
  out.validation_s = SecondsSince(t_validate);
  // Stabilisation only where approach and tracking passed (paper III-B).
  if (out.report.feasible && options.plan_stabilisation) {
    if (options.solve_time_left && options.solve_time_left() <= 0.0) {
      out.out_of_time = true;
      out.trajectory = ManeuverTrajectory();
      out.gamma_margin = out.report.gamma_margin;
      return out;
    }
    out.stabilisation_ran = true;
    Stabilise(scenario, target_motion, options, &out);
  }
  out.validated = true;
  out.gamma_margin = out.report.gamma_margin;
  if (out.report.feasible || options.energy_when_infeasible) {
    NlpEvaluation eval;
    problem.Evaluate(x_approach, false, &eval);  // Gamma_energy: the spline's alone
    out.gamma_energy = problem.last_diagnostics().gamma_energy;
  }
  return out;
}

ValidationReport ValidateWholeManeuver(const Scenario& scenario, const ManeuverParameters& params,
                                       const SimulationOptions& simulation, const ValidationTolerances& validation,
                                       ManeuverTrajectory* trajectory) {
  *trajectory = SimulateManeuver(scenario, params, simulation);
  ValidationReport report = ValidateTrajectory(scenario, *trajectory, validation);
  report.feasible = report.feasible && report.stabilisation_checked;
  return report;
}

}  // namespace spingrasp
