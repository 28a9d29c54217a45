// Online planning (paper III-E): from the Target's predicted flat spin over
// the prediction window, choose grasp times and table entries (the look-up), warm-start the approach
// NLP from each chosen entry's p1 with the online solver options, re-simulate and validate; the
// first plan that passes the dense validator is the answer. No DDS, no SQLite.
//
// Time: t = 0 is the epoch of the request's state. The scenario's own clock starts the manoeuvre at
// its t0 and grasps at GraspTime() = t0 + t_f1 + t_f2; a plan that grasps at t_g (since the epoch)
// runs the scenario's manoeuvre shifted by t_g - GraspTime() (so it starts at t_g - t_f1 - t_f2 when
// t0 = 0). The approach problem fixes the grasp at the scenario's GraspTime() with the Target's
// Cardan angles given there, so choosing t_g is choosing the GraspTask whose angles are those of the
// predicted orientation at t_g (the flat spin is time-invariant, so the shifted motion is the same).
//
// Modes:
// - paper: the grasp time is fixed at t_g = GraspTime() (the manoeuvre starts at the epoch + t0);
//   the key there, the nearest entry (OnlineOptions::neighbours, 1 in the paper preset).
// - extended (the paper's proposed improvement): every entry gets the grasp time in
//   [GraspTime(), prediction window] whose key is nearest to it (scanned every scan_step_s, then
//   refined by golden-section search around the best sample); the entries with the smallest such
//   distances are tried, nearest first.
//
// Candidates run one after another, or OnlineOptions::parallel_candidates at once on threads: the
// first plan that validates wins and the other solves stop (SolverOptions::stop).
//
// Each candidate: the approach NLP with the tracking constraints (stage 2 of the global search) from
// the entry's p1, keeping that warm start (OnlineOptions() sets a monotone barrier from a small mu);
// if approach and tracking validate, the stabilisation NLP from the entry's p3 (as RunStart does), a
// few iterations first and resumed only if that plan fails validation; then the whole manoeuvre is
// validated. Success = that validation passed.
//
// Mating point (phase 0): an entry of a table whose search freed it carries one; that candidate's
// approach starts there (ApproachOptions::fixed_mating_point, the entry's p1 being the warm start for
// that base position), and the validated manoeuvre includes the Servicer's manoeuvre to it. An entry
// without one starts where options.approach fixes it (the Observation Point by default); a plan that
// starts after the epoch (extended mode, a grasp-time shift) waits there, the arm at theta_in, and
// that wait is its phase 0, checked for collisions with the spinning Target (CheckWaitAtStart).
//
// Grasp-time shift (OnlineOptions::grasp_shift_s): the paper's online NLP has N = 17 variables, the
// spline's 14, the mating point's 2 and the grasp time. Here the grasp time can be the 15th
// (ApproachOptions::free_grasp_shift, exact derivatives through the Target's motion); the mating
// point stays at the entry's (freeing it online would need the Servicer's 200 s manoeuvre to it
// inside the prediction window).
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "planner/lookup/lookup_key.h"
#include "planner/problem/approach_problem.h"
#include "planner/problem/stabilisation_phase.h"
#include "planner/solver/solver.h"
#include "planner/validation/maneuver.h"

namespace spingrasp {

enum class OnlineMode { kPaper, kExtended };
const char* ToString(OnlineMode mode);  ///< "paper", "extended"

/// The Target's predicted motion as the planner receives it: a flat spin about the major axis.
struct OnlineRequest {
  Matrix3d R_OT_epoch = Matrix3d::Identity();  ///< orientation at the epoch (t = 0)
  double spin_rate = 0.0;                      ///< [rad/s], right-handed about the major axis
  double prediction_window_s = 100.0;          ///< the motion is known on [0, window]

  /// Cardan angles [deg] of the orientation at the epoch (not at the grasp) and the spin rate [deg/s].
  static OnlineRequest FromCardanAtEpoch(const TargetSpec& target, double phi1_deg, double phi2_deg,
                                         double phi3_deg, double spin_deg_s, double window_s = 100.0);
  /// Quaternion q_OT (w, x, y, z) and angular velocity omega_O [rad/s] at the epoch; throws
  /// std::invalid_argument (FlatSpinFromState) if omega is not a flat spin about the major axis.
  static OnlineRequest FromState(const TargetSpec& target, const Eigen::Vector4d& q_OT, const Vector3d& omega_O,
                                 double window_s = 100.0);
  /// The state whose key at the paper-mode grasp time (scenario.phases.GraspTime() after the epoch)
  /// is `key`: the evaluation protocol draws keys at the grasp time, as the paper does.
  static OnlineRequest FromKeyAtPaperGraspTime(const Scenario& scenario, const LookupKey& key,
                                               double window_s = 100.0);

  TargetMotion Motion(const TargetSpec& target) const;  ///< t_ref = 0 (the epoch)
};

/// The key (Cardan angles of R_OT(t), spin) and the exact GraspTask of the predicted motion at t.
GraspTask TaskAt(const TargetSpec& target, const TargetMotion& motion, double t);

struct OnlineOptions {
  OnlineMode mode = OnlineMode::kPaper;
  int neighbours = 1;            ///< entries tried (>= 1), nearest first
  /// Candidates solved at once, each on its own thread (1: one after another). The first plan that
  /// validates wins and the other solves stop at their next iteration; every thread has ended when
  /// PlanOnline returns. Needs a thread-safe linear solver (KktLdl: SolverOptions::linear_solver);
  /// with MUMPS the solves queue on its process-wide lock.
  int parallel_candidates = 1;
  double time_budget_s = 10.0;   ///< wall time for the whole plan, look-up to validation
  LookupMetric metric;
  /// Entries farther than this from their key are not tried (no-entry when none is near enough).
  double max_key_distance = std::numeric_limits<double>::infinity();
  double scan_step_s = 0.1;      ///< extended mode: grasp-time sampling step
  /// Time kept for the re-simulation and validation after a solve (its Ipopt max_cpu_time is the
  /// remaining budget minus this, and every solve's SolverOptions::deadline, a wall-clock stop since
  /// Ipopt 3.11 counts CPU time only, is the request's start + time_budget_s - this); a candidate is
  /// not started with less than twice this left.
  double validation_reserve_s = 0.5;
  /// The grasp-time shift as an NLP variable (the paper's online N = 17 counts it; here with the 14
  /// spline parameters, the mating point staying at the entry's): each candidate's approach may grasp
  /// up to this many seconds before or after the look-up's grasp time, never before the paper-mode
  /// grasp time (the manoeuvre cannot start before the epoch) nor after the prediction window. 0: the
  /// grasp time is the look-up's.
  double grasp_shift_s = 0.0;
  /// When every table candidate has failed (not for lack of time): up to this many seeded starts of
  /// the global search (RunStart with the table's search settings and this solver's linear solver) at
  /// the request's paper-mode key, as many at once as parallel_candidates, within what is left of the
  /// budget; the first that validates is the plan (entry -1). 0: off, the paper's planner. For keys
  /// no entry's solution carries over to (docs/benchmarks.md: how often a trial's key has a feasible
  /// manoeuvre at all).
  int cold_starts = 0;
  std::uint64_t cold_start_seed = 1;  ///< SearchOptions::seed of those starts
  /// constrain_tracking is forced on (stage 2 of the global search); free_mating_point must be off
  /// (not implemented online); fixed_mating_point is replaced by an entry's mating point if it has one.
  ApproachOptions approach;
  /// SolverOptions::Online() with no cap of its own on CPU time (max_cpu_time_s = 1e6): each solve
  /// gets what is left of time_budget_s. A smaller max_cpu_time_s caps every candidate's solve; a
  /// deadline set here is replaced by the one from time_budget_s.
  SolverOptions solver = SolverOptions::Online();
  /// The stabilisation solve's options (its CPU cap and deadline come from the budget, as above).
  SolverOptions stabilisation_solver = SolverOptions::Online();
  /// The stabilisation is solved first with at most this many iterations and the plan validated; only
  /// a plan that fails the dense check has its solve resumed (from that p3, up to
  /// stabilisation_solver.max_iterations). The validator, not optimality, decides success, as in the
  /// global search. Measured (docs/history/2026-12-15-*): with 5, the 8 plans near entries that validate
  /// after a full solve (15-113 iterations) all validated. 0: one solve with the full limit.
  int quick_stabilisation_iterations = 5;
  SimulationOptions simulation;
  ValidationTolerances validation;
  /// Plan the stabilisation phase (p3) too; false stops after approach and tracking (then a success
  /// carries no p3 and its validation says "stabilisation not planned").
  bool plan_stabilisation = true;
  StabilisationOptions stabilisation;
  /// An approach solve that stops without converging (its iteration limit or the deadline) but
  /// evaluated a feasible point (SolveResult::best_feasible) has that point validated, as the global
  /// search does (SearchOptions::use_best_feasible). false: only converged solves are validated.
  bool use_best_feasible = true;

  OnlineOptions();
  static OnlineOptions Paper();     ///< fixed grasp time, the nearest entry only
  static OnlineOptions Extended();  ///< grasp-time choice, the 4 nearest in turn
  bool IsValid(std::string* why) const;
};

/// One (grasp time, entry) pair to try.
struct GraspCandidate {
  int entry = -1;             ///< index into the entries
  double grasp_time_s = 0.0;  ///< since the epoch
  GraspTask task;             ///< exact angles at grasp_time_s
  LookupKey key;              ///< task in degrees
  double distance = 0.0;      ///< KeyDistance(key, entry key)
};

/// The look-up of both modes (see the header comment), nearest first, at most options.neighbours,
/// none farther than options.max_key_distance. Throws std::invalid_argument on invalid options or a
/// prediction window shorter than the scenario's GraspTime().
std::vector<GraspCandidate> ChooseCandidates(const Scenario& scenario, const std::vector<TableEntry>& entries,
                                             const OnlineRequest& request, const OnlineOptions& options);

enum class OnlineStatus {
  kSuccess,     ///< a plan passed the dense validator
  kInfeasible,  ///< every candidate tried, none validated
  kNoEntry,     ///< no table entry (near enough) to start from
  kDeadline,    ///< the time budget ran out before a plan validated
  kCancelled,   ///< the cancel callback asked to stop
};
const char* ToString(OnlineStatus status);  ///< "success", "infeasible", "no-entry", "deadline", "cancelled"

/// What happened to one candidate.
struct OnlineAttempt {
  /// The look-up's candidate; after a solve with the grasp-time shift, its grasp time, task, key and
  /// distance are those of the shifted grasp (grasp_shift_s from the look-up's grasp time).
  GraspCandidate candidate;
  double grasp_shift_s = 0.0;
  Vector2d mating_point = Vector2d::Zero();  ///< where its approach starts (x, z in O) [m]
  SolveStatus solve_status = SolveStatus::kSolverError;              ///< the approach solve
  bool stabilisation_ran = false;
  SolveStatus stabilisation_status = SolveStatus::kSolverError;      ///< of its last round, if it ran
  /// Iterations of each stabilisation round: one entry, or two when the quick round's plan failed
  /// validation and its solve was resumed (OnlineOptions::quick_stabilisation_iterations).
  std::vector<int> stabilisation_iterations;
  int iterations = 0;
  bool validated = false;      ///< the dense check ran
  bool feasible = false;       ///< and passed
  double solve_s = 0.0, validation_s = 0.0;  ///< solves (approach + stabilisation), dense checks
  std::string report;          ///< solver and validator one-liners
};

struct OnlinePlanResult {
  OnlineStatus status = OnlineStatus::kNoEntry;
  std::string message;         ///< why, for every status but success; a summary for success
  // The plan (set on success).
  double grasp_time_s = 0.0;   ///< since the epoch
  double time_offset_s = 0.0;  ///< epoch time = scenario time + this (grasp_time_s - GraspTime())
  GraspTask task;
  Eigen::VectorXd p1, p3;      ///< p3 empty only with plan_stabilisation false
  /// Where the plan's approach starts (x, z in O) [m]: its entry's mating point, else the one
  /// options.approach fixes (the Observation Point by default).
  Vector2d mating_point = Vector2d::Zero();
  ManeuverTrajectory trajectory;  ///< scenario time; add time_offset_s for time since the epoch
  ValidationReport validation;
  double gamma_energy = 0.0;
  /// Index into the entries of the plan's (or the last tried) entry; -1 for a plan from a cold start.
  int entry = -1;
  int cold_start = -1;         ///< the cold start (draw) that gave the plan, else -1
  /// Look-up distance from query_key to `entry`'s key; for kNoEntry to the nearest entry's (entry
  /// stays -1), 0 when the table has none.
  double key_distance = 0.0;
  LookupKey query_key;         ///< the key at the paper-mode grasp time (both modes, for reports)
  // Timings [s].
  double lookup_s = 0.0, solve_s = 0.0, validation_s = 0.0, total_s = 0.0;
  std::vector<OnlineAttempt> attempts;
  std::string BriefReport() const;
};

/// Plans one request. `entries` are the table's entries (their p1 must fit the approach problem:
/// mismatched entries are skipped as attempts with an evaluation error). `cancel`, when given, is
/// asked between candidates (with parallel candidates: every 20 ms on the calling thread, and a true
/// answer stops the running solves). Throws std::invalid_argument on invalid options or request.
OnlinePlanResult PlanOnline(const Scenario& scenario, const std::vector<TableEntry>& entries,
                            const OnlineRequest& request, const OnlineOptions& options,
                            const std::function<bool()>& cancel = nullptr);

}  // namespace spingrasp
