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

class TablePoisonTest : public TableTest {
 protected:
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
  const GridPoint point{30, 0, 45, 4};
  AddWorker("throw-w1", {PoisonEnv(point, "throw")});
  AddWorker("throw-w2", {PoisonEnv(point, "throw")});
  coordinator = StartCoordinator(args, "poison_throw_coordinator");
  // 1: every task is done or failed, and some failed.
  ASSERT_EQ(coordinator->WaitExit(Seconds(180)), std::optional<int>(1));
  ExpectWorkersStopCleanly("a throwing task must not take its worker down");
  const std::string& db = args.db;
  const auto poisoned = ExpectOnlyTaskFailed(db, point, 3, 4, args.starts);
  ASSERT_TRUE(poisoned);
  EXPECT_NE(poisoned->error.find("always fails"), std::string::npos) << poisoned->error;
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts JOIN tasks USING (table_id, task_id) WHERE tasks.state = 'failed'"), 0);
}

TEST_F(TablePoisonTest, AbortingTaskFailsAfterMaxAttemptsOthersDone) {
  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/poison_abort.db";
  args.table = "poison-abort";
  args.max_attempts = 3;
  const GridPoint point{30, 0, 0, -4};
  int started = 0;
  auto start_worker = [&] { AddWorker("abort-w" + std::to_string(++started), {PoisonEnv(point, "abort")}); };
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
  const auto poisoned = ExpectOnlyTaskFailed(args.db, point, 3, 4, args.starts);
  ASSERT_TRUE(poisoned);
  EXPECT_NE(poisoned->error, "NULL");
  EXPECT_FALSE(poisoned->error.empty());
}

}  // namespace
}  // namespace spingrasp::integration
