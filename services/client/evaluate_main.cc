// spingrasp-evaluate: the paper's evaluation protocol (services/client/evaluation.h), in-process
// (PlanOnline against the table read from the database) or against spingrasp-daemon over DDS.
// --plots DIR writes the pictures (planning-time histogram, success by region and by spin; pictures.h),
// --view FILE the 3D replay of the first trial that succeeded (replay_page.h).
// Exit codes: 0 ran (whatever the success rate), 2 bad arguments or inputs, 3 internal error.
#include <cmath>
#include <unistd.h>

#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include <CLI/CLI.hpp>

#include "proto/bind_address.h"
#include "protocol/plan_codec.h"
#include "runtime/cli_main.h"
#include "services/client/evaluation.h"
#include "services/client/pictures.h"
#include "services/client/replay_page.h"
#include "services/common/plan_client.h"
#include "services/common/plan_service.h"
#include "storage/database_exit.h"

namespace {

using namespace spingrasp;
using namespace spingrasp::services;
using namespace spingrasp::protocol;
using namespace spingrasp::runtime;
using spingrasp::storage::WithDatabaseExitCodes;

TrialOutcome FromResult(const OnlinePlanResult& r, const std::vector<TableEntry>& entries) {
  TrialOutcome t;
  t.status = ToString(r.status);
  t.success = r.status == OnlineStatus::kSuccess;
  for (const OnlineAttempt& a : r.attempts) t.approach_ok = t.approach_ok || a.stabilisation_ran;
  t.grasp_time_s = r.grasp_time_s;
  if (r.entry >= 0) t.entry_key = entries[r.entry].key;
  t.key_distance = r.key_distance;
  t.attempts = static_cast<int>(r.attempts.size());
  t.lookup_s = r.lookup_s;
  t.solve_s = r.solve_s;
  t.validation_s = r.validation_s;
  t.total_s = r.total_s;
  t.gamma_margin = r.validation.gamma_margin;
  t.least_distance = r.validation.least_distance;
  // A success records its solver and validator one-liners (iterations, status), a failure why it failed.
  t.message = t.success && !r.attempts.empty() ? r.attempts.back().report : r.message;
  return t;
}

TrialRecord ToRecord(const TrialOutcome& o) {
  TrialRecord r;
  r.trial = o.trial;
  r.phi1_deg = o.key.phi1_deg;
  r.phi2_deg = o.key.phi2_deg;
  r.phi3_deg = o.key.phi3_deg;
  r.spin_deg_s = o.key.spin_deg_s;
  r.mode = o.mode;
  r.rule = o.rule;
  r.status = o.status;
  r.success = o.success;
  r.total_s = o.total_s;
  return r;
}

int Run(int argc, char** argv) {
  CLI::App app{
      "spingrasp-evaluate: the paper's protocol (IV-B): N seeded random trials, keys at the paper-mode grasp\n"
      "time with phi1 in [30, 60], phi2 in [0, 45], phi3 in [0, 45] deg, spin in [-4, 4] deg/s; success rate\n"
      "and planning times per configuration, next to the paper's 90% and 102 s mean. In-process by default\n"
      "(one PlanOnline per trial and configuration; --rule picks the entries), or --daemon: requests to\n"
      "spingrasp-daemon over DDS (the daemon's --rule applies; planning time = request-to-reply wall time).\n" +
      std::string(spingrasp::dds::kConfigurationHelp)};
  std::string db_path, table, csv_path, plots_dir, view_path, mode = "both", rule = "both";
  int trials = 100, domain = 0, paper_neighbours = 1, extended_neighbours = 4, candidate_threads = 1;
  std::uint64_t seed = 1;
  double budget = 10.0, window = 100.0;
  bool use_daemon = false, recheck = false;
  app.add_option("--db", db_path, "table database (read-only)")->required();
  app.add_option("--table", table, "table name")->required()->check(runtime::PlainText());
  app.add_option("--trials", trials, "number of random trials")->capture_default_str()->check(Integer(1, 100000));
  app.add_option("--seed", seed, "trial seed (the same seed draws the same trials)")->capture_default_str()->check(Unsigned());
  app.add_option("--mode", mode, "paper, extended or both")->capture_default_str()->check(CLI::IsMember({"paper", "extended", "both"}));
  app.add_option("--rule", rule, "in-process entries: best-margin, first-found or both")
      ->capture_default_str()
      ->check(CLI::IsMember({"best-margin", "first-found", "both"}));
  app.add_option("--budget", budget, "time budget per plan [s]")->capture_default_str()->check(Real(0.01, 600.0));
  app.add_option("--window", window, "prediction window [s]")->capture_default_str()->check(Real(1.0, 3600.0));
  app.add_option("--paper-neighbours", paper_neighbours, "in-process: entries tried in paper mode")
      ->capture_default_str()
      ->check(Integer(1, 64));
  app.add_option("--extended-neighbours", extended_neighbours, "in-process: entries tried in extended mode")
      ->capture_default_str()
      ->check(Integer(1, 64));
  app.add_option("--candidate-threads", candidate_threads,
                 "in-process: candidates solved at once, one thread each (the daemon's --candidate-threads)")
      ->capture_default_str()
      ->check(Integer(1, 256));
  // Tuning of the in-process online solves, for experiments (docs/history/): the approach
  // solver's barrier, bound push, tolerances and stall rule, and the quick stabilisation round.
  SolverOptions online_solver = OnlineOptions().solver;
  app.add_option("--online-mu-strategy", online_solver.mu_strategy, "in-process: Ipopt mu_strategy of the online approach solves")
      ->capture_default_str()
      ->check(CLI::IsMember({"adaptive", "monotone"}));
  app.add_option("--online-mu-init", online_solver.mu_init, "in-process: Ipopt mu_init of the online approach solves (monotone)")
      ->capture_default_str()
      ->check(Real(1e-12, 1e3));
  app.add_option("--online-bound-push", online_solver.bound_push,
                 "in-process: Ipopt bound_push/bound_frac of the online approach solves (how far the warm start is pushed "
                 "into its bounds)")
      ->capture_default_str()
      ->check(Real(1e-12, 0.5));
  app.add_option("--online-tolerance", online_solver.tolerance,
                 "in-process: Ipopt tol of the online approach solves (optimality; the constraint tolerance stays)")
      ->capture_default_str()
      ->check(Real(1e-12, 1.0));
  app.add_option("--online-acceptable-iterations", online_solver.acceptable_iterations,
                 "in-process: Ipopt acceptable_iter of the online approach solves (iterations at the acceptable "
                 "level before it stops there)")
      ->capture_default_str()
      ->check(Integer(0, 1000));
  int quick_stabilisation = OnlineOptions().quick_stabilisation_iterations;
  app.add_option("--online-quick-stabilisation", quick_stabilisation,
                 "in-process: iterations of the first stabilisation solve, resumed only if its plan fails "
                 "validation (0: one solve to convergence)")
      ->capture_default_str()
      ->check(Integer(0, 100000));
  double grasp_shift = OnlineOptions().grasp_shift_s;
  app.add_option("--online-grasp-shift", grasp_shift,
                 "in-process: seconds each candidate's NLP may move its grasp time (spingrasp-daemon --grasp-shift); "
                 "0: the look-up's grasp time")
      ->capture_default_str()
      ->check(Real(0.0, 3600.0));
  int cold_starts = OnlineOptions().cold_starts;
  app.add_option("--online-cold-starts", cold_starts,
                 "in-process: seeded global-search starts at the trial's key once every table candidate failed "
                 "(spingrasp-daemon --cold-starts); 0: off")
      ->capture_default_str()
      ->check(Integer(0, 100000));
  std::string online_best_feasible = OnlineOptions().use_best_feasible ? "on" : "off";
  app.add_option("--online-best-feasible", online_best_feasible,
                 "in-process: validate the best feasible point of an approach solve that stopped without "
                 "converging (on), or only converged solves (off)")
      ->capture_default_str()
      ->check(CLI::IsMember({"on", "off"}));
  std::string online_linear_solver = ToString(online_solver.linear_solver);
  app.add_option("--online-linear-solver", online_linear_solver,
                 "in-process: the KKT systems' linear solver of the online approach and stabilisation solves "
                 "(spingrasp-coordinator --help says what each is)")
      ->capture_default_str()
      ->check(CLI::IsMember(LinearSolverNames()));
  app.add_flag("--online-stop-at-feasible", online_solver.stop_at_feasible,
               "in-process: stop each online approach solve at its first feasible point (SolverOptions::stop_at_feasible)");
  std::string online_stall = StallRuleText(OnlineOptions().solver.stall);
  app.add_option("--online-stall", online_stall,
                 "in-process: stall rule of the online approach solves (W,REDUCTION,INFEASIBILITY or off; "
                 "spingrasp-coordinator --help says what it does)")
      ->check(runtime::ParsedBy([](const std::string& text) { StallRuleFromText(text); }, "off or W,REDUCTION,INFEASIBILITY"))
      ->capture_default_str();
  app.add_flag("--daemon", use_daemon, "send the trials to spingrasp-daemon over DDS instead");
  app.add_option("--domain", domain, "DDS domain id (--daemon)")->capture_default_str()->check(Integer(0, 232));
  app.add_flag("--recheck", recheck, "--daemon: re-check every returned plan here by the independent route");
  app.add_option("--csv", csv_path, "write one row per trial and configuration here");
  app.add_option("--plots", plots_dir,
                 "write planning_time_histogram.svg, success_by_region.svg (phi1 x phi2) and success_by_spin.svg into "
                 "this directory (made if missing); `spingrasp-plot evaluation` remakes them from --csv");
  app.add_option("--view", view_path,
                 "write the 3D replay of the first trial that succeeded here (one HTML file for any browser, "
                 "offline; as `spingrasp view` of its trajectory file)");
  TrialRanges ranges;
  std::vector<double> phi1_range, phi2_range, phi3_range, spin_range;
  auto range_option = [&](const char* name, std::vector<double>& v, double lo, double hi, const char* unit,
                          double bound) {
    std::ostringstream help;
    help << "trial range [lo hi] " << unit << " (default " << lo << " " << hi
         << ", the paper's); narrow it to the region a partial table covers";
    app.add_option(name, v, help.str())->expected(2)->check(Real(-bound, bound));
  };
  range_option("--phi1", phi1_range, ranges.phi1_lo, ranges.phi1_hi, "[deg]", 360.0);
  range_option("--phi2", phi2_range, ranges.phi2_lo, ranges.phi2_hi, "[deg]", 90.0);
  range_option("--phi3", phi3_range, ranges.phi3_lo, ranges.phi3_hi, "[deg]", 360.0);
  range_option("--spin", spin_range, ranges.spin_lo, ranges.spin_hi, "[deg/s]", 90.0);
  if (const std::optional<int> code = ParseCommandLine(app, argc, argv)) return *code;
  online_solver.stall = StallRuleFromText(online_stall);  // checked by the option
  online_solver.linear_solver = *LinearSolverFromString(online_linear_solver);  // likewise
  // Before the trials (hours against a daemon): the outputs can be written.
  if (!csv_path.empty()) CheckOutputFile(csv_path, "--csv");
  if (!plots_dir.empty()) CheckOutputFolder(plots_dir, "--plots");
  if (!view_path.empty()) {
    CheckOutputFile(view_path, "--view");
    ReadThreeJs();
  }
  auto apply_range = [](const char* name, const std::vector<double>& v, double* lo, double* hi) {
    if (v.empty()) return true;
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || v[0] > v[1]) {
      std::cerr << "spingrasp-evaluate: " << name << " needs two finite values lo <= hi, got " << v[0] << " " << v[1] << "\n";
      return false;
    }
    *lo = v[0];
    *hi = v[1];
    return true;
  };
  if (!apply_range("--phi1", phi1_range, &ranges.phi1_lo, &ranges.phi1_hi) ||
      !apply_range("--phi2", phi2_range, &ranges.phi2_lo, &ranges.phi2_hi) ||
      !apply_range("--phi3", phi3_range, &ranges.phi3_lo, &ranges.phi3_hi) ||
      !apply_range("--spin", spin_range, &ranges.spin_lo, &ranges.spin_hi))
    return kExitBadInput;

  storage::DatabaseOptions dbo;
  dbo.mode = storage::OpenMode::kReadOnly;
  storage::Database db(db_path, dbo);
  std::vector<std::string> modes = mode == "both" ? std::vector<std::string>{"paper", "extended"} : std::vector<std::string>{mode};
  std::vector<std::string> rules = rule == "both" ? std::vector<std::string>{"best-margin", "first-found"} : std::vector<std::string>{rule};
  if (use_daemon) rules = {"daemon"};
  std::vector<LoadedTable> tables;
  for (const std::string& r : rules) {
    tables.push_back(LoadTable(db, table, r == "daemon" ? storage::LookupRule::kBestMargin : ParseLookupRule(r)));
    std::cerr << "table '" << table << "' (" << r << "): " << tables.back().entries.size() << " feasible entries\n";
  }
  const Scenario& scenario = *tables.front().scenario;
  const std::vector<LookupKey> keys = DrawTrials(seed, trials, ranges);

  std::unique_ptr<PlanClient> client;
  const std::string client_id = "evaluate-" + std::to_string(getpid());
  if (use_daemon) client = std::make_unique<PlanClient>(static_cast<dds_domainid_t>(domain), client_id);

  std::unique_ptr<std::ofstream> csv;
  if (!csv_path.empty()) {
    csv = std::make_unique<std::ofstream>(csv_path);
    if (!*csv) throw std::invalid_argument("cannot write '" + csv_path + "'");
    *csv << TrialCsvHeader() << "\n";
  }
  std::vector<Summary> summaries;
  std::vector<TrialRecord> records;
  // The replay of the first success; time_offset_s: where t = 0 of its trajectory is in its request's epoch.
  bool viewed = view_path.empty();
  const auto view = [&](const ManeuverTrajectory& trajectory, double time_offset_s, const std::string& trial) {
    const std::string comment = trial + " (table " + table + "): t = 0 is " + std::to_string(time_offset_s) +
                                " s after the request's epoch";
    WriteReplayPage(view_path, scenario, ReplayOfManeuver(scenario, trajectory, comment, trial));
    std::cerr << "wrote the replay of " << trial << " to " << view_path << "\n";
    viewed = true;
  };
  for (const std::string& m : modes) {
    for (size_t ri = 0; ri < rules.size(); ++ri) {
      const LoadedTable& t = tables[ri];
      std::vector<TrialOutcome> outcomes;
      for (int i = 0; i < trials; ++i) {
        const OnlineRequest state = OnlineRequest::FromKeyAtPaperGraspTime(scenario, keys[i], window);
        TrialOutcome o;
        if (!use_daemon) {
          OnlineOptions opt = m == "paper" ? OnlineOptions::Paper() : OnlineOptions::Extended();
          opt.neighbours = m == "paper" ? paper_neighbours : extended_neighbours;
          opt.parallel_candidates = candidate_threads;
          opt.time_budget_s = budget;
          opt.solver = online_solver;  // both modes' preset, with the options above
          opt.quick_stabilisation_iterations = quick_stabilisation;
          opt.grasp_shift_s = grasp_shift;
          opt.cold_starts = cold_starts;
          opt.use_best_feasible = online_best_feasible == "on";
          opt.stabilisation_solver.linear_solver = online_solver.linear_solver;
          const OnlinePlanResult result = PlanOnline(scenario, t.entries, state, opt);
          o = FromResult(result, t.entries);
          if (!viewed && o.success) view(result.trajectory, result.time_offset_s, m + " trial " + std::to_string(i));
        } else {
          dds::Owned<spingrasp_msg_PlanRequest> request;
          const std::string request_id = "s" + std::to_string(seed) + "-" + m + "-" + std::to_string(i);
          InitPlanRequest(&request.get(), client_id, request_id, table,
                          m == "extended" ? spingrasp_msg_MODE_EXTENDED : spingrasp_msg_MODE_PAPER, window, budget,
                          budget + 5.0);
          SetQuaternionState(&request.get(), scenario.target, state);
          const double t0 = UnixNow();
          auto reply = client->Plan(request.get(), std::chrono::duration_cast<dds::Duration>(std::chrono::duration<double>(budget + 30.0)));
          o.total_s = UnixNow() - t0;
          if (!reply) {
            o.status = "no-reply";
            o.message = "no reply within " + std::to_string(budget + 30.0) + " s";
          } else {
            const spingrasp_msg_PlanReply& r = reply->get();
            o.status = dds::ToString(r.status);
            o.success = r.status == spingrasp_msg_PLAN_SUCCESS;
            o.grasp_time_s = r.grasp_time_s;
            o.entry_key = LookupKey{r.entry_key[0], r.entry_key[1], r.entry_key[2], r.entry_key[3]};
            // The reply names the entry, not its distance: the distance (default metric) from the key
            // at the plan's grasp time, or for a failure at the paper-mode grasp time.
            if (r.status == spingrasp_msg_PLAN_SUCCESS || r.status == spingrasp_msg_PLAN_INFEASIBLE ||
                r.status == spingrasp_msg_PLAN_DEADLINE) {
              const LookupKey at = o.success ? LookupKey::FromTask(TaskAt(scenario.target, state.Motion(scenario.target),
                                                                           r.grasp_time_s))
                                             : keys[i];
              o.key_distance = KeyDistance(at, o.entry_key);
            }
            o.lookup_s = r.lookup_s;
            o.solve_s = r.solve_s;
            o.validation_s = r.validation_s;
            o.gamma_margin = r.gamma_margin;
            o.least_distance = r.min_signed_distance;
            o.message = std::string(dds::GetString(r.message));
            if (recheck && o.success) {
              o.rechecked = true;
              o.recheck_ok = RecheckReply(scenario, state, r).feasible;
            }
            if (!viewed && o.success) {
              try {
                view(TrajectoryOfReply(scenario, state, r), r.grasp_time_s - scenario.phases.GraspTime(),
                     m + " trial " + std::to_string(i));
              } catch (const std::invalid_argument& e) {  // the evaluation goes on; a later success may do
                std::cerr << "no replay of " << m << " trial " << i << ": " << e.what() << "\n";
              }
            }
          }
        }
        o.trial = i;
        o.key = keys[i];
        o.mode = m;
        o.rule = rules[ri];
        std::cerr << m << "/" << rules[ri] << " trial " << i << " " << keys[i].ToString() << ": " << o.status << " in "
                  << o.total_s << " s\n";
        if (csv) *csv << TrialCsvRow(o) << "\n" << std::flush;
        outcomes.push_back(o);
        records.push_back(ToRecord(o));
      }
      summaries.push_back(Summarise(outcomes));
    }
  }
  std::cout << "table '" << table << "' of " << db_path << ", " << trials << " trials, seed " << seed << ", budget "
            << budget << " s, " << (use_daemon ? "against the daemon" : "in-process") << "\n";
  PrintSummaries(std::cout, summaries);
  if (!plots_dir.empty()) {
    const std::string title = "table " + table + ", " + std::to_string(trials) + " trials, seed " + std::to_string(seed) +
                              (use_daemon ? ", daemon" : ", in-process");
    for (const std::string& path : WriteEvaluationPictures(records, plots_dir, title)) std::cerr << "wrote " << path << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return RunMain("spingrasp-evaluate",
                 [&] { return WithDatabaseExitCodes("spingrasp-evaluate", [&] { return Run(argc, argv); }); });
}
