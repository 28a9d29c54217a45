// Would the online approach solve gain from a table entry's multipliers? From one feasible table
// start (a grid point, a start index, a table seed), the entry's primal-dual point is the full
// approach problem's solution at its p1; for tasks offset from the grid point by a few degrees (each
// Cardan angle in turn), the online solve (OnlineOptions' solver) runs from the entry's p1 twice: with
// Ipopt's own multiplier estimate (what the daemon does now) and warm-started with the entry's
// multipliers. Prints iterations, CPU and whether approach and tracking pass the dense validator, per
// task and in sum. Asserts nothing.
//   build/bin/warm_start_bench [--phi a b c (30 0 45)] [--spin s (4)] [--start K (2)] [--seed S (1)]
//                              [--offsets "5 10 15 20"]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <sstream>
#include <string>
#include <vector>

#include "bench/bench_util.h"
#include "planner/lookup/online_planner.h"
#include "planner/model/scenario.h"
#include "planner/search/global_search.h"
#include "planner/validation/maneuver.h"

using namespace spingrasp;

namespace {

struct Outcome {
  SolveResult solve;
  double cpu_s = 0.0;
  bool validated = false;
};

Outcome SolveOnline(const Scenario& scenario, const GraspTask& task, const ApproachOptions& approach,
                    const PrimalDual& from, const SolverOptions& solver) {
  ApproachProblem problem(scenario, task, approach);
  Eigen::VectorXd lo, hi;
  problem.VariableBounds(&lo, &hi);
  PrimalDual start = from;
  start.x = from.x.cwiseMax(lo).cwiseMin(hi);
  Outcome out;
  const std::clock_t c0 = std::clock();
  out.solve = SolveNlp(problem, start, solver);
  out.cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  if (Converged(out.solve.status)) {
    ManeuverParameters params;
    params.task = task;
    params.p1 = out.solve.solution.x;
    params.interior_points = approach.interior_points;
    params.degree = approach.degree;
    out.validated = ValidateTrajectory(scenario, SimulateManeuver(scenario, params, SimulationOptions())).feasible;
  }
  return out;
}

int Die(const std::string& why) {
  std::fprintf(stderr, "warm_start_bench: %s\n", why.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  double phi[3] = {30, 0, 45}, spin = 4;
  int start_index = 2;
  long seed = 1;
  std::vector<double> offsets = {5, 10, 15, 20};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--phi" && i + 3 < argc) {
      for (double& p : phi) p = std::atof(argv[++i]);
    } else if (a == "--spin" && i + 1 < argc) {
      spin = std::atof(argv[++i]);
    } else if (a == "--start" && i + 1 < argc) {
      start_index = std::atoi(argv[++i]);
    } else if (a == "--seed" && i + 1 < argc) {
      seed = std::atol(argv[++i]);
    } else if (a == "--offsets" && i + 1 < argc) {
      offsets.clear();
      std::istringstream in(argv[++i]);
      for (double d; in >> d;) offsets.push_back(d);
      if (offsets.empty()) return Die("--offsets needs numbers");
    } else {
      return Die("usage: warm_start_bench [--phi a b c] [--spin s] [--start K] [--seed S] [--offsets \"5 10 15 20\"]");
    }
  }
  bench::PrintMachine("warm_start_bench");
  const Scenario scenario = LoadScenario("scenarios/reference/scenario.yaml");
  const GraspTask entry_task = GraspTask::FromDegrees(phi[0], phi[1], phi[2], spin);
  SearchOptions search;
  search.seed = static_cast<std::uint64_t>(seed);
  search.stage1_stall = TableStage1StallRule();
  const StartOutcome entry = RunStart(scenario, entry_task, start_index, search);
  if (!entry.feasible)
    return Die("start " + std::to_string(start_index) + " of " + entry_task.ToString() + " (seed " + std::to_string(seed) +
               ") is not feasible: pick a feasible one (region_scan rows say which)");
  const OnlineOptions online;
  ApproachOptions approach = online.approach;
  approach.constrain_tracking = true;
  // The entry's multipliers: the full problem solved at its own task from its p1 (already optimal,
  // so a few iterations), as the table's stage 2 ends.
  ApproachProblem entry_problem(scenario, entry_task, approach);
  PrimalDual p1;
  p1.x = entry.p1;
  const SolveResult at_entry = SolveNlp(entry_problem, p1, SolverOptions::TableGeneration());
  std::printf("# entry %s start %d seed %ld: re-solved at its own task in %d iterations (%s)\n",
              entry_task.ToString().c_str(), start_index, seed, at_entry.iterations, ToString(at_entry.status));
  if (!Converged(at_entry.status)) return Die("the entry does not re-solve at its own task");
  PrimalDual warm_from = at_entry.solution;
  warm_from.x = entry.p1;
  SolverOptions cold = online.solver, warm = online.solver;
  warm.warm_start = true;
  int n = 0, cold_ok = 0, warm_ok = 0, cold_it = 0, warm_it = 0;
  double cold_cpu = 0, warm_cpu = 0;
  std::printf("# task | cold: status iterations cpu validated | warm: status iterations cpu validated\n");
  for (double d : offsets)
    for (int axis = 0; axis < 3; ++axis) {
      double p[3] = {phi[0], phi[1], phi[2]};
      p[axis] += d;
      const GraspTask task = GraspTask::FromDegrees(p[0], p[1], p[2], spin);
      const Outcome c = SolveOnline(scenario, task, approach, p1, cold);
      const Outcome w = SolveOnline(scenario, task, approach, warm_from, warm);
      ++n;
      cold_ok += c.validated;
      warm_ok += w.validated;
      cold_it += c.solve.iterations;
      warm_it += w.solve.iterations;
      cold_cpu += c.cpu_s;
      warm_cpu += w.cpu_s;
      std::printf("(%g, %g, %g, %+g) | %s %d %.3f s %s | %s %d %.3f s %s\n", p[0], p[1], p[2], spin,
                  ToString(c.solve.status), c.solve.iterations, c.cpu_s, c.validated ? "ok" : "-",
                  ToString(w.solve.status), w.solve.iterations, w.cpu_s, w.validated ? "ok" : "-");
      std::fflush(stdout);
    }
  std::printf("cold (Ipopt's multiplier estimate): %d of %d validated, %d iterations, %.2f s CPU in all\n", cold_ok, n,
              cold_it, cold_cpu);
  std::printf("warm (the entry's multipliers):     %d of %d validated, %d iterations, %.2f s CPU in all\n", warm_ok, n,
              warm_it, warm_cpu);
  return 0;
}
