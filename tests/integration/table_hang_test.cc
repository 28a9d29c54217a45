// A task that never ends (docs/reliability.md): the attempt deadline stops it and the worker
// stays usable. The grid point is made to hang by the worker's test hook
// SPINGRASP_TEST_POISON_TASK=...,hang (the attempt sleeps for ever and ignores the cancel flag, like
// a solver stuck in a loop, while the worker keeps heartbeating). Real coordinator and worker
// processes, DDS on loopback and a SQLite file; plus the deadline's bookkeeping on the Dispatcher
// (a late result of a timed-out attempt, the stored reason) and the option's bad values.
#include <cmath>
#include <csignal>

#include "coordinator/dispatcher.h"
#include "protocol/assignment_codec.h"
#include "protocol/solver_options.h"
#include "tests/coordinator/dispatch_support.h"
#include "tests/integration/table_support.h"

namespace spingrasp::integration {
namespace {

class TableHangTest : public TableTest {};

size_t Count(const std::string& text, const std::string& needle) { return LinesWith(text, needle).size(); }

// Lines that name task 1 and contain `needle`: the hanging task's own events, so that a normal task
// that once ran past the deadline on a loaded machine (and was retried) does not change the counts.
size_t CountForTask1(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (const std::string& line : LinesWith(text, needle))
    if (line.find("task 1 ") != std::string::npos) ++n;
  return n;
}

TEST_F(TableHangTest, HangingTaskTimesOutAfterMaxAttemptsAndTheSameWorkerDoesTheRest) {
  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/hang.db";
  args.table = "hang";
  args.max_attempts = 3;
  // A normal task of this table (2 starts, 5 iterations) takes about a second; 10 s leaves room
  // for a loaded machine, and the hanging one needs 3 x (10 s + the worker's 5 s grace).
  args.attempt_timeout_s = 10.0;
  // Task 1 of grids/tiny (task ids: phi3 outer, spin inner). Task 0 runs before it, tasks 2 and
  // 3 only after it failed (the lowest pending task is leased first, and a requeued task 1 is the
  // lowest), so they are run by the worker's re-executed self.
  const GridPoint point{30, 0, 0, 4};
  Process& worker = AddWorker("hang-w1", {PoisonEnv(point, "hang")});
  const pid_t pid = worker.pid();
  coordinator = StartCoordinator(args, "hang_coordinator");
  // 1: every task is done or failed, and some failed.
  ASSERT_EQ(coordinator->WaitExit(Seconds(200)), std::optional<int>(1));
  ASSERT_FALSE(worker.Exited()) << "the worker must survive its stuck attempts";
  EXPECT_EQ(worker.pid(), pid);

  const std::string& db = args.db;
  const auto hung = ExpectOnlyTaskFailed(db, point, 3, 4, args.starts);
  ASSERT_TRUE(hung);
  EXPECT_EQ(hung->task_id, "1");
  EXPECT_NE(hung->error.find("timed out"), std::string::npos) << hung->error;
  EXPECT_NE(hung->error.find("no result after 3 attempts"), std::string::npos) << hung->error;
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts WHERE task_id = 1"), 0);

  // Every other task done by this worker, exactly one row per start, task 1 never stored twice.
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done' AND worker = 'hang-w1'"), 3);
  ASSERT_NO_FATAL_FAILURE(ExpectOneRowPerStart(db, 3, args.starts));
  EXPECT_EQ(QueryInt(db, "SELECT duplicates FROM tasks WHERE task_id = 1"), 0);

  // One abandoned attempt and one re-execution per attempt of task 1; tasks 2 and 3 finished by
  // the process after its last re-execution.
  const std::string log = worker.Log();
  EXPECT_EQ(CountForTask1(log, "ran past its deadline of 10.0 s: abandoned"), 3u);
  EXPECT_EQ(CountForTask1(log, "is stuck: re-executing"), 3u);
  const size_t last_restart = log.find("re-executed after a stuck attempt (restart 3,");
  ASSERT_NE(last_restart, std::string::npos);
  for (const char* task : {"finished table 1 task 2 attempt 1", "finished table 1 task 3 attempt 1"}) {
    const size_t at = log.find(task);
    ASSERT_NE(at, std::string::npos) << task;
    EXPECT_GT(at, last_restart) << task;
  }
  // The coordinator counted each attempt at its deadline, though the worker kept heartbeating.
  const std::string coordinator_log = coordinator->Log();
  EXPECT_EQ(Count(coordinator_log, "task 1 timed out: attempt"), 3u);
  EXPECT_EQ(CountForTask1(coordinator_log, "counted as failed, task requeued"), 2u);
  EXPECT_EQ(CountForTask1(coordinator_log, "FAILED: attempt limit reached"), 1u);

  ExpectWorkersStopCleanly("the re-executed worker stops cleanly");
  EXPECT_EQ(Query(db, "PRAGMA integrity_check"), (std::vector<std::vector<std::string>>{{"ok"}}));
}

// The same bookkeeping on the Dispatcher, without processes: the deadline counts an attempt even
// while its worker heartbeats, a late result of a timed-out attempt is a duplicate once another
// attempt was committed, and the last attempt's timeout is the stored reason.
class DeadlineDispatchTest : public ::testing::Test {
 protected:
  static constexpr char kHash[] = "feedc0de";
  static constexpr char kBuild[] = "build-deadline";
  static constexpr int kStarts = 2;

  DeadlineDispatchTest() : db(":memory:") {
    coordinator::DispatchOptions options;
    options.max_attempts = 2;
    options.lease_s = 10.0;
    options.attempt_timeout_s = 30.0;
    dispatcher = std::make_unique<coordinator::Dispatcher>(
        db,
        coordinator::test_support::CreateTestTable(db, "deadline", kHash, kBuild, kStarts,
                                                   {{0, 30.0, 0.0, 0.0, 4.0}, {1, 30.0, 0.0, 45.0, 4.0}}),
        options, kBuild);
  }

  coordinator::ResultSubmission Result(const std::string& worker, std::int64_t task_id, int attempt) const {
    return coordinator::test_support::TestResult(dispatcher->table(), worker, task_id, attempt, 0.25);
  }

  storage::Database db;
  std::unique_ptr<coordinator::Dispatcher> dispatcher;
};

TEST_F(DeadlineDispatchTest, TimedOutAttemptIsRequeuedAndItsLateResultIsADuplicate) {
  const std::int64_t table_id = dispatcher->table().table_id;
  const auto first = dispatcher->OnWorkRequest("stuck", kBuild, {kHash}, 1000.0);
  ASSERT_TRUE(first.lease);
  ASSERT_EQ(first.lease->point.task_id, 0);
  // Heartbeats keep the lease, not the attempt: at 1029 s it still runs, at 1030 s it is over.
  for (double t = 1004.0; t < 1030.0; t += 4.0) EXPECT_TRUE(dispatcher->OnHeartbeat("stuck", table_id, 0, 1, t));
  EXPECT_TRUE(dispatcher->ExpireDeadlines(1029.0).empty());
  const auto timed_out = dispatcher->ExpireDeadlines(1030.0);
  ASSERT_EQ(timed_out.size(), 1u);
  EXPECT_EQ(timed_out[0].task_id, 0);
  EXPECT_EQ(timed_out[0].attempt, 1);
  EXPECT_EQ(timed_out[0].worker, "stuck");
  EXPECT_EQ(timed_out[0].outcome, storage::AttemptOutcome::kRequeued);
  EXPECT_NE(timed_out[0].reason.find("timed out"), std::string::npos) << timed_out[0].reason;
  EXPECT_EQ(db.Task(table_id, 0)->state, storage::TaskState::kPending);
  EXPECT_TRUE(dispatcher->ExpireDeadlines(1031.0).empty()) << "counted once";
  EXPECT_FALSE(dispatcher->OnHeartbeat("stuck", table_id, 0, 1, 1031.0)) << "the stuck worker no longer holds it";

  const auto second = dispatcher->OnWorkRequest("fresh", kBuild, {kHash}, 1032.0);
  ASSERT_TRUE(second.lease);
  EXPECT_EQ(second.lease->point.task_id, 0);
  EXPECT_EQ(second.lease->attempt, 2);
  EXPECT_EQ(dispatcher->OnResult(Result("fresh", 0, 2), 1035.0).verdict, coordinator::Verdict::kCommitted);
  // The stuck attempt comes back after all: a duplicate, no second row.
  EXPECT_EQ(dispatcher->OnResult(Result("stuck", 0, 1), 1036.0).verdict, coordinator::Verdict::kDuplicate);
  EXPECT_EQ(db.StartsOf(table_id, 0).size(), static_cast<size_t>(kStarts));
  const storage::TaskRecord task = *db.Task(table_id, 0);
  EXPECT_EQ(task.state, storage::TaskState::kDone);
  EXPECT_EQ(task.result_attempt, std::optional<int>(2));
  EXPECT_EQ(task.duplicates, 1);
}

TEST_F(DeadlineDispatchTest, LastAttemptPastItsDeadlineFailsTheTaskWithTheReason) {
  const std::int64_t table_id = dispatcher->table().table_id;
  for (int attempt = 1; attempt <= 2; ++attempt) {
    const double t0 = 1000.0 + 100.0 * attempt;
    const auto d = dispatcher->OnWorkRequest("w" + std::to_string(attempt), kBuild, {kHash}, t0);
    ASSERT_TRUE(d.lease);
    ASSERT_EQ(d.lease->point.task_id, 0);
    ASSERT_EQ(d.lease->attempt, attempt);
    const auto timed_out = dispatcher->ExpireDeadlines(t0 + 31.0);
    ASSERT_EQ(timed_out.size(), 1u);
    EXPECT_EQ(timed_out[0].outcome,
              attempt == 2 ? storage::AttemptOutcome::kFailed : storage::AttemptOutcome::kRequeued);
  }
  const storage::TaskRecord task = *db.Task(table_id, 0);
  EXPECT_EQ(task.state, storage::TaskState::kFailed);
  ASSERT_TRUE(task.error);
  EXPECT_NE(task.error->find("timed out"), std::string::npos) << *task.error;
  EXPECT_NE(task.error->find("no result after 2 attempts"), std::string::npos) << *task.error;
  // The other task is untouched and still handed out.
  EXPECT_EQ(db.Task(table_id, 1)->state, storage::TaskState::kPending);
}

TEST_F(DeadlineDispatchTest, AResultBeforeTheDeadlineIsNotTimedOut) {
  const std::int64_t table_id = dispatcher->table().table_id;
  ASSERT_TRUE(dispatcher->OnWorkRequest("w", kBuild, {kHash}, 1000.0).lease);
  EXPECT_EQ(dispatcher->OnResult(Result("w", 0, 1), 1020.0).verdict, coordinator::Verdict::kCommitted);
  EXPECT_TRUE(dispatcher->ExpireDeadlines(5000.0).empty());
  EXPECT_EQ(db.Task(table_id, 0)->state, storage::TaskState::kDone);
}

TEST(AttemptTimeoutValuesTest, DefaultFollowsTheSolverBudgetAndBadValuesAreNamed) {
  SolverOptions solver = SolverOptions::TableGeneration();
  solver.max_cpu_time_s = 10.0;
  EXPECT_DOUBLE_EQ(protocol::DefaultAttemptTimeoutS(4, solver),
                   4 * protocol::kSolvesPerStart * 10.0 * protocol::kWallPerCpu + protocol::kAttemptSlackS);
  EXPECT_THROW(protocol::DefaultAttemptTimeoutS(0, solver), std::invalid_argument);
  for (double bad : {0.0, 0.5, -3.0, 2e7, std::nan(""), HUGE_VAL}) {
    EXPECT_THROW(protocol::CheckAttemptTimeout(bad, "--attempt-timeout-s"), std::invalid_argument) << bad;
  }
  coordinator::DispatchOptions options;
  options.attempt_timeout_s = std::nan("");
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("attempt_timeout_s"), std::string::npos) << why;

  // The assignment carries the deadline in a field of its own beside the table's solver options.
  protocol::TaskSpec task;
  task.worker_id = "w";
  task.n_starts = 4;
  task.scenario_hash = "h";
  task.options.solver = solver;
  task.attempt_timeout_s = 42.0;
  const auto assignment = protocol::EncodeAssignment(task);
  const protocol::TaskBudget parsed = protocol::DecodeBudget(*assignment);
  EXPECT_EQ(protocol::TableOptionsToJson(parsed.options), protocol::TableOptionsToJson(task.options));
  EXPECT_EQ(parsed.attempt_timeout_s, 42.0);
  for (const double bad : {-1.0, 0.5, 2e7, std::nan("")}) {
    auto m = protocol::EncodeAssignment(task);
    m->attempt_timeout_s = bad;
    try {
      protocol::DecodeBudget(*m);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("attempt_timeout_s"), std::string::npos) << e.what();
    }
  }
}

TEST(AttemptTimeoutOptionTest, BadValuesExitTwoNamingTheOptionWithNothingWritten) {
  for (const char* bad : {"0", "0.5", "-1", "nan", "inf", "1e9", "soon"}) {
    CoordinatorArgs args;
    args.db = TestEnv::Dir() + "/bad_timeout.db";
    std::vector<std::string> argv = args.Args();
    argv.insert(argv.end(), {"--attempt-timeout-s", bad});
    Process p(argv, TestEnv::Dir() + "/bad_timeout_" + std::string(bad) + ".log");
    EXPECT_EQ(p.WaitExit(Seconds(60)), std::optional<int>(2)) << bad;
    EXPECT_NE(p.Log().find("--attempt-timeout-s"), std::string::npos) << bad << ": " << p.Log();
    EXPECT_FALSE(FileExists(args.db)) << bad;
  }
}

}  // namespace
}  // namespace spingrasp::integration
