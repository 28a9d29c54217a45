// The coordinator/worker agreement: build version, table options JSON, status codes, start outcomes.
#include "coordinator/task_codec.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#ifndef SPINGRASP_BUILD_VERSION
#error "SPINGRASP_BUILD_VERSION must be defined by coordinator/CMakeLists.txt"
#endif

namespace spingrasp::coordinator {
namespace {

constexpr SolveStatus kAllStatuses[] = {SolveStatus::kSolved,         SolveStatus::kAcceptable,
                                        SolveStatus::kInfeasible,     SolveStatus::kIterationLimit,
                                        SolveStatus::kTimeLimit,      SolveStatus::kEvaluationError,
                                        SolveStatus::kSolverError};

[[noreturn]] void Bad(const std::string& field, const std::string& problem) {
  throw std::invalid_argument("solver_options." + field + ": " + problem);
}

const nlohmann::json& Require(const nlohmann::json& json, const char* field) {
  auto it = json.find(field);
  if (it == json.end()) Bad(field, "missing");
  return *it;
}

double Number(const nlohmann::json& json, const char* field) {
  const nlohmann::json& v = Require(json, field);
  if (!v.is_number()) Bad(field, "must be a number, got " + v.dump());
  const double d = v.get<double>();
  if (!std::isfinite(d)) Bad(field, "must be finite");
  return d;
}

int Integer(const nlohmann::json& json, const char* field) {
  const nlohmann::json& v = Require(json, field);
  if (!v.is_number_integer()) Bad(field, "must be an integer, got " + v.dump());
  const auto i = v.get<std::int64_t>();
  if (i < INT32_MIN || i > INT32_MAX) Bad(field, "out of range: " + v.dump());
  return static_cast<int>(i);
}

std::string Text(const nlohmann::json& json, const char* field) {
  const nlohmann::json& v = Require(json, field);
  if (!v.is_string()) Bad(field, "must be a string, got " + v.dump());
  return v.get<std::string>();
}

}  // namespace

const std::string& BuildVersion() {
  static const std::string version = SPINGRASP_BUILD_VERSION;
  return version;
}

nlohmann::json SolverOptionsToJson(const SolverOptions& o, const std::string& preset) {
  return {{"preset", preset},
          {"tolerance", o.tolerance},
          {"constraint_tolerance", o.constraint_tolerance},
          {"acceptable_tolerance", o.acceptable_tolerance},
          {"acceptable_iterations", o.acceptable_iterations},
          {"max_iterations", o.max_iterations},
          {"max_cpu_time_s", o.max_cpu_time_s},
          {"lbfgs_memory", o.lbfgs_memory},
          {"mu_strategy", o.mu_strategy}};
}

SolverOptions SolverOptionsFromJson(const nlohmann::json& json) {
  if (!json.is_object()) throw std::invalid_argument("solver_options: must be a JSON object, got " + json.dump());
  static const std::set<std::string> known = {"preset",         "tolerance",    "constraint_tolerance",
                                              "acceptable_tolerance", "acceptable_iterations",
                                              "max_iterations", "max_cpu_time_s", "lbfgs_memory",
                                              "mu_strategy"};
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
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("solver_options: " + why);
  return o;
}

nlohmann::json TableOptionsToJson(const TableOptions& options) {
  nlohmann::json json = SolverOptionsToJson(options.solver);
  if (options.free_mating_point) json["free_mating_point"] = true;
  return json;
}

TableOptions TableOptionsFromJson(const nlohmann::json& json) {
  if (!json.is_object()) throw std::invalid_argument("solver_options: must be a JSON object, got " + json.dump());
  TableOptions options;
  nlohmann::json solver = json;
  auto it = solver.find("free_mating_point");
  if (it != solver.end()) {
    if (!it->is_boolean()) Bad("free_mating_point", "must be true or false, got " + it->dump());
    options.free_mating_point = it->get<bool>();
    solver.erase(it);
  }
  options.solver = SolverOptionsFromJson(solver);
  return options;
}

SearchOptions MakeSearchOptions(int starts, std::uint64_t seed, const nlohmann::json& solver_options) {
  const TableOptions table = TableOptionsFromJson(solver_options);
  SearchOptions options;
  options.starts = starts;
  options.seed = seed;
  options.solver = table.solver;
  options.approach.free_mating_point = table.free_mating_point;
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("search options: " + why);
  return options;
}

double DefaultAttemptTimeoutS(int n_starts, const SolverOptions& solver) {
  if (n_starts < 1) throw std::invalid_argument("DefaultAttemptTimeoutS: n_starts must be >= 1, got " + std::to_string(n_starts));
  std::string why;
  if (!solver.IsValid(&why)) throw std::invalid_argument("DefaultAttemptTimeoutS: solver options: " + why);
  return std::min(n_starts * kSolvesPerStart * solver.max_cpu_time_s * kWallPerCpu + kAttemptSlackS, kMaxAttemptTimeoutS);
}

void CheckAttemptTimeout(double seconds, const std::string& what) {
  if (!(seconds >= kMinAttemptTimeoutS && seconds <= kMaxAttemptTimeoutS)) {
    std::ostringstream o;
    o << what << " must be a number of seconds in [1, 1e7], got " << seconds;
    throw std::invalid_argument(o.str());
  }
}

std::string AssignmentOptionsText(const nlohmann::json& table_solver_options, double attempt_timeout_s) {
  if (!table_solver_options.is_object()) {
    throw std::invalid_argument("solver_options: must be a JSON object, got " + table_solver_options.dump());
  }
  if (table_solver_options.contains("attempt_timeout_s")) {
    throw std::invalid_argument("solver_options: the table's options already hold attempt_timeout_s");
  }
  CheckAttemptTimeout(attempt_timeout_s, "attempt_timeout_s");
  nlohmann::json json = table_solver_options;
  json["attempt_timeout_s"] = attempt_timeout_s;
  return json.dump();
}

AssignmentOptions ParseAssignmentOptions(const std::string& text) {
  AssignmentOptions out;
  try {
    out.solver_options = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("solver_options: not JSON: ") + e.what());
  }
  if (!out.solver_options.is_object()) {
    throw std::invalid_argument("solver_options: must be a JSON object, got " + out.solver_options.dump());
  }
  auto it = out.solver_options.find("attempt_timeout_s");
  if (it != out.solver_options.end()) {
    if (!it->is_number()) Bad("attempt_timeout_s", "must be a number, got " + it->dump());
    const double seconds = it->get<double>();
    CheckAttemptTimeout(seconds, "solver_options.attempt_timeout_s");
    out.attempt_timeout_s = seconds;
    out.solver_options.erase(it);
  }
  return out;
}

std::int32_t StatusCode(SolveStatus status) { return static_cast<std::int32_t>(status); }

std::optional<std::string> ApproachStatusName(std::int32_t code) {
  for (SolveStatus s : kAllStatuses) {
    if (StatusCode(s) == code) return std::string(ToString(s));
  }
  return std::nullopt;
}

std::optional<std::string> StabilisationStatusName(std::int32_t code) {
  if (code == kNotPlannedCode) return std::string("not_planned");
  return ApproachStatusName(code);
}

std::int32_t StabilisationStatusCode(const std::string& name) {
  if (name == "not_planned") return kNotPlannedCode;
  for (SolveStatus s : kAllStatuses) {
    if (name == ToString(s)) return StatusCode(s);
  }
  throw std::invalid_argument("stabilisation_status: unknown status '" + name + "'");
}

void FillStartOutcome(const StartOutcome& s, spingrasp_msg_StartOutcome* out) {
  out->start_index = s.start_index;
  out->seed = s.seed;
  out->approach_status = StatusCode(s.approach_status);
  out->stabilisation_status = StabilisationStatusCode(s.stabilisation_status);
  out->feasible = s.feasible;
  out->gamma_energy = s.gamma_energy;
  out->gamma_margin = s.gamma_margin;
  dds::SetSequence(out->p1, std::vector<double>(s.p1.data(), s.p1.data() + s.p1.size()), "StartOutcome.p1");
  dds::SetSequence(out->p3, std::vector<double>(s.p3.data(), s.p3.data() + s.p3.size()), "StartOutcome.p3");
  out->iterations_approach = s.iterations_approach;
  out->iterations_stabilisation = s.iterations_stabilisation;
  out->time_s = s.time_s;
  out->worst_violation = std::isfinite(s.worst_violation) ? s.worst_violation : kViolationUnavailable;
  out->has_mating_point = s.mating_point.has_value();
  out->mating_point_x = s.mating_point ? (*s.mating_point)(0) : 0.0;
  out->mating_point_z = s.mating_point ? (*s.mating_point)(1) : 0.0;
}

}  // namespace spingrasp::coordinator
