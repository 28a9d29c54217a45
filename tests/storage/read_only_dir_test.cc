// Read-only use of a database, on real files: a reader that cannot write the
// database's folder (a process running as `nobody` here, the folder root's with mode 0555) opens a
// WAL database with no writer (no -wal file) immutable and reads it; with a writer running it reads
// the normal way and sees the writer's last commit; an immutable reader whose file later gets a writer
// reopens and sees the new rows. And a stored row that does not decode is skipped and named, not fatal.
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <functional>
#include <optional>
#include <random>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "storage/database.h"
#include "test_support.h"
#include "tests/support/unprivileged_user.h"

namespace spingrasp::storage {
namespace {

using testing::RawDb;
using testing::TempDir;

// Runs `check` in a child process that cannot write the folder: as user nobody when this process
// is root (root writes any folder), else as this user. Returns the child's text (its stdout) and exit code.
int RunAsReader(const std::function<std::string()>& check, std::string* text) {
  const std::optional<spingrasp::testing::UserIds> reader = spingrasp::testing::UnprivilegedUser();
  if (!reader) return -1;
  int fd[2];
  if (pipe(fd) != 0) return -1;
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    if (!spingrasp::testing::BecomeUser(*reader)) _exit(90);
    int code = 0;
    std::string out;
    try {
      out = check();
    } catch (const std::exception& e) {
      out = std::string("exception: ") + e.what();
      code = 1;
    }
    (void)!write(fd[1], out.data(), out.size());
    close(fd[1]);
    _exit(code);
  }
  close(fd[1]);
  text->clear();
  char buffer[4096];
  for (ssize_t n; (n = read(fd[0], buffer, sizeof buffer)) > 0;) text->append(buffer, static_cast<std::size_t>(n));
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string Describe(Database& db) {
  const auto tables = db.ListTables();
  std::string out = std::string(db.immutable() ? "immutable" : "normal") + " tables=" + std::to_string(tables.size());
  if (!tables.empty()) out += " pending=" + std::to_string(db.Progress(tables[0].table_id).pending);
  return out;
}

class ReadOnlyFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = dir_.File("ro");
    ASSERT_EQ(chmod(folder_.substr(0, folder_.rfind('/')).c_str(), 0755), 0);  // mkdtemp's 0700: let nobody in
    ASSERT_EQ(mkdir(folder_.c_str(), 0755), 0);
    path_ = folder_ + "/t.db";
    {
      Database writer(path_);
      testing::MakeTable(writer, 3);
    }  // closed: SQLite removes the -wal and -shm files
    ASSERT_EQ(chmod(path_.c_str(), 0644), 0);
    ASSERT_EQ(chmod(folder_.c_str(), 0555), 0);
  }
  void TearDown() override { chmod(folder_.c_str(), 0755); }

  TempDir dir_;
  std::string folder_, path_;
};

TEST_F(ReadOnlyFolder, AReaderThatCannotWriteTheFolderOpensImmutable) {
  struct stat st {};
  ASSERT_NE(stat((path_ + "-wal").c_str(), &st), 0) << "the writer left a -wal file";
  std::string text;
  const int code = RunAsReader(
      [&] {
        DatabaseOptions options;
        options.mode = OpenMode::kReadOnly;
        Database reader(path_, options);
        return Describe(reader) + " integrity=" + reader.IntegrityCheck();
      },
      &text);
  EXPECT_EQ(code, 0) << text;
  EXPECT_EQ(text, "immutable tables=1 pending=3 integrity=ok");
  // Nothing was created in the folder.
  EXPECT_NE(stat((path_ + "-shm").c_str(), &st), 0);
  EXPECT_NE(stat((path_ + "-wal").c_str(), &st), 0);
}

TEST_F(ReadOnlyFolder, WithAWriterRunningTheReaderReadsTheWalNormally) {
  Database writer(path_);  // root: may write the folder; keeps -wal and -shm while open
  const auto table = writer.ListTables().at(0).table_id;
  ASSERT_TRUE(writer.LeaseNextPending(table, "w1", 2e9, 1e9));
  ASSERT_EQ(chmod((path_ + "-shm").c_str(), 0644), 0);
  std::string text;
  const int code = RunAsReader(
      [&] {
        DatabaseOptions options;
        options.mode = OpenMode::kReadOnly;
        Database reader(path_, options);
        return Describe(reader);
      },
      &text);
  EXPECT_EQ(code, 0) << text;
  EXPECT_EQ(text, "normal tables=1 pending=2");  // the lease is in the WAL, not yet in the main file
}

TEST_F(ReadOnlyFolder, AnImmutableReaderReopensOnceAWriterStarts) {
  int ready[2], go[2];
  ASSERT_EQ(pipe(ready), 0);
  ASSERT_EQ(pipe(go), 0);
  std::string text;
  int code = -1;
  // The reader (a child) opens immutable and says so; the writer (this process, root) then starts
  // and commits a lease; the reader reads again.
  std::thread writer([&] {
    char byte;
    if (read(ready[0], &byte, 1) != 1) return;
    Database db(path_);
    ASSERT_TRUE(db.LeaseNextPending(db.ListTables().at(0).table_id, "w1", 2e9, 1e9));
    chmod((path_ + "-shm").c_str(), 0644);
    (void)!write(go[1], "g", 1);
    if (read(ready[0], &byte, 1) != 1) return;  // held open until the reader has read
  });
  code = RunAsReader(
      [&] {
        DatabaseOptions options;
        options.mode = OpenMode::kReadOnly;
        Database reader(path_, options);
        const std::string before = Describe(reader);
        (void)!write(ready[1], "r", 1);
        char byte;
        if (read(go[0], &byte, 1) != 1) return std::string("no signal from the writer");
        const std::string after = Describe(reader);
        (void)!write(ready[1], "d", 1);
        return before + " | " + after;
      },
      &text);
  if (code != 0) (void)!write(ready[1], "xx", 2);
  writer.join();
  for (int f : {ready[0], ready[1], go[0], go[1]}) close(f);
  EXPECT_EQ(code, 0) << text;
  EXPECT_EQ(text, "immutable tables=1 pending=3 | normal tables=1 pending=2");
}

TEST(LookupRows, ARowThatDoesNotDecodeIsSkippedAndNamed) {
  TempDir dir;
  const std::string path = dir.File("bad-rows.db");
  Database db(path);
  const std::int64_t table_id = testing::MakeTable(db, 3);
  std::mt19937_64 rng(3);
  for (int task = 0; task < 3; ++task) {
    const auto lease = db.LeaseNextPending(table_id, "w1", 2e9, 1e9);
    ASSERT_TRUE(lease);
    db.CommitResult(table_id, lease->point.task_id, "w1", lease->attempt, testing::SampleStarts(3, rng), testing::kTimings);
  }
  ASSERT_EQ(db.LookupEntries(table_id).size(), 3u);
  {
    RawDb raw(path);
    raw.Exec("UPDATE starts SET p1 = '[1, \"x\"]' WHERE table_id = " + std::to_string(table_id) + " AND task_id = 0");
    raw.Exec("UPDATE starts SET p3 = '[\"x\"]' WHERE table_id = " + std::to_string(table_id) + " AND task_id = 2");
  }
  std::vector<std::string> skipped;
  DatabaseOptions options;
  options.mode = OpenMode::kReadOnly;
  Database reader(path, options);
  const std::vector<LookupEntry> entries = reader.LookupEntries(table_id, LookupRule::kBestMargin, &skipped);
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].key.task_id, 1);
  ASSERT_EQ(skipped.size(), 2u);
  EXPECT_EQ(skipped[0].rfind("task 0 start ", 0), 0u) << skipped[0];
  EXPECT_NE(skipped[0].find("p1"), std::string::npos) << skipped[0];
  EXPECT_EQ(skipped[1].rfind("task 2 start ", 0), 0u) << skipped[1];
  EXPECT_NE(skipped[1].find("p3"), std::string::npos) << skipped[1];
  // Without the out-parameter the rows are skipped all the same.
  EXPECT_EQ(reader.LookupEntries(table_id, LookupRule::kFirstFound).size(), 1u);
}

}  // namespace
}  // namespace spingrasp::storage
