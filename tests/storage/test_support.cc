// Helpers shared by the storage tests (see test_support.h).
#include "test_support.h"

#include <stdlib.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace spingrasp::storage::testing {

TempDir::TempDir() {
  std::string pattern =
      (std::filesystem::temp_directory_path() / "spingrasp-storage-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed: " + pattern);
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

RawDb::RawDb(const std::string& path, int flags) {
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string message = sqlite3_errmsg(db_);
    sqlite3_close_v2(db_);
    throw std::runtime_error("RawDb: cannot open '" + path + "': " + message);
  }
}

RawDb::~RawDb() { sqlite3_close_v2(db_); }

int RawDb::TryExec(const std::string& sql, std::string* message) {
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr);
  if (message != nullptr) *message = sqlite3_errmsg(db_);
  return rc;
}

void RawDb::Exec(const std::string& sql) {
  std::string message;
  if (TryExec(sql, &message) != SQLITE_OK) {
    throw std::runtime_error("RawDb: " + message + " in: " + sql);
  }
}

namespace {

// Steps sql to its first row and hands the statement to read.
template <typename Read>
auto FirstRow(sqlite3* db, const std::string& sql, Read read) {
  sqlite3_stmt* statement = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &statement, nullptr) != SQLITE_OK) {
    throw std::runtime_error(std::string("RawDb: ") + sqlite3_errmsg(db) + " in: " + sql);
  }
  if (sqlite3_step(statement) != SQLITE_ROW) {
    const std::string message = sqlite3_errmsg(db);
    sqlite3_finalize(statement);
    throw std::runtime_error("RawDb: no row (" + message + ") from: " + sql);
  }
  auto value = read(statement);
  sqlite3_finalize(statement);
  return value;
}

}  // namespace

std::int64_t RawDb::Int(const std::string& sql) {
  return FirstRow(db_, sql, [](sqlite3_stmt* s) { return sqlite3_column_int64(s, 0); });
}

double RawDb::Real(const std::string& sql) {
  return FirstRow(db_, sql, [](sqlite3_stmt* s) { return sqlite3_column_double(s, 0); });
}

std::string RawDb::Text(const std::string& sql) {
  return FirstRow(db_, sql, [](sqlite3_stmt* s) {
    const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
    return text != nullptr ? std::string(text) : std::string("<null>");
  });
}

TableSpec SampleSpec(const std::string& name, int starts_per_task) {
  TableSpec spec;
  spec.name = name;
  spec.scenario_hash = kScenarioHash;
  spec.grid_name = "unit";
  spec.grid_spec = {{"phi1_deg", {30, 60}}, {"phi2_deg", {0, 45}}, {"spin_deg_s", {-4.0, 4.0}}};
  spec.starts_per_task = starts_per_task;
  spec.seed = 20240601;
  spec.solver_options = {{"tol", 1e-6}, {"max_iter", 500}};
  spec.build_version = "0.1.0-test";
  return spec;
}

std::vector<GridPoint> SamplePoints(int n) {
  std::vector<GridPoint> points;
  for (int i = 0; i < n; ++i) {
    points.push_back(GridPoint{i, 30.0 + 30.0 * (i % 2), 45.0 * ((i / 2) % 2), 45.0 * (i / 4),
                               i % 3 == 0 ? -4.0 : 4.0});
  }
  return points;
}

std::vector<StartRow> SampleStarts(int n, std::mt19937_64& rng, int feasible_every) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<StartRow> rows;
  for (int i = 0; i < n; ++i) {
    StartRow row;
    row.start_index = i;
    row.seed = rng();
    row.approach_status = "solved";
    row.stabilisation_status = "acceptable";
    row.feasible = i % feasible_every == 0;
    row.gamma_energy = 10.0 + unit(rng);
    row.gamma_margin = 1.0 + unit(rng);
    for (int k = 0; k < 14; ++k) row.p1.push_back(unit(rng));
    row.p3 = std::vector<double>{unit(rng), unit(rng)};
    row.iterations_approach = 40 + i;
    row.iterations_stabilisation = 20 + i;
    row.time_s = 1.5 + 0.25 * i;
    row.worst_violation = 1e-9 * (i + 1);
    row.found_order = n - 1 - i;
    rows.push_back(std::move(row));
  }
  return rows;
}

namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool SameBits(const std::optional<double>& a, const std::optional<double>& b) {
  return a.has_value() == b.has_value() && (!a || SameBits(*a, *b));
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!SameBits(a[i], b[i])) return false;
  }
  return true;
}

bool SameBits(const std::optional<std::vector<double>>& a,
              const std::optional<std::vector<double>>& b) {
  return a.has_value() == b.has_value() && (!a || SameBits(*a, *b));
}

}  // namespace

::testing::AssertionResult SameStarts(const std::vector<StartRow>& expected,
                                      const std::vector<StartRow>& actual) {
  if (expected.size() != actual.size()) {
    return ::testing::AssertionFailure()
           << expected.size() << " rows expected, " << actual.size() << " found";
  }
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const StartRow& e = expected[i];
    const StartRow& a = actual[i];
    std::ostringstream differences;
    if (e.start_index != a.start_index) differences << " start_index";
    if (e.seed != a.seed) differences << " seed";
    if (e.approach_status != a.approach_status) differences << " approach_status";
    if (e.stabilisation_status != a.stabilisation_status) differences << " stabilisation_status";
    if (e.feasible != a.feasible) differences << " feasible";
    if (!SameBits(e.gamma_energy, a.gamma_energy)) differences << " gamma_energy";
    if (!SameBits(e.gamma_margin, a.gamma_margin)) differences << " gamma_margin";
    if (!SameBits(e.p1, a.p1)) differences << " p1";
    if (!SameBits(e.p3, a.p3)) differences << " p3";
    if (e.iterations_approach != a.iterations_approach) differences << " iterations_approach";
    if (e.iterations_stabilisation != a.iterations_stabilisation) {
      differences << " iterations_stabilisation";
    }
    if (!SameBits(e.time_s, a.time_s)) differences << " time_s";
    if (!SameBits(e.worst_violation, a.worst_violation)) differences << " worst_violation";
    if (e.found_order != a.found_order) differences << " found_order";
    if (e.mating_point.has_value() != a.mating_point.has_value() ||
        (e.mating_point && !(SameBits(e.mating_point->x, a.mating_point->x) &&
                             SameBits(e.mating_point->z, a.mating_point->z)))) {
      differences << " mating_point";
    }
    if (!differences.str().empty()) {
      return ::testing::AssertionFailure() << "row " << i << " differs in" << differences.str();
    }
  }
  return ::testing::AssertionSuccess();
}

std::vector<StartRow> Version1Starts() {
  std::vector<StartRow> rows(2);
  rows[0].start_index = 0;
  rows[0].seed = 7;
  rows[0].approach_status = "solved";
  rows[0].stabilisation_status = "solved";
  rows[0].feasible = true;
  rows[0].gamma_energy = 10.5;
  rows[0].gamma_margin = 0.5;
  rows[0].p1 = {0.25, -0.5, 0.1 + 0.2};
  rows[0].p3 = std::vector<double>{1.5, -2.25};
  rows[0].iterations_approach = 30;
  rows[0].iterations_stabilisation = 12;
  rows[0].time_s = 2.0;
  rows[0].worst_violation = 1e-9;
  rows[0].found_order = 1;
  rows[1] = rows[0];
  rows[1].start_index = 1;
  rows[1].seed = 8;
  rows[1].gamma_energy = 11.0;
  rows[1].gamma_margin = 0.25;
  rows[1].p1 = {0.75, 0.125, -3.0};
  rows[1].p3.reset();
  rows[1].stabilisation_status = "not_planned";
  rows[1].worst_violation.reset();
  rows[1].found_order = 0;
  return rows;
}

std::string FixturePath(int version) {
  const char* root = std::getenv("SPINGRASP_SOURCE_DIR");
  if (root == nullptr) throw std::runtime_error("SPINGRASP_SOURCE_DIR is not set (ctest sets it)");
  return std::string(root) + "/tests/storage/fixtures/schema-v" + std::to_string(version) + ".sql";
}

void MakeFixtureDatabase(const std::string& path, int version) {
  const std::string fixture = FixturePath(version);
  std::ifstream in(fixture);
  if (!in) throw std::runtime_error("cannot read the fixture '" + fixture + "'");
  std::stringstream sql;
  sql << in.rdbuf();
  RawDb(path).Exec(sql.str());
}

void MakeVersion1Database(const std::string& path) { MakeFixtureDatabase(path, 1); }
void MakeVersion2Database(const std::string& path) { MakeFixtureDatabase(path, 2); }
void MakeVersion3Database(const std::string& path) { MakeFixtureDatabase(path, 3); }

std::vector<StartRow> FixtureTable2Starts(int version) {
  StartRow feasible;
  feasible.start_index = 0;
  feasible.seed = 9;
  feasible.approach_status = "solved";
  feasible.stabilisation_status = "solved";
  feasible.feasible = true;
  feasible.gamma_energy = 12.5;
  feasible.gamma_margin = 0.75;
  feasible.p1 = {0.5, 0.25};
  feasible.p3 = std::vector<double>{0.125};
  feasible.iterations_approach = 40;
  feasible.iterations_stabilisation = 15;
  feasible.time_s = 1.5;
  feasible.worst_violation = 0.0009765625;
  feasible.found_order = 0;
  feasible.mating_point = MatingPoint{0.125, -0.375};
  if (version < 3) return {feasible};
  StartRow first_pass = feasible;
  first_pass.approach_status = "infeasible";
  first_pass.stabilisation_status = "not_planned";
  first_pass.feasible = false;
  first_pass.gamma_energy.reset();
  first_pass.gamma_margin.reset();
  first_pass.p3.reset();
  first_pass.iterations_stabilisation = 0;
  first_pass.worst_violation = 0.5;
  first_pass.found_order = 1;
  first_pass.mating_point.reset();
  feasible.start_index = 1;
  feasible.seed = 10;
  return {first_pass, feasible};
}

std::int64_t MakeTable(Database& db, int n_points, int starts_per_task, const std::string& name) {
  db.PutScenario(kScenarioHash, "reference", kScenarioContent);
  return db.CreateTable(SampleSpec(name, starts_per_task), SamplePoints(n_points));
}

}  // namespace spingrasp::storage::testing
