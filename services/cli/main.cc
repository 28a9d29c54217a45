// spingrasp: local jobs on one machine. Subcommands:
//   simulate  re-simulate a manoeuvre from its parameters, validate it, write a trajectory file
//   solve     one start of the global search (seeded), write its trajectory file
//   search    the global search of one grid point (N starts, --jobs processes), JSON out
//   view      a trajectory file -> its 3D replay, one self-contained HTML file (replay_page.h)
// Exit codes: 0 success (for solve: a feasible manoeuvre), 1 ran but found nothing feasible,
// 2 bad arguments or input files, 3 internal error.
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>

#include "planner/model/scenario.h"
#include "planner/search/search_json.h"
#include "planner/validation/trajectory_file.h"
#include "runtime/choice_option.h"
#include "runtime/cli_main.h"
#include "runtime/data_files.h"
#include "services/cli/parallel_search.h"
#include "services/client/replay_page.h"
#include "services/common/output_file.h"

namespace spingrasp {
namespace {

using runtime::kExitBadInput;
constexpr int kExitNothingFeasible = 1;  // bad input and internal errors: cli_main.h

struct TaskArgs {
  std::vector<double> phi{30.0, 0.0, 0.0};
  double spin = 4.0;
  void Add(CLI::App* app) {
    app->add_option("--phi", phi, "Cardan angles phi1 phi2 phi3 of the Target at the grasp time [deg]")
        ->expected(3)
        ->check(runtime::Real(-360.0, 360.0))
        ->capture_default_str();
    app->add_option("--spin", spin, "spin rate about the Target's major axis [deg/s]")
        ->check(runtime::Real(-90.0, 90.0))
        ->capture_default_str();
  }
  GraspTask Task() const { return GraspTask::FromDegrees(phi[0], phi[1], phi[2], spin); }
};

void WriteTrajectory(const std::string& path, const Scenario& scenario, const ManeuverTrajectory& traj,
                     const std::string& comment) {
  std::ostringstream s;
  WriteTrajectoryCsv(s, scenario, traj, comment);
  services::WriteFileAtomically(path, s.str());
  std::cerr << "wrote " << traj.samples.size() << " samples to " << path << "\n";
}

int Run(int argc, char** argv) {
  CLI::App app{"SpinGrasp: plan feasible trajectories for a free-flying 7-DOF robot grasping a spinning target.\n"
               "Angles in degrees, rates in deg/s at this interface. See README.md and docs/."};
  app.require_subcommand(1);
  app.footer(runtime::DataFileHelp());
  std::string scenario_path = "scenarios/reference/scenario.yaml";
  app.add_option("--scenario", scenario_path, "scenario YAML (names its URDF)")->capture_default_str();
  double rate = 100.0;

  // simulate
  CLI::App* sim = app.add_subcommand("simulate", "re-simulate a manoeuvre from JSON parameters, validate it, write a trajectory CSV");
  std::string params_path, out_path;
  sim->add_option("--params", params_path, "JSON: {phi_deg:[3], spin_deg_s, p1:[...], p3:[...]} (p1, p3 as `search` writes per start; "
                 "optional interior_points, mating_point; no other key)")
      ->required();
  sim->add_option("--out", out_path, "trajectory CSV to write (docs/trajectory-format.md)");
  sim->add_option("--rate", rate, "sample rate [Hz]")->check(runtime::Real(1.0, 10000.0))->capture_default_str();

  // solve
  CLI::App* solve = app.add_subcommand("solve", "one seeded start of the global search; writes its trajectory");
  TaskArgs solve_task;
  solve_task.Add(solve);
  std::uint64_t seed = 1;
  int start_index = 0;
  solve->add_option("--seed", seed, "table seed")->check(runtime::Unsigned())->capture_default_str();
  solve->add_option("--start", start_index, "start index (its seed derives from --seed, the grid point and this)")
      ->check(runtime::Integer(0, 1000000))
      ->capture_default_str();
  solve->add_option("--out", out_path, "trajectory CSV of the solution");
  solve->add_option("--rate", rate, "sample rate [Hz]")->check(runtime::Real(1.0, 10000.0))->capture_default_str();
  bool derivative_test = false, no_collision = false;
  solve->add_flag("--no-collision", no_collision, "diagnostic: drop the signed-distance constraints");
  solve->add_flag("--derivative-test", derivative_test, "run Ipopt's first-order derivative checker");
  bool mating_point = false;
  const char* mating_help =
      "free the Servicer's mating point (phase 0: the base's start in the orbital plane, inside the scenario's "
      "servicer_maneuver box); off, the Servicer starts at the Observation Point as in the paper's table";
  solve->add_flag("--mating-point", mating_point, mating_help);

  // search
  CLI::App* search = app.add_subcommand("search", "global search of one grid point: N seeded starts, JSON with every start");
  TaskArgs search_task;
  search_task.Add(search);
  int starts = 100, jobs = 1;
  search->add_option("--starts", starts, "number of random starts")->check(runtime::Integer(1, 10000))->capture_default_str();
  search->add_option("--seed", seed, "table seed")->check(runtime::Unsigned())->capture_default_str();
  int first_start = 0;
  search->add_option("--first-start", first_start, "index of the first start (starts first..first+N-1)")
      ->check(runtime::Integer(0, 1000000))
      ->capture_default_str();
  search->add_option("--jobs", jobs, "parallel processes (Ipopt/MUMPS is not thread-safe; one per core)")
      ->check(runtime::Integer(1, 256))
      ->capture_default_str();
  search->add_option("--out", out_path, "write the JSON here instead of stdout");
  std::string search_mating_point = ToString(MatingPointMode::kOff);
  runtime::AddChoiceOption(*search, "--mating-point", search_mating_point, {"off", "free", "fallback"},
                           ToString(MatingPointMode::kFree), kMatingPointModesHelp);
  std::string search_stage1_stall = StallRuleText(TableStage1StallRule());
  search->add_option("--stage1-stall", search_stage1_stall,
                     "stop a start's first approach stage once it has stalled (W,REDUCTION,INFEASIBILITY: the "
                     "least primal infeasibility of its last W iterations above INFEASIBILITY and above "
                     "REDUCTION x the least before them), or off; the default is the table's "
                     "(spingrasp-coordinator --stage1-stall)")
      ->check(runtime::ParsedBy([](const std::string& text) { StallRuleFromText(text); }, "off or W,REDUCTION,INFEASIBILITY"))
      ->capture_default_str();

  // view
  CLI::App* view = app.add_subcommand("view", "a trajectory file -> its 3D replay in the browser (one HTML file, offline)");
  std::string trajectory_path;
  view->add_option("trajectory", trajectory_path, "trajectory CSV (spingrasp simulate|solve --out, spingrasp-plan --csv)")
      ->required();
  view->add_option("--out,-o", out_path, "HTML file to write")->required();

  if (const std::optional<int> code = runtime::ParseCommandLine(app, argc, argv)) return *code;
  scenario_path = runtime::FindDataFile(scenario_path);  // from any folder (runtime/data_files.h)
  // Before any work: a search of hours must not end in "cannot write".
  if (!out_path.empty()) services::CheckOutputFile(out_path, "--out");

  Scenario scenario;
  try {
    scenario = LoadScenario(scenario_path);
  } catch (const std::exception& e) {
    std::cerr << "spingrasp: " << e.what() << "\n";
    return kExitBadInput;
  }
  // The samples a trajectory of this scenario holds at --rate, before anything is solved or simulated.
  try {
    if (*sim || (*solve && !out_path.empty())) CheckManeuverSampleCount(scenario, rate, true);
  } catch (const std::invalid_argument& e) {
    std::cerr << "spingrasp: " << scenario_path << " with --rate " << rate << ": " << e.what() << "\n";
    return kExitBadInput;
  }

  if (*view) {
    try {
      const services::ReplayTrajectory trajectory = services::ReadReplayTrajectory(trajectory_path, scenario);
      services::WriteReplayPage(out_path, scenario, trajectory);
      std::cerr << "wrote the replay of " << trajectory.samples.size() << " samples to " << out_path << "\n";
    } catch (const std::invalid_argument& e) {
      std::cerr << "spingrasp view: " << e.what() << "\n";
      return kExitBadInput;
    }
    return 0;
  }

  if (*sim) {
    ManeuverParameters params;
    try {
      std::ifstream f(params_path);
      if (!f) throw std::invalid_argument("cannot read '" + params_path + "'");
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(f);
      } catch (const nlohmann::json::parse_error& e) {
        throw std::invalid_argument(params_path + ": not valid JSON: " + e.what());
      }
      params = ManeuverParametersFromJson(j, params_path);
    } catch (const std::invalid_argument& e) {
      std::cerr << "spingrasp simulate: " << e.what() << "\n";
      return kExitBadInput;
    }
    SimulationOptions opt;
    opt.rate_hz = rate;
    ManeuverTrajectory traj;
    try {
      traj = SimulateManeuver(scenario, params, opt);
    } catch (const std::invalid_argument& e) {
      std::cerr << "spingrasp simulate: " << params_path << ": " << e.what() << "\n";
      return kExitBadInput;
    }
    // Parameters far outside any real motion (p1 = 1e308) overflow to inf and nan: not a trajectory.
    for (const ManeuverSample& s : traj.samples) {
      if (!std::isfinite(s.t) || !s.base.allFinite() || !s.q.allFinite() || !s.qd.allFinite() || !s.tau.allFinite()) {
        std::cerr << "spingrasp simulate: " << params_path << ": p1/p3 give non-finite joint or base values from t = "
                  << s.t << " s on; nothing written\n";
        return kExitBadInput;
      }
    }
    const ValidationReport report = ValidateTrajectory(scenario, traj);
    std::cout << "validation: " << report.BriefReport() << "\n";
    for (const std::string& v : report.violations) std::cout << "  violation: " << v << "\n";
    std::cout << "approach integrator steps: " << traj.approach_steps << "\n";
    if (!out_path.empty()) WriteTrajectory(out_path, scenario, traj, params.task.ToString());
    return report.feasible ? 0 : kExitNothingFeasible;
  }

  if (*solve) {
    SearchOptions opt;
    opt.starts = 1;
    opt.seed = seed;
    opt.simulation.rate_hz = rate;
    opt.solver.derivative_test = derivative_test;
    opt.approach.check_collisions = !no_collision;
    opt.approach.free_mating_point = mating_point;
    if (derivative_test) opt.solver.print_level = 4;
    if (const char* lvl = std::getenv("SPINGRASP_IPOPT_PRINT_LEVEL")) opt.solver.print_level = std::atoi(lvl);
    if (const char* mu = std::getenv("SPINGRASP_IPOPT_MU")) opt.solver.mu_strategy = mu;
    GraspTask task;
    try {
      task = solve_task.Task();
    } catch (const std::invalid_argument& e) {
      std::cerr << "spingrasp solve: " << e.what() << "\n";
      return kExitBadInput;
    }
    const StartOutcome s = RunStart(scenario, task, start_index, opt);
    std::cout << ToJson(s).dump(2) << "\n";
    std::cerr << task.ToString() << " start " << start_index << ": approach " << ToString(s.approach_status) << ", "
              << (s.feasible ? "FEASIBLE" : "not feasible") << ", " << s.iterations_approach << " iterations, "
              << s.time_s << " s\n  solver: " << s.solver_report << "\n  validation: " << s.validation << "\n";
    if (!out_path.empty()) {
      ManeuverParameters params;
      params.task = task;
      params.p1 = s.p1;
      params.p3 = s.p3;
      params.mating_point = s.mating_point;
      SimulationOptions so;
      so.rate_hz = rate;
      WriteTrajectory(out_path, scenario, SimulateManeuver(scenario, params, so), task.ToString());
    }
    return s.feasible ? 0 : kExitNothingFeasible;
  }

  if (*search) {
    SearchOptions opt;
    opt.starts = starts;
    opt.first_start = first_start;
    opt.seed = seed;
    SetMatingPointMode(*MatingPointModeFromString(search_mating_point), &opt);  // checked by the option
    opt.stage1_stall = StallRuleFromText(search_stage1_stall);                    // likewise
    GraspTask task;
    try {
      task = search_task.Task();
    } catch (const std::invalid_argument& e) {
      std::cerr << "spingrasp search: " << e.what() << "\n";
      return kExitBadInput;
    }
    int done = 0, feasible = 0, total = starts;
    const SearchResult r = RunSearchInProcesses(
        scenario, task, opt, jobs,
        [&](const StartOutcome& s) {
          ++done;
          feasible += s.feasible ? 1 : 0;
          std::cerr << "\r[" << done << "/" << total << "] feasible " << feasible << ", last start " << s.start_index
                    << ": " << ToString(s.approach_status) << (s.feasible ? " (feasible)" : "") << "          "
                    << std::flush;
        },
        [&] {
          total += starts;
          std::cerr << "\nno start feasible from the Observation Point: running the same " << starts
                    << " draws again with the mating point free (start indices " << first_start + starts << ".."
                    << first_start + 2 * starts - 1 << ")\n";
        });
    std::cerr << "\n";
    const std::string json = ToJson(r).dump(1) + "\n";
    if (out_path.empty()) std::cout << json; else services::WriteFileAtomically(out_path, json);
    std::cerr << "summary: " << r.SummaryLine() << "\n";
    return r.feasible_count > 0 ? 0 : kExitNothingFeasible;
  }
  return kExitBadInput;
}

}  // namespace
}  // namespace spingrasp

int main(int argc, char** argv) {
  return spingrasp::runtime::RunMain("spingrasp", [&] { return spingrasp::Run(argc, argv); });
}
