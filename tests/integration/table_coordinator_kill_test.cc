// kill -9 the coordinator in the middle of a run and start it again on the same database: every
// result a worker saw acknowledged is still there, PRAGMA integrity_check is ok, and the restarted
// coordinator resumes (leased tasks back to pending, re-sent results taken) and completes the table.
// And kill -9 the coordinator and the worker running a task together: the attempt lost with them is
// not counted against --max-attempts (docs/table-service.md "Restarts"), so with one attempt allowed
// the task is still run to its result after the restart instead of failing. The workers are held
// (the hold hook) before they send a result, so that the kills fall inside a task on any machine.
#include <csignal>
#include <regex>
#include <set>

#include "tests/integration/table_support.h"

namespace spingrasp::integration {
namespace {

using Acked = std::set<std::pair<std::string, std::string>>;  // (task_id, attempt)

// Every "ack committed" a worker logged.
Acked AckedIn(const std::string& log) {
  Acked acked;
  const std::regex line("ack committed table=1 task=(\\d+) attempt=(\\d+)");
  for (const std::string& l : LinesWith(log, "ack committed")) {
    std::smatch m;
    if (std::regex_search(l, m, line)) acked.emplace(m[1], m[2]);
  }
  return acked;
}

class TableCoordinatorKillTest : public ::testing::Test {
 protected:
  void TearDown() override {
    if (HasFailure()) DumpLogs({first.get(), second.get(), w1.get(), w2.get()});
  }
  std::unique_ptr<Process> first, second, w1, w2;
};

TEST_F(TableCoordinatorKillTest, RestartResumesWithoutLosingAcknowledgedResults) {
  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/coordinator_kill.db";
  args.starts = 3;
  args.max_iterations = 10;
  args.lease_s = 4.0;
  const HoldGate gate(TestEnv::Dir() + "/coordinator-kill-hold");
  w1 = StartWorker("ck-w1", {gate.Env()});
  w2 = StartWorker("ck-w2", {gate.Env()});
  first = StartCoordinator(args, "coordinator_kill_first");

  // Kill it once one result is committed and acknowledged and another task is held by a worker.
  const std::optional<std::string> released = gate.WaitHeld(Seconds(120));
  ASSERT_TRUE(released) << "no worker held an attempt";
  gate.Release(*released);
  const std::string released_worker = HoldGate::WorkerOf(*released);
  Process& committer = released_worker == "ck-w1" ? *w1 : *w2;
  ASSERT_TRUE(WaitUntil(
      [&] {
        return !LinesWith(committer.Log(), "ack committed table=1 task=" + HoldGate::TaskOf(*released)).empty() &&
               !gate.Held().empty();
      },
      Seconds(120)));
  ASSERT_GE(QueryInt(args.db, "SELECT count(*) FROM tasks WHERE state = 'leased'"), 1)
      << "a task held by a worker is leased";
  first->Signal(SIGKILL);
  ASSERT_TRUE(WaitUntil([&] { return first->Exited(); }, Seconds(10)));

  Acked acked = AckedIn(w1->Log());
  for (const auto& a : AckedIn(w2->Log())) acked.insert(a);
  EXPECT_EQ(Query(args.db, "PRAGMA integrity_check"), (std::vector<std::vector<std::string>>{{"ok"}}));
  for (const auto& [task, attempt] : acked) {
    EXPECT_EQ(QueryInt(args.db, "SELECT count(*) FROM tasks WHERE task_id = " + task +
                                    " AND state = 'done' AND result_attempt = " + attempt),
              1)
        << "acknowledged result of task " << task << " attempt " << attempt << " is not in the database";
    EXPECT_EQ(QueryInt(args.db, "SELECT count(*) FROM starts WHERE task_id = " + task), args.starts);
  }
  const long long done_before = QueryInt(args.db, "SELECT count(*) FROM tasks WHERE state = 'done'");
  EXPECT_GE(done_before, static_cast<long long>(acked.size()));

  gate.Open();
  second = StartCoordinator(args, "coordinator_kill_second");
  ASSERT_EQ(second->WaitExit(Seconds(180)), std::optional<int>(0));
  EXPECT_FALSE(LinesWith(second->Log(), "resuming table 'test'").empty());
  ExpectCleanStop({w1.get(), w2.get()});

  const std::string& db = args.db;
  EXPECT_EQ(Query(db, "PRAGMA integrity_check"), (std::vector<std::vector<std::string>>{{"ok"}}));
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done'"), 4);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts"), 4 * args.starts);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tables"), 1) << "the restart must resume, not create a table";
  // Results acknowledged before the kill were not replaced by a later attempt.
  for (const auto& [task, attempt] : acked) {
    EXPECT_EQ(QueryInt(db, "SELECT result_attempt FROM tasks WHERE task_id = " + task), std::stoll(attempt));
  }
}

TEST_F(TableCoordinatorKillTest, AnAttemptLostWithTheCoordinatorIsNotCounted) {
  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/coordinator_and_worker_kill.db";
  args.table = "together";
  args.max_attempts = 1;  // a counted loss fails the task at once
  args.starts = 3;
  args.lease_s = 4.0;
  const HoldGate gate(TestEnv::Dir() + "/together-hold");
  w1 = StartWorker("ckt-w1", {gate.Env()});
  first = StartCoordinator(args, "together_first");
  const std::optional<std::string> held = gate.WaitHeld(Seconds(120), "ckt-w1");
  ASSERT_TRUE(held) << "ckt-w1 never held an attempt";
  const long long task = std::stoll(HoldGate::TaskOf(*held));
  // The coordinator first, so that it cannot see the worker go (that loss would be counted).
  first->Signal(SIGKILL);
  w1->Signal(SIGKILL);
  ASSERT_TRUE(WaitUntil([&] { return first->Exited() && w1->Exited(); }, Seconds(10)));
  const std::string where = " WHERE task_id = " + std::to_string(task);
  ASSERT_EQ(Query(args.db, "SELECT state, attempts FROM tasks" + where),
            (std::vector<std::vector<std::string>>{{"leased", "1"}}));

  w2 = StartWorker("ckt-w2");
  second = StartCoordinator(args, "together_second");
  ASSERT_EQ(second->WaitExit(Seconds(180)), std::optional<int>(0)) << "the table did not complete without failures";
  ExpectCleanStop({w2.get()});

  const std::string& db = args.db;
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done'"), 4);
  // The lost attempt 1 kept its number; attempt 2 ran the task.
  EXPECT_EQ(Query(db, "SELECT state, attempts, result_attempt, worker FROM tasks" + where),
            (std::vector<std::vector<std::string>>{{"done", "2", "2", "ckt-w2"}}));
  EXPECT_FALSE(LinesWith(second->Log(), "task " + std::to_string(task) +
                                            " attempt 1 of ckt-w1 was lost with the previous coordinator")
                   .empty());
  ASSERT_NO_FATAL_FAILURE(ExpectOneRowPerStart(db, 4, args.starts));
  EXPECT_EQ(Query(db, "PRAGMA integrity_check"), (std::vector<std::vector<std::string>>{{"ok"}}));
}

}  // namespace
}  // namespace spingrasp::integration
