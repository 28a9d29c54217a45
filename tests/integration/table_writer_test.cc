// One writer per database, with real processes: while a coordinator runs, a second
// one on the same database exits 2 naming the first (its pid) and changes nothing; after the first is
// killed (-9) a restarted coordinator takes the lock and ADOPTS the task a live worker is still
// running: the lease keeps its worker and attempt and is renewed by the worker's heartbeats, where it
// used to be reset to pending and run again. The running task is made to last with the worker's
// `hang` test hook (it heartbeats, never returns). The lock is the database file's, not its name's:
// a coordinator given a hard link or a symlink to a database that another one writes is refused too.
#include <unistd.h>

#include <csignal>
#include <ctime>
#include <string>

#include <gtest/gtest.h>

#include "tests/integration/table_support.h"

namespace spingrasp::integration {
namespace {

class TableWriterTest : public TableTest {};

TEST_F(TableWriterTest, ASecondCoordinatorIsRefusedAndARestartAdoptsTheRunningTask) {
  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/writer.db";
  args.table = "writer";
  args.lease_s = 4.0;
  args.attempt_timeout_s = 3600.0;  // the hanging attempt must outlive the test, not time out
  args.exit_when_done = false;
  const GridPoint hanging{30, 0, 0, -4};  // task 0 of grids/tiny: the first leased
  AddWorker("writer-w1", {PoisonEnv(hanging, "hang")});
  coordinator = StartCoordinator(args, "writer_coordinator_1");
  const std::string& db = args.db;
  const std::string task0 = "SELECT count(*) FROM tasks WHERE task_id = 0 AND state = 'leased' AND attempts = 1 "
                            "AND worker = 'writer-w1'";
  ASSERT_TRUE(WaitUntil([&] { return QueryInt(db, task0) == 1; }, Seconds(60)));

  // A second coordinator: refused before it opens the database, naming the holder.
  auto second = StartCoordinator(args, "writer_coordinator_2");
  ASSERT_EQ(second->WaitExit(Seconds(60)), std::optional<int>(2)) << second->Log();
  EXPECT_NE(second->Log().find("is being written by another coordinator (pid " + std::to_string(coordinator->pid())),
            std::string::npos)
      << second->Log();
  EXPECT_EQ(QueryInt(db, task0), 1) << "the second coordinator touched the first one's lease";
  EXPECT_EQ(second->Log().find("resuming table"), std::string::npos) << second->Log();

  // kill -9 the first; the restarted one takes the lock and keeps the running task's lease.
  coordinator->Signal(SIGKILL);
  coordinator->WaitExit(Seconds(30));
  const double restarted_at = static_cast<double>(std::time(nullptr));
  coordinator = StartCoordinator(args, "writer_coordinator_3");
  ASSERT_TRUE(WaitUntil([&] { return ReadFile(coordinator->log_path()).find("resuming table") != std::string::npos; },
                        Seconds(60)))
      << coordinator->Log();
  EXPECT_NE(coordinator->Log().find("1 leased tasks kept for one lease"), std::string::npos) << coordinator->Log();
  // Renewed by the worker's heartbeats well past the lease the restart gave it: adopted.
  const std::string renewed = "SELECT count(*) FROM tasks WHERE task_id = 0 AND state = 'leased' AND lease_deadline > " +
                              std::to_string(restarted_at + 3 * args.lease_s);
  EXPECT_TRUE(WaitUntil([&] { return QueryInt(db, renewed) == 1; }, Seconds(60)));
  EXPECT_EQ(QueryInt(db, task0), 1) << "the running task was not adopted (same worker, same attempt)";
  EXPECT_EQ(QueryInt(db, "SELECT max(attempts) FROM tasks"), 1) << "some task ran twice";
  EXPECT_FALSE(coordinator->Exited()) << coordinator->Log();
}

TEST_F(TableWriterTest, AHardLinkOrASymlinkToTheDatabaseMeetsTheSameLock) {
  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/linked.db";
  args.table = "linked";
  args.exit_when_done = false;  // no workers: it serves until stopped, holding the lock
  coordinator = StartCoordinator(args, "linked_coordinator");
  ASSERT_TRUE(WaitUntil([&] { return QueryInt(args.db, "SELECT count(*) FROM tasks") == 4; }, Seconds(60)))
      << coordinator->Log();
  const std::string hard = TestEnv::Dir() + "/hard.db";
  const std::string soft = TestEnv::Dir() + "/soft.db";
  ASSERT_EQ(link(args.db.c_str(), hard.c_str()), 0);
  ASSERT_EQ(symlink(args.db.c_str(), soft.c_str()), 0);
  for (const std::string& other : {hard, soft}) {
    CoordinatorArgs second = args;
    second.db = other;
    second.table = "other";  // another table: the lock is per file, whatever is written in it
    auto refused = StartCoordinator(second, "refused_" + other.substr(other.rfind('/') + 1));
    ASSERT_EQ(refused->WaitExit(Seconds(60)), std::optional<int>(2)) << other << "\n" << refused->Log();
    EXPECT_NE(refused->Log().find("is being written by another coordinator (pid " + std::to_string(coordinator->pid())),
              std::string::npos)
        << refused->Log();
    EXPECT_FALSE(FileExists(other + "-wal")) << "the refused coordinator opened the database through " << other;
  }
  EXPECT_EQ(QueryInt(args.db, "SELECT count(*) FROM tables"), 1);
  coordinator->Signal(SIGTERM);
  EXPECT_EQ(coordinator->WaitExit(Seconds(60)), std::optional<int>(4)) << coordinator->Log();
}

}  // namespace
}  // namespace spingrasp::integration
