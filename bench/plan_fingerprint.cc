// Everything an online plan decides, as text that compares byte for byte across builds: for seeded
// trials (spingrasp-evaluate's draw) against a table, PlanOnline's status, message, every attempt
// (statuses, iterations, reports with their wall times cut out), the plan's p1, p3, mating point,
// Gamma_energy and validation report as exact (hex) doubles, and each success's trajectory file.
// A refactoring of the planner that must not change its results is checked by running this before
// and after and diffing the outputs (bench/plan_fingerprint.sh does both runs' listing). Asserts
// nothing; a large --budget keeps the deadline out of the result.
//   build/bin/plan_fingerprint --db D --table T --out DIR [--trials 10] [--seed 1] [--mode paper|extended]
//                              [--rule best-margin|first-found] [--budget 60] [--grasp-shift 0]
//                              [--cold-starts 0] [--quick 5]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "planner/lookup/online_planner.h"
#include "planner/validation/trajectory_file.h"
#include "services/client/evaluation.h"
#include "services/common/plan_service.h"

using namespace spingrasp;
using namespace spingrasp::services;

namespace {

std::string Hex(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%a", v);
  return b;
}
std::string Hex(const Eigen::VectorXd& v) {
  std::string s;
  for (int i = 0; i < v.size(); ++i) s += (i ? " " : "") + Hex(v(i));
  return s;
}
// Wall times in reports (" in 0.123 s") differ from run to run; they are cut out.
std::string WithoutTimes(const std::string& text) {
  static const std::regex timed(" in [0-9.eE+-]+ s");
  return std::regex_replace(text, timed, " in <t> s");
}
int Die(const std::string& why) {
  std::fprintf(stderr, "plan_fingerprint: %s\n", why.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string db_path, table, out_dir, mode = "paper", rule = "best-margin";
  int trials = 10, cold_starts = 0, quick = 5;
  std::uint64_t seed = 1;
  double budget = 60.0, grasp_shift = 0.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return Die("option " + a + " needs a value");
    const std::string v = argv[++i];
    if (a == "--db") db_path = v;
    else if (a == "--table") table = v;
    else if (a == "--out") out_dir = v;
    else if (a == "--mode") mode = v;
    else if (a == "--rule") rule = v;
    else if (a == "--trials") trials = std::atoi(v.c_str());
    else if (a == "--seed") seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (a == "--budget") budget = std::atof(v.c_str());
    else if (a == "--grasp-shift") grasp_shift = std::atof(v.c_str());
    else if (a == "--cold-starts") cold_starts = std::atoi(v.c_str());
    else if (a == "--quick") quick = std::atoi(v.c_str());
    else return Die("unknown option " + a);
  }
  if (db_path.empty() || table.empty() || out_dir.empty()) return Die("--db, --table and --out are required");
  if (mode != "paper" && mode != "extended") return Die("--mode must be paper or extended, got " + mode);
  storage::DatabaseOptions dbo;
  dbo.mode = storage::OpenMode::kReadOnly;
  storage::Database db(db_path, dbo);
  const LoadedTable t = LoadTable(db, table, ParseLookupRule(rule));
  const Scenario& scenario = *t.scenario;
  const std::vector<LookupKey> keys = DrawTrials(seed, trials);
  std::ofstream summary(out_dir + "/plans.txt");
  if (!summary) return Die("cannot write " + out_dir + "/plans.txt");
  summary << "table " << table << " rule " << rule << " mode " << mode << " entries " << t.entries.size() << "\n";
  for (int i = 0; i < trials; ++i) {
    OnlineOptions opt = mode == "paper" ? OnlineOptions::Paper() : OnlineOptions::Extended();
    opt.time_budget_s = budget;
    opt.grasp_shift_s = grasp_shift;
    opt.cold_starts = cold_starts;
    opt.quick_stabilisation_iterations = quick;
    const OnlineRequest request = OnlineRequest::FromKeyAtPaperGraspTime(scenario, keys[i], 100.0);
    const OnlinePlanResult r = PlanOnline(scenario, t.entries, request, opt);
    summary << "trial " << i << " key " << keys[i].ToString() << "\n  status " << ToString(r.status) << "\n  message "
            << WithoutTimes(r.message) << "\n  entry " << r.entry << " cold_start " << r.cold_start << " key_distance "
            << Hex(r.key_distance) << "\n";
    for (const OnlineAttempt& a : r.attempts) {
      summary << "  attempt entry " << a.candidate.entry << " grasp " << Hex(a.candidate.grasp_time_s) << " shift "
              << Hex(a.grasp_shift_s) << " solve " << ToString(a.solve_status) << " it " << a.iterations
              << " stabilisation " << (a.stabilisation_ran ? ToString(a.stabilisation_status) : "-") << " its";
      for (int n : a.stabilisation_iterations) summary << " " << n;
      summary << " validated " << a.validated << " feasible " << a.feasible << "\n    " << WithoutTimes(a.report)
              << "\n";
    }
    if (r.status != OnlineStatus::kSuccess) continue;
    summary << "  grasp " << Hex(r.grasp_time_s) << " offset " << Hex(r.time_offset_s) << "\n  p1 " << Hex(r.p1)
            << "\n  p3 " << Hex(r.p3) << "\n  mating_point " << Hex(r.mating_point) << "\n  gamma_energy "
            << Hex(r.gamma_energy) << " gamma_margin " << Hex(r.validation.gamma_margin) << "\n  validation "
            << r.validation.BriefReport() << "\n";
    std::ofstream traj(out_dir + "/trial" + std::to_string(i) + ".csv");
    WriteTrajectoryCsv(traj, scenario, r.trajectory, "trial " + std::to_string(i));
  }
  return 0;
}
