// SIGSTOP a worker in the middle of a task for longer than its lease, then SIGCONT: the task is
// re-dispatched and done by the other worker; the stopped worker's late result for its expired
// attempt is a duplicate: acknowledged as such, counted in tasks.duplicates, no second row.
#include <csignal>
#include <regex>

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
  Process& stopped = AddWorker("stop-w1");

  std::string task_id;
  ASSERT_TRUE(WaitUntil(
      [&] {
        const auto lines = LinesWith(stopped.Log(), "running table 1 task ");
        std::smatch m;
        if (lines.empty() || !std::regex_search(lines.front(), m, std::regex("task (\\d+) attempt 1"))) return false;
        task_id = m[1];
        return true;
      },
      Seconds(60)));
  stopped.Signal(SIGSTOP);
  ASSERT_EQ(QueryInt(args.db, "SELECT count(*) FROM starts WHERE task_id = " + task_id), 0)
      << "the worker finished before it was stopped; the test needs a longer task";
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
