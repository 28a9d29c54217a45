// Schema tests: application_id / user_version stamping, reopening, refusing other files, PRAGMAs,
// the migration of a version-1 file (no mating point columns) and of a version-3 file (no CHECK on
// the status columns) to the current version, and the rollback of a migration that fails part way or
// refuses what the file holds (the file is left as it was). The old files come from the frozen SQL of
// tests/storage/fixtures/schema-v<N>.sql (one per released version): each holds the schema its
// released migrations made, so an edit to a released migration fails the fixture tests below.
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>
#include <tuple>
#include <utility>

#include <gtest/gtest.h>

#include "storage/database.h"
#include "storage/schema.h"
#include "test_support.h"

namespace spingrasp::storage {
namespace {

using testing::RawDb;
using testing::TempDir;
using testing::ThrowsWith;

// The whole schema as text, to see that a refused migration left it as it was.
constexpr char kSchemaSql[] = "SELECT group_concat(type || ' ' || name || ': ' || coalesce(sql, ''), char(10)) FROM "
                              "(SELECT * FROM sqlite_schema ORDER BY type, name)";

TEST(SchemaTest, NewFileIsStampedAndInWalMode) {
  TempDir dir;
  const std::string path = dir.File("new.db");
  { Database db(path); }
  RawDb raw(path);
  EXPECT_EQ(raw.Int("PRAGMA application_id"), kApplicationId);
  EXPECT_EQ(raw.Int("PRAGMA application_id"), 0x53504752);  // 'SPGR', fixed forever.
  EXPECT_EQ(raw.Int("PRAGMA user_version"), SchemaVersion());
  EXPECT_GE(SchemaVersion(), 1);
  EXPECT_EQ(raw.Text("PRAGMA journal_mode"), "wal");
  for (const char* object : {"scenarios", "tables", "tasks", "starts", "lookup",
                             "lookup_first_found"}) {
    EXPECT_EQ(raw.Int(std::string("SELECT count(*) FROM sqlite_schema WHERE name = '") + object +
                      "'"),
              1)
        << object;
  }
}

TEST(SchemaTest, ReopenKeepsDataAndVersion) {
  TempDir dir;
  const std::string path = dir.File("reopen.db");
  std::int64_t table_id = 0;
  {
    Database db(path);
    table_id = testing::MakeTable(db, 4);
  }
  Database db(path);
  const auto tables = db.ListTables();
  ASSERT_EQ(tables.size(), 1u);
  EXPECT_EQ(tables[0].table_id, table_id);
  EXPECT_EQ(tables[0].spec.grid_spec, testing::SampleSpec().grid_spec);
  EXPECT_EQ(db.Progress(table_id).total, 4);
  EXPECT_EQ(db.IntegrityCheck(), "ok");
  RawDb raw(path);
  EXPECT_EQ(raw.Int("PRAGMA user_version"), SchemaVersion());
}

TEST(SchemaTest, RefusesAnotherApplicationsFileAndLeavesItUnchanged) {
  TempDir dir;
  const std::string path = dir.File("other.db");
  {
    RawDb raw(path);
    raw.Exec("PRAGMA application_id = 1234; CREATE TABLE notes (x); INSERT INTO notes VALUES (7);");
  }
  EXPECT_TRUE(ThrowsWith<SchemaError>([&] { Database db(path); },
                                      {path, "not a SpinGrasp database", "application_id",
                                       "0x000004d2"}));
  RawDb raw(path);
  EXPECT_EQ(raw.Int("PRAGMA application_id"), 1234);
  EXPECT_EQ(raw.Text("PRAGMA journal_mode"), "delete");  // Not switched to WAL.
  EXPECT_EQ(raw.Int("SELECT count(*) FROM sqlite_schema"), 1);
}

TEST(SchemaTest, RefusesUnstampedFileThatHasTables) {
  TempDir dir;
  const std::string path = dir.File("unstamped.db");
  { RawDb(path).Exec("CREATE TABLE tasks (x);"); }
  EXPECT_TRUE(ThrowsWith<SchemaError>([&] { Database db(path); },
                                      {path, "not a SpinGrasp database", "1 schema objects"}));
}

TEST(SchemaTest, RefusesNewerSchemaVersion) {
  TempDir dir;
  const std::string path = dir.File("future.db");
  { Database db(path); }
  const int future = SchemaVersion() + 1;
  { RawDb(path).Exec("PRAGMA user_version = " + std::to_string(future)); }
  const std::string version = "schema version " + std::to_string(future);
  EXPECT_TRUE(ThrowsWith<SchemaError>([&] { Database db(path); }, {path, version, "newer"}));
  DatabaseOptions read_only{OpenMode::kReadOnly};
  EXPECT_TRUE(ThrowsWith<SchemaError>([&] { Database db(path, read_only); }, {path, version}));
}

TEST(SchemaTest, Version1FileMigratesAndKeepsItsRowsWithoutAMatingPoint) {
  ASSERT_GE(SchemaVersion(), 2);
  TempDir dir;
  const std::string path = dir.File("v1.db");
  testing::MakeVersion1Database(path);
  {
    RawDb raw(path);
    ASSERT_EQ(raw.Int("PRAGMA user_version"), 1);
    ASSERT_EQ(raw.Int("SELECT count(*) FROM pragma_table_info('starts') WHERE name LIKE 'mating_point%'"), 0);
  }
  Database db(path);
  {
    RawDb raw(path);
    EXPECT_EQ(raw.Int("PRAGMA user_version"), SchemaVersion());
    EXPECT_EQ(raw.Int("SELECT count(*) FROM pragma_table_info('starts') WHERE name LIKE 'mating_point%'"), 2);
    EXPECT_EQ(raw.Int("SELECT count(*) FROM pragma_table_info('lookup') WHERE name LIKE 'mating_point%'"), 2);
  }
  const std::vector<StartRow> old_rows = testing::Version1Starts();
  EXPECT_TRUE(testing::SameStarts(old_rows, db.StartsOf(1, 0)));  // mating_point nullopt in both
  for (LookupRule rule : {LookupRule::kBestMargin, LookupRule::kFirstFound}) {
    const auto entries = db.LookupEntries(1, rule);
    ASSERT_EQ(entries.size(), 1u);
    EXPECT_EQ(entries[0].start_index, rule == LookupRule::kBestMargin ? 1 : 0);
    EXPECT_FALSE(entries[0].mating_point);
  }
  EXPECT_EQ(db.FindTable("old")->spec.build_version, "v1-build");
  EXPECT_EQ(db.IntegrityCheck(), "ok");

  // The migrated file stores a mating point with a new result, and a reopen reads both tasks.
  const auto lease = db.LeaseNextPending(1, "w2", 1e9, 10.0);
  ASSERT_TRUE(lease);
  ASSERT_EQ(lease->point.task_id, 1);
  std::vector<StartRow> new_rows = old_rows;
  new_rows[0].mating_point = MatingPoint{0.125, -0.375};
  new_rows[1].mating_point = MatingPoint{-0.5, 0.1 + 0.2};
  ASSERT_EQ(db.CommitResult(1, 1, "w2", lease->attempt, new_rows, testing::kTimings), CommitOutcome::kCommitted);
  Database reopened(path);
  EXPECT_TRUE(testing::SameStarts(old_rows, reopened.StartsOf(1, 0)));
  EXPECT_TRUE(testing::SameStarts(new_rows, reopened.StartsOf(1, 1)));
  const auto best = reopened.LookupEntries(1, LookupRule::kBestMargin);
  ASSERT_EQ(best.size(), 2u);
  EXPECT_FALSE(best[0].mating_point);
  ASSERT_TRUE(best[1].mating_point);
  EXPECT_EQ(*best[1].mating_point, *new_rows[1].mating_point);
}

// A version-2 file (no tables.search_passes): read-only it reads its table as one pass without being
// migrated; opened read-write it migrates, the table reads search_passes 1, resumes with a one-pass
// spec (and conflicts with a two-pass one), and its rows and look-up are unchanged.
TEST(SchemaTest, Version2FileMigratesAndItsTablesAreOnePass) {
  ASSERT_GE(SchemaVersion(), 3);
  TempDir dir;
  const std::string path = dir.File("v2.db");
  testing::MakeVersion2Database(path);
  const char* kColumn = "SELECT count(*) FROM pragma_table_info('tables') WHERE name = 'search_passes'";
  ASSERT_EQ(RawDb(path).Int("PRAGMA user_version"), 2);
  ASSERT_EQ(RawDb(path).Int(kColumn), 0);
  {
    Database db(path, DatabaseOptions{OpenMode::kReadOnly});
    ASSERT_TRUE(db.FindTable("old"));
    EXPECT_EQ(db.FindTable("old")->spec.search_passes, 1);
    EXPECT_EQ(db.ListTables().at(0).spec.search_passes, 1);
    EXPECT_EQ(db.Progress(1).second_pass_points, 0);
    EXPECT_TRUE(testing::SameStarts(testing::Version1Starts(), db.StartsOf(1, 0)));
  }
  EXPECT_EQ(RawDb(path).Int("PRAGMA user_version"), 2) << "a read-only open migrated the file";
  Database db(path);
  EXPECT_EQ(RawDb(path).Int("PRAGMA user_version"), SchemaVersion());
  EXPECT_EQ(RawDb(path).Int(kColumn), 1);
  const std::optional<TableInfo> old = db.FindTable("old");
  ASSERT_TRUE(old);
  EXPECT_EQ(old->spec.search_passes, 1);
  EXPECT_EQ(db.ResumeTable(old->spec).table_id, 1);
  TableSpec two_passes = old->spec;
  two_passes.search_passes = 2;
  EXPECT_TRUE(ThrowsWith<ConflictError>([&] { db.ResumeTable(two_passes); }, {"search_passes (stored 1, given 2)"}));
  EXPECT_TRUE(testing::SameStarts(testing::Version1Starts(), db.StartsOf(1, 0)));
  const auto best = db.LookupEntries(1, LookupRule::kBestMargin);
  ASSERT_EQ(best.size(), 1u);
  EXPECT_EQ(best[0].start_index, 1);
  EXPECT_EQ(db.IntegrityCheck(), "ok");
  // A one-pass table of the migrated file still refuses a second pass.
  const auto lease = db.LeaseNextPending(1, "w2", 1e9, 10.0);
  ASSERT_TRUE(lease);
  std::vector<StartRow> rows = testing::Version1Starts();
  for (StartRow r : testing::Version1Starts()) {
    r.start_index += 2;
    rows.push_back(r);
  }
  for (StartRow& r : rows) r.feasible = false;
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db.CommitResult(1, 1, "w2", lease->attempt, rows, testing::kTimings); }, {"start_index 2", "0..1"}));
}

// Migration 2 made to fail at its fourth statement (the view it drops is already gone), after its two
// ALTER TABLEs and its first DROP VIEW succeeded: the open fails naming the migration, and the whole
// migration is rolled back, so the file is the version-1 file it was (same schema text, same rows,
// user_version 1), still readable, and migrates once the obstacle is removed.
TEST(SchemaTest, AFailingMigrationIsRolledBackWhole) {
  ASSERT_GE(SchemaVersion(), 2);
  TempDir dir;
  const std::string path = dir.File("v1-broken.db");
  testing::MakeVersion1Database(path);
  std::string schema_before;
  {
    RawDb raw(path);
    raw.Exec("DROP VIEW lookup_first_found;");
    schema_before = raw.Text(kSchemaSql);
    ASSERT_EQ(raw.Int("PRAGMA user_version"), 1);
  }
  EXPECT_TRUE(ThrowsWith<SchemaError>([&] { Database db(path); },
                                      {path, "migration to schema version 2", "mating_point_x", "lookup_first_found"}));
  {
    RawDb raw(path);
    EXPECT_EQ(raw.Int("PRAGMA user_version"), 1);
    EXPECT_EQ(raw.Text(kSchemaSql), schema_before);
    EXPECT_EQ(raw.Int("SELECT count(*) FROM pragma_table_info('starts') WHERE name LIKE 'mating_point%'"), 0);
    EXPECT_EQ(raw.Int("SELECT count(*) FROM sqlite_schema WHERE name = 'lookup'"), 1);
    EXPECT_EQ(raw.Text("PRAGMA integrity_check"), "ok");
  }
  {
    DatabaseOptions read_only{OpenMode::kReadOnly};
    Database db(path, read_only);
    EXPECT_TRUE(testing::SameStarts(testing::Version1Starts(), db.StartsOf(1, 0)));
  }
  // With the view back (as version 1 made it) the same file migrates.
  {
    TempDir fresh;
    const std::string good = fresh.File("v1.db");
    testing::MakeVersion1Database(good);
    const std::string view = RawDb(good).Text("SELECT sql FROM sqlite_schema WHERE name = 'lookup_first_found'");
    RawDb(path).Exec(view + ";");
  }
  Database db(path);
  EXPECT_EQ(RawDb(path).Int("PRAGMA user_version"), SchemaVersion());
  EXPECT_TRUE(testing::SameStarts(testing::Version1Starts(), db.StartsOf(1, 0)));
}

// A version-3 file (status columns without a CHECK) migrates: its rows, look-up and integrity as
// before, and from then on the file itself refuses a status outside storage's names, for each column
// (by raw SQL, past Database's own checks), while every name storage knows is accepted.
TEST(SchemaTest, Version3FileMigratesAndThenRefusesAnUnknownStatus) {
  ASSERT_GE(SchemaVersion(), 4);
  TempDir dir;
  const std::string path = dir.File("v3.db");
  testing::MakeVersion3Database(path);
  ASSERT_EQ(RawDb(path).Int("PRAGMA user_version"), 3);
  {
    Database db(path);
    EXPECT_TRUE(testing::SameStarts(testing::Version1Starts(), db.StartsOf(1, 0)));
    const auto best = db.LookupEntries(1, LookupRule::kBestMargin);
    ASSERT_EQ(best.size(), 1u);
    EXPECT_EQ(best[0].start_index, 1);
    EXPECT_EQ(db.LookupEntries(1, LookupRule::kFirstFound).at(0).start_index, 0);
    EXPECT_EQ(db.IntegrityCheck(), "ok");
  }
  RawDb raw(path);
  EXPECT_EQ(raw.Int("PRAGMA user_version"), SchemaVersion());
  EXPECT_EQ(raw.Int("SELECT count(*) FROM sqlite_schema WHERE name IN ('starts_feasible', 'lookup', "
                    "'lookup_first_found')"),
            3);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM sqlite_schema WHERE name LIKE 'starts_v%'"), 0);
  raw.Exec("UPDATE tasks SET state = 'done', attempts = 1, result_attempt = 1 WHERE task_id = 1");
  int index = 0;
  const auto insert = [&](const std::string& approach, const std::string& stabilisation, std::string* message) {
    return raw.TryExec("INSERT INTO starts (table_id, task_id, start_index, seed, approach_status, "
                       "stabilisation_status, feasible, p1, iterations_approach, iterations_stabilisation, time_s, "
                       "found_order) VALUES (1, 1, " + std::to_string(index++) + ", 1, '" + approach + "', '" +
                           stabilisation + "', 0, '[]', 0, 0, 0, 0)",
                       message);
  };
  std::string message;
  for (std::string_view name : kSolveStatusNames) {
    EXPECT_EQ(insert(std::string(name), std::string(name), &message), SQLITE_OK) << name << ": " << message;
  }
  EXPECT_EQ(insert("infeasible", std::string(kNotPlannedStatus), &message), SQLITE_OK) << message;
  for (const auto& [approach, stabilisation, column] :
       {std::tuple<std::string, std::string, std::string>{"converged", "solved", "approach_status"},
        {std::string(kNotPlannedStatus), "solved", "approach_status"},
        {"solved", "not_run", "stabilisation_status"},
        {"Solved", "solved", "approach_status"}}) {
    EXPECT_NE(insert(approach, stabilisation, &message), SQLITE_OK) << approach << " / " << stabilisation;
    EXPECT_NE(message.find("CHECK"), std::string::npos) << message;
    EXPECT_NE(message.find(column), std::string::npos) << message;
  }
}

// A version-3 file holding a status no reader knows: a read-only open (no migration) reads the other
// rows and names the bad one's field, value, task and start; a read-write open refuses to migrate,
// naming the same, and leaves the file as it was (version 3, same schema, same rows); with the value
// repaired the file migrates.
TEST(SchemaTest, AVersion3FileWithAnUnknownStatusIsRefusedNamingFieldAndValue) {
  ASSERT_GE(SchemaVersion(), 4);
  TempDir dir;
  const std::string path = dir.File("v3-bad.db");
  testing::MakeVersion3Database(path);
  const char* kRowsSql = "SELECT group_concat(start_index || approach_status || stabilisation_status, ',') FROM "
                         "(SELECT * FROM starts ORDER BY task_id, start_index)";
  for (const auto& [column, value] : {std::pair<std::string, std::string>{"stabilisation_status", "not_run"},
                                      {"approach_status", "converged"}}) {
    SCOPED_TRACE(column);
    RawDb(path).Exec("UPDATE starts SET " + column + " = '" + value + "' WHERE start_index = 1");
    const std::string schema_before = RawDb(path).Text(kSchemaSql), rows_before = RawDb(path).Text(kRowsSql);
    {
      Database db(path, DatabaseOptions{OpenMode::kReadOnly});
      EXPECT_TRUE(ThrowsWith<StorageError>([&] { db.StartsOf(1, 0); },
                                           {path, "starts." + column, "task 0 start 1", "'" + value + "'"}));
      EXPECT_EQ(db.LookupEntries(1, LookupRule::kFirstFound).size(), 1u);
    }
    EXPECT_TRUE(ThrowsWith<SchemaError>(
        [&] { Database db(path); },
        {path, "migration to schema version 4", "starts." + column + " of table 1 task 0 start 1 is '" + value + "'"}));
    RawDb raw(path);
    EXPECT_EQ(raw.Int("PRAGMA user_version"), 3);
    EXPECT_EQ(raw.Text(kSchemaSql), schema_before);
    EXPECT_EQ(raw.Text(kRowsSql), rows_before);
  }
  RawDb(path).Exec("UPDATE starts SET approach_status = 'solved', stabilisation_status = 'not_planned' "
                   "WHERE start_index = 1");
  Database db(path);
  EXPECT_EQ(RawDb(path).Int("PRAGMA user_version"), SchemaVersion());
  EXPECT_TRUE(testing::SameStarts(testing::Version1Starts(), db.StartsOf(1, 0)));
}

// Every schema object of a file: name -> "type on table: sql" (SQLite keeps each CREATE's text).
std::map<std::string, std::string> SchemaObjects(const std::string& path) {
  RawDb raw(path, SQLITE_OPEN_READONLY);
  sqlite3_stmt* statement = nullptr;
  const char* sql = "SELECT type, name, tbl_name, coalesce(sql, '') FROM sqlite_schema";
  if (sqlite3_prepare_v2(raw.get(), sql, -1, &statement, nullptr) != SQLITE_OK) {
    throw std::runtime_error(std::string("cannot read the schema of ") + path + ": " + sqlite3_errmsg(raw.get()));
  }
  std::map<std::string, std::string> objects;
  while (sqlite3_step(statement) == SQLITE_ROW) {
    const auto text = [&](int i) { return std::string(reinterpret_cast<const char*>(sqlite3_column_text(statement, i))); };
    objects[text(1)] = text(0) + " on " + text(2) + ": " + text(3);
  }
  sqlite3_finalize(statement);
  return objects;
}

// Success if both files hold the same schema objects with the same SQL text; else names each object
// that differs, with both texts.
::testing::AssertionResult SameSchema(const std::string& expected_path, const std::string& actual_path) {
  const auto expected = SchemaObjects(expected_path), actual = SchemaObjects(actual_path);
  std::ostringstream differences;
  for (const auto& [name, text] : expected) {
    const auto found = actual.find(name);
    if (found == actual.end()) {
      differences << "\n  " << name << " missing from " << actual_path;
    } else if (found->second != text) {
      differences << "\n  " << name << " differs:\n    " << expected_path << ": " << text << "\n    " << actual_path
                  << ": " << found->second;
    }
  }
  for (const auto& [name, text] : actual) {
    if (expected.count(name) == 0) differences << "\n  " << name << " only in " << actual_path << ": " << text;
  }
  if (expected.empty()) differences << "\n  " << expected_path << " holds no schema object";
  if (differences.str().empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "the schemas differ:" << differences.str();
}

// A file made by the given migration texts, run in order in one transaction, as Migrate runs them.
void MakeFromMigrations(const std::string& path, const std::vector<std::string>& migrations) {
  RawDb raw(path);
  raw.Exec("BEGIN");
  for (const std::string& sql : migrations) raw.Exec(sql);
  raw.Exec("COMMIT");
}

std::vector<std::string> CurrentMigrations(int up_to_version) {
  std::vector<std::string> texts;
  for (int v = 1; v <= up_to_version; ++v) texts.push_back(internal::Migrations().at(v - 1).sql);
  return texts;
}

// Every released version has its fixture: a new schema version must commit one (made once from its
// released SQL) in the same change.
TEST(SchemaFixtureTest, EveryReleasedVersionHasAFixture) {
  for (int v = 1; v <= SchemaVersion(); ++v) {
    EXPECT_TRUE(std::filesystem::is_regular_file(testing::FixturePath(v)))
        << testing::FixturePath(v) << " is missing: commit a fixture of schema version " << v
        << " (its released migrations' SQL and a few rows; see the fixtures' headers)";
  }
  EXPECT_FALSE(std::filesystem::exists(testing::FixturePath(SchemaVersion() + 1)))
      << "a fixture of a version this build does not have";
}

// The fixture of version N holds what the current migrations 1..N make: a released migration edited
// since its release (its SQL text, a column, a CHECK) makes a new file differ from every file that
// build wrote, and fails here naming the object.
TEST(SchemaFixtureTest, EachFixtureHoldsTheSchemaOfTheReleasedMigrations) {
  for (int v = 1; v <= SchemaVersion(); ++v) {
    SCOPED_TRACE("schema version " + std::to_string(v));
    TempDir dir;
    const std::string fixture = dir.File("fixture.db"), migrated = dir.File("migrations.db");
    testing::MakeFixtureDatabase(fixture, v);
    EXPECT_EQ(RawDb(fixture).Int("PRAGMA user_version"), v);
    EXPECT_EQ(RawDb(fixture).Int("PRAGMA application_id"), kApplicationId);
    EXPECT_EQ(RawDb(fixture).Text("PRAGMA integrity_check"), "ok");
    MakeFromMigrations(migrated, CurrentMigrations(v));
    EXPECT_TRUE(SameSchema(fixture, migrated)) << "migrations 1.." << v << " of this build no longer make what "
                                               << testing::FixturePath(v) << " holds: a released migration was edited";
  }
}

// The comparison above notices an edit: migration 1 with one CHECK changed makes another schema.
TEST(SchemaFixtureTest, AnEditedReleasedMigrationIsNoticed) {
  TempDir dir;
  const std::string fixture = dir.File("fixture.db"), edited = dir.File("edited.db");
  testing::MakeFixtureDatabase(fixture, 1);
  std::vector<std::string> migrations = CurrentMigrations(1);
  const std::string check = "CHECK (starts_per_task > 0)";
  const std::size_t at = migrations[0].find(check);
  ASSERT_NE(at, std::string::npos);
  migrations[0].replace(at, check.size(), "CHECK (starts_per_task >= 0)");
  MakeFromMigrations(edited, migrations);
  const ::testing::AssertionResult same = SameSchema(fixture, edited);
  EXPECT_FALSE(same);
  EXPECT_NE(std::string(same.message()).find("tables differs"), std::string::npos) << same.message();
  EXPECT_NE(std::string(same.message()).find("starts_per_task >= 0"), std::string::npos) << same.message();
}

// Every fixture opened read-write by this build migrates to the schema of a new file, object for object,
// and keeps its rows bit for bit: table 1's starts and look-up; from version 2 table 2's starts with their
// mating point, its look-up entry carrying it, and its number of passes (1 before version 3, which
// stored the fixture's two-pass table).
TEST(SchemaFixtureTest, EachFixtureUpgradesToTheSchemaOfANewFileKeepingItsRows) {
  TempDir dir;
  const std::string fresh = dir.File("fresh.db");
  { Database db(fresh); }
  for (int v = 1; v <= SchemaVersion(); ++v) {
    SCOPED_TRACE("schema version " + std::to_string(v));
    const std::string path = dir.File("v" + std::to_string(v) + ".db");
    testing::MakeFixtureDatabase(path, v);
    {
      Database db(path);
      EXPECT_EQ(db.IntegrityCheck(), "ok");
      EXPECT_TRUE(testing::SameStarts(testing::Version1Starts(), db.StartsOf(1, 0)));
      EXPECT_EQ(db.Progress(1).total, 2);
      EXPECT_EQ(db.Progress(1).pending, 1);
      const auto best = db.LookupEntries(1, LookupRule::kBestMargin);
      ASSERT_EQ(best.size(), 1u);
      EXPECT_EQ(best[0].start_index, 1);
      EXPECT_FALSE(best[0].mating_point);
      EXPECT_EQ(db.LookupEntries(1, LookupRule::kFirstFound).at(0).start_index, 0);
      EXPECT_EQ(db.FindTable("old")->spec.search_passes, 1);
      if (v >= 2) {
        const std::vector<StartRow> rows = testing::FixtureTable2Starts(v);
        EXPECT_TRUE(testing::SameStarts(rows, db.StartsOf(2, 0)));
        const auto entries = db.LookupEntries(2, LookupRule::kBestMargin);
        ASSERT_EQ(entries.size(), 1u);
        EXPECT_EQ(entries[0].start_index, rows.back().start_index);
        ASSERT_TRUE(entries[0].mating_point);
        EXPECT_EQ(*entries[0].mating_point, *rows.back().mating_point);
        const std::optional<TableInfo> table = db.FindTable(v == 2 ? "mating" : "two-pass");
        ASSERT_TRUE(table);
        EXPECT_EQ(table->spec.search_passes, v == 2 ? 1 : 2);
      }
    }
    EXPECT_EQ(RawDb(path).Int("PRAGMA user_version"), SchemaVersion());
    EXPECT_EQ(RawDb(path).Int("PRAGMA application_id"), kApplicationId);
    EXPECT_TRUE(SameSchema(fresh, path)) << "the upgrade of " << testing::FixturePath(v)
                                         << " does not end at the schema of a new file";
  }
}

TEST(SchemaTest, AMatingPointIsStoredWholeOrNotAtAll) {
  TempDir dir;
  const std::string path = dir.File("half.db");
  {
    Database db(path);
    testing::MakeTable(db, 1, 1);
  }
  // Past Database's own checks: the schema refuses one coordinate without the other.
  RawDb raw(path);
  raw.Exec("UPDATE tasks SET state = 'done', attempts = 1, result_attempt = 1");
  const std::string insert =
      "INSERT INTO starts (table_id, task_id, start_index, seed, approach_status, stabilisation_status, "
      "feasible, p1, iterations_approach, iterations_stabilisation, time_s, found_order, mating_point_x, "
      "mating_point_z) VALUES (1, 0, 0, 1, 'solved', 'not_planned', 0, '[]', 0, 0, 0, 0, ";
  std::string message;
  EXPECT_NE(raw.TryExec(insert + "0.5, NULL)", &message), SQLITE_OK);
  EXPECT_NE(message.find("CHECK"), std::string::npos) << message;
  EXPECT_NE(raw.TryExec(insert + "NULL, 0.5)", &message), SQLITE_OK);
  EXPECT_EQ(raw.TryExec(insert + "0.5, 0.25)", &message), SQLITE_OK) << message;
}

TEST(SchemaTest, RefusesAFileThatIsNotSqlite) {
  TempDir dir;
  const std::string path = dir.File("garbage.db");
  {
    std::ofstream out(path);
    for (int i = 0; i < 200; ++i) out << "this is not an sqlite database file\n";
  }
  EXPECT_TRUE(ThrowsWith<SqliteError>([&] { Database db(path); }, {path, "not a database"}));
}

TEST(SchemaTest, InMemoryDatabaseHasTheSchema) {
  Database db(":memory:");
  const std::int64_t table_id = testing::MakeTable(db, 2);
  EXPECT_EQ(db.Progress(table_id).pending, 2);
  EXPECT_EQ(db.IntegrityCheck(), "ok");
}

TEST(SchemaTest, TwoConnectionsOpeningANewFileMigrateOnce) {
  TempDir dir;
  const std::string path = dir.File("shared.db");
  Database first(path);
  Database second(path);
  testing::MakeTable(first, 1);
  EXPECT_EQ(second.ListTables().size(), 1u);
  EXPECT_EQ(second.IntegrityCheck(), "ok");
}

TEST(SchemaTest, RejectsBadOpenArguments) {
  EXPECT_THROW(Database(""), std::invalid_argument);
  DatabaseOptions options;
  options.busy_timeout_ms = -1;
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>([&] { Database db(":memory:", options); },
                                                {"busy_timeout_ms", "-1"}));
}

TEST(SchemaTest, ForeignKeysAreEnforced) {
  TempDir dir;
  const std::string path = dir.File("fk.db");
  Database db(path);
  // A table for a scenario that was never stored is refused before SQL, with a clear message ...
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db.CreateTable(testing::SampleSpec(), testing::SamplePoints(1)); },
      {"scenario_hash", "not stored"}));
  // ... and the schema itself refuses orphans from any connection that enables foreign keys.
  RawDb raw(path);
  raw.Exec("PRAGMA foreign_keys = ON");
  std::string message;
  EXPECT_NE(raw.TryExec("INSERT INTO tasks (table_id, task_id, phi1_deg, phi2_deg, phi3_deg, "
                        "spin_deg_s) VALUES (99, 0, 0, 0, 0, 0)",
                        &message),
            SQLITE_OK);
  EXPECT_NE(message.find("FOREIGN KEY"), std::string::npos) << message;
}

}  // namespace
}  // namespace spingrasp::storage
