// Read-only connections (the daemon's): writes refused with a clear error, committed data visible
// while a writer is in the middle of a transaction (WAL), a file of an older schema version read as
// it is without writing to it.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include <gtest/gtest.h>

#include "storage/database.h"
#include "test_support.h"

namespace spingrasp::storage {
namespace {

using testing::TempDir;
using testing::ThrowsWith;

const DatabaseOptions kReadOnly{OpenMode::kReadOnly};

TEST(ReadOnlyTest, WritesThrowReadOnlyErrorAndChangeNothing) {
  TempDir dir;
  const std::string path = dir.File("ro.db");
  Database writer(path);
  const std::int64_t table_id = testing::MakeTable(writer, 2);
  const auto lease = writer.LeaseNextPending(table_id, "w1", 200.0, 100.0);
  ASSERT_TRUE(lease);

  Database reader(path, kReadOnly);
  EXPECT_TRUE(reader.read_only());
  std::mt19937_64 rng(7);
  const auto starts = testing::SampleStarts(3, rng);
  const std::initializer_list<std::string> expected = {"read-only", path};
  EXPECT_TRUE(ThrowsWith<ReadOnlyError>(
      [&] { reader.PutScenario("h2", "other", "content"); }, expected));
  EXPECT_TRUE(ThrowsWith<ReadOnlyError>(
      [&] { reader.CreateTable(testing::SampleSpec("second"), testing::SamplePoints(1)); },
      expected));
  EXPECT_TRUE(ThrowsWith<ReadOnlyError>(
      [&] { reader.LeaseNextPending(table_id, "w2", 200.0, 100.0); }, expected));
  EXPECT_TRUE(ThrowsWith<ReadOnlyError>(
      [&] { reader.CommitResult(table_id, 0, "w1", 1, starts, testing::kTimings); },
      {"CommitResult", "read-only"}));
  EXPECT_TRUE(ThrowsWith<ReadOnlyError>([&] { reader.ExpireLeases(table_id, 1e9, 3); }, expected));
  EXPECT_TRUE(ThrowsWith<ReadOnlyError>([&] { reader.ResetLeasedOnStartup(table_id); }, expected));
  EXPECT_TRUE(ThrowsWith<ReadOnlyError>(
      [&] { reader.SetTableStatus(table_id, TableStatus::kComplete); }, expected));

  const auto progress = writer.Progress(table_id);
  EXPECT_EQ(progress.leased, 1);
  EXPECT_EQ(progress.pending, 1);
  EXPECT_EQ(writer.ListTables().size(), 1u);
  EXPECT_FALSE(writer.GetScenario("h2"));
  EXPECT_EQ(reader.IntegrityCheck(), "ok");
}

TEST(ReadOnlyTest, SeesCommittedDataWhileAWriterIsMidTransaction) {
  TempDir dir;
  const std::string path = dir.File("wal.db");
  Database writer(path);
  const std::int64_t table_id = testing::MakeTable(writer, 2);
  std::mt19937_64 rng(11);
  const auto first = writer.LeaseNextPending(table_id, "w1", 200.0, 100.0);
  const auto second = writer.LeaseNextPending(table_id, "w2", 200.0, 100.0);
  ASSERT_TRUE(first && second);
  ASSERT_EQ(writer.CommitResult(table_id, first->point.task_id, "w1", 1,
                                testing::SampleStarts(3, rng), testing::kTimings),
            CommitOutcome::kCommitted);

  Database reader(path, kReadOnly);
  bool checked = false;
  writer.SetCrashPointForTesting([&](std::string_view point) {
    if (point != "CommitResult/before-commit") return;
    // The writer holds the write lock with every row of the second result inserted.
    EXPECT_EQ(reader.StartsOf(table_id, first->point.task_id).size(), 3u);
    EXPECT_TRUE(reader.StartsOf(table_id, second->point.task_id).empty());
    EXPECT_EQ(reader.Task(table_id, second->point.task_id)->state, TaskState::kLeased);
    EXPECT_EQ(reader.LookupEntries(table_id).size(), 1u);
    EXPECT_EQ(reader.Progress(table_id).done, 1);
    checked = true;
  });
  ASSERT_EQ(writer.CommitResult(table_id, second->point.task_id, "w2", 1,
                                testing::SampleStarts(3, rng), testing::kTimings),
            CommitOutcome::kCommitted);
  EXPECT_TRUE(checked);
  EXPECT_EQ(reader.StartsOf(table_id, second->point.task_id).size(), 3u);
  EXPECT_EQ(reader.Progress(table_id).done, 2);
  EXPECT_EQ(reader.LookupEntries(table_id).size(), 2u);
}

TEST(ReadOnlyTest, OpensAFileNoWriterHasOpen) {
  TempDir dir;
  const std::string path = dir.File("closed.db");
  std::int64_t table_id = 0;
  {
    Database writer(path);
    table_id = testing::MakeTable(writer, 3);
  }
  Database reader(path, kReadOnly);
  EXPECT_EQ(reader.Progress(table_id).total, 3);
  EXPECT_EQ(reader.FindTable("demo")->table_id, table_id);
  EXPECT_EQ(reader.GetScenario(testing::kScenarioHash)->content, testing::kScenarioContent);
}

std::string FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The daemon must serve a table built before the mating point columns existed: it reads the version-1
// file (no mating points) and neither migrates nor otherwise writes it.
TEST(ReadOnlyTest, ReadsAVersion1FileWithoutMigratingOrWritingIt) {
  TempDir dir;
  const std::string path = dir.File("v1.db");
  testing::MakeVersion1Database(path);
  ASSERT_FALSE(std::filesystem::exists(path + "-wal"));  // checkpointed on the last close
  const std::string before = FileBytes(path);
  ASSERT_FALSE(before.empty());
  {
    Database reader(path, kReadOnly);
    EXPECT_TRUE(testing::SameStarts(testing::Version1Starts(), reader.StartsOf(1, 0)));
    const auto best = reader.LookupEntries(1, LookupRule::kBestMargin);
    ASSERT_EQ(best.size(), 1u);
    EXPECT_EQ(best[0].start_index, 1);
    EXPECT_FALSE(best[0].mating_point);
    const auto first = reader.LookupEntries(1, LookupRule::kFirstFound);
    ASSERT_EQ(first.size(), 1u);
    EXPECT_EQ(first[0].start_index, 0);
    EXPECT_EQ(reader.Progress(1).done, 1);
    EXPECT_EQ(reader.FindTable("old")->table_id, 1);
    EXPECT_EQ(reader.IntegrityCheck(), "ok");
    EXPECT_TRUE(ThrowsWith<ReadOnlyError>([&] { reader.SetTableStatus(1, TableStatus::kComplete); },
                                          {"read-only", path}));
  }
  EXPECT_EQ(FileBytes(path), before);
  EXPECT_EQ(testing::RawDb(path, SQLITE_OPEN_READONLY).Int("PRAGMA user_version"), 1);
}

// A reader opened on a version-1 file while a coordinator migrates it and commits results with a
// mating point sees them from its next read on (the version is asked per read, not once at open).
TEST(ReadOnlyTest, AReaderOfAVersion1FileSeesTheMigrationOfAWriter) {
  TempDir dir;
  const std::string path = dir.File("v1-live.db");
  testing::MakeVersion1Database(path);
  Database reader(path, kReadOnly);
  EXPECT_FALSE(reader.LookupEntries(1)[0].mating_point);
  Database writer(path);
  const auto lease = writer.LeaseNextPending(1, "w2", 1e9, 10.0);
  ASSERT_TRUE(lease);
  std::vector<StartRow> rows = testing::Version1Starts();
  rows[0].mating_point = MatingPoint{0.25, -0.125};
  rows[1].mating_point = MatingPoint{0.5, 0.375};
  ASSERT_EQ(writer.CommitResult(1, lease->point.task_id, "w2", lease->attempt, rows, testing::kTimings),
            CommitOutcome::kCommitted);
  EXPECT_TRUE(testing::SameStarts(rows, reader.StartsOf(1, lease->point.task_id)));
  const auto entries = reader.LookupEntries(1);
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_FALSE(entries[0].mating_point);
  ASSERT_TRUE(entries[1].mating_point);
  EXPECT_EQ(*entries[1].mating_point, *rows[1].mating_point);
}

TEST(ReadOnlyTest, RefusesAMissingFileWithoutCreatingIt) {
  TempDir dir;
  const std::string path = dir.File("missing.db");
  EXPECT_TRUE(ThrowsWith<SqliteError>([&] { Database db(path, kReadOnly); },
                                      {path, "unable to open"}));
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(ReadOnlyTest, RefusesAnEmptyDatabase) {
  TempDir dir;
  const std::string path = dir.File("empty.db");
  { testing::RawDb raw(path); }
  EXPECT_TRUE(ThrowsWith<SchemaError>([&] { Database db(path, kReadOnly); }, {path, "empty"}));
}

}  // namespace
}  // namespace spingrasp::storage
