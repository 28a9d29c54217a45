// Planning core II benchmark: cold-start approach solves (two stages + dense validation) over N seeded
// starts of one grid point, with exact derivatives and with the paper's finite-difference gradients;
// median / p90 time and iterations, feasible counts, and the ratio. Prints figures; asserts nothing.
//   build/bin/solve_bench [--starts N] [--phi a b c] [--spin s] [--fd forward|central|none] [--hessian dense|lbfgs] [--lbfgs-memory N] [--scenario F]
//                         [--mu-strategy adaptive|monotone] [--row-screening SLACK] [--stage1-row-screening SLACK]
//                         [--distance-aggregation BUFFER] [--stabilisation-aggregation BUFFER] [--limit-aggregation FRACTION]
//                         [--stage1-stall W,R,T] (the usage line lists the rest)
// After each run it prints where the time went: per solve, value evaluations, derivatives, Ipopt itself.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "bench/bench_util.h"
#include "planner/model/scenario.h"
#include "planner/search/global_search.h"
#include "planner/search/initial_guess.h"

using namespace spingrasp;

namespace {
struct Stats {
  std::vector<double> time, cpu, iterations;
  int converged = 0, feasible = 0;
  std::vector<StartProfile> profiles;
};
double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}
double stage1_rate_fraction = 0.0;  // --stage1-rate-fraction
int base_aware_passes = -1;         // --base-passes (-1: the preset's)
double stage1_tolerance = 0.0;      // --stage1-tol (0: the preset's)
double nlp_integrator_tolerance = 0.0;  // --nlp-integrator-tol (0: the preset's)
int first_start = 0;                // --first
bool guess_only = false;            // --guess-only
double null_space_gain = -1.0;      // --null-space-gain (-1: the preset's), NLP and validator alike
std::string mu_strategy;            // --mu-strategy (empty: the preset's)
double row_screening = -1.0;        // --row-screening SLACK, stage 2 (-1: the preset's; 0 = off)
double stage1_row_screening = -1.0; // --stage1-row-screening SLACK
double distance_aggregation = -1.0; // --distance-aggregation BUFFER (-1: the preset's; 0 = a row per pair and point)
double stabilisation_aggregation = -1.0;  // --stabilisation-aggregation BUFFER, the stabilisation's rows
double limit_aggregation = -1.0;  // --limit-aggregation FRACTION, the tracking block's limit rows (-1: the preset's)
StallRule stage1_stall;             // --stage1-stall W,R,T|off (default off)
// --linear-solver mumps|kkt-ldl (default: SolverOptions')
SolverOptions::LinearSolver linear_solver = SolverOptions().linear_solver;

Stats Run(const Scenario& s, const GraspTask& task, int starts, int fd, SolverOptions::Hessian hessian, int lbfgs_memory) {
  SearchOptions o;
  o.approach.initial_tracking_rate_fraction = stage1_rate_fraction;
  o.finite_differences = fd;
  if (base_aware_passes >= 0) o.base_aware_passes = base_aware_passes;
  if (stage1_tolerance > 0) o.stage1_tolerance = stage1_tolerance;
  if (null_space_gain >= 0) o.approach.tracking.null_space_gain = o.simulation.tracking.null_space_gain = null_space_gain;
  if (nlp_integrator_tolerance > 0)
    o.approach.integrator.abs_tolerance = o.approach.integrator.rel_tolerance = nlp_integrator_tolerance;
  o.solver.hessian = hessian;
  if (lbfgs_memory > 0) o.solver.lbfgs_memory = lbfgs_memory;
  o.solver.linear_solver = linear_solver;
  if (!mu_strategy.empty()) o.solver.mu_strategy = mu_strategy;
  if (row_screening >= 0) o.row_screening.slack = row_screening;
  if (stage1_row_screening >= 0) o.stage1_row_screening.slack = stage1_row_screening;
  if (distance_aggregation >= 0) o.approach.distance_aggregation = distance_aggregation;
  if (stabilisation_aggregation >= 0) o.stabilisation.distance_aggregation = stabilisation_aggregation;
  if (limit_aggregation >= 0) o.approach.limit_aggregation = limit_aggregation;
  if (stage1_stall.enabled()) o.stage1_stall = stage1_stall;
  Stats st;
  for (int i = first_start; i < first_start + starts; ++i) {
    const std::clock_t c0 = std::clock();
    StartProfile profile;
    const StartOutcome r = RunStart(s, task, i, o, &profile);
    st.profiles.push_back(profile);
    st.cpu.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    st.time.push_back(r.time_s);
    st.iterations.push_back(r.iterations_approach);
    st.converged += Converged(r.approach_status) ? 1 : 0;
    st.feasible += r.feasible ? 1 : 0;
    std::fprintf(stderr, "  %s start %d: guess off by %.3g, %s%s, %d iterations (stage 1: %d, tracking block then off by %.3g), %.2f s (cpu %.2f s)\n",
                 fd ? "fd" : "exact", i, r.initial_guess_residual, ToString(r.approach_status), r.feasible ? " FEASIBLE" : "",
                 r.iterations_approach, r.iterations_stage1, r.stage1_tracking_violation, r.time_s, st.cpu.back());
    if (!r.feasible) std::fprintf(stderr, "    %s\n", r.solver_report.c_str());
  }
  return st;
}
void Print(const char* name, const Stats& st) {
  std::printf("%-22s wall median %7.2f s  p90 %7.2f s | cpu median %7.2f s  p90 %7.2f s | iterations median %5.0f  p90 %5.0f | converged %d  feasible %d of %zu\n",
              name, Quantile(st.time, 0.5), Quantile(st.time, 0.9), Quantile(st.cpu, 0.5), Quantile(st.cpu, 0.9),
              Quantile(st.iterations, 0.5),
              Quantile(st.iterations, 0.9), st.converged, st.feasible, st.time.size());
}
// Where the time goes, summed over all starts (so shares are of the whole run), per solve kind.
void PrintProfile(const Stats& st) {
  StartProfile::Solve sum[3];
  double guess = 0, validation = 0, total = 0;
  for (size_t k = 0; k < st.profiles.size(); ++k) {
    const StartProfile& p = st.profiles[k];
    const StartProfile::Solve* parts[3] = {&p.stage1, &p.stage2, &p.stabilisation};
    for (int j = 0; j < 3; ++j) {
      sum[j].total_s += parts[j]->total_s;
      sum[j].value_s += parts[j]->value_s;
      sum[j].derivative_s += parts[j]->derivative_s;
      sum[j].iterations += parts[j]->iterations;
      sum[j].evaluations += parts[j]->evaluations;
      sum[j].derivative_evaluations += parts[j]->derivative_evaluations;
    }
    guess += p.guess_s;
    validation += p.validation_s;
    total += st.time[k];
  }
  const double n = std::max<size_t>(1, st.profiles.size());
  std::printf("  profile, mean per start (wall %.2f s): guess %.3f s, validation %.3f s\n", total / n, guess / n, validation / n);
  const char* names[3] = {"stage 1", "stage 2", "stabilisation"};
  for (int j = 0; j < 3; ++j) {
    const StartProfile::Solve& s = sum[j];
    const double it = std::max(1, s.iterations);
    std::printf("  %-13s %6.3f s: values %6.3f s (%5.1f evals, %.2f ms each), derivatives %6.3f s (%5.1f, %.2f ms each), "
                "Ipopt %6.3f s (%.2f ms per iteration); %5.1f iterations\n",
                names[j], s.total_s / n, s.value_s / n, s.evaluations / n, 1e3 * s.value_s / std::max(1, s.evaluations),
                s.derivative_s / n, s.derivative_evaluations / n, 1e3 * s.derivative_s / std::max(1, s.derivative_evaluations),
                s.ipopt_s() / n, 1e3 * s.ipopt_s() / it, s.iterations / n);
  }
}
}  // namespace

int main(int argc, char** argv) {
  int starts = 30, fd = 1, lbfgs_memory = 0;
  SolverOptions::Hessian hessian = SolverOptions::TableGeneration().hessian;
  double phi[3] = {30, 0, 45}, spin = 4;
  std::string scenario_path = "scenarios/reference/scenario.yaml";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--starts") && i + 1 < argc) starts = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--spin") && i + 1 < argc) spin = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--scenario") && i + 1 < argc) scenario_path = argv[++i];
    else if (!std::strcmp(argv[i], "--phi") && i + 3 < argc) for (double& p : phi) p = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--fd") && i + 1 < argc) {
      const std::string m = argv[++i];
      fd = m == "none" ? 0 : m == "central" ? 2 : 1;
    } else if (!std::strcmp(argv[i], "--stage1-rate-fraction") && i + 1 < argc) {
      stage1_rate_fraction = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--null-space-gain") && i + 1 < argc) {
      null_space_gain = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--mu-strategy") && i + 1 < argc) {
      mu_strategy = argv[++i];
      if (mu_strategy != "adaptive" && mu_strategy != "monotone") {
        std::fprintf(stderr, "solve_bench: --mu-strategy must be adaptive or monotone, got %s\n", mu_strategy.c_str());
        return 2;
      }
    } else if ((!std::strcmp(argv[i], "--row-screening") || !std::strcmp(argv[i], "--stage1-row-screening")) &&
               i + 1 < argc) {
      double& slack = !std::strcmp(argv[i], "--row-screening") ? row_screening : stage1_row_screening;
      slack = std::atof(argv[++i]);
      if (!(slack >= 0)) {
        std::fprintf(stderr, "solve_bench: %s must be >= 0 (0 = off), got %s\n", argv[i - 1], argv[i]);
        return 2;
      }
    } else if ((!std::strcmp(argv[i], "--distance-aggregation") || !std::strcmp(argv[i], "--stabilisation-aggregation")) &&
               i + 1 < argc) {
      double& buffer = !std::strcmp(argv[i], "--distance-aggregation") ? distance_aggregation : stabilisation_aggregation;
      buffer = std::atof(argv[++i]);
      if (!(buffer >= 0 && buffer <= 1)) {
        std::fprintf(stderr, "solve_bench: %s must be in [0, 1] m (0 = off), got %s\n", argv[i - 1], argv[i]);
        return 2;
      }
    } else if (!std::strcmp(argv[i], "--limit-aggregation") && i + 1 < argc) {
      limit_aggregation = std::atof(argv[++i]);
      if (!(limit_aggregation >= 0 && limit_aggregation < 1)) {
        std::fprintf(stderr, "solve_bench: --limit-aggregation must be in [0, 1) (0 = off), got %s\n", argv[i]);
        return 2;
      }
    } else if (!std::strcmp(argv[i], "--stage1-stall") && i + 1 < argc) {
      try {
        stage1_stall = StallRuleFromText(argv[++i]);
      } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "solve_bench: --stage1-stall: %s\n", e.what());
        return 2;
      }
    } else if (!std::strcmp(argv[i], "--linear-solver") && i + 1 < argc) {
      const auto solver = LinearSolverFromString(argv[++i]);
      if (!solver) {
        std::fprintf(stderr, "solve_bench: --linear-solver must be mumps or kkt-ldl, got %s\n", argv[i]);
        return 2;
      }
      linear_solver = *solver;
    } else if (!std::strcmp(argv[i], "--guess-only")) {
      guess_only = true;
    } else if (!std::strcmp(argv[i], "--nlp-integrator-tol") && i + 1 < argc) {
      nlp_integrator_tolerance = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--stage1-tol") && i + 1 < argc) {
      stage1_tolerance = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--base-passes") && i + 1 < argc) {
      base_aware_passes = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--first") && i + 1 < argc) {
      first_start = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--lbfgs-memory") && i + 1 < argc) {
      lbfgs_memory = std::atoi(argv[++i]);
      if (lbfgs_memory < 1) {
        std::fprintf(stderr, "solve_bench: --lbfgs-memory must be >= 1\n");
        return 2;
      }
    } else if (!std::strcmp(argv[i], "--hessian") && i + 1 < argc) {
      const std::string m = argv[++i];
      if (m != "dense" && m != "lbfgs") {
        std::fprintf(stderr, "solve_bench: --hessian must be dense or lbfgs, got %s\n", m.c_str());
        return 2;
      }
      hessian = m == "dense" ? SolverOptions::Hessian::kDenseBfgs : SolverOptions::Hessian::kLimitedMemory;
    } else {
      std::fprintf(stderr, "usage: solve_bench [--starts N] [--phi a b c] [--spin s] [--fd forward|central|none] [--hessian dense|lbfgs] [--lbfgs-memory N] [--stage1-rate-fraction F] [--base-passes N] [--stage1-tol T] [--nlp-integrator-tol T] [--guess-only] [--null-space-gain K] [--first I] [--mu-strategy adaptive|monotone] [--row-screening SLACK] [--stage1-row-screening SLACK] [--distance-aggregation BUFFER] [--stabilisation-aggregation BUFFER] [--limit-aggregation FRACTION] [--stage1-stall W,R,T] [--linear-solver mumps|kkt-ldl]\n");
      return 2;
    }
  }
  const Scenario s = LoadScenario(scenario_path);
  const GraspTask task = GraspTask::FromDegrees(phi[0], phi[1], phi[2], spin);
  if (guess_only) {
    // Initial-guess quality alone: the pre-grasp residual of each start's guess after 0..6 base-aware passes.
    ApproachOptions o;
    o.constrain_tracking = false;
    ApproachProblem approach(s, task, o);
    std::printf("# %s: pre-grasp residual of the straight-line guess by base-aware passes 0..6\n", task.ToString().c_str());
    for (int i = first_start; i < first_start + starts; ++i) {
      std::printf("start %3d:", i);
      for (int passes = 0; passes <= 6; ++passes)
        std::printf(" %8.4f", MakeApproachStartGuess(s, approach, StartSeed(1, task, i), true, passes).residual);
      std::printf("\n");
    }
    return 0;
  }
  bench::PrintMachine("solve_bench: cold-start approach solves (stage 1 + stage 2 + validation), one process, one core");
  std::printf("# grid point %s, %d starts, table-generation preset (tol 1e-6, <= 150 iterations per stage), integrator 1e-9, Hessian %s (L-BFGS memory %d), linear solver %s\n",
              task.ToString().c_str(), starts, hessian == SolverOptions::Hessian::kDenseBfgs ? "dense BFGS" : "Ipopt L-BFGS",
              lbfgs_memory > 0 ? lbfgs_memory : SolverOptions::TableGeneration().lbfgs_memory, ToString(linear_solver));
  const Stats exact = Run(s, task, starts, 0, hessian, lbfgs_memory);
  Print("exact (AD) gradients", exact);
  PrintProfile(exact);
  if (fd != 0) {
    const Stats diff = Run(s, task, starts, fd, hessian, lbfgs_memory);
    Print(fd == 1 ? "forward differences" : "central differences", diff);
    PrintProfile(diff);
    std::printf("ratio (finite differences / exact), median time: %.2f\n",
                Quantile(diff.time, 0.5) / std::max(1e-9, Quantile(exact.time, 0.5)));
  }
  return 0;
}
