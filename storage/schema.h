// The schema migrations of a SpinGrasp database. PRAGMA user_version = number of migrations applied;
// migration i (1-based) turns version i-1 into version i and is never edited once released.
// A released version N has its frozen file, tests/storage/fixtures/schema-vN.sql (its migrations' SQL as
// released and a few rows): the schema tests fail if the current migrations 1..N no longer make it.
#pragma once

#include <vector>

namespace spingrasp::storage::internal {

struct Migration {
  int version;              // user_version after this migration.
  const char* description;  // One line, for error messages.
  const char* sql;          // Statements run inside the migration's transaction.
  // A query run first in the same transaction: its first row, if any, is text naming what the file
  // holds that the migration cannot carry over (the migration then fails with it); null: none.
  const char* refuse_if = nullptr;
};

// All migrations, in order; Migrations().size() == SchemaVersion().
const std::vector<Migration>& Migrations();

// The first version with starts.mating_point_x / mating_point_z (and the views' columns of them): a
// read-only connection to an older file reads NULL in their place.
inline constexpr int kMatingPointVersion = 2;
// The first version with tables.search_passes: an older file's tables read 1 (one pass).
inline constexpr int kSearchPassesVersion = 3;

}  // namespace spingrasp::storage::internal
