// Global search: seeded random starts, approach solve, dense validation.
#include "planner/search/global_search.h"

#include "planner/search/initial_guess.h"
#include "planner/validation/complete_maneuver.h"
#include "planner/solver/finite_difference.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace spingrasp {

namespace {
std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
std::uint64_t Bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
}  // namespace

const char* ToString(MatingPointMode mode) {
  switch (mode) {
    case MatingPointMode::kOff: return "off";
    case MatingPointMode::kFree: return "free";
    case MatingPointMode::kFallback: return "fallback";
  }
  return "?";
}

std::optional<MatingPointMode> MatingPointModeFromString(std::string_view text) {
  for (MatingPointMode m : {MatingPointMode::kOff, MatingPointMode::kFree, MatingPointMode::kFallback}) {
    if (text == ToString(m)) return m;
  }
  return std::nullopt;
}

MatingPointMode MatingPointModeOf(const SearchOptions& options) {
  if (options.mating_point_fallback) return MatingPointMode::kFallback;
  return options.approach.free_mating_point ? MatingPointMode::kFree : MatingPointMode::kOff;
}

void SetMatingPointMode(MatingPointMode mode, SearchOptions* options) {
  options->approach.free_mating_point = mode == MatingPointMode::kFree;
  options->mating_point_fallback = mode == MatingPointMode::kFallback;
}

int MaxStartsRun(const SearchOptions& options) {
  return options.mating_point_fallback ? 2 * options.starts : options.starts;
}

SearchOptions SecondPassOptions(const SearchOptions& options) {
  SearchOptions second = options;
  second.mating_point_fallback = false;
  second.approach.free_mating_point = true;
  second.start_index_offset = options.start_index_offset + options.starts;
  return second;
}

StallRule TableStage1StallRule() {
  StallRule rule;
  rule.iterations = 30;
  rule.reduction = 0.9;
  rule.infeasibility = 0.1;
  return rule;
}

bool SearchOptions::IsValid(std::string* why) const {
  if (starts < 1 || starts > 10000) {
    if (why) *why = "starts must be in 1..10000, got " + std::to_string(starts);
    return false;
  }
  if (first_start < 0) {
    if (why) *why = "first_start must be >= 0, got " + std::to_string(first_start);
    return false;
  }
  if (stage2_max_iterations < 0) {
    if (why) *why = "stage2_max_iterations must be >= 0 (0: solver.max_iterations), got " + std::to_string(stage2_max_iterations);
    return false;
  }
  if (!(stage1_tolerance > 0) || !(stage1_tolerance <= 1)) {
    if (why) *why = "stage1_tolerance must be in (0, 1], got " + std::to_string(stage1_tolerance);
    return false;
  }
  if (!(stage1_handoff_violation >= 0)) {
    if (why) *why = "stage1_handoff_violation must be >= 0, got " + std::to_string(stage1_handoff_violation);
    return false;
  }
  std::string stall_why;
  if (!stage1_stall.IsValid(&stall_why)) {
    if (why) *why = "stage1_" + stall_why;
    return false;
  }
  if (mating_point_fallback && approach.free_mating_point) {
    if (why) *why = "mating_point_fallback needs approach.free_mating_point off (its first pass fixes the mating point)";
    return false;
  }
  if (start_index_offset < 0 || start_index_offset > 1000000) {
    if (why) *why = "start_index_offset must be in 0..1000000, got " + std::to_string(start_index_offset);
    return false;
  }
  if (base_aware_passes < 0 || base_aware_passes > 10) {
    if (why) *why = "base_aware_passes must be in 0..10, got " + std::to_string(base_aware_passes);
    return false;
  }
  return solver.IsValid(why) && stage1_row_screening.IsValid(why) && row_screening.IsValid(why) && simulation.integrator.IsValid(why);
}

std::uint64_t StartSeed(std::uint64_t table_seed, const GraspTask& task, int start_index) {
  std::uint64_t h = SplitMix64(table_seed);
  for (double v : {task.phi(0), task.phi(1), task.phi(2), task.spin_rate}) h = SplitMix64(h ^ Bits(v));
  return SplitMix64(h ^ static_cast<std::uint64_t>(start_index));
}

namespace {
// Worst violation of the tracking block's bounds at x (0 when it holds).
double TrackingBlockViolation(ApproachProblem& problem, const Eigen::VectorXd& x) {
  NlpEvaluation eval;
  if (!problem.Evaluate(x, false, &eval)) return INFINITY;
  return MaxConstraintViolation(problem, eval, problem.tracking_row_begin(), problem.num_constraints());
}
}  // namespace

namespace {
using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
void Record(const SolveResult& r, StartProfile::Solve* s) {
  s->total_s = r.time_s;
  s->value_s = r.value_time_s;
  s->derivative_s = r.derivative_time_s;
  s->iterations = r.iterations;
  s->evaluations = r.evaluations;
  s->derivative_evaluations = r.derivative_evaluations;
  s->status = r.status;
  s->infeasibility_history = r.infeasibility_history;
}
}  // namespace

StartOutcome RunStart(const Scenario& scenario, const GraspTask& task, int draw, const SearchOptions& options,
                      StartProfile* profile) {
  StartProfile unused;
  if (!profile) profile = &unused;
  *profile = StartProfile();
  const auto t_begin = Clock::now();
  StartOutcome out;
  out.start_index = draw + options.start_index_offset;
  out.seed = StartSeed(options.seed, task, draw);
  // Two stages: the approach alone first (from a random start the tracking law is meaningless far
  // from the pre-grasp pose: its commanded rates explode), then, from there, with the tracking
  // constraints that decide whether the grasp is reachable.
  ApproachOptions stage1_options = options.approach;
  stage1_options.constrain_tracking = false;
  ApproachProblem stage1(scenario, task, stage1_options);
  ApproachProblem problem(scenario, task, options.approach);
  const ApproachStartGuess guess =
      MakeApproachStartGuess(scenario, stage1, out.seed, options.project_start, options.base_aware_passes);
  out.initial_guess_residual = guess.residual;
  profile->guess_s = SecondsSince(t_begin);
  PrimalDual start;
  start.x = guess.x;
  auto solve_nlp = [&](NlpProblem& nlp, const PrimalDual& from, const SolverOptions& solver,
                       const RowScreeningOptions& screening) {
    if (options.finite_differences == 0) return SolveNlpWithRowScreening(nlp, from, solver, screening);
    FiniteDifferenceProblem fd(nlp, options.finite_differences == 1 ? FiniteDifferenceProblem::Scheme::kForward
                                                                    : FiniteDifferenceProblem::Scheme::kCentral);
    return SolveNlpWithRowScreening(fd, from, solver, screening);
  };
  SolverOptions stage1_solver = options.solver;
  if (options.stage1_stall.enabled()) stage1_solver.stall = options.stage1_stall;
  if (options.stage1_tolerance > stage1_solver.tolerance) {
    stage1_solver.tolerance = options.stage1_tolerance;
    stage1_solver.acceptable_tolerance = std::max(stage1_solver.acceptable_tolerance, options.stage1_tolerance);
  }
  SolveResult solve = solve_nlp(stage1, start, stage1_solver, options.stage1_row_screening);
  Record(solve, &profile->stage1);
  int iterations = solve.iterations;
  out.iterations_stage1 = solve.iterations;
  // Stage 1 only supplies stage 2's start: one stopped at its iteration limit on a feasible point
  // (not yet optimal) is as good a start as a converged one.
  // A stage 1 that left a feasible point behind hands that one on.
  const bool stage1_usable = Converged(solve.status) || (solve.status == SolveStatus::kIterationLimit &&
                                                         solve.max_violation <= options.stage1_handoff_violation);
  const bool stage1_best_feasible = !stage1_usable && options.use_best_feasible && solve.best_feasible.has_value();
  if ((stage1_usable || stage1_best_feasible) && options.approach.constrain_tracking) {
    PrimalDual from_stage1;
    from_stage1.x = stage1_best_feasible ? solve.best_feasible->x : solve.solution.x;
    out.stage1_tracking_violation = TrackingBlockViolation(problem, from_stage1.x);
    const SolveResult stage1_result = solve;
    SolverOptions stage2_solver = options.solver;
    if (options.stage2_max_iterations > 0) stage2_solver.max_iterations = options.stage2_max_iterations;
    solve = solve_nlp(problem, from_stage1, stage2_solver, options.row_screening);
    Record(solve, &profile->stage2);
    iterations += solve.iterations;
    solve.message = "stage 1 " + stage1_result.message + (stage1_best_feasible ? " (its best feasible point)" : "") +
                    ", stage 2 " + solve.message;
  }
  out.approach_status = solve.status;
  out.iterations_approach = iterations;
  out.solver_report = solve.BriefReport();
  // A solve that did not converge is validated at its best feasible point, if it evaluated one.
  out.from_best_feasible = !Converged(solve.status) && options.use_best_feasible && solve.best_feasible.has_value();
  const Eigen::VectorXd& x_approach = out.from_best_feasible ? solve.best_feasible->x : solve.solution.x;
  if (out.from_best_feasible) {
    std::ostringstream o;
    o << "; validated at its best feasible point (f=" << solve.best_feasible->f
      << " max_violation=" << solve.best_feasible->max_violation << ")";
    out.solver_report += o.str();
  }
  out.p1 = x_approach.head(problem.num_spline_parameters());
  if (problem.free_mating_point()) out.mating_point = problem.MatingPointOf(x_approach);
  if (Converged(solve.status) || out.from_best_feasible) {
    ManeuverParameters params;
    params.task = task;
    params.p1 = out.p1;
    params.mating_point = out.mating_point;
    params.interior_points = options.approach.interior_points;
    params.degree = options.approach.degree;
    CompletionOptions completion;
    completion.simulation = options.simulation;
    completion.stabilisation = options.stabilisation;
    completion.stabilisation_solver = options.solver;
    completion.energy_when_infeasible = true;
    const CompletedManeuver maneuver =
        CompleteManeuver(scenario, problem, x_approach, problem.target_motion(), params, completion);
    profile->validation_s += maneuver.validation_s;
    if (!maneuver.stabilisation_solves.empty()) {
      const SolveResult& stabilisation = maneuver.stabilisation_solves.back();
      Record(stabilisation, &profile->stabilisation);
      out.stabilisation_status = stabilisation.status;
      out.iterations_stabilisation = stabilisation.iterations;
      out.p3 = maneuver.params.p3;
      out.solver_report += "; stabilisation " + stabilisation.BriefReport();
    }
    out.feasible = maneuver.report.feasible;
    out.gamma_margin = maneuver.gamma_margin;
    out.worst_violation = maneuver.report.worst_violation;
    out.validation = maneuver.report.BriefReport();
    out.gamma_energy = maneuver.gamma_energy;
  } else {
    out.worst_violation = solve.max_violation;
  }
  out.time_s = SecondsSince(t_begin);
  return out;
}

void SearchResult::Summarise() {
  best_by_margin = first_found = -1;
  feasible_count = 0;
  for (int i = 0; i < static_cast<int>(starts.size()); ++i) {
    if (!starts[i].feasible) continue;
    ++feasible_count;
    if (first_found < 0 || starts[i].start_index < starts[first_found].start_index) first_found = i;
    if (best_by_margin < 0 || starts[i].gamma_margin < starts[best_by_margin].gamma_margin ||
        (starts[i].gamma_margin == starts[best_by_margin].gamma_margin &&
         starts[i].start_index < starts[best_by_margin].start_index))
      best_by_margin = i;
  }
}

std::string SearchResult::SummaryLine() const {
  std::ostringstream o;
  double solve_time = 0.0;
  int converged = 0;
  for (const StartOutcome& s : starts) {
    solve_time += s.time_s;
    converged += Converged(s.approach_status) ? 1 : 0;
  }
  o << task.ToString() << ": " << feasible_count << "/" << starts.size() << " feasible (" << converged
    << " approach solves converged)";
  if (second_pass) o << ", fell back to the mating point (the Observation Point's starts found nothing)";
  if (best_by_margin >= 0)
    o << ", best Gamma_margin " << starts[best_by_margin].gamma_margin << " (start " << starts[best_by_margin].start_index
      << "), first found start " << starts[first_found].start_index;
  o << ", " << time_s << " s wall, " << (starts.empty() ? 0.0 : solve_time / starts.size()) << " s per start";
  return o.str();
}

SearchResult RunSearchPasses(const GraspTask& task, const SearchOptions& options, const PassRunner& run_pass,
                             const SearchHooks& hooks) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("SearchOptions: " + why);
  const auto t_begin = std::chrono::steady_clock::now();
  SearchResult result;
  result.task = task;
  SearchOptions first = options;
  first.mating_point_fallback = false;
  result.starts = run_pass(first);
  result.stopped = static_cast<int>(result.starts.size()) < options.starts;
  const bool found = std::any_of(result.starts.begin(), result.starts.end(),
                                 [](const StartOutcome& s) { return s.feasible; });
  if (options.mating_point_fallback && !found && !result.stopped) {
    if (hooks.on_second_pass) hooks.on_second_pass(result.starts);
    result.second_pass = true;
    std::vector<StartOutcome> second = run_pass(SecondPassOptions(options));
    result.stopped = static_cast<int>(second.size()) < options.starts;
    for (StartOutcome& s : second) result.starts.push_back(std::move(s));
  }
  result.Summarise();
  result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  return result;
}

SearchResult RunSearch(const Scenario& scenario, const GraspTask& task, const SearchOptions& options,
                       const SearchHooks& hooks) {
  return RunSearchPasses(
      task, options,
      [&](const SearchOptions& pass) {
        std::vector<StartOutcome> starts;
        for (int i = pass.first_start; i < pass.first_start + pass.starts; ++i) {
          if (hooks.stop && hooks.stop()) break;
          starts.push_back(RunStart(scenario, task, i, pass));
          if (hooks.on_start) hooks.on_start(starts.back());
        }
        return starts;
      },
      hooks);
}

SearchResult RunSearch(const Scenario& scenario, const GraspTask& task, const SearchOptions& options,
                       const std::function<void(const StartOutcome&)>& progress) {
  SearchHooks hooks;
  hooks.on_start = progress;
  return RunSearch(scenario, task, options, hooks);
}

}  // namespace spingrasp
