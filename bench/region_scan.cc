// region_scan: cold-start global searches over a region of grid points, to compare scenarios (and the
// search's options) before a table is built. Every start runs as the table's global search runs it
// (RunStart: seeded draw, two approach stages, stabilisation, dense validation); the manoeuvre of
// every start whose approach converged is re-simulated here to record the base's rotation, the
// largest joint acceleration and the largest rate jump at a phase boundary. One CSV row per start,
// appended and flushed as it ends, so a scan killed at any point resumes where it was (rows already
// in the file are skipped). Prints figures; asserts nothing.
//
//   build/bin/region_scan run --csv FILE [--trace FILE] [--scenario F] [--starts N (20)] [--seed S (1)]
//                             [--phi1 "30 60"] [--phi2 "0 45"] [--phi3 "0 45 ... 315"] [--spin "-4 4"]
//                             [--shard K/N (0/1)] [--mating-point] [--points "a,b,c,s a,b,c,s ..."]
//                             [--interior-points M (the search's default)] [--tracking-steps K (default)]
//                             [--distance-aggregation B (the search's default; 0 = a row per pair and point)]
//                             [--stage1-stall W,R,T|off (StallRule for stage 1; default off, the search's)]
//                             [--best-feasible on|off (SearchOptions::use_best_feasible; default on)]
//                             [--limit-aggregation F (ApproachOptions::limit_aggregation; default the search's)]
//                             [--stage2-max-iterations N (SearchOptions::stage2_max_iterations; default the solver's)]
//                             [--linear-solver mumps|kkt-ldl (SolverOptions::linear_solver; default the search's)]
// (the default scenario path is relative: run from the repository root, or pass --scenario)
//   build/bin/region_scan summary FILE [FILE ...]
//
// The default region is the paper-demo grid (64 points). Shards split every point's starts by start
// index (start k goes to shard k mod N) between processes (one per core: Ipopt with MUMPS is not thread-safe), each with its own CSV file; the
// summary reads them all: feasible starts per point, per (phi1, phi2, spin) corner, overall
// convergence, and the base rotation and joint accelerations of the feasible manoeuvres (median, p90).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "bench/bench_util.h"
#include "planner/model/scenario.h"
#include "planner/search/global_search.h"

using namespace spingrasp;

namespace {

[[noreturn]] void Die(const std::string& why) {
  std::fprintf(stderr, "region_scan: %s (see the header of bench/region_scan.cc)\n", why.c_str());
  std::exit(2);
}

std::vector<double> Numbers(const std::string& option, const std::string& text) {
  std::istringstream in(text);
  std::vector<double> v;
  std::string item;
  while (in >> item) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0' || !std::isfinite(x)) Die(option + ": '" + item + "' is not a number");
    v.push_back(x);
  }
  if (v.empty()) Die(option + " needs at least one value");
  return v;
}

int PositiveInt(const std::string& option, const std::string& text) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0' || v < 1 || v > 100000) Die(option + " must be a positive integer, got '" + text + "'");
  return static_cast<int>(v);
}

using Key = std::tuple<double, double, double, double>;  // phi1, phi2, phi3 [deg], spin [deg/s]

struct Row {
  Key key;
  int start = 0;
  bool converged = false, feasible = false;
  std::string status;
  int iterations = 0;
  double time_s = 0, base_rotation_deg = NAN, max_base_rotation_deg = NAN, max_acceleration = NAN,
         boundary_jump = NAN, gamma_margin = NAN, worst_violation = 0;
  std::string first_violation;
};

const char* kHeader =
    "phi1_deg,phi2_deg,phi3_deg,spin_deg_s,start,converged,feasible,approach_status,iterations,time_s,"
    "base_rotation_deg,max_base_rotation_deg,max_joint_acceleration,boundary_rate_jump,gamma_margin,"
    "worst_violation,first_violation";

std::string Csv(const Row& r) {
  std::string v = r.first_violation;
  std::replace(v.begin(), v.end(), ',', ';');
  std::replace(v.begin(), v.end(), '"', '\'');
  char buf[512];
  std::snprintf(buf, sizeof buf, "%g,%g,%g,%g,%d,%d,%d,%s,%d,%.3f,%.4g,%.4g,%.4g,%.4g,%.6g,%.4g,", std::get<0>(r.key),
                std::get<1>(r.key), std::get<2>(r.key), std::get<3>(r.key), r.start, r.converged ? 1 : 0,
                r.feasible ? 1 : 0, r.status.c_str(), r.iterations, r.time_s, r.base_rotation_deg,
                r.max_base_rotation_deg, r.max_acceleration, r.boundary_jump, r.gamma_margin, r.worst_violation);
  return std::string(buf) + "\"" + v + "\"";
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> f;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) { f.push_back(cur); cur.clear(); }
    else cur += c;
  }
  f.push_back(cur);
  return f;
}

std::vector<Row> ReadRows(const std::string& path, bool must_exist) {
  std::ifstream in(path);
  std::vector<Row> rows;
  if (!in) {
    if (must_exist) Die("cannot read '" + path + "'");
    return rows;
  }
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#' || line.rfind("phi1_deg", 0) == 0) continue;
    const std::vector<std::string> f = SplitCsv(line);
    if (f.size() != 17) {
      // A row cut short by a kill is dropped (its start runs again); anything else is an error.
      std::fprintf(stderr, "region_scan: %s:%d: %zu fields, expected 17: ignored\n", path.c_str(), number, f.size());
      continue;
    }
    Row r;
    r.key = Key(std::atof(f[0].c_str()), std::atof(f[1].c_str()), std::atof(f[2].c_str()), std::atof(f[3].c_str()));
    r.start = std::atoi(f[4].c_str());
    r.converged = f[5] == "1";
    r.feasible = f[6] == "1";
    r.status = f[7];
    r.iterations = std::atoi(f[8].c_str());
    r.time_s = std::atof(f[9].c_str());
    r.base_rotation_deg = std::atof(f[10].c_str());
    r.max_base_rotation_deg = std::atof(f[11].c_str());
    r.max_acceleration = std::atof(f[12].c_str());
    r.boundary_jump = std::atof(f[13].c_str());
    r.gamma_margin = std::atof(f[14].c_str());
    r.worst_violation = std::atof(f[15].c_str());
    r.first_violation = f[16];
    rows.push_back(r);
  }
  return rows;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

int Run(int argc, char** argv) {
  std::string csv, trace_path, scenario_path = "scenarios/reference/scenario.yaml";
  int starts = 20, shard = 0, shards = 1;
  long seed = 1;
  bool mating = false;
  int interior_points = 0;  // 0: the search's default
  int tracking_steps = 0;   // 0: the search's default
  double distance_aggregation = -1;  // < 0: the search's default
  double limit_aggregation = -1;     // < 0: the search's default
  int stage2_max_iterations = 0;     // 0: the search's default (the solver's limit)
  StallRule stage1_stall;            // --stage1-stall (off: the search's default)
  bool best_feasible = SearchOptions().use_best_feasible;  // --best-feasible on|off
  auto linear_solver = SearchOptions().solver.linear_solver;  // --linear-solver mumps|kkt-ldl
  std::vector<Key> points;  // --points: these keys instead of the grid product
  std::vector<double> phi1 = {30, 60}, phi2 = {0, 45}, phi3 = {0, 45, 90, 135, 180, 225, 270, 315}, spin = {-4, 4};
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) Die(a + " needs a value");
      return argv[++i];
    };
    if (a == "--csv") csv = value();
    else if (a == "--trace") trace_path = value();
    else if (a == "--scenario") scenario_path = value();
    else if (a == "--starts") starts = PositiveInt(a, value());
    else if (a == "--seed") seed = PositiveInt(a, value());
    else if (a == "--phi1") phi1 = Numbers(a, value());
    else if (a == "--phi2") phi2 = Numbers(a, value());
    else if (a == "--phi3") phi3 = Numbers(a, value());
    else if (a == "--spin") spin = Numbers(a, value());
    else if (a == "--mating-point") mating = true;
    else if (a == "--best-feasible") {
      const std::string v = value();
      if (v != "on" && v != "off") Die("--best-feasible takes on or off, got '" + v + "'");
      best_feasible = v == "on";
    }
    else if (a == "--linear-solver") {
      const std::string v = value();
      const auto solver = LinearSolverFromString(v);
      if (!solver) Die("--linear-solver takes mumps or kkt-ldl, got '" + v + "'");
      linear_solver = *solver;
    }
    else if (a == "--interior-points") interior_points = PositiveInt(a, value());
    else if (a == "--tracking-steps") tracking_steps = PositiveInt(a, value());
    else if (a == "--distance-aggregation") {
      const std::vector<double> b = Numbers(a, value());
      if (b.size() != 1 || b[0] < 0 || b[0] > 1) Die("--distance-aggregation takes one buffer in [0, 1] m");
      distance_aggregation = b[0];
    }
    else if (a == "--stage2-max-iterations") stage2_max_iterations = PositiveInt(a, value());
    else if (a == "--limit-aggregation") {
      const std::vector<double> f = Numbers(a, value());
      if (f.size() != 1 || f[0] < 0 || f[0] >= 1) Die("--limit-aggregation takes one fraction in [0, 1)");
      limit_aggregation = f[0];
    }
    else if (a == "--stage1-stall") {
      try {
        stage1_stall = StallRuleFromText(value());
      } catch (const std::invalid_argument& e) {
        Die(std::string("--stage1-stall: ") + e.what());
      }
    }
    else if (a == "--points") {
      std::istringstream in(value());
      std::string item;
      while (in >> item) {
        double k[4];
        char tail = 0;
        if (std::sscanf(item.c_str(), "%lf,%lf,%lf,%lf%c", &k[0], &k[1], &k[2], &k[3], &tail) != 4)
          Die("--points takes phi1,phi2,phi3,spin groups separated by spaces, got '" + item + "'");
        points.emplace_back(k[0], k[1], k[2], k[3]);
      }
      if (points.empty()) Die("--points needs at least one point");
    }
    else if (a == "--shard") {
      const std::string v = value();
      if (std::sscanf(v.c_str(), "%d/%d", &shard, &shards) != 2 || shards < 1 || shard < 0 || shard >= shards)
        Die("--shard takes K/N with 0 <= K < N, got '" + v + "'");
    } else {
      Die("unknown option '" + a + "'");
    }
  }
  if (csv.empty()) Die("run needs --csv FILE");
  const Scenario scenario = LoadScenario(scenario_path);
  SearchOptions options;
  options.seed = static_cast<std::uint64_t>(seed);
  options.approach.free_mating_point = mating;
  if (interior_points > 0) options.approach.interior_points = interior_points;
  if (tracking_steps > 0) options.approach.tracking_steps = tracking_steps;
  if (distance_aggregation >= 0) options.approach.distance_aggregation = distance_aggregation;
  if (limit_aggregation >= 0) options.approach.limit_aggregation = limit_aggregation;
  if (stage2_max_iterations > 0) options.stage2_max_iterations = stage2_max_iterations;
  if (stage1_stall.enabled()) options.stage1_stall = stage1_stall;
  options.use_best_feasible = best_feasible;
  options.solver.linear_solver = linear_solver;
  std::string why;
  if (!options.IsValid(&why)) Die(why);

  std::set<std::pair<Key, int>> done;
  for (const Row& r : ReadRows(csv, false)) done.insert({r.key, r.start});
  const bool fresh = !std::ifstream(csv).good();
  std::ofstream out(csv, std::ios::app);
  if (!out) Die("cannot write '" + csv + "'");
  if (fresh) out << kHeader << "\n";
  // --trace: per start and approach stage, its status, CPU and Ipopt's primal infeasibility at every
  // iteration (SolveResult::infeasibility_history), for studying stall rules offline.
  std::ofstream trace;
  if (!trace_path.empty()) {
    const bool trace_fresh = !std::ifstream(trace_path).good();
    trace.open(trace_path, std::ios::app);
    if (!trace) Die("cannot write '" + trace_path + "'");
    if (trace_fresh) trace << "phi1,phi2,phi3,spin,start,feasible,stage,status,iterations,seconds,cpu_s,history\n";
  }
  bench::PrintMachine("region_scan");
  std::printf("# scenario %s (%s), %d starts per point, table seed %ld, shard %d/%d, mating point %s, %d interior points, %d tracking steps, distance aggregation %g m, stage-1 stall rule %d,%g,%g, linear solver %s, %zu points; %zu starts already in %s\n",
              scenario_path.c_str(), scenario.content_hash.substr(0, 12).c_str(), starts, seed, shard, shards,
              mating ? "free" : "off", options.approach.interior_points, options.approach.tracking_steps, options.approach.distance_aggregation, options.stage1_stall.iterations, options.stage1_stall.reduction, options.stage1_stall.infeasibility, ToString(options.solver.linear_solver), points.empty() ? phi1.size() * phi2.size() * phi3.size() * spin.size() : points.size(),
              done.size(), csv.c_str());
  std::fflush(stdout);
  if (points.empty())
    for (double a : phi1)
      for (double b : phi2)
        for (double s : spin)
          for (double c : phi3) points.emplace_back(a, b, c, s);
  for (const Key& point : points) {
    const auto [a, b, c, s] = point;
    for (int k = 0; k < starts; ++k) {
      // By start index, not by position in the loop: a later run with more starts per point
      // gives every shard the same starts it had, so the shards' files never overlap.
      if (k % shards != shard) continue;
      const Key key(a, b, c, s);
      if (done.count({key, k})) continue;
      const GraspTask task = GraspTask::FromDegrees(a, b, c, s);
      StartProfile profile;
      const std::clock_t cpu0 = std::clock();
      const StartOutcome o = RunStart(scenario, task, k, options, &profile);
      const double cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
      if (trace) {
        const std::pair<const char*, const StartProfile::Solve*> stages[] = {
            {"stage1", &profile.stage1}, {"stage2", &profile.stage2}, {"stabilisation", &profile.stabilisation}};
        for (const auto& [name, solve] : stages) {
          if (solve->infeasibility_history.empty()) continue;
          trace << a << "," << b << "," << c << "," << s << "," << k << "," << (o.feasible ? 1 : 0) << "," << name << ","
                << ToString(solve->status) << "," << solve->iterations << "," << solve->total_s << "," << cpu_s << ",";
          for (size_t i = 0; i < solve->infeasibility_history.size(); ++i)
            trace << (i ? " " : "") << solve->infeasibility_history[i];
          trace << "\n";
        }
        trace.flush();
      }
      Row r;
      r.key = key;
      r.start = k;
      r.converged = Converged(o.approach_status);
      r.feasible = o.feasible;
      r.status = ToString(o.approach_status);
      r.iterations = o.iterations_approach;
      r.time_s = o.time_s;
      r.worst_violation = o.worst_violation;
      if (r.converged) {
        ManeuverParameters p;
        p.task = task;
        p.p1 = o.p1;
        p.p3 = o.p3;
        p.mating_point = o.mating_point;
        const ValidationReport v = ValidateTrajectory(scenario, SimulateManeuver(scenario, p, options.simulation));
        r.base_rotation_deg = v.base_rotation_approach_deg;
        r.max_base_rotation_deg = v.max_base_rotation_deg;
        r.max_acceleration = v.max_joint_acceleration;
        r.boundary_jump = v.max_boundary_rate_jump;
        r.gamma_margin = v.gamma_margin;
        if (!v.violations.empty()) r.first_violation = v.violations.front();
      } else {
        r.first_violation = o.solver_report;
      }
      out << Csv(r) << "\n";
      out.flush();
      std::printf("(%g, %g, %g, %+g) start %d: %s%s, %.1f s\n", a, b, c, s, k, r.status.c_str(),
                  r.feasible ? " FEASIBLE" : "", r.time_s);
      std::fflush(stdout);
    }
  }
  return 0;
}

int Summary(int argc, char** argv) {
  if (argc < 3) Die("summary needs at least one CSV file");
  std::map<Key, std::vector<Row>> by_point;
  std::set<std::pair<Key, int>> seen;  // a start in two files (shards run twice) counts once
  int duplicates = 0;
  for (int i = 2; i < argc; ++i)
    for (const Row& r : ReadRows(argv[i], true)) {
      if (!seen.insert({r.key, r.start}).second) {
        ++duplicates;
        continue;
      }
      by_point[r.key].push_back(r);
    }
  if (duplicates > 0) std::printf("# %d duplicate starts ignored\n", duplicates);
  if (by_point.empty()) Die("no rows in the given files");
  std::printf("# region_scan summary of %d file(s)\n", argc - 2);
  // Per (phi1, phi2, spin): feasible counts per phi3, in phi3 order.
  std::map<Key, std::vector<std::pair<double, std::pair<int, int>>>> corners;
  int points = 0, points_with_entry = 0, total = 0, converged = 0, feasible = 0;
  std::vector<double> rotation, max_rotation, acceleration, jump, time;
  for (const auto& [key, rows] : by_point) {
    int f = 0;
    for (const Row& r : rows) {
      ++total;
      converged += r.converged;
      f += r.feasible;
      time.push_back(r.time_s);
      if (r.feasible) {
        rotation.push_back(r.base_rotation_deg);
        max_rotation.push_back(r.max_base_rotation_deg);
        acceleration.push_back(r.max_acceleration);
        jump.push_back(r.boundary_jump);
      }
    }
    feasible += f;
    ++points;
    points_with_entry += f > 0;
    const Key corner(std::get<0>(key), std::get<1>(key), 0, std::get<3>(key));
    corners[corner].push_back({std::get<2>(key), {f, static_cast<int>(rows.size())}});
  }
  std::printf("| (phi1, phi2), spin | feasible starts per phi3 (of the starts run) | points with a feasible start |\n|---|---|---|\n");
  std::map<std::pair<double, double>, std::pair<int, int>> corner_points;
  for (const auto& [corner, list] : corners) {
    std::string counts;
    int with = 0;
    for (const auto& [phi3, c] : list) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%s%g: %d/%d", counts.empty() ? "" : ", ", phi3, c.first, c.second);
      counts += buf;
      with += c.first > 0;
    }
    std::printf("| (%g, %g), %+g deg/s | %s | %d / %zu |\n", std::get<0>(corner), std::get<1>(corner), std::get<3>(corner),
                counts.c_str(), with, list.size());
  }
  std::printf("\npoints with a feasible start: %d / %d; feasible starts %d / %d (%.1f%%); approach converged %d / %d\n",
              points_with_entry, points, feasible, total, 100.0 * feasible / std::max(total, 1), converged, total);
  std::printf("wall time per start: median %.2f s, p90 %.2f s, total %.2f h\n", Quantile(time, 0.5), Quantile(time, 0.9),
              [&] { double s = 0; for (double t : time) s += t; return s / 3600; }());
  std::printf("feasible manoeuvres (%zu): base rotation at the end of the approach median %.1f deg, p90 %.1f deg, max %.1f; "
              "largest over approach and tracking median %.1f deg, p90 %.1f deg\n",
              rotation.size(), Quantile(rotation, 0.5), Quantile(rotation, 0.9), Quantile(rotation, 1.0),
              Quantile(max_rotation, 0.5), Quantile(max_rotation, 0.9));
  std::printf("feasible manoeuvres: largest joint acceleration median %.3f rad/s^2, max %.3f; largest boundary rate jump max %.4f rad/s\n",
              Quantile(acceleration, 0.5), Quantile(acceleration, 1.0), Quantile(jump, 1.0));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::printf("usage: region_scan run --csv FILE [options] | region_scan summary FILE [FILE ...]\n"
                "(options and their defaults: the header of bench/region_scan.cc)\n");
    return 0;
  }
  if (argc >= 2 && std::strcmp(argv[1], "run") == 0) return Run(argc, argv);
  if (argc >= 2 && std::strcmp(argv[1], "summary") == 0) return Summary(argc, argv);
  Die("first argument must be run or summary");
}
