// The reads that the parts of Database (catalog, task queue, results, look-up reads, opening) share,
// internal to storage/: the schema version a file has, whether a table exists, one value of a query,
// and the mating point columns of a row.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "storage/connection.h"
#include "storage/types.h"

namespace spingrasp::storage::internal {

// One constant for every part: statements are cached by the SQL text's address.
inline constexpr char kSqlUserVersion[] = "PRAGMA user_version";

// Throws std::invalid_argument unless the table exists; returns its starts_per_task.
int RequireTable(Connection& connection, std::int64_t table_id);

// The first column of the first row of `sql`; StorageError when it returns none.
std::int64_t QueryInt(Connection& connection, const char* sql);
std::string QueryText(Connection& connection, const char* sql);

// Whether the file has the mating point columns (tables.search_passes). Asked inside each read
// transaction, not once at open: a read-only connection to an older file sees a coordinator's
// migration as soon as it commits.
bool HasMatingPointColumns(Connection& connection);
bool HasSearchPassesColumn(Connection& connection);

// The mating point in columns x_column and x_column + 1: both NULL or both set (a CHECK of the schema).
std::optional<MatingPoint> ReadMatingPoint(const Connection& connection, const Statement& row, int x_column);

}  // namespace spingrasp::storage::internal
