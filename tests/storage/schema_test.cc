// Schema tests: application_id / user_version stamping, reopening, refusing other files, PRAGMAs.
#include <fstream>

#include <gtest/gtest.h>

#include "storage/database.h"
#include "test_support.h"

namespace spingrasp::storage {
namespace {

using testing::RawDb;
using testing::TempDir;
using testing::ThrowsWith;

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
