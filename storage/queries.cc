// The reads the parts of Database share (queries.h).
#include "storage/queries.h"

#include "storage/schema.h"
#include "storage/validation.h"

namespace spingrasp::storage::internal {
namespace {
constexpr char kSqlStartsPerTask[] = "SELECT starts_per_task FROM tables WHERE table_id = ?1";
}  // namespace

int RequireTable(Connection& connection, std::int64_t table_id) {
  Statement statement(connection, kSqlStartsPerTask);
  statement.BindInt(1, table_id);
  if (!statement.Step()) {
    Invalid(connection.operation,
            "no table with table_id " + std::to_string(table_id) + " in '" + connection.path + "'");
  }
  return static_cast<int>(statement.Int(0));
}

std::int64_t QueryInt(Connection& connection, const char* sql) {
  Statement statement(connection, sql);
  if (!statement.Step()) {
    throw StorageError(std::string(connection.operation) + ": no result from " + sql);
  }
  return statement.Int(0);
}

std::string QueryText(Connection& connection, const char* sql) {
  Statement statement(connection, sql);
  if (!statement.Step()) {
    throw StorageError(std::string(connection.operation) + ": no result from " + sql);
  }
  return statement.Text(0);
}

bool HasMatingPointColumns(Connection& connection) {
  return QueryInt(connection, kSqlUserVersion) >= kMatingPointVersion;
}
bool HasSearchPassesColumn(Connection& connection) {
  return QueryInt(connection, kSqlUserVersion) >= kSearchPassesVersion;
}

std::optional<MatingPoint> ReadMatingPoint(const Connection& connection, const Statement& row, int x_column) {
  const bool has_x = !row.IsNull(x_column), has_z = !row.IsNull(x_column + 1);
  if (has_x != has_z) {
    throw StorageError(std::string(connection.operation) + " on '" + connection.path +
                       "': a stored mating point has only one of its two coordinates");
  }
  if (!has_x) return std::nullopt;
  return MatingPoint{row.Real(x_column), row.Real(x_column + 1)};
}

}  // namespace spingrasp::storage::internal
