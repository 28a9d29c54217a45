// Storage's argument checks and value encodings (validation.h).
#include "storage/validation.h"

#include <cmath>
#include <cstring>
#include <iomanip>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "runtime/text_format.h"

namespace spingrasp::storage::internal {

std::string Number(double value) {
  std::ostringstream out;
  out << std::setprecision(17) << value;
  return out.str();
}

[[noreturn]] void Invalid(std::string_view operation, const std::string& message) {
  throw std::invalid_argument(std::string(operation) + ": " + message);
}

void RequireFinite(std::string_view operation, const std::string& field, double value) {
  if (!std::isfinite(value)) Invalid(operation, field + " is " + Number(value) + ", must be finite");
}

void RequireNonNegative(std::string_view operation, const std::string& field, double value) {
  RequireFinite(operation, field, value);
  if (value < 0) Invalid(operation, field + " is " + Number(value) + ", must be >= 0");
}

void RequireNonEmpty(std::string_view operation, const std::string& field, const std::string& value) {
  if (value.empty()) Invalid(operation, field + " is empty");
}

void RequireMaxAttempts(std::string_view operation, int max_attempts) {
  if (max_attempts < 1) {
    Invalid(operation, "max_attempts is " + std::to_string(max_attempts) + ", must be >= 1");
  }
}

void RequireFiniteJson(std::string_view operation, const std::string& field,
                       const nlohmann::json& value) {
  if (value.is_number_float()) {
    RequireFinite(operation, field, value.get<double>());
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) {
      RequireFiniteJson(operation, field + "[" + std::to_string(i) + "]", value[i]);
    }
  } else if (value.is_object()) {
    for (const auto& item : value.items()) {
      RequireFiniteJson(operation, field + "." + item.key(), item.value());
    }
  }
}

std::string DumpJson(std::string_view operation, const std::string& field,
                     const nlohmann::json& value) {
  RequireFiniteJson(operation, field, value);
  try {
    return value.dump();
  } catch (const nlohmann::json::exception& e) {
    Invalid(operation, field + " cannot be written as JSON: " + e.what());
  }
}

std::string DumpVector(std::string_view operation, const std::string& field,
                       const std::vector<double>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    RequireFinite(operation, field + "[" + std::to_string(i) + "]", values[i]);
  }
  return nlohmann::json(values).dump();
}

nlohmann::json ParseJson(const Connection& connection, const std::string& field,
                         const std::string& text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw StorageError(std::string(connection.operation) + " on '" + connection.path +
                       "': stored " + field + " is not valid JSON: " + e.what());
  }
}

std::vector<double> ParseVector(const Connection& connection, const std::string& field,
                                const std::string& text) {
  const nlohmann::json value = ParseJson(connection, field, text);
  std::vector<double> result;
  if (value.is_array()) {
    result.reserve(value.size());
    for (const auto& element : value) {
      if (!element.is_number()) break;
      result.push_back(element.get<double>());
    }
    if (result.size() == value.size()) return result;
  }
  throw StorageError(std::string(connection.operation) + " on '" + connection.path + "': stored " +
                     field + " is not a JSON array of numbers");
}

std::int64_t SeedToSql(std::uint64_t seed) {
  std::int64_t value;
  std::memcpy(&value, &seed, sizeof value);
  return value;
}
std::uint64_t SeedFromSql(std::int64_t value) {
  std::uint64_t seed;
  std::memcpy(&seed, &value, sizeof seed);
  return seed;
}

namespace {
// "is 'x', not one of solved, acceptable, ...", or "" for a known status.
std::string UnknownStatus(StatusField field, const std::string& value) {
  const bool stabilisation = field == StatusField::kStabilisation;
  if (stabilisation ? IsStabilisationStatus(value) : IsApproachStatus(value)) return "";
  std::string choices;
  for (std::string_view name : kSolveStatusNames) choices += (choices.empty() ? "" : ", ") + std::string(name);
  if (stabilisation) choices += ", " + std::string(kNotPlannedStatus);
  return " is '" + value + "', not one of " + choices;
}
const char* ColumnOf(StatusField field) {
  return field == StatusField::kStabilisation ? "stabilisation_status" : "approach_status";
}
}  // namespace

void RequireStatus(std::string_view operation, const std::string& row, StatusField field, const std::string& value) {
  const std::string unknown = UnknownStatus(field, value);
  if (!unknown.empty()) Invalid(operation, row + "." + ColumnOf(field) + unknown);
}

void RequireStoredStatus(const Connection& connection, StatusField field, const std::string& value,
                         std::int64_t task_id, int start_index) {
  const std::string unknown = UnknownStatus(field, value);
  if (unknown.empty()) return;
  throw StorageError(std::string(connection.operation) + " on '" + connection.path + "': stored starts." +
                     ColumnOf(field) + " of task " + std::to_string(task_id) + " start " +
                     std::to_string(start_index) + unknown);
}

TableStatus ParseTableStatus(const Connection& connection, const std::string& text) {
  for (TableStatus status : {TableStatus::kBuilding, TableStatus::kComplete, TableStatus::kFailed}) {
    if (text == ToString(status)) return status;
  }
  throw StorageError(std::string(connection.operation) + ": unknown table status '" + text + "'");
}

TaskState ParseTaskState(const Connection& connection, const std::string& text) {
  for (TaskState state :
       {TaskState::kPending, TaskState::kLeased, TaskState::kDone, TaskState::kFailed}) {
    if (text == ToString(state)) return state;
  }
  throw StorageError(std::string(connection.operation) + ": unknown task state '" + text + "'");
}

void ValidateSpec(std::string_view operation, const TableSpec& spec) {
  RequireNonEmpty(operation, "name", spec.name);
  // Names are printed by every tool and matched by clients, whose ids the protocol keeps plain.
  for (const auto& [field, value] : {std::pair{"name", &spec.name}, std::pair{"grid_name", &spec.grid_name}}) {
    if (runtime::FirstControlCharacter(*value)) {
      Invalid(operation, std::string(field) + " '" + runtime::Printable(*value) + "' holds a control character");
    }
  }
  RequireNonEmpty(operation, "scenario_hash", spec.scenario_hash);
  RequireNonEmpty(operation, "grid_name", spec.grid_name);
  RequireNonEmpty(operation, "build_version", spec.build_version);
  if (spec.starts_per_task <= 0) {
    Invalid(operation,
            "starts_per_task is " + std::to_string(spec.starts_per_task) + ", must be > 0");
  }
  if (spec.search_passes != 1 && spec.search_passes != 2) {
    Invalid(operation, "search_passes is " + std::to_string(spec.search_passes) + ", must be 1 or 2");
  }
  RequireFiniteJson(operation, "grid_spec", spec.grid_spec);
  RequireFiniteJson(operation, "solver_options", spec.solver_options);
}

void ValidatePoints(std::string_view operation, const std::vector<GridPoint>& points) {
  if (points.empty()) Invalid(operation, "the grid has no points");
  std::set<std::int64_t> task_ids;
  std::set<std::tuple<double, double, double, double>> keys;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const GridPoint& point = points[i];
    const std::string field = "points[" + std::to_string(i) + "]";
    if (point.task_id < 0) {
      Invalid(operation, field + ".task_id is " + std::to_string(point.task_id) + ", must be >= 0");
    }
    RequireFinite(operation, field + ".phi1_deg", point.phi1_deg);
    RequireFinite(operation, field + ".phi2_deg", point.phi2_deg);
    RequireFinite(operation, field + ".phi3_deg", point.phi3_deg);
    RequireFinite(operation, field + ".spin_deg_s", point.spin_deg_s);
    if (!task_ids.insert(point.task_id).second) {
      Invalid(operation, field + ".task_id " + std::to_string(point.task_id) + " is repeated");
    }
    if (!keys.emplace(point.phi1_deg, point.phi2_deg, point.phi3_deg, point.spin_deg_s).second) {
      Invalid(operation, field + " (task " + std::to_string(point.task_id) +
                             ") repeats the key of an earlier grid point");
    }
  }
}

std::vector<EncodedStart> ValidateStarts(std::string_view operation,
                                         const std::vector<StartRow>& rows) {
  std::vector<EncodedStart> encoded;
  encoded.reserve(rows.size());
  std::set<int> indices;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const StartRow& row = rows[i];
    const std::string field = "starts[" + std::to_string(i) + "]";
    if (row.start_index < 0) {
      Invalid(operation,
              field + ".start_index is " + std::to_string(row.start_index) + ", must be >= 0");
    }
    if (!indices.insert(row.start_index).second) {
      Invalid(operation, field + ".start_index " + std::to_string(row.start_index) + " is repeated");
    }
    RequireStatus(operation, field, StatusField::kApproach, row.approach_status);
    RequireStatus(operation, field, StatusField::kStabilisation, row.stabilisation_status);
    if (row.gamma_energy) RequireFinite(operation, field + ".gamma_energy", *row.gamma_energy);
    if (row.gamma_margin) RequireFinite(operation, field + ".gamma_margin", *row.gamma_margin);
    if (row.feasible && !row.gamma_energy) {
      Invalid(operation, field + ".gamma_energy is missing for a feasible start");
    }
    if (row.feasible && !row.gamma_margin) {
      Invalid(operation, field + ".gamma_margin is missing for a feasible start");
    }
    if (row.iterations_approach < 0) {
      Invalid(operation, field + ".iterations_approach is " +
                             std::to_string(row.iterations_approach) + ", must be >= 0");
    }
    if (row.iterations_stabilisation < 0) {
      Invalid(operation, field + ".iterations_stabilisation is " +
                             std::to_string(row.iterations_stabilisation) + ", must be >= 0");
    }
    RequireNonNegative(operation, field + ".time_s", row.time_s);
    if (row.worst_violation) {
      RequireFinite(operation, field + ".worst_violation", *row.worst_violation);
    }
    if (row.found_order < 0) {
      Invalid(operation,
              field + ".found_order is " + std::to_string(row.found_order) + ", must be >= 0");
    }
    if (row.mating_point) {
      RequireFinite(operation, field + ".mating_point.x", row.mating_point->x);
      RequireFinite(operation, field + ".mating_point.z", row.mating_point->z);
    }
    EncodedStart text;
    text.p1 = DumpVector(operation, field + ".p1", row.p1);
    if (row.p3) text.p3 = DumpVector(operation, field + ".p3", *row.p3);
    encoded.push_back(std::move(text));
  }
  return encoded;
}

void ValidateResultShape(std::string_view operation, const std::vector<StartRow>& rows, int starts_per_task,
                         int search_passes) {
  const std::string n = std::to_string(starts_per_task);
  std::size_t first = 0, second = 0;
  bool first_feasible = false;
  for (const StartRow& row : rows) {
    if (row.start_index < starts_per_task) {
      ++first;
      first_feasible = first_feasible || row.feasible;
    } else if (search_passes == 2 && row.start_index < 2 * starts_per_task) {
      ++second;
    } else {
      Invalid(operation, "start_index " + std::to_string(row.start_index) + " is outside the table's 0.." +
                             std::to_string(search_passes * starts_per_task - 1) +
                             (search_passes == 2 ? " (two passes of " + n + ")" : ""));
    }
  }
  // Indices are distinct (ValidateStarts), so this many below the bound is all of them.
  const auto count = static_cast<std::size_t>(starts_per_task);
  if (first != count || (second != 0 && second != count)) {
    Invalid(operation, "the result has " + std::to_string(rows.size()) + " starts; the table needs start_index 0.." +
                           std::to_string(starts_per_task - 1) + " exactly once each" +
                           (search_passes == 2 ? ", and after a second pass " + n + ".." +
                                                     std::to_string(2 * starts_per_task - 1) + " exactly once each"
                                               : std::string()));
  }
  if (second != 0 && first_feasible) {
    Invalid(operation, "the result has a second pass (start_index " + n + " on) although a start of its first pass is "
                           "feasible: the second pass runs only where the first found nothing");
  }
}

}  // namespace spingrasp::storage::internal
