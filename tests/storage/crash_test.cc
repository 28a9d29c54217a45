// Crash safety: a child process that dies inside a write transaction (_exit or SIGKILL, no cleanup)
// leaves no partial rows, the file passes integrity_check, and the work can be redone. A child that
// dies right after COMMIT keeps its result (synchronous=FULL).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "storage/database.h"
#include "test_support.h"

namespace spingrasp::storage {
namespace {

constexpr int kCrashedAtPoint = 42;
constexpr int kReturned = 43;
constexpr int kThrew = 44;

// Runs body in a forked child that ends with _exit (never returns into the test runner) and returns
// its wait status. The parent must hold no connection to the file: sqlite connections must not
// cross fork().
int RunChild(const std::function<void()>& body) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) ADD_FAILURE() << "fork failed";
  if (pid == 0) {
    try {
      body();
    } catch (...) {
      _exit(kThrew);
    }
    _exit(kReturned);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

// In the child: dies at the count-th time the database reaches point.
void DieAt(Database& db, std::string_view point, int count, bool sigkill = false) {
  db.SetCrashPointForTesting([point, count, sigkill, seen = 0](std::string_view at) mutable {
    if (at == point && ++seen == count) {
      if (sigkill) raise(SIGKILL);
      _exit(kCrashedAtPoint);
    }
  });
}

class CrashTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Database db(path_);
    table_id_ = testing::MakeTable(db, 2, kStarts);
    ASSERT_TRUE(db.LeaseNextPending(table_id_, "w1", 1e9, 100.0));
  }  // Closed before any fork.

  // The child's result for task 0; the same rows every call (seeded).
  static std::vector<StartRow> Result() {
    std::mt19937_64 rng(5);
    return testing::SampleStarts(kStarts, rng);
  }

  void ExpectNoTraceOfTheCommit() {
    Database db(path_);
    EXPECT_EQ(db.IntegrityCheck(), "ok");
    EXPECT_TRUE(db.StartsOf(table_id_, 0).empty());
    const auto task = db.Task(table_id_, 0);
    EXPECT_EQ(task->state, TaskState::kLeased);
    EXPECT_EQ(task->duplicates, 0);
    EXPECT_EQ(db.Progress(table_id_).done, 0);
    testing::RawDb raw(path_);
    EXPECT_EQ(raw.Int("SELECT count(*) FROM starts"), 0);
    // The worker re-sends; now it is stored, once.
    EXPECT_EQ(db.CommitResult(table_id_, 0, "w1", 1, Result(), testing::kTimings),
              CommitOutcome::kCommitted);
    EXPECT_TRUE(testing::SameStarts(Result(), db.StartsOf(table_id_, 0)));
  }

  static constexpr int kStarts = 4;
  testing::TempDir dir_;
  const std::string path_ = dir_.File("crash.db");
  std::int64_t table_id_ = 0;
};

TEST_F(CrashTest, ExitAfterSomeStartRowsLeavesNoPartialRows) {
  const int status = RunChild([&] {
    Database db(path_);
    DieAt(db, "CommitResult/after-start", 2);
    db.CommitResult(table_id_, 0, "w1", 1, Result(), testing::kTimings);
  });
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), kCrashedAtPoint);
  ExpectNoTraceOfTheCommit();
}

TEST_F(CrashTest, SigkillJustBeforeCommitLeavesNoPartialRows) {
  const int status = RunChild([&] {
    Database db(path_);
    DieAt(db, "CommitResult/before-commit", 1, /*sigkill=*/true);
    db.CommitResult(table_id_, 0, "w1", 1, Result(), testing::kTimings);
  });
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_EQ(WTERMSIG(status), SIGKILL);
  ExpectNoTraceOfTheCommit();
}

TEST_F(CrashTest, ExitRightAfterCommitKeepsTheResult) {
  const int status = RunChild([&] {
    Database db(path_);
    if (db.CommitResult(table_id_, 0, "w1", 1, Result(), testing::kTimings) ==
        CommitOutcome::kCommitted) {
      _exit(kCrashedAtPoint);  // Acknowledged, then gone without closing the connection.
    }
  });
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), kCrashedAtPoint);
  Database db(path_);
  EXPECT_EQ(db.IntegrityCheck(), "ok");
  EXPECT_EQ(db.Task(table_id_, 0)->state, TaskState::kDone);
  EXPECT_TRUE(testing::SameStarts(Result(), db.StartsOf(table_id_, 0)));
  EXPECT_EQ(db.CommitResult(table_id_, 0, "w1", 1, Result(), testing::kTimings),
            CommitOutcome::kDuplicate);
}

TEST_F(CrashTest, ExitInsideCreateTableLeavesNoTable) {
  const int status = RunChild([&] {
    Database db(path_);
    DieAt(db, "CreateTable/before-commit", 1);
    db.CreateTable(testing::SampleSpec("second"), testing::SamplePoints(5));
  });
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), kCrashedAtPoint);
  Database db(path_);
  EXPECT_EQ(db.IntegrityCheck(), "ok");
  EXPECT_FALSE(db.FindTable("second"));
  const std::int64_t second = db.CreateTable(testing::SampleSpec("second"), testing::SamplePoints(5));
  EXPECT_EQ(db.Progress(second).pending, 5);
}

}  // namespace
}  // namespace spingrasp::storage
