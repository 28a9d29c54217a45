// Look-up entries as a file (entry_file.h).
#include "storage/entry_file.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "runtime/atomic_file.h"
#include "runtime/clock.h"
#include "storage/validation.h"

namespace spingrasp::storage {

namespace {

constexpr char kImportWorker[] = "import";

[[noreturn]] void Bad(const std::string& origin, const std::string& field, const std::string& problem) {
  throw std::invalid_argument(origin + ": " + field + ": " + problem);
}

const nlohmann::json& Field(const nlohmann::json& object, const char* name, const std::string& origin,
                            const std::string& where) {
  if (!object.is_object()) Bad(origin, where, "must be an object");
  const auto it = object.find(name);
  if (it == object.end()) Bad(origin, where.empty() ? name : where + "." + name, "is missing");
  return *it;
}

double Number(const nlohmann::json& v, const std::string& origin, const std::string& field) {
  if (!v.is_number()) Bad(origin, field, "must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) Bad(origin, field, "must be finite");
  return d;
}

std::int64_t Integer(const nlohmann::json& v, const std::string& origin, const std::string& field) {
  if (!v.is_number_integer()) Bad(origin, field, "must be an integer");
  return v.get<std::int64_t>();
}

std::string Text(const nlohmann::json& v, const std::string& origin, const std::string& field) {
  if (!v.is_string()) Bad(origin, field, "must be a string");
  return v.get<std::string>();
}

std::vector<double> Numbers(const nlohmann::json& v, const std::string& origin, const std::string& field) {
  if (!v.is_array()) Bad(origin, field, "must be a list of numbers");
  std::vector<double> out;
  for (size_t i = 0; i < v.size(); ++i) out.push_back(Number(v[i], origin, field + "[" + std::to_string(i) + "]"));
  return out;
}

std::optional<double> OptionalNumber(const nlohmann::json& v, const std::string& origin, const std::string& field) {
  if (v.is_null()) return std::nullopt;
  return Number(v, origin, field);
}

nlohmann::json OptionalJson(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

nlohmann::json EncodeStart(const StartRow& r) {
  nlohmann::json j;
  j["start_index"] = r.start_index;
  j["seed"] = r.seed;
  j["approach_status"] = r.approach_status;
  j["stabilisation_status"] = r.stabilisation_status;
  j["feasible"] = r.feasible;
  j["gamma_energy"] = OptionalJson(r.gamma_energy);
  j["gamma_margin"] = OptionalJson(r.gamma_margin);
  j["p1"] = r.p1;
  j["p3"] = r.p3 ? nlohmann::json(*r.p3) : nlohmann::json();
  j["iterations_approach"] = r.iterations_approach;
  j["iterations_stabilisation"] = r.iterations_stabilisation;
  j["time_s"] = r.time_s;
  j["worst_violation"] = OptionalJson(r.worst_violation);
  j["found_order"] = r.found_order;
  j["mating_point"] = r.mating_point ? nlohmann::json::array({r.mating_point->x, r.mating_point->z}) : nlohmann::json();
  return j;
}

StartRow DecodeStart(const nlohmann::json& j, const std::string& origin, const std::string& at) {
  const auto f = [&](const char* name) -> const nlohmann::json& { return Field(j, name, origin, at); };
  const auto name = [&](const char* field) { return at + "." + field; };
  StartRow r;
  r.start_index = static_cast<int>(Integer(f("start_index"), origin, name("start_index")));
  if (!f("seed").is_number_unsigned()) Bad(origin, name("seed"), "must be a non-negative integer");
  r.seed = f("seed").get<std::uint64_t>();
  r.approach_status = Text(f("approach_status"), origin, name("approach_status"));
  r.stabilisation_status = Text(f("stabilisation_status"), origin, name("stabilisation_status"));
  if (!f("feasible").is_boolean()) Bad(origin, name("feasible"), "must be true or false");
  r.feasible = f("feasible").get<bool>();
  r.gamma_energy = OptionalNumber(f("gamma_energy"), origin, name("gamma_energy"));
  r.gamma_margin = OptionalNumber(f("gamma_margin"), origin, name("gamma_margin"));
  r.p1 = Numbers(f("p1"), origin, name("p1"));
  if (!f("p3").is_null()) r.p3 = Numbers(f("p3"), origin, name("p3"));
  r.iterations_approach = static_cast<int>(Integer(f("iterations_approach"), origin, name("iterations_approach")));
  r.iterations_stabilisation =
      static_cast<int>(Integer(f("iterations_stabilisation"), origin, name("iterations_stabilisation")));
  r.time_s = Number(f("time_s"), origin, name("time_s"));
  r.worst_violation = OptionalNumber(f("worst_violation"), origin, name("worst_violation"));
  r.found_order = static_cast<int>(Integer(f("found_order"), origin, name("found_order")));
  if (!f("mating_point").is_null()) {
    const std::vector<double> mp = Numbers(f("mating_point"), origin, name("mating_point"));
    if (mp.size() != 2) Bad(origin, name("mating_point"), "must be [x, z] or null");
    r.mating_point = MatingPoint{mp[0], mp[1]};
  }
  return r;
}

}  // namespace

std::string_view LookupRuleName(LookupRule rule) {
  return rule == LookupRule::kBestMargin ? "best-margin" : "first-found";
}

LookupRule LookupRuleFromName(std::string_view name) {
  if (name == "best-margin") return LookupRule::kBestMargin;
  if (name == "first-found") return LookupRule::kFirstFound;
  throw std::invalid_argument("unknown look-up rule '" + std::string(name) + "' (best-margin or first-found)");
}

EntryFile ExportEntries(Database& db, const std::string& table_name, LookupRule rule) {
  const std::optional<TableInfo> table = db.FindTable(table_name);
  if (!table) throw std::invalid_argument("no table '" + table_name + "' in " + db.path());
  EntryFile file;
  file.scenario_hash = table->spec.scenario_hash;
  if (const std::optional<Scenario> scenario = db.GetScenario(file.scenario_hash)) file.scenario_name = scenario->name;
  file.source = table->spec;
  file.rule = rule;
  std::vector<std::string> skipped;
  for (const LookupEntry& e : db.LookupEntries(table->table_id, rule, &skipped)) {
    FileEntry f;
    f.key = e.key;
    f.feasible_starts = e.feasible_starts;
    bool found = false;
    for (StartRow& row : db.StartsOf(table->table_id, e.key.task_id)) {
      if (row.start_index != e.start_index) continue;
      f.start = std::move(row);
      found = true;
      break;
    }
    if (!found) {
      throw std::runtime_error("table '" + table_name + "' task " + std::to_string(e.key.task_id) + ": start " +
                               std::to_string(e.start_index) + " of its look-up entry is not stored");
    }
    file.entries.push_back(std::move(f));
  }
  if (!skipped.empty()) {
    throw std::runtime_error("table '" + table_name + "' has " + std::to_string(skipped.size()) +
                             " stored rows that do not decode (first: " + skipped.front() + "); nothing exported");
  }
  return file;
}

nlohmann::json EncodeEntryFile(const EntryFile& file) {
  nlohmann::json j;
  j["format"] = kEntryFileFormat;
  j["version"] = kEntryFileVersion;
  j["scenario"] = {{"hash", file.scenario_hash}, {"name", file.scenario_name}};
  const TableSpec& s = file.source;
  j["source"] = {{"table", s.name},
                 {"grid", s.grid_name},
                 {"grid_spec", s.grid_spec},
                 {"starts_per_task", s.starts_per_task},
                 {"search_passes", s.search_passes},
                 {"seed", s.seed},
                 {"solver_options", s.solver_options},
                 {"build_version", s.build_version},
                 {"rule", LookupRuleName(file.rule)}};
  nlohmann::json entries = nlohmann::json::array();
  for (const FileEntry& e : file.entries) {
    entries.push_back({{"key", {e.key.phi1_deg, e.key.phi2_deg, e.key.phi3_deg, e.key.spin_deg_s}},
                       {"source_task_id", e.key.task_id},
                       {"source_start_index", e.start.start_index},
                       {"feasible_starts", e.feasible_starts},
                       {"start", EncodeStart(e.start)}});
    if (!e.provenance.is_null()) entries.back()["provenance"] = e.provenance;
  }
  j["entries"] = std::move(entries);
  if (!file.failed.empty()) {
    nlohmann::json failed = nlohmann::json::array();
    for (const FailedRequest& f : file.failed) {
      failed.push_back({{"key", {f.key.phi1_deg, f.key.phi2_deg, f.key.phi3_deg, f.key.spin_deg_s}},
                        {"mode", f.mode},
                        {"status", f.status},
                        {"message", f.message},
                        {"client_id", f.client_id},
                        {"request_id", f.request_id},
                        {"created_at", f.created_at}});
    }
    j["failed_requests"] = std::move(failed);
  }
  return j;
}

EntryFile DecodeEntryFile(const nlohmann::json& j, const std::string& origin) {
  if (!j.is_object()) Bad(origin, "(top level)", "must be a JSON object");
  if (Field(j, "format", origin, "") != kEntryFileFormat)
    Bad(origin, "format", std::string("must be \"") + kEntryFileFormat + "\"");
  if (Integer(Field(j, "version", origin, ""), origin, "version") != kEntryFileVersion)
    Bad(origin, "version", "this build reads version " + std::to_string(kEntryFileVersion));
  EntryFile file;
  const nlohmann::json& scenario = Field(j, "scenario", origin, "");
  file.scenario_hash = Text(Field(scenario, "hash", origin, "scenario"), origin, "scenario.hash");
  // The hash's form is the scenario loader's business; here it only has to name one.
  if (file.scenario_hash.empty() ||
      std::any_of(file.scenario_hash.begin(), file.scenario_hash.end(),
                  [](char c) { return static_cast<unsigned char>(c) <= 0x20 || c == 0x7f; }))
    Bad(origin, "scenario.hash", "must be a non-empty text without spaces or control characters");
  file.scenario_name = Text(Field(scenario, "name", origin, "scenario"), origin, "scenario.name");
  const nlohmann::json& source = Field(j, "source", origin, "");
  const auto src = [&](const char* name) -> const nlohmann::json& { return Field(source, name, origin, "source"); };
  TableSpec& s = file.source;
  s.name = Text(src("table"), origin, "source.table");
  s.grid_name = Text(src("grid"), origin, "source.grid");
  s.grid_spec = src("grid_spec");
  s.starts_per_task = static_cast<int>(Integer(src("starts_per_task"), origin, "source.starts_per_task"));
  s.search_passes = static_cast<int>(Integer(src("search_passes"), origin, "source.search_passes"));
  if (!src("seed").is_number_unsigned()) Bad(origin, "source.seed", "must be a non-negative integer");
  s.seed = src("seed").get<std::uint64_t>();
  s.solver_options = src("solver_options");
  if (!s.solver_options.is_object()) Bad(origin, "source.solver_options", "must be an object");
  s.build_version = Text(src("build_version"), origin, "source.build_version");
  s.scenario_hash = file.scenario_hash;
  try {
    file.rule = LookupRuleFromName(Text(src("rule"), origin, "source.rule"));
  } catch (const std::invalid_argument& e) {
    Bad(origin, "source.rule", e.what());
  }
  const nlohmann::json& entries = Field(j, "entries", origin, "");
  if (!entries.is_array()) Bad(origin, "entries", "must be a list");
  for (size_t i = 0; i < entries.size(); ++i) {
    const std::string at = "entries[" + std::to_string(i) + "]";
    const nlohmann::json& e = entries[i];
    FileEntry f;
    const std::vector<double> key = Numbers(Field(e, "key", origin, at), origin, at + ".key");
    if (key.size() != 4) Bad(origin, at + ".key", "must be [phi1_deg, phi2_deg, phi3_deg, spin_deg_s]");
    f.key = GridPoint{Integer(Field(e, "source_task_id", origin, at), origin, at + ".source_task_id"), key[0], key[1],
                      key[2], key[3]};
    f.feasible_starts = static_cast<int>(Integer(Field(e, "feasible_starts", origin, at), origin, at + ".feasible_starts"));
    f.start = DecodeStart(Field(e, "start", origin, at), origin, at + ".start");
    const std::int64_t index = Integer(Field(e, "source_start_index", origin, at), origin, at + ".source_start_index");
    if (index != f.start.start_index) Bad(origin, at + ".source_start_index", "differs from start.start_index");
    if (!f.start.feasible) Bad(origin, at + ".start.feasible", "a look-up entry must be a feasible start");
    if (const auto p = e.find("provenance"); p != e.end()) {
      if (!p->is_object()) Bad(origin, at + ".provenance", "must be an object");
      f.provenance = *p;
    }
    file.entries.push_back(std::move(f));
  }
  if (const auto failed = j.find("failed_requests"); failed != j.end()) {
    if (!failed->is_array()) Bad(origin, "failed_requests", "must be a list");
    for (size_t i = 0; i < failed->size(); ++i) {
      const std::string at = "failed_requests[" + std::to_string(i) + "]";
      const nlohmann::json& e = (*failed)[i];
      const auto text = [&](const char* name) { return Text(Field(e, name, origin, at), origin, at + "." + name); };
      FailedRequest f;
      const std::vector<double> key = Numbers(Field(e, "key", origin, at), origin, at + ".key");
      if (key.size() != 4) Bad(origin, at + ".key", "must be [phi1_deg, phi2_deg, phi3_deg, spin_deg_s]");
      f.key = GridPoint{0, key[0], key[1], key[2], key[3]};
      f.mode = text("mode");
      f.status = text("status");
      f.message = text("message");
      f.client_id = text("client_id");
      f.request_id = text("request_id");
      f.created_at = Number(Field(e, "created_at", origin, at), origin, at + ".created_at");
      file.failed.push_back(std::move(f));
    }
  }
  return file;
}

void WriteEntryFile(const EntryFile& file, const std::string& path) {
  // One entry per line keeps a diff of two exports readable; nlohmann writes the shortest text of a
  // double that reads back exactly.
  const nlohmann::json j = EncodeEntryFile(file);
  std::ostringstream out;
  out << "{\"format\": " << j["format"].dump() << ", \"version\": " << j["version"].dump() << ",\n"
      << " \"scenario\": " << j["scenario"].dump() << ",\n"
      << " \"source\": " << j["source"].dump() << ",\n"
      << " \"entries\": [";
  for (size_t i = 0; i < j["entries"].size(); ++i) out << (i == 0 ? "\n  " : ",\n  ") << j["entries"][i].dump();
  out << "\n ]";
  if (j.contains("failed_requests")) {
    out << ",\n \"failed_requests\": [";
    for (size_t i = 0; i < j["failed_requests"].size(); ++i)
      out << (i == 0 ? "\n  " : ",\n  ") << j["failed_requests"][i].dump();
    out << "\n ]";
  }
  out << "}\n";
  runtime::WriteFileAtomically(path, out.str());
}

EntryFile ReadEntryFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot open entry file '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw std::invalid_argument(path + ": not JSON: " + e.what());
  }
  return DecodeEntryFile(j, path);
}

TableInfo ImportEntries(Database& db, const EntryFile& file, const std::string& table_name) {
  constexpr std::string_view kOperation = "ImportEntries";
  if (file.entries.empty()) throw std::invalid_argument("the entry file holds no entries: nothing to import");
  if (db.FindTable(table_name)) {
    throw std::invalid_argument("a table '" + table_name + "' already exists in " + db.path() +
                                "; import under another name");
  }
  if (!db.GetScenario(file.scenario_hash)) {
    throw std::invalid_argument("the entries are for scenario " + file.scenario_hash + " ('" + file.scenario_name +
                                "'), which " + db.path() + " does not hold; store that scenario first");
  }
  TableSpec spec;
  spec.name = table_name;
  spec.scenario_hash = file.scenario_hash;
  spec.grid_name = "entries:" + file.source.name;
  spec.grid_spec = {{"imported_from", file.source.name},
                    {"rule", LookupRuleName(file.rule)},
                    {"source_grid", file.source.grid_name},
                    {"source_grid_spec", file.source.grid_spec},
                    {"source_starts_per_task", file.source.starts_per_task},
                    {"source_search_passes", file.source.search_passes}};
  spec.starts_per_task = 1;
  spec.search_passes = 1;
  spec.seed = file.source.seed;
  spec.solver_options = file.source.solver_options;
  spec.build_version = file.source.build_version;
  std::vector<GridPoint> points;
  std::vector<std::vector<StartRow>> results;
  for (size_t i = 0; i < file.entries.size(); ++i) {
    GridPoint p = file.entries[i].key;
    p.task_id = static_cast<std::int64_t>(i);
    points.push_back(p);
    StartRow row = file.entries[i].start;
    row.start_index = 0;
    results.push_back({row});
  }
  // Everything checked before the first write: a refused import leaves the database as it was.
  internal::ValidateSpec(kOperation, spec);
  internal::ValidatePoints(kOperation, points);
  for (const auto& rows : results) {
    internal::ValidateStarts(kOperation, rows);
    internal::ValidateResultShape(kOperation, rows, 1, 1);
  }
  const std::int64_t table_id = db.CreateTable(spec, points);
  for (size_t i = 0; i < points.size(); ++i) {
    const double now = runtime::UnixNow();
    const std::optional<Lease> lease = db.LeaseNextPending(table_id, kImportWorker, now + 3600.0, now);
    if (!lease || lease->point.task_id != points[i].task_id) {
      throw std::runtime_error("import into '" + table_name + "': task " + std::to_string(points[i].task_id) +
                               " was not the next pending task");
    }
    const CommitOutcome outcome = db.CommitResult(table_id, points[i].task_id, kImportWorker, lease->attempt,
                                                  results[i], CommitTimings{now, results[i][0].time_s});
    if (outcome != CommitOutcome::kCommitted) {
      throw std::runtime_error("import into '" + table_name + "': task " + std::to_string(points[i].task_id) + ": " +
                               std::string(ToString(outcome)));
    }
  }
  db.SetTableStatus(table_id, TableStatus::kComplete);
  const std::optional<TableInfo> info = db.FindTable(table_name);
  if (!info) throw std::runtime_error("import into '" + table_name + "': the table vanished");
  return *info;
}

}  // namespace spingrasp::storage
