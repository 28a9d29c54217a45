// SIGSTOP a worker in the middle of a task for longer than its lease, then SIGCONT: the task is
// re-dispatched and done by the other worker; the stopped worker's late result for its expired
// attempt is a duplicate: acknowledged as such, counted in tasks.duplicates, no second row. The
// stopped worker is held (the hold hook) after its search and before it sends the result, so it is
// stopped inside its task whatever the machine's speed.
#include <csignal>

#include "tests/integration/table_support.h"

namespace spingrasp::integration {
namespace {

class TableSigstopTest : public TableTest {};

TEST_F(TableSigstopTest, LateResultOfExpiredLeaseIsDroppedAndCounted) {
  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/sigstop.db";
  args.starts = 3;
  args.max_iterations = 15;
  args.lease_s = 3.0;
  args.exit_when_done = false;  // it must still be there when the late result arrives
  coordinator = StartCoordinator(args, "sigstop_coordinator");
  const HoldGate gate(TestEnv::Dir() + "/sigstop-hold");
  Process& stopped = AddWorker("stop-w1", {gate.Env()});

  const std::optional<std::string> held = gate.WaitHeld(Seconds(120), "stop-w1");
  ASSERT_TRUE(held) << "stop-w1 never held an attempt";
  const std::string task_id = HoldGate::TaskOf(*held);
  ASSERT_EQ(*held, "stop-w1." + task_id + ".1");
  stopped.Signal(SIGSTOP);
  ASSERT_EQ(QueryInt(args.db, "SELECT count(*) FROM starts WHERE task_id = " + task_id), 0)
      << "a held attempt's result was committed";
  gate.Open();  // stop-w1 sends its result when it runs again; stop-w2 is never held
  AddWorker("stop-w2");

  // Past the lease, the task goes to the other worker and is committed from a later attempt.
  ASSERT_TRUE(WaitUntil(
      [&] {
        return QueryInt(args.db, "SELECT count(*) FROM tasks WHERE task_id = " + task_id +
                                     " AND state = 'done' AND result_attempt >= 2") == 1;
      },
      Seconds(120)));
  stopped.Signal(SIGCONT);

  // The stopped worker finishes its attempt 1 and sends it: a duplicate.
  ASSERT_TRUE(WaitUntil(
      [&] { return !LinesWith(stopped.Log(), "ack duplicate table=1 task=" + task_id + " attempt=1").empty(); },
      Seconds(120)));
  const std::string& db = args.db;
  EXPECT_EQ(QueryInt(db, "SELECT duplicates FROM tasks WHERE task_id = " + task_id), 1);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts WHERE task_id = " + task_id), args.starts);
  EXPECT_FALSE(LinesWith(coordinator->Log(), "duplicate: result table 1 task " + task_id + " attempt 1 from 'stop-w1'").empty());

  ASSERT_TRUE(WaitUntil([&] { return QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done'") == 4; },
                        Seconds(120)));
  coordinator->Signal(SIGTERM);
  EXPECT_EQ(coordinator->WaitExit(Seconds(30)), std::optional<int>(0)) << "complete table, clean stop";
  ExpectWorkersStopCleanly();
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts"), 4 * args.starts);
  EXPECT_EQ(Query(db, "PRAGMA integrity_check"), (std::vector<std::vector<std::string>>{{"ok"}}));
}

}  // namespace
}  // namespace spingrasp::integration
