// The catalog (catalog.h): the SQL and the operations, each one transaction.
#include "storage/catalog.h"

#include <string>

#include "runtime/clock.h"
#include "storage/queries.h"
#include "storage/validation.h"

namespace spingrasp::storage::internal {
namespace {

using runtime::UnixNow;

constexpr char kSqlSelectScenario[] =
    "SELECT scenario_hash, name, content, created_at FROM scenarios WHERE scenario_hash = ?1";
constexpr char kSqlInsertScenario[] =
    "INSERT INTO scenarios (scenario_hash, name, content, created_at) VALUES (?1, ?2, ?3, ?4)";
constexpr char kSqlScenarioExists[] = "SELECT 1 FROM scenarios WHERE scenario_hash = ?1";

// The table reads in two forms: with tables.search_passes, or 1 in its place for a file of a
// version before internal::kSearchPassesVersion (read-only connections do not migrate).
#define SPINGRASP_TABLE_COLUMNS(passes)                                                          \
  "table_id, name, scenario_hash, grid_name, grid_spec, starts_per_task, seed, solver_options, " \
  "status, build_version, created_at, updated_at, " passes
constexpr char kSqlSelectTableByName[] =
    "SELECT " SPINGRASP_TABLE_COLUMNS("search_passes") " FROM tables WHERE name = ?1";
constexpr char kSqlSelectTables[] = "SELECT " SPINGRASP_TABLE_COLUMNS("search_passes") " FROM tables ORDER BY table_id";
constexpr char kSqlSelectTableByNameV2[] = "SELECT " SPINGRASP_TABLE_COLUMNS("1") " FROM tables WHERE name = ?1";
constexpr char kSqlSelectTablesV2[] = "SELECT " SPINGRASP_TABLE_COLUMNS("1") " FROM tables ORDER BY table_id";
#undef SPINGRASP_TABLE_COLUMNS
constexpr char kSqlInsertTable[] =
    "INSERT INTO tables (name, scenario_hash, grid_name, grid_spec, starts_per_task, seed, "
    "solver_options, status, build_version, created_at, updated_at, search_passes) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, 'building', ?8, ?9, ?9, ?10) RETURNING table_id";
constexpr char kSqlSetTableStatus[] = "UPDATE tables SET status = ?2, updated_at = ?3 WHERE table_id = ?1";
constexpr char kSqlInsertTask[] =
    "INSERT INTO tasks (table_id, task_id, phi1_deg, phi2_deg, phi3_deg, spin_deg_s, state, attempts) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, 'pending', 0)";

TableInfo ReadTable(const Connection& connection, const Statement& row) {
  TableInfo info;
  info.table_id = row.Int(0);
  info.spec.name = row.Text(1);
  info.spec.scenario_hash = row.Text(2);
  info.spec.grid_name = row.Text(3);
  info.spec.grid_spec = ParseJson(connection, "grid_spec", row.Text(4));
  info.spec.starts_per_task = static_cast<int>(row.Int(5));
  info.spec.seed = SeedFromSql(row.Int(6));
  info.spec.solver_options = ParseJson(connection, "solver_options", row.Text(7));
  info.status = ParseTableStatus(connection, row.Text(8));
  info.spec.build_version = row.Text(9);
  info.created_at = row.Real(10);
  info.updated_at = row.Real(11);
  info.spec.search_passes = static_cast<int>(row.Int(12));
  return info;
}

}  // namespace

void Catalog::PutScenario(const std::string& hash, const std::string& name, const std::string& content) {
  constexpr char kOp[] = "PutScenario";
  RequireNonEmpty(kOp, "hash", hash);
  RequireNonEmpty(kOp, "name", name);
  RequireNonEmpty(kOp, "content", content);
  Connection& c = connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, kOp);
  {
    Statement existing(c, kSqlSelectScenario);
    existing.BindText(1, hash);
    if (existing.Step()) {
      const std::string stored = existing.Text(2);
      if (stored != content) {
        throw ConflictError(std::string(kOp) + ": scenario hash '" + hash + "' is already stored in '" + c.path +
                            "' with different content (" + std::to_string(stored.size()) + " bytes stored, " +
                            std::to_string(content.size()) + " given)");
      }
      return;  // Same content: nothing to write; the transaction rolls back an empty change set.
    }
  }
  Statement insert(c, kSqlInsertScenario);
  insert.BindText(1, hash).BindText(2, name).BindText(3, content).BindReal(4, UnixNow()).Run();
  transaction.Commit();
}

std::optional<Scenario> Catalog::GetScenario(const std::string& hash) {
  Connection& c = connection_;
  Transaction transaction(c, Transaction::Kind::kRead, "GetScenario");
  std::optional<Scenario> result;
  {
    Statement statement(c, kSqlSelectScenario);
    statement.BindText(1, hash);
    if (statement.Step()) {
      result = Scenario{statement.Text(0), statement.Text(1), statement.Text(2), statement.Real(3)};
    }
  }
  transaction.Commit();
  return result;
}

std::int64_t Catalog::CreateTable(const TableSpec& spec, const std::vector<GridPoint>& points) {
  constexpr char kOp[] = "CreateTable";
  ValidateSpec(kOp, spec);
  ValidatePoints(kOp, points);
  const std::string grid_spec = DumpJson(kOp, "grid_spec", spec.grid_spec);
  const std::string solver_options = DumpJson(kOp, "solver_options", spec.solver_options);
  Connection& c = connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, kOp);
  {
    Statement scenario(c, kSqlScenarioExists);
    scenario.BindText(1, spec.scenario_hash);
    if (!scenario.Step()) {
      Invalid(kOp, "scenario_hash '" + spec.scenario_hash + "' is not stored in '" + c.path + "' (PutScenario first)");
    }
  }
  {
    Statement existing(c, kSqlSelectTableByName);
    existing.BindText(1, spec.name);
    if (existing.Step()) {
      throw ConflictError(std::string(kOp) + ": a table named '" + spec.name + "' already exists in '" + c.path +
                          "' (table_id " + std::to_string(existing.Int(0)) +
                          "); resume it with ResumeTable or choose another name");
    }
  }
  std::int64_t table_id = 0;
  {
    Statement insert(c, kSqlInsertTable);
    insert.BindText(1, spec.name)
        .BindText(2, spec.scenario_hash)
        .BindText(3, spec.grid_name)
        .BindText(4, grid_spec)
        .BindInt(5, spec.starts_per_task)
        .BindInt(6, SeedToSql(spec.seed))
        .BindText(7, solver_options)
        .BindText(8, spec.build_version)
        .BindReal(9, UnixNow())
        .BindInt(10, spec.search_passes);
    if (!insert.Step()) throw StorageError(std::string(kOp) + ": INSERT returned no table_id");
    table_id = insert.Int(0);
    insert.Run();
  }
  for (const GridPoint& point : points) {
    Statement insert(c, kSqlInsertTask);
    insert.BindInt(1, table_id)
        .BindInt(2, point.task_id)
        .BindReal(3, point.phi1_deg)
        .BindReal(4, point.phi2_deg)
        .BindReal(5, point.phi3_deg)
        .BindReal(6, point.spin_deg_s)
        .Run();
  }
  transaction.Commit();
  return table_id;
}

TableInfo Catalog::ResumeTable(const TableSpec& spec) {
  constexpr char kOp[] = "ResumeTable";
  ValidateSpec(kOp, spec);
  const std::optional<TableInfo> stored = FindTable(spec.name);
  if (!stored) {
    Invalid(kOp, "no table named '" + spec.name + "' in '" + connection_.path + "'");
  }
  std::vector<std::string> differences;
  const auto compare = [&](const char* field, const std::string& old_value, const std::string& new_value) {
    if (old_value != new_value) {
      constexpr std::size_t kShown = 120;
      const auto shorten = [](const std::string& text) {
        return text.size() > kShown ? text.substr(0, kShown) + "..." : text;
      };
      differences.push_back(std::string(field) + " (stored " + shorten(old_value) + ", given " + shorten(new_value) +
                            ")");
    }
  };
  const TableSpec& old_spec = stored->spec;
  compare("scenario_hash", old_spec.scenario_hash, spec.scenario_hash);
  compare("grid_name", old_spec.grid_name, spec.grid_name);
  if (old_spec.grid_spec != spec.grid_spec) {
    compare("grid_spec", old_spec.grid_spec.dump(), DumpJson(kOp, "grid_spec", spec.grid_spec));
  }
  compare("starts_per_task", std::to_string(old_spec.starts_per_task), std::to_string(spec.starts_per_task));
  compare("seed", std::to_string(old_spec.seed), std::to_string(spec.seed));
  compare("search_passes", std::to_string(old_spec.search_passes), std::to_string(spec.search_passes));
  if (old_spec.solver_options != spec.solver_options) {
    compare("solver_options", old_spec.solver_options.dump(), DumpJson(kOp, "solver_options", spec.solver_options));
  }
  if (!differences.empty()) {
    std::string message = std::string(kOp) + ": table '" + spec.name + "' in '" + connection_.path +
                          "' was built with a different spec: ";
    for (std::size_t i = 0; i < differences.size(); ++i) {
      message += (i > 0 ? "; " : "") + differences[i];
    }
    throw ConflictError(message + ". Resume with the original inputs or choose another table name");
  }
  return *stored;
}

std::optional<TableInfo> Catalog::FindTable(const std::string& name) {
  Connection& c = connection_;
  Transaction transaction(c, Transaction::Kind::kRead, "FindTable");
  std::optional<TableInfo> result;
  {
    Statement statement(c, HasSearchPassesColumn(c) ? kSqlSelectTableByName : kSqlSelectTableByNameV2);
    statement.BindText(1, name);
    if (statement.Step()) result = ReadTable(c, statement);
  }
  transaction.Commit();
  return result;
}

std::vector<TableInfo> Catalog::ListTables() {
  Connection& c = connection_;
  Transaction transaction(c, Transaction::Kind::kRead, "ListTables");
  std::vector<TableInfo> result;
  {
    Statement statement(c, HasSearchPassesColumn(c) ? kSqlSelectTables : kSqlSelectTablesV2);
    while (statement.Step()) result.push_back(ReadTable(c, statement));
  }
  transaction.Commit();
  return result;
}

void Catalog::SetTableStatus(std::int64_t table_id, TableStatus status) {
  Connection& c = connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, "SetTableStatus");
  RequireTable(c, table_id);
  Statement(c, kSqlSetTableStatus).BindInt(1, table_id).BindText(2, ToString(status)).BindReal(3, UnixNow()).Run();
  transaction.Commit();
}

}  // namespace spingrasp::storage::internal
