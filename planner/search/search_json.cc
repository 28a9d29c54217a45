// JSON conversions for search results and manoeuvre parameters.
#include "planner/search/search_json.h"

#include "planner/dynamics/angles.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "planner/solver/solve_statuses.h"

namespace spingrasp {

namespace {

std::vector<double> ToVector(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

Eigen::VectorXd VectorField(const nlohmann::json& j, const char* name, const std::string& origin, bool required) {
  if (!j.contains(name) || j[name].is_null()) {
    if (required) throw std::invalid_argument(origin + ": missing field '" + name + "'");
    return Eigen::VectorXd();
  }
  if (!j[name].is_array()) throw std::invalid_argument(origin + ": field '" + name + "' must be an array of numbers");
  Eigen::VectorXd v(j[name].size());
  for (size_t i = 0; i < j[name].size(); ++i) {
    if (!j[name][i].is_number())
      throw std::invalid_argument(origin + ": " + name + "[" + std::to_string(i) + "] is not a number");
    v(i) = j[name][i].get<double>();
    if (!std::isfinite(v(i))) throw std::invalid_argument(origin + ": " + name + "[" + std::to_string(i) + "] is not finite");
  }
  return v;
}

template <typename T>
T Field(const nlohmann::json& j, const char* name, const std::string& origin) {
  if (!j.contains(name)) throw std::invalid_argument(origin + ": missing field '" + name + "'");
  const nlohmann::json& v = j[name];
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    // get<T>() would convert a float or an integer outside T's range with a cast (undefined for 8.9e48,
    // found by fuzzing): only an integer that fits is taken.
    const auto out_of_range = [&] {
      return std::invalid_argument(origin + ": field '" + name + "' is out of range: " + v.dump());
    };
    if (!v.is_number_integer()) throw std::invalid_argument(origin + ": field '" + name + "' must be an integer, got " + v.dump());
    if (v.is_number_unsigned()) {
      const std::uint64_t u = v.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(std::numeric_limits<T>::max())) throw out_of_range();
      return static_cast<T>(u);
    }
    const std::int64_t i = v.get<std::int64_t>();
    if constexpr (std::is_signed_v<T>) {
      if (i < static_cast<std::int64_t>(std::numeric_limits<T>::min()) || i > static_cast<std::int64_t>(std::numeric_limits<T>::max()))
        throw out_of_range();
    } else if (i < 0) {
      throw out_of_range();
    }
    return static_cast<T>(i);
  } else {
    try {
      return v.get<T>();
    } catch (const nlohmann::json::exception&) {
      throw std::invalid_argument(origin + ": field '" + name + "' has the wrong type");
    }
  }
}
}  // namespace

SolveStatus SolveStatusFromString(const std::string& name) {
  for (SolveStatus s : kAllSolveStatuses)
    if (name == ToString(s)) return s;
  throw std::invalid_argument("unknown solve status '" + name + "'");
}

namespace {
constexpr char kNotPlanned[] = "not_planned";
}  // namespace

std::string StabilisationStatusName(const std::optional<SolveStatus>& status) {
  return status ? ToString(*status) : kNotPlanned;
}

std::optional<SolveStatus> StabilisationStatusFromString(const std::string& name) {
  if (name == kNotPlanned) return std::nullopt;
  return SolveStatusFromString(name);
}

namespace {
// "mating_point": [x, z] in metres, present only when the search freed it (older files lack it).
std::optional<Vector2d> MatingPointField(const nlohmann::json& j, const std::string& origin) {
  if (!j.contains("mating_point") || j.at("mating_point").is_null()) return std::nullopt;
  const Eigen::VectorXd v = VectorField(j, "mating_point", origin, true);
  if (v.size() != 2 || !v.allFinite())
    throw std::invalid_argument(origin + ": mating_point must be 2 finite values [x, z] in metres");
  return Vector2d(v(0), v(1));
}
}  // namespace

nlohmann::json ToJson(const StartOutcome& s) {
  nlohmann::json j = {{"start_index", s.start_index},
          {"seed", s.seed},
          {"approach_status", ToString(s.approach_status)},
          {"stabilisation_status", StabilisationStatusName(s.stabilisation_status)},
          {"feasible", s.feasible},
          {"gamma_energy", s.gamma_energy},
          {"gamma_margin", s.gamma_margin},
          {"p1", ToVector(s.p1)},
          {"p3", ToVector(s.p3)},
          {"iterations_approach", s.iterations_approach},
          {"iterations_stabilisation", s.iterations_stabilisation},
          {"time_s", s.time_s},
          {"worst_violation", s.worst_violation},
          {"validation", s.validation},
          {"solver_report", s.solver_report}};
  if (s.mating_point) j["mating_point"] = {(*s.mating_point)(0), (*s.mating_point)(1)};
  return j;
}

StartOutcome StartOutcomeFromJson(const nlohmann::json& j) {
  const std::string origin = "start outcome";
  StartOutcome s;
  s.start_index = Field<int>(j, "start_index", origin);
  s.seed = Field<std::uint64_t>(j, "seed", origin);
  s.approach_status = SolveStatusFromString(Field<std::string>(j, "approach_status", origin));
  s.stabilisation_status = StabilisationStatusFromString(Field<std::string>(j, "stabilisation_status", origin));
  s.feasible = Field<bool>(j, "feasible", origin);
  s.gamma_energy = Field<double>(j, "gamma_energy", origin);
  s.gamma_margin = Field<double>(j, "gamma_margin", origin);
  s.p1 = VectorField(j, "p1", origin, true);
  s.p3 = VectorField(j, "p3", origin, false);
  s.iterations_approach = Field<int>(j, "iterations_approach", origin);
  s.iterations_stabilisation = Field<int>(j, "iterations_stabilisation", origin);
  s.time_s = Field<double>(j, "time_s", origin);
  s.worst_violation = Field<double>(j, "worst_violation", origin);
  s.validation = Field<std::string>(j, "validation", origin);
  s.solver_report = Field<std::string>(j, "solver_report", origin);
  s.mating_point = MatingPointField(j, origin);
  return s;
}

nlohmann::json ToJson(const SearchResult& r) {
  nlohmann::json starts = nlohmann::json::array();
  for (const StartOutcome& s : r.starts) starts.push_back(ToJson(s));
  return {{"grid_point",
           {{"phi1_deg", r.task.phi(0) * kRadToDeg},
            {"phi2_deg", r.task.phi(1) * kRadToDeg},
            {"phi3_deg", r.task.phi(2) * kRadToDeg},
            {"spin_deg_s", r.task.spin_rate * kRadToDeg}}},
          {"feasible_count", r.feasible_count},
          // The fallback's second pass ran: its starts are those with start_index >= the per-pass count.
          {"second_pass", r.second_pass},
          {"best_by_margin", r.best_by_margin >= 0 ? nlohmann::json(r.starts[r.best_by_margin].start_index) : nlohmann::json()},
          {"first_found", r.first_found >= 0 ? nlohmann::json(r.starts[r.first_found].start_index) : nlohmann::json()},
          {"starts", starts}};
}

ManeuverParameters ManeuverParametersFromJson(const nlohmann::json& j, const std::string& origin) {
  if (!j.is_object()) throw std::invalid_argument(origin + ": expected a JSON object");
  // A misspelt key ("mating_pt") would otherwise be ignored and the run silently another one.
  static const char* const kKeys[] = {"phi_deg", "spin_deg_s", "p1", "p3", "interior_points", "mating_point"};
  for (const auto& [key, value] : j.items()) {
    if (std::find(std::begin(kKeys), std::end(kKeys), key) == std::end(kKeys)) {
      throw std::invalid_argument(origin + ": unknown key '" + key +
                                  "' (known: phi_deg, spin_deg_s, p1, p3, interior_points, mating_point)");
    }
  }
  ManeuverParameters p;
  const Eigen::VectorXd phi = VectorField(j, "phi_deg", origin, true);
  if (phi.size() != 3) throw std::invalid_argument(origin + ": phi_deg must have 3 values, got " + std::to_string(phi.size()));
  p.task = GraspTask::FromDegrees(phi(0), phi(1), phi(2), Field<double>(j, "spin_deg_s", origin));
  p.p1 = VectorField(j, "p1", origin, true);
  p.p3 = VectorField(j, "p3", origin, false);
  if (j.contains("interior_points")) p.interior_points = Field<int>(j, "interior_points", origin);
  p.mating_point = MatingPointField(j, origin);
  return p;
}

nlohmann::json ToJson(const ManeuverParameters& p) {
  nlohmann::json j = {{"phi_deg", {p.task.phi(0) * kRadToDeg, p.task.phi(1) * kRadToDeg, p.task.phi(2) * kRadToDeg}},
                      {"spin_deg_s", p.task.spin_rate * kRadToDeg},
                      {"p1", ToVector(p.p1)},
                      {"p3", ToVector(p.p3)},
                      {"interior_points", p.interior_points}};
  if (p.mating_point) j["mating_point"] = {(*p.mating_point)(0), (*p.mating_point)(1)};
  return j;
}

}  // namespace spingrasp
