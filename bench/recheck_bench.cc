// The independent re-check against the dense validator over a sample of plans: reads `spingrasp
// search` JSON files, re-checks every start the validator called feasible (and every other start
// with parameters) by both routes, and prints how often they agree (verdict, and the set of fired
// checks), the disagreements, and each route's CPU time per plan.
//   recheck_bench [--scenario FILE] [--all] search1.json [search2.json ...]
// --all: also the starts the validator rejected (a sample of failing plans).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/bench_util.h"
#include "planner/model/scenario.h"
#include "planner/search/search_json.h"
#include "planner/validation/independent_check.h"
#include "planner/validation/maneuver.h"

using namespace spingrasp;

namespace {

double CpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

std::string Names(const std::set<FiredCheck>& fired) {
  std::string out;
  for (const FiredCheck& f : fired) out += (out.empty() ? "" : ", ") + f.ToString();
  return out.empty() ? "none" : out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenario_path = "scenarios/reference/scenario.yaml";
  bool all = false;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--scenario") && i + 1 < argc) scenario_path = argv[++i];
    else if (!std::strcmp(argv[i], "--all")) all = true;
    else if (argv[i][0] == '-') {
      std::fprintf(stderr, "recheck_bench: unknown option %s (--scenario FILE, --all)\n", argv[i]);
      return 2;
    } else files.push_back(argv[i]);
  }
  if (files.empty()) {
    std::fprintf(stderr, "recheck_bench: give one or more `spingrasp search --out` JSON files\n");
    return 2;
  }
  const Scenario s = LoadScenario(scenario_path);
  bench::PrintMachine("recheck_bench: the independent re-check against the dense validator");
  std::printf("# scenario %s; validator: Dormand-Prince 1e-9, 100 Hz; independent: RK4 1 ms, 100 Hz; %s starts\n",
              scenario_path.c_str(), all ? "all" : "feasible");
  int plans = 0, verdict_agree = 0, checks_agree = 0, feasible_by_validator = 0, feasible_by_both = 0;
  double validator_cpu = 0.0, independent_cpu = 0.0, torque_ratio = 0.0;
  for (const std::string& path : files) {
    std::ifstream in(path);
    if (!in) {
      std::fprintf(stderr, "recheck_bench: cannot read %s\n", path.c_str());
      return 2;
    }
    const nlohmann::json j = nlohmann::json::parse(in);
    const nlohmann::json& g = j.at("grid_point");
    const GraspTask task = GraspTask::FromDegrees(g.at("phi1_deg"), g.at("phi2_deg"), g.at("phi3_deg"), g.at("spin_deg_s"));
    for (const nlohmann::json& start : j.at("starts")) {
      const StartOutcome o = StartOutcomeFromJson(start);
      if (!o.feasible && !all) continue;
      if (o.p1.size() == 0) continue;
      ManeuverParameters p;
      p.task = task;
      p.p1 = o.p1;
      p.p3 = o.p3;
      if (start.contains("mating_point")) p.mating_point = Vector2d(start["mating_point"][0], start["mating_point"][1]);
      double t = CpuSeconds();
      const ValidationReport v = ValidateTrajectory(s, SimulateManeuver(s, p));
      validator_cpu += CpuSeconds() - t;
      t = CpuSeconds();
      const IndependentReport i = IndependentCheck(s, p);
      independent_cpu += CpuSeconds() - t;
      ++plans;
      if (v.feasible) torque_ratio = std::max(torque_ratio, v.max_torque_ratio);
      feasible_by_validator += v.feasible ? 1 : 0;
      feasible_by_both += v.feasible && i.feasible ? 1 : 0;
      verdict_agree += v.feasible == i.feasible ? 1 : 0;
      checks_agree += v.fired == i.fired ? 1 : 0;
      if (v.feasible != i.feasible || v.fired != i.fired)
        std::printf("disagree: %s start %d: validator {%s}, independent {%s}\n    %s\n    %s\n", path.c_str(),
                    o.start_index, Names(v.fired).c_str(), Names(i.fired).c_str(), v.BriefReport().c_str(),
                    i.BriefReport().c_str());
    }
  }
  std::printf("plans %d: verdict agrees on %d, fired checks agree on %d; validator feasible %d, both feasible %d\n", plans,
              verdict_agree, checks_agree, feasible_by_validator, feasible_by_both);
  std::printf("largest joint torque of a feasible plan: %.1f%% of its effort limit\n", 100.0 * torque_ratio);
  if (plans > 0)
    std::printf("CPU per plan: validator (simulate + validate) %.3f s, independent re-check %.3f s (%.2fx)\n",
                validator_cpu / plans, independent_cpu / plans, independent_cpu / std::max(validator_cpu, 1e-12));
  return 0;
}
