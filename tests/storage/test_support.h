// Shared helpers of the storage tests: a temporary directory, an independent raw sqlite3 connection
// for checks that must not go through Database, and small deterministic fixtures.
#pragma once

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sqlite3.h>

#include "storage/database.h"

namespace spingrasp::storage::testing {

// A fresh directory, removed with its content at scope exit.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// A plain sqlite3 connection, opened without any of Database's settings.
class RawDb {
 public:
  explicit RawDb(const std::string& path, int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  ~RawDb();
  RawDb(const RawDb&) = delete;
  RawDb& operator=(const RawDb&) = delete;
  void Exec(const std::string& sql);  // Throws std::runtime_error with sqlite's message.
  // Returns sqlite's result code and its message, without throwing.
  int TryExec(const std::string& sql, std::string* message);
  std::int64_t Int(const std::string& sql);       // First column of the first row.
  double Real(const std::string& sql);
  std::string Text(const std::string& sql);
  sqlite3* get() { return db_; }

 private:
  sqlite3* db_ = nullptr;
};

inline constexpr char kScenarioHash[] = "sha256:0f1e2d3c";
inline constexpr char kScenarioContent[] = "scenario: reference\n---\n<robot name=\"arm\"/>\n";

TableSpec SampleSpec(const std::string& name = "demo", int starts_per_task = 3);
// Distinct grid points with task ids 0 .. n-1.
std::vector<GridPoint> SamplePoints(int n);
// A complete, valid result: start indices 0 .. n-1, values drawn from rng; every start feasible
// unless feasible_every > 1 (then only every feasible_every-th).
std::vector<StartRow> SampleStarts(int n, std::mt19937_64& rng, int feasible_every = 1);
// Stores the scenario and creates a table with n_points points and SampleSpec's starts.
std::int64_t MakeTable(Database& db, int n_points, int starts_per_task = 3,
                       const std::string& name = "demo");

inline constexpr CommitTimings kTimings{1000.0, 12.5};

// Files as a build of an older schema version left them, from the frozen SQL of
// tests/storage/fixtures/schema-v<N>.sql (that version's released migrations, copied from the git
// history of storage/schema.cc, and rows with its columns; never made by the current migration code).
// Every fixture holds scenario kScenarioHash and table "old" (table_id 1, 2 starts per task) with task 0
// done (the rows of Version1Starts(), both feasible, start 1 the lower margin) and task 1 pending; from
// version 2 also table 2 with one done task holding FixtureTable2Starts(version): "mating" (version 2,
// one start with a mating point) or "two-pass" (version 3 on: search_passes 2, the first pass's start
// infeasible, the second's feasible with a mating point).
std::string FixturePath(int version);  // Under SPINGRASP_SOURCE_DIR.
void MakeFixtureDatabase(const std::string& path, int version);
std::vector<StartRow> Version1Starts();
std::vector<StartRow> FixtureTable2Starts(int version);
void MakeVersion1Database(const std::string& path);  // MakeFixtureDatabase(path, 1)
void MakeVersion2Database(const std::string& path);  // ... 2: no tables.search_passes
void MakeVersion3Database(const std::string& path);  // ... 3: status columns without a CHECK

// Field-by-field equality, doubles compared bit for bit (so -0.0 differs from 0.0).
::testing::AssertionResult SameStarts(const std::vector<StartRow>& expected,
                                      const std::vector<StartRow>& actual);

// Success if f throws Exception and its what() contains every fragment.
template <typename Exception, typename F>
::testing::AssertionResult ThrowsWith(F f, std::initializer_list<std::string> fragments) {
  try {
    f();
  } catch (const Exception& e) {
    for (const std::string& fragment : fragments) {
      if (std::string(e.what()).find(fragment) == std::string::npos) {
        return ::testing::AssertionFailure() << "message lacks '" << fragment << "': " << e.what();
      }
    }
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "nothing thrown";
}

}  // namespace spingrasp::storage::testing
