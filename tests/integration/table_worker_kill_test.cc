// kill -9 a worker in the middle of a task: the coordinator notices (lease expiry or lost DDS
// liveliness), hands the task to another worker, and the task is stored exactly once, by a later
// attempt. The victim is held (the hold hook) after its search and before it sends the result, so
// the kill falls inside its task whatever the machine's speed. A clean stop (SIGTERM) in the middle
// of a task is not a failure: the task goes back to pending without spending an attempt.
#include <csignal>

#include "tests/integration/table_support.h"

namespace spingrasp::integration {
namespace {

class TableWorkerKillTest : public TableTest {};

TEST_F(TableWorkerKillTest, KilledWorkersTaskCompletesOnAnotherExactlyOnce) {
  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/worker_kill.db";
  args.starts = 3;
  args.max_iterations = 15;
  args.lease_s = 4.0;
  coordinator = StartCoordinator(args, "worker_kill_coordinator");
  const HoldGate gate(TestEnv::Dir() + "/worker-kill-hold");
  Process& victim = AddWorker("kill-victim", {gate.Env()});

  // The victim takes the first task; kill it while the task is leased to it and not done.
  const std::optional<std::string> held = gate.WaitHeld(Seconds(120), "kill-victim");
  ASSERT_TRUE(held) << "the victim never held an attempt";
  const std::string task_id = HoldGate::TaskOf(*held);
  ASSERT_EQ(*held, "kill-victim." + task_id + ".1");
  ASSERT_EQ(QueryInt(args.db, "SELECT count(*) FROM tasks WHERE task_id = " + task_id +
                                  " AND state = 'leased' AND worker = 'kill-victim'"),
            1);
  victim.Signal(SIGKILL);
  ASSERT_TRUE(WaitUntil([&] { return victim.Exited(); }, Seconds(10)));
  ASSERT_EQ(QueryInt(args.db, "SELECT count(*) FROM starts WHERE task_id = " + task_id), 0)
      << "a held attempt's result was committed";

  Process& survivor = AddWorker("kill-survivor");
  ASSERT_EQ(coordinator->WaitExit(Seconds(180)), std::optional<int>(0));
  ExpectCleanStop({&survivor});

  const std::string& db = args.db;
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done'"), 4);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts"), 4 * args.starts);
  // The killed task: one set of rows, committed by a later attempt of another worker.
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts WHERE task_id = " + task_id), args.starts);
  EXPECT_GE(QueryInt(db, "SELECT attempts FROM tasks WHERE task_id = " + task_id), 2);
  EXPECT_GE(QueryInt(db, "SELECT result_attempt FROM tasks WHERE task_id = " + task_id), 2);
  EXPECT_EQ(Query(db, "SELECT worker FROM tasks WHERE task_id = " + task_id),
            (std::vector<std::vector<std::string>>{{"kill-survivor"}}));
  // The coordinator said why the task went back to pending.
  const std::string log = coordinator->Log();
  const bool lost = !LinesWith(log, "worker 'kill-victim' lost").empty();
  const bool expired = !LinesWith(log, "task " + task_id + " (attempt 1 of kill-victim) requeued").empty();
  EXPECT_TRUE(lost || expired);
  EXPECT_EQ(Query(db, "PRAGMA integrity_check"), (std::vector<std::vector<std::string>>{{"ok"}}));
}

TEST_F(TableWorkerKillTest, ACleanStopGivesTheTaskBackWithoutSpendingAnAttempt) {
  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/clean_stop.db";
  args.max_attempts = 1;  // one counted attempt: a stop that spent it would fail the task
  coordinator = StartCoordinator(args, "clean_stop_coordinator");
  const HoldGate gate(TestEnv::Dir() + "/clean-stop-hold");
  // Held before its search: the stop cancels the search, so the victim sends no result.
  Process& victim = AddWorker("stop-victim", {gate.Env(), "SPINGRASP_TEST_HOLD_AT=before-search"});
  const std::optional<std::string> held = gate.WaitHeld(Seconds(120), "stop-victim");
  ASSERT_TRUE(held) << "the victim never held an attempt";
  const std::string task_id = HoldGate::TaskOf(*held);
  ExpectCleanStop({&victim}, "SIGTERM while holding " + *held);
  EXPECT_NE(victim.Log().find("the coordinator will requeue it"), std::string::npos) << victim.Log();
  const std::string given_back = "SELECT count(*) FROM tasks WHERE task_id = " + task_id +
                                 " AND state = 'pending' AND attempts = 1 AND error IS NULL";
  ASSERT_TRUE(WaitUntil([&] { return QueryInt(args.db, given_back) == 1; }, Seconds(60))) << coordinator->Log();
  EXPECT_FALSE(LinesWith(coordinator->Log(), "given back, not counted").empty()) << coordinator->Log();

  Process& survivor = AddWorker("stop-survivor");
  ASSERT_EQ(coordinator->WaitExit(Seconds(180)), std::optional<int>(0)) << "a task failed";
  ExpectCleanStop({&survivor});
  EXPECT_EQ(QueryInt(args.db, "SELECT count(*) FROM tasks WHERE state = 'done'"), 4);
  EXPECT_EQ(Query(args.db, "SELECT attempts, result_attempt, worker FROM tasks WHERE task_id = " + task_id),
            (std::vector<std::vector<std::string>>{{"2", "2", "stop-survivor"}}));
}

}  // namespace
}  // namespace spingrasp::integration
