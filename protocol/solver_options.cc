// The table's solver options JSON, search options and attempt deadline (solver_options.h).
#include "protocol/solver_options.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

namespace spingrasp::protocol {

namespace {

// The one error form of the solver_options JSON: "solver_options.<field>: <problem>".
[[noreturn]] void Bad(const std::string& field, const std::string& problem) {
  throw std::invalid_argument("solver_options." + field + ": " + problem);
}

// `prefix` names the object a field sits in for the error ("stage1_stall." for the stall rule's).
const nlohmann::json& Require(const nlohmann::json& json, const char* field, const std::string& prefix = "") {
  auto it = json.find(field);
  if (it == json.end()) Bad(prefix + field, "missing");
  return *it;
}

double Number(const nlohmann::json& json, const char* field, const std::string& prefix = "") {
  const nlohmann::json& v = Require(json, field, prefix);
  if (!v.is_number()) Bad(prefix + field, "must be a number, got " + v.dump());
  const double d = v.get<double>();
  if (!std::isfinite(d)) Bad(prefix + field, "must be finite");
  return d;
}

int Integer(const nlohmann::json& json, const char* field, const std::string& prefix = "") {
  const nlohmann::json& v = Require(json, field, prefix);
  if (!v.is_number_integer()) Bad(prefix + field, "must be an integer, got " + v.dump());
  const auto i = v.get<std::int64_t>();
  if (i < INT32_MIN || i > INT32_MAX) Bad(prefix + field, "out of range: " + v.dump());
  return static_cast<int>(i);
}

std::string Text(const nlohmann::json& json, const char* field) {
  const nlohmann::json& v = Require(json, field);
  if (!v.is_string()) Bad(field, "must be a string, got " + v.dump());
  return v.get<std::string>();
}

}  // namespace

// "linear_solver" only when it is not MUMPS: the JSON of a MUMPS table is what it was before the
// field existed, so such tables resume with the same arguments (ResumeTable compares the text).
constexpr char kLinearSolverField[] = "linear_solver";

nlohmann::json SolverOptionsToJson(const SolverOptions& o, const std::string& preset) {
  nlohmann::json json = {{"preset", preset},
                         {"tolerance", o.tolerance},
                         {"constraint_tolerance", o.constraint_tolerance},
                         {"acceptable_tolerance", o.acceptable_tolerance},
                         {"acceptable_iterations", o.acceptable_iterations},
                         {"max_iterations", o.max_iterations},
                         {"max_cpu_time_s", o.max_cpu_time_s},
                         {"lbfgs_memory", o.lbfgs_memory},
                         {"mu_strategy", o.mu_strategy}};
  if (o.linear_solver != SolverOptions::LinearSolver::kMumps) json[kLinearSolverField] = ToString(o.linear_solver);
  return json;
}

SolverOptions SolverOptionsFromJson(const nlohmann::json& json) {
  if (!json.is_object()) throw std::invalid_argument("solver_options: must be a JSON object, got " + json.dump());
  static const std::set<std::string> known = {
      "preset",         "tolerance",      "constraint_tolerance", "acceptable_tolerance", "acceptable_iterations",
      "max_iterations", "max_cpu_time_s", "lbfgs_memory",         "mu_strategy",         kLinearSolverField};
  for (const auto& item : json.items()) {
    if (known.count(item.key()) == 0) Bad(item.key(), "unknown field (another build's options?)");
  }
  const std::string preset = Text(json, "preset");
  if (preset != "table_generation") Bad("preset", "unknown preset '" + preset + "'");
  SolverOptions o = SolverOptions::TableGeneration();
  o.tolerance = Number(json, "tolerance");
  o.constraint_tolerance = Number(json, "constraint_tolerance");
  o.acceptable_tolerance = Number(json, "acceptable_tolerance");
  o.acceptable_iterations = Integer(json, "acceptable_iterations");
  o.max_iterations = Integer(json, "max_iterations");
  o.max_cpu_time_s = Number(json, "max_cpu_time_s");
  o.lbfgs_memory = Integer(json, "lbfgs_memory");
  o.mu_strategy = Text(json, "mu_strategy");
  // Absent: MUMPS, what every table built before the field existed used.
  o.linear_solver = SolverOptions::LinearSolver::kMumps;
  if (json.contains(kLinearSolverField)) {
    const std::string name = Text(json, kLinearSolverField);
    const auto solver = LinearSolverFromString(name);
    if (!solver || *solver == SolverOptions::LinearSolver::kMumps)
      Bad(kLinearSolverField, "must be \"kkt-ldl\" (absent means mumps), got \"" + name + "\"");
    o.linear_solver = *solver;
  }
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("solver_options: " + why);
  return o;
}

namespace {
constexpr char kMatingPointField[] = "free_mating_point";
constexpr char kFallbackValue[] = "fallback";
constexpr char kStage1StallField[] = "stage1_stall";

StallRule StallRuleFromJson(const nlohmann::json& json) {
  const std::string field = kStage1StallField, prefix = field + ".";
  if (!json.is_object()) Bad(field, "must be an object {iterations, reduction, infeasibility}, got " + json.dump());
  static const std::set<std::string> known = {"iterations", "reduction", "infeasibility"};
  for (const auto& item : json.items())
    if (known.count(item.key()) == 0) Bad(prefix + item.key(), "unknown field");
  StallRule rule;
  rule.iterations = Integer(json, "iterations", prefix);
  if (rule.iterations < 1 || rule.iterations > 100000)
    Bad(prefix + "iterations", "must be in 1..100000 (an absent stage1_stall means off), got " +
                                   std::to_string(rule.iterations));
  rule.reduction = Number(json, "reduction", prefix);
  rule.infeasibility = Number(json, "infeasibility", prefix);
  std::string why;
  if (!rule.IsValid(&why)) Bad(field, why);
  return rule;
}
}  // namespace

nlohmann::json TableOptionsToJson(const TableOptions& options) {
  nlohmann::json json = SolverOptionsToJson(options.solver);
  if (options.mating_point == MatingPointMode::kFree) json[kMatingPointField] = true;
  if (options.mating_point == MatingPointMode::kFallback) json[kMatingPointField] = kFallbackValue;
  if (options.stage1_stall.enabled())
    json[kStage1StallField] = {{"iterations", options.stage1_stall.iterations},
                               {"reduction", options.stage1_stall.reduction},
                               {"infeasibility", options.stage1_stall.infeasibility}};
  return json;
}

TableOptions TableOptionsFromJson(const nlohmann::json& json) {
  if (!json.is_object()) throw std::invalid_argument("solver_options: must be a JSON object, got " + json.dump());
  TableOptions options;
  nlohmann::json solver = json;
  auto it = solver.find(kMatingPointField);
  if (it != solver.end()) {
    if (it->is_boolean()) {
      options.mating_point = it->get<bool>() ? MatingPointMode::kFree : MatingPointMode::kOff;
    } else if (it->is_string() && it->get<std::string>() == kFallbackValue) {
      options.mating_point = MatingPointMode::kFallback;
    } else {
      Bad(kMatingPointField, std::string("must be true, false or \"") + kFallbackValue + "\", got " + it->dump());
    }
    solver.erase(it);
  }
  auto stall = solver.find(kStage1StallField);
  if (stall != solver.end()) {
    options.stage1_stall = StallRuleFromJson(*stall);
    solver.erase(stall);
  }
  options.solver = SolverOptionsFromJson(solver);
  return options;
}

TableOptions TableOptionsFromText(const std::string& text) {
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("solver_options: not JSON: ") + e.what());
  }
  return TableOptionsFromJson(json);
}

SearchOptions MakeSearchOptions(int starts, std::uint64_t seed, const TableOptions& table) {
  SearchOptions options;
  options.starts = starts;
  options.seed = seed;
  options.solver = table.solver;
  options.stage1_stall = table.stage1_stall;
  SetMatingPointMode(table.mating_point, &options);
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("search options: " + why);
  return options;
}

double DefaultAttemptTimeoutS(int n_starts, const SolverOptions& solver) {
  if (n_starts < 1)
    throw std::invalid_argument("DefaultAttemptTimeoutS: n_starts must be >= 1, got " + std::to_string(n_starts));
  std::string why;
  if (!solver.IsValid(&why)) throw std::invalid_argument("DefaultAttemptTimeoutS: solver options: " + why);
  return std::min(n_starts * kSolvesPerStart * solver.max_cpu_time_s * kWallPerCpu + kAttemptSlackS,
                  kMaxAttemptTimeoutS);
}

double DefaultAttemptTimeoutS(int starts, const TableOptions& table) {
  const SearchOptions search = MakeSearchOptions(starts, /*seed=*/0, table);  // the seed changes no bound
  return DefaultAttemptTimeoutS(MaxStartsRun(search), search.solver);
}

void CheckAttemptTimeout(double seconds, const std::string& what) {
  if (!(seconds >= kMinAttemptTimeoutS && seconds <= kMaxAttemptTimeoutS)) {
    std::ostringstream o;
    o << what << " must be a number of seconds in [1, 1e7], got " << seconds;
    throw std::invalid_argument(o.str());
  }
}

}  // namespace spingrasp::protocol
