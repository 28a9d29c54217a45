// A poison task (a grid point whose run always fails hard, through the worker's documented test
// hook SPINGRASP_TEST_POISON_TASK): after --max-attempts attempts it is failed with the reason, and
// every other task is done. Two ways to fail: the task throws (the worker survives and reports the
// error), and the task aborts the worker process (the coordinator sees the worker vanish; a
// supervisor, here the test, restarts workers as systemd would).
#include <sys/resource.h>
#include <sys/wait.h>

#include <csignal>

#include "tests/integration/table_support.h"

namespace spingrasp::integration {
namespace {

class TablePoisonTest : public ::testing::Test {
 protected:
  void TearDown() override {
    if (HasFailure()) {
      std::vector<const Process*> all = {coordinator.get()};
      for (const auto& w : workers) all.push_back(w.get());
      DumpLogs(all);
    }
  }
  std::unique_ptr<Process> coordinator;
  std::vector<std::unique_ptr<Process>> workers;
  void SetUp() override {
    // The aborting workers (children, which inherit this limit) leave no core files behind.
    const rlimit no_core{0, 0};
    setrlimit(RLIMIT_CORE, &no_core);
  }
};

TEST_F(TablePoisonTest, ThrowingTaskFailsAfterMaxAttemptsOthersDone) {
  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/poison_throw.db";
  args.table = "poison-throw";
  args.max_attempts = 3;
  const std::string poison = "SPINGRASP_TEST_POISON_TASK=30,0,45,4,throw";
  workers.push_back(StartWorker("throw-w1", {poison}));
  workers.push_back(StartWorker("throw-w2", {poison}));
  coordinator = StartCoordinator(args, "poison_throw_coordinator");
  // 1: every task is done or failed, and some failed.
  ASSERT_EQ(coordinator->WaitExit(Seconds(180)), std::optional<int>(1));
  for (auto& w : workers) {
    w->Signal(SIGTERM);
    EXPECT_EQ(w->WaitExit(Seconds(60)), std::optional<int>(0)) << "a throwing task must not take its worker down";
  }
  const std::string& db = args.db;
  const auto poisoned = Query(db, "SELECT state, attempts, error FROM tasks WHERE phi1_deg = 30 AND phi2_deg = 0 "
                                  "AND phi3_deg = 45 AND spin_deg_s = 4");
  ASSERT_EQ(poisoned.size(), 1u);
  EXPECT_EQ(poisoned[0][0], "failed");
  EXPECT_EQ(poisoned[0][1], "3");
  EXPECT_NE(poisoned[0][2].find("always fails"), std::string::npos) << poisoned[0][2];
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done'"), 3);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts"), 3 * args.starts);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts JOIN tasks USING (table_id, task_id) WHERE tasks.state = 'failed'"), 0);
}

TEST_F(TablePoisonTest, AbortingTaskFailsAfterMaxAttemptsOthersDone) {
  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/poison_abort.db";
  args.table = "poison-abort";
  args.max_attempts = 3;
  const std::string poison = "SPINGRASP_TEST_POISON_TASK=30,0,0,-4,abort";
  int started = 0;
  auto start_worker = [&] { workers.push_back(StartWorker("abort-w" + std::to_string(++started), {poison})); };
  start_worker();
  start_worker();
  coordinator = StartCoordinator(args, "poison_abort_coordinator");
  // Supervise: keep two workers alive until the coordinator is finished.
  const bool finished = WaitUntil(
      [&] {
        if (coordinator->Exited()) return true;
        int alive = 0;
        for (auto& w : workers) alive += w->Exited() ? 0 : 1;
        for (; alive < 2 && started < 12; ++alive) start_worker();
        return false;
      },
      Seconds(240));
  ASSERT_TRUE(finished);
  ASSERT_EQ(coordinator->WaitExit(Seconds(1)), std::optional<int>(1));
  int aborted = 0;
  for (auto& w : workers) {
    if (w->Exited()) {
      aborted += WIFSIGNALED(w->exit_status()) && WTERMSIG(w->exit_status()) == SIGABRT ? 1 : 0;
    } else {
      w->Signal(SIGTERM);
      EXPECT_EQ(w->WaitExit(Seconds(60)), std::optional<int>(0));
    }
  }
  EXPECT_EQ(aborted, 3) << "one crash per attempt of the poison task";
  const std::string& db = args.db;
  const auto poisoned = Query(db, "SELECT state, attempts, error FROM tasks WHERE phi1_deg = 30 AND phi2_deg = 0 "
                                  "AND phi3_deg = 0 AND spin_deg_s = -4");
  ASSERT_EQ(poisoned.size(), 1u);
  EXPECT_EQ(poisoned[0][0], "failed");
  EXPECT_EQ(poisoned[0][1], "3");
  EXPECT_NE(poisoned[0][2], "NULL");
  EXPECT_FALSE(poisoned[0][2].empty());
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done'"), 3);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts"), 3 * args.starts);
}

}  // namespace
}  // namespace spingrasp::integration
