// Online planning: grasp-time choice, warm-started approach solve, dense validation (online_planner.h).
#include "planner/lookup/online_planner.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <iomanip>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "planner/problem/servicer_maneuver.h"
#include "planner/search/global_search.h"
#include "planner/target/target_orientation.h"
#include "planner/validation/complete_maneuver.h"

namespace spingrasp {

namespace {

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Golden-section search of f on [a, b] (f unimodal there: the refinement around a scanned sample).
template <typename F>
double GoldenMinimum(const F& f, double a, double b, int iterations) {
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - r * (b - a), d = a + r * (b - a);
  double fc = f(c), fd = f(d);
  for (int i = 0; i < iterations; ++i) {
    if (fc <= fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - r * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + r * (b - a);
      fd = f(d);
    }
  }
  return fc <= fd ? c : d;
}

// A solver's one-line report with its wall time (SolveResult::BriefReport has none: it must compare
// equal across runs; an online plan's report is read for where its time went).
std::string TimedReport(const SolveResult& solve) {
  std::ostringstream o;
  o << solve.BriefReport() << " in " << std::setprecision(3) << solve.time_s << " s";
  return o.str();
}
}  // namespace

const char* ToString(OnlineMode mode) { return mode == OnlineMode::kPaper ? "paper" : "extended"; }

const char* ToString(OnlineStatus status) {
  switch (status) {
    case OnlineStatus::kSuccess: return "success";
    case OnlineStatus::kInfeasible: return "infeasible";
    case OnlineStatus::kNoEntry: return "no-entry";
    case OnlineStatus::kDeadline: return "deadline";
    case OnlineStatus::kCancelled: return "cancelled";
  }
  return "unknown";
}

OnlineRequest OnlineRequest::FromCardanAtEpoch(const TargetSpec& target, double phi1_deg, double phi2_deg,
                                               double phi3_deg, double spin_deg_s, double window_s) {
  const GraspTask task = GraspTask::FromDegrees(phi1_deg, phi2_deg, phi3_deg, spin_deg_s);
  OnlineRequest r;
  r.R_OT_epoch = TargetOrientationFromCardan(target, task.phi);
  r.spin_rate = task.spin_rate;
  r.prediction_window_s = window_s;
  return r;
}

OnlineRequest OnlineRequest::FromState(const TargetSpec& target, const Eigen::Vector4d& q_OT, const Vector3d& omega_O,
                                       double window_s) {
  const FlatSpinState state = FlatSpinFromState(target, q_OT, omega_O, 0.0);
  OnlineRequest r;
  r.R_OT_epoch = state.motion.Orientation(0.0);
  r.spin_rate = state.spin_rate;
  r.prediction_window_s = window_s;
  return r;
}

OnlineRequest OnlineRequest::FromKeyAtPaperGraspTime(const Scenario& scenario, const LookupKey& key, double window_s) {
  const GraspTask task = GraspTask::FromDegrees(key.phi1_deg, key.phi2_deg, key.phi3_deg, key.spin_deg_s);
  const TargetMotion motion =
      TargetMotion::FromCardan(scenario.target, task.phi, scenario.phases.GraspTime(), task.spin_rate);
  OnlineRequest r;
  r.R_OT_epoch = motion.Orientation(0.0);
  r.spin_rate = task.spin_rate;
  r.prediction_window_s = window_s;
  return r;
}

TargetMotion OnlineRequest::Motion(const TargetSpec& target) const {
  return TargetMotion(target, R_OT_epoch, 0.0, spin_rate);
}

GraspTask TaskAt(const TargetSpec& target, const TargetMotion& motion, double t) {
  GraspTask task;
  task.phi = CardanAnglesOf(target, motion.Orientation(t));
  task.spin_rate = motion.spin_rate();
  return task;
}

OnlineOptions::OnlineOptions() {
  // The request's budget bounds each solve, not the online preset's own cap.
  solver.max_cpu_time_s = 1e6;
  stabilisation_solver.max_cpu_time_s = 1e6;
  // The approach starts from a table entry's solution of a nearby task, so keep it: Ipopt's defaults
  // (adaptive barrier from mu 0.1, start pushed 1e-2 into its bounds) first move the iterate away
  // from the active collision and limit constraints and then back. A monotone barrier from mu 1e-4
  // with the start pushed 1e-6 in halved the iterations (docs/history/2026-12-15-*). Not for the
  // stabilisation: its warm start (the entry's p3 for another start state) is not near a solution,
  // and the same settings there took 30-150 iterations instead of 19-57.
  solver.mu_strategy = "monotone";
  solver.mu_init = 1e-4;
  solver.bound_push = 1e-6;
  // The dense validator, not optimality, decides a plan: the approach stops at the first iterate
  // within the acceptable level (Ipopt tol 1e-2 scaled, constraints 1e-5) instead of waiting three
  // iterations there, and aims at 1e-3 instead of 1e-4. On the paper's 100 trials (docs/history/
  // 2026-12-21-solve-time.md) the same 44 trials succeeded, in 25 approach iterations instead of 30
  // (median plan 0.72 -> 0.52 s); tol 1e-2 gave the same successes and no further gain.
  solver.tolerance = 1e-3;
  solver.acceptable_iterations = 1;
}

OnlineOptions OnlineOptions::Paper() { return OnlineOptions(); }

OnlineOptions OnlineOptions::Extended() {
  OnlineOptions o;
  o.mode = OnlineMode::kExtended;
  o.neighbours = 4;
  return o;
}

bool OnlineOptions::IsValid(std::string* why) const {
  std::ostringstream e;
  std::string metric_why;
  if (neighbours < 1) e << "neighbours must be >= 1, got " << neighbours;
  else if (parallel_candidates < 1 || parallel_candidates > 256)
    e << "parallel_candidates must be in [1, 256], got " << parallel_candidates;
  else if (!(std::isfinite(time_budget_s) && time_budget_s > 0)) e << "time_budget_s must be positive, got " << time_budget_s;
  else if (!metric.IsValid(&metric_why)) e << "metric: " << metric_why;
  else if (!(max_key_distance > 0)) e << "max_key_distance must be positive, got " << max_key_distance;
  else if (!(std::isfinite(scan_step_s) && scan_step_s > 0)) e << "scan_step_s must be positive, got " << scan_step_s;
  else if (!(std::isfinite(grasp_shift_s) && grasp_shift_s >= 0))
    e << "grasp_shift_s must be >= 0, got " << grasp_shift_s;
  else if (!(std::isfinite(validation_reserve_s) && validation_reserve_s >= 0))
    e << "validation_reserve_s must be >= 0, got " << validation_reserve_s;
  if (e.str().empty() && !solver.IsValid(&metric_why)) e << "solver: " << metric_why;
  if (e.str().empty() && !stabilisation_solver.IsValid(&metric_why)) e << "stabilisation_solver: " << metric_why;
  if (e.str().empty() && (cold_starts < 0 || cold_starts > 100000))
    e << "cold_starts must be in [0, 100000], got " << cold_starts;
  if (e.str().empty() && quick_stabilisation_iterations < 0)
    e << "quick_stabilisation_iterations must be >= 0, got " << quick_stabilisation_iterations;
  if (e.str().empty() && approach.free_mating_point)
    e << "approach.free_mating_point is set: freeing the mating point online is not implemented (a candidate "
         "starts at its entry's)";
  if (why) *why = e.str();
  return e.str().empty();
}

std::vector<GraspCandidate> ChooseCandidates(const Scenario& scenario, const std::vector<TableEntry>& entries,
                                             const OnlineRequest& request, const OnlineOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("OnlineOptions: " + why);
  const double t_first = scenario.phases.GraspTime();
  if (!(request.prediction_window_s >= t_first)) {
    throw std::invalid_argument("prediction window " + std::to_string(request.prediction_window_s) +
                                " s is shorter than the scenario's grasp time " + std::to_string(t_first) + " s");
  }
  const TargetMotion motion = request.Motion(scenario.target);
  auto make = [&](int entry, double t) {
    GraspCandidate c;
    c.entry = entry;
    c.grasp_time_s = t;
    c.task = TaskAt(scenario.target, motion, t);
    c.key = LookupKey::FromTask(c.task);
    c.distance = KeyDistance(c.key, entries[entry].key, options.metric);
    return c;
  };
  std::vector<GraspCandidate> out;
  if (options.mode == OnlineMode::kPaper) {
    const LookupKey key = LookupKey::FromTask(TaskAt(scenario.target, motion, t_first));
    for (const Neighbour& n : NearestEntries(entries, key, options.neighbours, options.metric)) {
      if (n.distance <= options.max_key_distance) out.push_back(make(n.index, t_first));
    }
    return out;
  }
  // Extended: the keys along the window once, then each entry's nearest sample, refined.
  const double t_last = request.prediction_window_s;
  const int n_samples = 1 + static_cast<int>(std::floor((t_last - t_first) / options.scan_step_s + 1e-9));
  std::vector<LookupKey> keys(n_samples);
  for (int i = 0; i < n_samples; ++i) keys[i] = LookupKey::FromTask(TaskAt(scenario.target, motion, t_first + i * options.scan_step_s));
  std::vector<GraspCandidate> per_entry;
  per_entry.reserve(entries.size());
  for (int e = 0; e < static_cast<int>(entries.size()); ++e) {
    int best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n_samples; ++i) {
      const double d = KeyDistance(keys[i], entries[e].key, options.metric);
      if (d < best_d) {  // strict: the earliest of equally near times
        best_d = d;
        best = i;
      }
    }
    const double a = std::max(t_first, t_first + (best - 1) * options.scan_step_s);
    const double b = std::min(t_last, t_first + (best + 1) * options.scan_step_s);
    const auto distance_at = [&](double t) {
      return KeyDistance(LookupKey::FromTask(TaskAt(scenario.target, motion, t)), entries[e].key, options.metric);
    };
    GraspCandidate c = make(e, t_first + best * options.scan_step_s);
    if (b > a) {
      const GraspCandidate refined = make(e, GoldenMinimum(distance_at, a, b, 30));
      if (refined.distance < c.distance) c = refined;
    }
    per_entry.push_back(c);
  }
  std::sort(per_entry.begin(), per_entry.end(), [](const GraspCandidate& x, const GraspCandidate& y) {
    return x.distance < y.distance || (x.distance == y.distance && x.entry < y.entry);
  });
  for (const GraspCandidate& c : per_entry) {
    if (static_cast<int>(out.size()) >= options.neighbours) break;
    if (c.distance <= options.max_key_distance) out.push_back(c);
  }
  return out;
}

std::string OnlinePlanResult::BriefReport() const {
  std::ostringstream o;
  o << ToString(status);
  if (status == OnlineStatus::kSuccess) {
    o << ": grasp at " << grasp_time_s << " s, entry " << entry << " at distance " << key_distance << ", Gamma_margin "
      << validation.gamma_margin << ", least distance " << validation.least_distance << " m, mating point ("
      << mating_point(0) << ", " << mating_point(1) << ") m";
  } else {
    o << ": " << message;
  }
  o << "; " << attempts.size() << " attempt(s), look-up " << lookup_s << " s, solve " << solve_s << " s, validation "
    << validation_s << " s, total " << total_s << " s";
  return o.str();
}

namespace {

// What one candidate gave: its attempt record, and on success the plan.
struct CandidateOutcome {
  OnlineAttempt attempt;
  bool out_of_time = false;  ///< the request's budget ended during it (not a stop by another candidate)
  ManeuverParameters params;
  ManeuverTrajectory trajectory;
  ValidationReport report;
  double gamma_energy = 0.0;
};

// An online plan's parameters. Phase 0 is the Servicer's manoeuvre to a mating point other than the
// Observation Point, or else its wait there, the arm at theta_in, from the epoch until the approach
// starts (grasp_time_s is since the epoch).
ManeuverParameters OnlinePlanParameters(const Scenario& scenario, const GraspTask& task, const Eigen::VectorXd& p1,
                                        const Vector2d& mating_point, double grasp_time_s,
                                        const ApproachOptions& approach) {
  ManeuverParameters params;
  params.task = task;
  params.p1 = p1;
  if (mating_point != scenario.servicer_maneuver.observation_point) params.mating_point = mating_point;
  else params.wait_s = WaitBeforeApproach(scenario, grasp_time_s);
  params.interior_points = approach.interior_points;
  params.degree = approach.degree;
  return params;
}

// One candidate through the manoeuvre pipeline: the approach solve warm-started from the entry, its
// dense validation, then the stabilisation (quick round, resumed only if its plan fails the check) and
// the whole manoeuvre validated. Every solve ends at `solve_deadline` or when `*stop` becomes true.
// Thread-safe: it shares nothing mutable with other candidates.
CandidateOutcome TryCandidate(const Scenario& scenario, const TableEntry& entry, const GraspCandidate& c,
                              const OnlineOptions& options, const ApproachOptions& approach, double window_s,
                              Clock::time_point t_begin, Clock::time_point solve_deadline,
                              const std::atomic<bool>* stop, int threads) {
  CandidateOutcome out;
  OnlineAttempt& attempt = out.attempt;
  attempt.candidate = c;
  const auto stopped = [&] { return stop != nullptr && stop->load(); };
  const double remaining = options.time_budget_s - SecondsSince(t_begin);
  // The entry's p1 is a warm start for the base position its search started from.
  ApproachOptions candidate_approach = approach;
  if (entry.mating_point) candidate_approach.fixed_mating_point = *entry.mating_point;
  if (options.grasp_shift_s > 0.0) {
    // Never before the paper-mode grasp time (the manoeuvre would start before the epoch), never
    // after the prediction window.
    candidate_approach.free_grasp_shift = true;
    candidate_approach.grasp_shift_lower = std::max(-options.grasp_shift_s, scenario.phases.GraspTime() - c.grasp_time_s);
    candidate_approach.grasp_shift_upper = std::min(options.grasp_shift_s, window_s - c.grasp_time_s);
  }
  ApproachProblem problem(scenario, c.task, candidate_approach);
  attempt.mating_point = problem.MatingPointOf(entry.p1);  // fixed: x is not read
  const int n_shift = candidate_approach.free_grasp_shift ? 1 : 0;
  if (entry.p1.size() + n_shift != problem.num_variables()) {
    attempt.solve_status = SolveStatus::kEvaluationError;
    attempt.report = "entry p1 has " + std::to_string(entry.p1.size()) + " parameters, the approach problem " +
                     std::to_string(problem.num_variables() - n_shift);
    return out;
  }
  Eigen::VectorXd xl, xu;
  problem.VariableBounds(&xl, &xu);
  PrimalDual start;
  start.x = Eigen::VectorXd::Zero(problem.num_variables());  // the shift, if any, from 0 (the look-up's time)
  start.x.head(entry.p1.size()) = entry.p1;
  start.x = start.x.cwiseMax(xl).cwiseMin(xu);
  // Ipopt 3.11's max_cpu_time counts the process's CPU time, which `threads` solves advance together:
  // the budget's share is scaled by them, and the wall-clock deadline is what ends the plan.
  const double cpu_scale = static_cast<double>(threads);
  SolverOptions solver = options.solver;
  solver.max_cpu_time_s =
      std::max(0.05, std::min(solver.max_cpu_time_s, remaining - options.validation_reserve_s) * cpu_scale);
  solver.deadline = solve_deadline;
  solver.stop = stop;
  const auto t_solve = Clock::now();
  const SolveResult solve = SolveNlp(problem, start, solver);
  attempt.solve_s = SecondsSince(t_solve);
  attempt.solve_status = solve.status;
  attempt.iterations = solve.iterations;
  attempt.report = "solve: " + TimedReport(solve);
  // A solve that stopped short but left a feasible point behind has that point validated.
  const bool from_best_feasible = !Converged(solve.status) && options.use_best_feasible && solve.best_feasible;
  if (!Converged(solve.status)) {
    // A solve stopped by the budget (its wall-clock deadline, or a max_cpu_time the budget set) ends
    // the plan (after its best feasible point, if any, has been validated in the reserve); one
    // stopped by its own smaller cap (solver.max_cpu_time_s) is a failed candidate, and one stopped
    // because another candidate won is neither.
    const bool budget_cap = solver.max_cpu_time_s >= (remaining - options.validation_reserve_s) * cpu_scale - 1e-9;
    out.out_of_time = solve.status == SolveStatus::kTimeLimit && !stopped() &&
                      (budget_cap || Clock::now() >= solve_deadline);
    if (!from_best_feasible || stopped()) return out;
  }
  if (from_best_feasible) {
    std::ostringstream o;
    o << "; its best feasible point (f=" << solve.best_feasible->f << ") taken";
    attempt.report += o.str();
  }
  const auto t_validate = Clock::now();
  const Eigen::VectorXd x_solved = from_best_feasible ? solve.best_feasible->x : solve.solution.x;
  // A shifted grasp is the same manoeuvre started that much later: the task becomes the Target's
  // orientation at the shifted grasp time, p1 is unchanged.
  const TargetMotion target_motion = problem.TargetMotionAt(x_solved);
  if (n_shift == 1) {
    const double shift = problem.GraspShiftOf(x_solved);
    GraspCandidate& shifted = attempt.candidate;
    attempt.grasp_shift_s = shift;
    shifted.grasp_time_s = c.grasp_time_s + shift;
    shifted.task = TaskAt(scenario.target, target_motion, scenario.phases.GraspTime());
    shifted.key = LookupKey::FromTask(shifted.task);
    shifted.distance = KeyDistance(shifted.key, entry.key, options.metric);
    std::ostringstream o;
    o << "; grasp shifted by " << shift << " s";
    attempt.report += o.str();
  }
  ManeuverParameters& params = out.params;
  params = OnlinePlanParameters(scenario, attempt.candidate.task, x_solved.head(entry.p1.size()), attempt.mating_point,
                                attempt.candidate.grasp_time_s, approach);
  // As the global search does: stabilisation only once approach and tracking passed, then the whole
  // manoeuvre validated; the solves share the budget, the validation reserve kept back.
  CompletionOptions completion;
  completion.simulation = options.simulation;
  completion.validation = options.validation;
  completion.plan_stabilisation = options.plan_stabilisation;
  completion.stabilisation = options.stabilisation;
  completion.stabilisation_solver = options.stabilisation_solver;
  completion.stabilisation_solver.deadline = solve_deadline;
  completion.stabilisation_solver.stop = stop;
  // The entry's p3 when it fits the layout (a table built with other options may not), else
  // SolveStabilisation's own guess. The first round stops after quick_stabilisation_iterations; the
  // validator, not optimality, decides, so the solve is resumed only when that round's plan fails.
  const bool p3_fits =
      entry.p3.size() == JointSplineLayout::StabilisationParameterCount(scenario.robot.num_joints(),
                                                                        options.stabilisation.interior_points);
  if (p3_fits) completion.p3_start = entry.p3;
  completion.quick_iterations = options.quick_stabilisation_iterations;
  completion.solve_time_left = [&] { return options.time_budget_s - SecondsSince(t_begin) - options.validation_reserve_s; };
  completion.cpu_scale = cpu_scale;
  completion.stop = stop;
  const double set_up_s = SecondsSince(t_validate);
  CompletedManeuver maneuver = CompleteManeuver(scenario, problem, x_solved, target_motion, params, completion);
  attempt.validation_s = set_up_s + maneuver.validation_s;
  attempt.solve_s += maneuver.stabilisation_s;
  out.out_of_time = out.out_of_time || maneuver.out_of_time;  // the approach solve may have spent the budget
  if (!maneuver.validated) {
    attempt.report += "; approach and tracking validated, no time left for the stabilisation";
    return out;
  }
  attempt.stabilisation_ran = maneuver.stabilisation_ran;
  for (size_t round = 0; round < maneuver.stabilisation_solves.size(); ++round) {
    const SolveResult& stabilisation = maneuver.stabilisation_solves[round];
    attempt.stabilisation_status = stabilisation.status;
    attempt.stabilisation_iterations.push_back(stabilisation.iterations);
    attempt.report += (round == 0 ? "; stabilisation: " : "; stabilisation resumed: ") + TimedReport(stabilisation);
  }
  attempt.validated = true;
  attempt.feasible = maneuver.report.feasible;
  attempt.report += "; validation: " + maneuver.report.BriefReport();
  out.params = std::move(maneuver.params);
  out.gamma_energy = maneuver.gamma_energy;
  out.trajectory = std::move(maneuver.trajectory);
  out.report = std::move(maneuver.report);
  return out;
}

// What the cold starts gave: one attempt per start that ran, and the first that validated.
struct ColdStartOutcome {
  std::vector<OnlineAttempt> attempts;
  std::optional<StartOutcome> winner;
  bool out_of_time = false, cancelled = false;
};

// Seeded starts of the global search at `task` on `threads` threads until one validates, all have
// run, the budget ends or the caller cancels; the others stop at their next solver iteration.
ColdStartOutcome RunColdStarts(const Scenario& scenario, const GraspTask& task, const OnlineOptions& options,
                               Clock::time_point t_begin, Clock::time_point solve_deadline, int threads,
                               const std::function<bool()>& cancel) {
  ColdStartOutcome out;
  std::atomic<bool> stop{false};
  SearchOptions search;
  search.seed = options.cold_start_seed;
  search.approach = options.approach;
  search.stabilisation = options.stabilisation;
  search.simulation = options.simulation;
  search.solver.linear_solver = options.solver.linear_solver;
  search.solver.deadline = solve_deadline;
  search.solver.stop = &stop;
  // Ipopt's max_cpu_time counts the process: the threads' share of the budget, the deadline decides.
  search.solver.max_cpu_time_s =
      std::max(0.05, (options.time_budget_s - SecondsSince(t_begin) - options.validation_reserve_s) * threads);
  std::vector<std::optional<StartOutcome>> starts(options.cold_starts);
  std::atomic<int> next{0};
  std::mutex mutex;
  int winner = -1;
  const auto work = [&] {
    for (;;) {
      const int draw = next.fetch_add(1);
      if (draw >= options.cold_starts || stop.load()) break;
      if (options.time_budget_s - SecondsSince(t_begin) < 2.0 * options.validation_reserve_s) {
        std::lock_guard<std::mutex> lock(mutex);
        out.out_of_time = true;
        break;
      }
      StartOutcome o = RunStart(scenario, task, draw, search);
      std::lock_guard<std::mutex> lock(mutex);
      if (o.feasible && winner < 0 && !stop.load()) {
        winner = draw;
        stop = true;
      }
      if (o.approach_status == SolveStatus::kTimeLimit && winner < 0 && Clock::now() >= solve_deadline)
        out.out_of_time = true;
      starts[draw] = std::move(o);
      if (threads == 1 && cancel && winner < 0 && cancel()) {
        out.cancelled = true;
        stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (int draw = 0; draw < options.cold_starts; ++draw) {
    if (!starts[draw]) continue;
    const StartOutcome& o = *starts[draw];
    OnlineAttempt a;
    a.candidate.entry = -1;
    a.candidate.grasp_time_s = scenario.phases.GraspTime();
    a.candidate.task = task;
    a.candidate.key = LookupKey::FromTask(task);
    a.solve_status = o.approach_status;
    a.iterations = o.iterations_stage1 + o.iterations_approach;
    a.validated = !o.validation.empty();
    a.feasible = o.feasible;
    a.solve_s = o.time_s;
    a.report = "cold start " + std::to_string(draw) + ": " + o.solver_report +
               (o.validation.empty() ? std::string() : "; validation: " + o.validation);
    out.attempts.push_back(std::move(a));
  }
  if (winner >= 0) out.winner = std::move(starts[winner]);
  return out;
}

// What the table candidates gave: each one's outcome (unset: not tried), the winner (-1: none).
struct CandidateRun {
  std::vector<std::optional<CandidateOutcome>> outcomes;
  int winner = -1, threads = 1;
  bool out_of_time = false, cancelled = false;
};

CandidateRun RunCandidates(const Scenario& scenario, const std::vector<TableEntry>& entries,
                           const std::vector<GraspCandidate>& candidates, const OnlineRequest& request,
                           const OnlineOptions& options, const ApproachOptions& approach, Clock::time_point t_begin,
                           Clock::time_point solve_deadline, const std::function<bool()>& cancel) {
  // Candidates are taken in order (nearest first) by `threads` solver threads; the first plan that
  // validates wins and the others are stopped at their next solver iteration. With one thread this
  // is the sequential loop: candidate after candidate until one validates or the budget ends.
  const int n = static_cast<int>(candidates.size());
  CandidateRun run;
  const int threads = run.threads = std::max(1, std::min(options.parallel_candidates, n));
  std::vector<std::optional<CandidateOutcome>>& outcomes = run.outcomes;
  outcomes.resize(n);
  std::atomic<bool> stop{false};
  std::atomic<int> next{0};
  std::mutex mutex;
  std::condition_variable finished;
  int& winner = run.winner;
  int running = threads;
  bool& out_of_time = run.out_of_time;
  bool& cancelled = run.cancelled;
  std::exception_ptr failure;
  const auto work = [&] {
    for (;;) {
      if (stop.load()) break;
      const int i = next.fetch_add(1);
      if (i >= n) break;
      const double remaining = options.time_budget_s - SecondsSince(t_begin);
      if (remaining < 2.0 * options.validation_reserve_s || remaining <= 0.0) {
        std::lock_guard<std::mutex> lock(mutex);
        out_of_time = true;
        break;
      }
      CandidateOutcome o;
      try {
        o = TryCandidate(scenario, entries[candidates[i].entry], candidates[i], options, approach,
                         request.prediction_window_s, t_begin, solve_deadline, threads > 1 ? &stop : nullptr, threads);
      } catch (...) {
        // Rethrown on the caller's thread once every thread has ended (an exception must not leave one).
        std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
        stop = true;
        break;
      }
      std::lock_guard<std::mutex> lock(mutex);
      const bool won = o.attempt.feasible && winner < 0 && !cancelled;
      if (won) {
        winner = i;
        stop = true;
      }
      if (o.out_of_time) {
        out_of_time = true;
        stop = true;  // the budget is spent for every candidate
      }
      outcomes[i] = std::move(o);
      if (threads == 1 && cancel && !won && !out_of_time && cancel()) {
        cancelled = true;
        stop = true;
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    --running;
    finished.notify_all();
  };
  if (threads == 1) {
    if (cancel && cancel()) {
      cancelled = true;
      running = 0;
    } else {
      work();
    }
  } else {
    std::vector<std::thread> pool;
    pool.reserve(threads);
    for (int t = 0; t < threads; ++t) pool.emplace_back(work);
    {
      // The cancel callback is asked here, on the caller's thread, as the candidates run.
      std::unique_lock<std::mutex> lock(mutex);
      while (running > 0) {
        finished.wait_for(lock, std::chrono::milliseconds(20));
        if (running > 0 && winner < 0 && !cancelled && cancel) {
          lock.unlock();
          const bool asked = cancel();
          lock.lock();
          if (asked && winner < 0) {
            cancelled = true;
            stop = true;
          }
        }
      }
    }
    for (std::thread& t : pool) t.join();
  }
  if (failure) std::rethrow_exception(failure);
  return run;
}

}  // namespace

OnlinePlanResult PlanOnline(const Scenario& scenario, const std::vector<TableEntry>& entries,
                            const OnlineRequest& request, const OnlineOptions& options,
                            const std::function<bool()>& cancel) {
  const auto t_begin = Clock::now();
  OnlinePlanResult result;
  const TargetMotion motion = request.Motion(scenario.target);
  result.query_key = LookupKey::FromTask(TaskAt(scenario.target, motion, scenario.phases.GraspTime()));
  const std::vector<GraspCandidate> candidates = ChooseCandidates(scenario, entries, request, options);
  result.lookup_s = SecondsSince(t_begin);
  if (candidates.empty()) {
    result.status = OnlineStatus::kNoEntry;
    std::ostringstream m;
    if (entries.empty()) {
      m << "the table has no feasible entries";
    } else {
      const Neighbour n = NearestEntry(entries, result.query_key, options.metric);
      result.key_distance = n.distance;
      m << "no entry within " << options.max_key_distance << " of the key (nearest in paper mode: "
        << entries[n.index].key.ToString() << " at " << n.distance << ")";
    }
    result.message = m.str();
    result.total_s = SecondsSince(t_begin);
    return result;
  }

  ApproachOptions approach = options.approach;
  approach.constrain_tracking = true;
  // Every solve of the request stops here (SolverOptions::deadline), keeping validation_reserve_s of
  // the budget for the re-simulation and validation after it.
  const Clock::time_point solve_deadline =
      t_begin + std::chrono::duration_cast<Clock::duration>(
                    std::chrono::duration<double>(options.time_budget_s - options.validation_reserve_s));

  CandidateRun run =
      RunCandidates(scenario, entries, candidates, request, options, approach, t_begin, solve_deadline, cancel);
  const int n = static_cast<int>(candidates.size());
  const int threads = run.threads, winner = run.winner;
  std::vector<std::optional<CandidateOutcome>>& outcomes = run.outcomes;
  bool out_of_time = run.out_of_time, cancelled = run.cancelled;

  // The attempts in candidate order; those stopped by the winner say so.
  for (int i = 0; i < n; ++i) {
    if (!outcomes[i]) continue;
    OnlineAttempt& a = outcomes[i]->attempt;
    if (winner >= 0 && i != winner && !a.feasible && a.solve_status == SolveStatus::kTimeLimit)
      a.report += "; stopped: candidate " + std::to_string(winner + 1) + " validated first";
    result.solve_s += a.solve_s;
    result.validation_s += a.validation_s;
    result.entry = a.candidate.entry;
    result.key_distance = a.candidate.distance;
    result.attempts.push_back(a);
  }
  if (winner >= 0) {
    CandidateOutcome& w = *outcomes[winner];
    const GraspCandidate& c = w.attempt.candidate;
    result.status = OnlineStatus::kSuccess;
    result.entry = c.entry;
    result.key_distance = c.distance;
    result.grasp_time_s = c.grasp_time_s;
    result.time_offset_s = c.grasp_time_s - scenario.phases.GraspTime();
    result.task = c.task;
    result.p1 = w.params.p1;
    result.p3 = w.params.p3;
    result.mating_point = w.attempt.mating_point;
    result.gamma_energy = w.gamma_energy;
    result.trajectory = std::move(w.trajectory);
    result.validation = std::move(w.report);
    result.message = "validated after " + std::to_string(result.attempts.size()) + " attempt(s)" +
                     (threads > 1 ? " on " + std::to_string(threads) + " threads (candidate " +
                                        std::to_string(winner + 1) + " won)"
                                  : std::string());
    result.total_s = SecondsSince(t_begin);
    return result;
  }
  const int table_attempts = static_cast<int>(result.attempts.size());
  if (options.cold_starts > 0 && !cancelled && !out_of_time) {
    const GraspTask task = TaskAt(scenario.target, motion, scenario.phases.GraspTime());
    ColdStartOutcome cold = RunColdStarts(scenario, task, options, t_begin, solve_deadline,
                                          std::max(1, options.parallel_candidates), cancel);
    for (OnlineAttempt& a : cold.attempts) {
      result.solve_s += a.solve_s;
      result.attempts.push_back(std::move(a));
    }
    cancelled = cold.cancelled;
    out_of_time = cold.out_of_time;
    if (cold.winner) {
      // RunStart validated the start but keeps no trajectory: the plan is simulated once more here for
      // the reply, with the online plan's phase 0 (the wait from the epoch when the scenario's t0 > 0),
      // and this validation is the plan's gate, as for a table candidate.
      const auto t_validate = Clock::now();
      const StartOutcome& w = *cold.winner;
      const Vector2d mating_point = w.mating_point.value_or(scenario.servicer_maneuver.observation_point);
      ManeuverParameters params = OnlinePlanParameters(scenario, task, w.p1, mating_point,
                                                       scenario.phases.GraspTime(), options.approach);
      params.p3 = w.p3;
      result.validation =
          ValidateWholeManeuver(scenario, params, options.simulation, options.validation, &result.trajectory);
      result.validation_s += SecondsSince(t_validate);
      if (result.validation.feasible) {
        result.status = OnlineStatus::kSuccess;
        result.entry = -1;
        result.cold_start = w.start_index;
        result.key_distance = 0.0;
        result.grasp_time_s = scenario.phases.GraspTime();
        result.time_offset_s = 0.0;
        result.task = task;
        result.p1 = w.p1;
        result.p3 = w.p3;
        result.mating_point = mating_point;
        result.gamma_energy = w.gamma_energy;
        result.message = "validated after " + std::to_string(result.attempts.size()) + " attempt(s): the " +
                         std::to_string(table_attempts) + " table candidate(s) failed, cold start " +
                         std::to_string(w.start_index) + " validated";
        result.total_s = SecondsSince(t_begin);
        return result;
      }
    }
  }
  std::ostringstream m;
  const int tried = static_cast<int>(result.attempts.size());
  if (cancelled) {
    result.status = OnlineStatus::kCancelled;
    m << "cancelled after " << tried << " attempt(s)";
    result.message = m.str();
    result.total_s = SecondsSince(t_begin);
    return result;
  }
  if (out_of_time) {
    result.status = OnlineStatus::kDeadline;
    m << "time budget of " << options.time_budget_s << " s spent after " << tried << " of " << candidates.size()
      << " candidate(s) without a validated plan";
  } else {
    result.status = OnlineStatus::kInfeasible;
    m << "none of " << tried << " candidate(s) gave a validated plan";
  }
  if (!result.attempts.empty()) m << " (last: " << result.attempts.back().report << ")";
  result.message = m.str();
  result.total_s = SecondsSince(t_begin);
  return result;
}

}  // namespace spingrasp
