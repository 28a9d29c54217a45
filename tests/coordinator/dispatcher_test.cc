// The dispatch state machine on an in-memory database: leases and re-sends, renewals, expiry and
// lost workers, bounded retries, and the verdict on every kind of result (each protocol transition
// asserted, like beanstalkd's testserv.c).
#include "coordinator/dispatcher.h"

#include <gtest/gtest.h>

#include "tests/coordinator/dispatch_support.h"

namespace spingrasp::coordinator {
namespace {

constexpr char kHash[] = "0123abcd";
constexpr char kBuild[] = "build-1";
constexpr int kStarts = 2;

class DispatcherTest : public ::testing::Test {
 protected:
  DispatcherTest() : db(":memory:") {
    std::vector<storage::GridPoint> points;
    for (int i = 0; i < 3; ++i) points.push_back({i, 30.0, 0.0, 45.0 * i, 4.0});
    DispatchOptions options;
    options.max_attempts = 2;
    options.lease_s = 10.0;
    dispatcher = std::make_unique<Dispatcher>(db, test_support::CreateTestTable(db, "t", kHash, kBuild, kStarts, points),
                                              options, kBuild);
  }

  WorkDecision Ask(const std::string& worker, double now) { return dispatcher->OnWorkRequest(worker, kBuild, {kHash}, now); }

  ResultSubmission Result(const std::string& worker, std::int64_t task_id, int attempt) const {
    return test_support::TestResult(dispatcher->table(), worker, task_id, attempt, 0.5);
  }

  storage::TaskRecord Task(std::int64_t id) { return *db.Task(dispatcher->table().table_id, id); }

  storage::Database db;
  std::unique_ptr<Dispatcher> dispatcher;
};

TEST_F(DispatcherTest, WorkersOfAnotherBuildOrWithoutTheScenarioGetNothing) {
  WorkDecision d = dispatcher->OnWorkRequest("a", "build-0", {kHash}, 1000.0);
  EXPECT_FALSE(d.lease);
  EXPECT_NE(d.reason.find("build-0"), std::string::npos);
  d = dispatcher->OnWorkRequest("a", kBuild, {"other"}, 1000.0);
  EXPECT_FALSE(d.lease);
  EXPECT_NE(d.reason.find(kHash), std::string::npos);
  EXPECT_EQ(dispatcher->Progress().leased, 0);
}

TEST_F(DispatcherTest, AWorkerAskingAgainGetsItsLeaseAgainNotASecondTask) {
  const WorkDecision first = Ask("a", 1000.0);
  ASSERT_TRUE(first.lease);
  EXPECT_FALSE(first.resend);
  EXPECT_EQ(first.lease->point.task_id, 0);
  EXPECT_EQ(first.lease->attempt, 1);
  EXPECT_EQ(first.lease->lease_deadline, 1010.0);
  const WorkDecision again = Ask("a", 1003.0);
  ASSERT_TRUE(again.lease);
  EXPECT_TRUE(again.resend);
  EXPECT_EQ(again.lease->point.task_id, 0);
  EXPECT_EQ(again.lease->attempt, 1);
  EXPECT_EQ(Task(0).lease_deadline, std::optional<double>(1013.0)) << "the re-send renews the lease";
  EXPECT_EQ(dispatcher->Progress().leased, 1);
  const WorkDecision other = Ask("b", 1003.0);
  ASSERT_TRUE(other.lease);
  EXPECT_EQ(other.lease->point.task_id, 1);
}

TEST_F(DispatcherTest, HeartbeatsRenewOnlyTheHeldAttemptAndOnlyAfterHalfTheLease) {
  ASSERT_TRUE(Ask("a", 1000.0).lease);
  const std::int64_t table = dispatcher->table().table_id;
  EXPECT_TRUE(dispatcher->OnHeartbeat("a", table, 0, 1, 1002.0));
  EXPECT_EQ(Task(0).lease_deadline, std::optional<double>(1010.0)) << "less than half the lease passed";
  EXPECT_TRUE(dispatcher->OnHeartbeat("a", table, 0, 1, 1006.0));
  EXPECT_EQ(Task(0).lease_deadline, std::optional<double>(1016.0));
  EXPECT_FALSE(dispatcher->OnHeartbeat("a", table, 0, 2, 1007.0));
  EXPECT_FALSE(dispatcher->OnHeartbeat("b", table, 0, 1, 1007.0));
  EXPECT_FALSE(dispatcher->OnHeartbeat("a", table + 1, 0, 1, 1007.0));
}

TEST_F(DispatcherTest, CommitOnceReAckAResendAndCountALateDuplicate) {
  ASSERT_TRUE(Ask("a", 1000.0).lease);
  // a's lease expires; b gets the task as attempt 2 and commits it.
  const storage::LeaseSweep sweep = dispatcher->Tick(1011.0);
  ASSERT_EQ(sweep.requeued.size(), 1u);
  const WorkDecision b = Ask("b", 1011.0);
  ASSERT_TRUE(b.lease);
  EXPECT_EQ(b.lease->point.task_id, 0);
  EXPECT_EQ(b.lease->attempt, 2);
  EXPECT_EQ(dispatcher->OnResult(Result("b", 0, 2), 1012.0).verdict, Verdict::kCommitted);
  // b's result again (its ack was lost): acknowledged, not a duplicate execution.
  EXPECT_EQ(dispatcher->OnResult(Result("b", 0, 2), 1013.0).verdict, Verdict::kResent);
  EXPECT_EQ(dispatcher->Progress().duplicates, 0);
  // a wakes up and sends attempt 1: a duplicate, counted, no second set of rows.
  EXPECT_EQ(dispatcher->OnResult(Result("a", 0, 1), 1014.0).verdict, Verdict::kDuplicate);
  EXPECT_EQ(dispatcher->Progress().duplicates, 1);
  EXPECT_EQ(db.StartsOf(dispatcher->table().table_id, 0).size(), static_cast<size_t>(kStarts));
  EXPECT_EQ(Task(0).result_attempt, std::optional<int>(2));
  EXPECT_EQ(dispatcher->commits(), 1);
  EXPECT_EQ(dispatcher->duplicates(), 1);
  EXPECT_EQ(dispatcher->resends(), 1);
  // a asks for work: no stale lease is re-sent, it gets the next task.
  const WorkDecision next = Ask("a", 1015.0);
  ASSERT_TRUE(next.lease);
  EXPECT_EQ(next.lease->point.task_id, 1);
}

TEST_F(DispatcherTest, ErrorResultsCountAttemptsUntilTheTaskFails) {
  ASSERT_TRUE(Ask("a", 1000.0).lease);
  ResultSubmission failed = Result("a", 0, 1);
  failed.error = "solver threw";
  failed.rows.clear();
  ResultDecision d = dispatcher->OnResult(failed, 1001.0);
  EXPECT_EQ(d.verdict, Verdict::kFailureRecorded);
  EXPECT_NE(d.message.find("requeued"), std::string::npos);
  EXPECT_EQ(Task(0).state, storage::TaskState::kPending);
  ASSERT_TRUE(Ask("a", 1002.0).lease);
  failed.attempt = 2;
  d = dispatcher->OnResult(failed, 1003.0);
  EXPECT_EQ(d.verdict, Verdict::kFailureRecorded);
  EXPECT_EQ(Task(0).state, storage::TaskState::kFailed);
  ASSERT_TRUE(Task(0).error);
  EXPECT_NE(Task(0).error->find("solver threw"), std::string::npos);
  // The same failure again (re-sent): nothing held any more, nothing recorded.
  EXPECT_EQ(dispatcher->OnResult(failed, 1004.0).verdict, Verdict::kRejected);
  EXPECT_EQ(Task(0).attempts, 2);
}

TEST_F(DispatcherTest, ALostWorkersTaskGoesBackToPending) {
  ASSERT_TRUE(Ask("a", 1000.0).lease);
  const storage::LeaseSweep sweep = dispatcher->OnWorkerLost("a");
  ASSERT_EQ(sweep.requeued.size(), 1u);
  EXPECT_EQ(sweep.requeued[0].task_id, 0);
  EXPECT_EQ(Task(0).state, storage::TaskState::kPending);
  const WorkDecision b = Ask("b", 1001.0);
  ASSERT_TRUE(b.lease);
  EXPECT_EQ(b.lease->point.task_id, 0);
  EXPECT_EQ(b.lease->attempt, 2);
}

// A coordinator restart on this database, as the service does it: the leases left behind are kept
// for one lease (KeepLeasedOnStartup at `now`), then a new Dispatcher with `max_attempts` takes over.
class DispatcherRestartTest : public DispatcherTest {
 protected:
  void Restart(double now, int max_attempts) {
    db.KeepLeasedOnStartup(dispatcher->table().table_id, now + 10.0);
    DispatchOptions options;
    options.max_attempts = max_attempts;
    options.lease_s = 10.0;
    dispatcher = std::make_unique<Dispatcher>(db, dispatcher->table(), options, kBuild);
  }
};

TEST_F(DispatcherRestartTest, AnInheritedLeaseThatRunsOutUnreportedIsNotCounted) {
  ASSERT_TRUE(Ask("a", 1000.0).lease);
  // The coordinator and "a" die together; the restarted one allows a single attempt per task.
  Restart(1001.0, 1);
  EXPECT_TRUE(dispatcher->Tick(1005.0).requeued.empty()) << "kept for one lease";
  EXPECT_EQ(Task(0).state, storage::TaskState::kLeased);
  const storage::LeaseSweep sweep = dispatcher->Tick(1012.0);
  EXPECT_TRUE(sweep.failed.empty()) << "an attempt lost with the coordinator failed the task";
  ASSERT_EQ(sweep.requeued.size(), 1u);
  EXPECT_EQ(sweep.requeued[0].task_id, 0);
  EXPECT_EQ(Task(0).state, storage::TaskState::kPending);
  const std::vector<storage::TaskRef> not_counted = dispatcher->TakeNotCounted();
  ASSERT_EQ(not_counted.size(), 1u);
  EXPECT_EQ(not_counted[0].task_id, 0);
  EXPECT_EQ(not_counted[0].attempts, 1);
  EXPECT_EQ(not_counted[0].worker, "a");
  EXPECT_TRUE(dispatcher->TakeNotCounted().empty());

  // Attempt numbers stay unique: the next one is 2, and it runs to a commit.
  const WorkDecision b = Ask("b", 1013.0);
  ASSERT_TRUE(b.lease);
  EXPECT_EQ(b.lease->point.task_id, 0);
  EXPECT_EQ(b.lease->attempt, 2);
  EXPECT_EQ(dispatcher->OnResult(Result("b", 0, 2), 1014.0).verdict, Verdict::kCommitted);
}

TEST_F(DispatcherRestartTest, AWorkerCrashAfterTheAllowanceStillCounts) {
  ASSERT_TRUE(Ask("a", 1000.0).lease);
  Restart(1001.0, 1);
  dispatcher->Tick(1012.0);
  ASSERT_EQ(dispatcher->TakeNotCounted().size(), 1u);
  ASSERT_TRUE(Ask("b", 1013.0).lease);
  // "b" is seen and lost (a real crash): with max_attempts 1 that is the task's one counted attempt.
  const storage::LeaseSweep sweep = dispatcher->OnWorkerLost("b");
  ASSERT_EQ(sweep.failed.size(), 1u);
  EXPECT_EQ(sweep.failed[0].task_id, 0);
  EXPECT_EQ(Task(0).state, storage::TaskState::kFailed);
  EXPECT_EQ(Task(0).attempts, 2);
  // The same for an error result and for a lease of this instance running out.
  ResultSubmission failed = Result("c", 1, 1);
  failed.error = "solver threw";
  failed.rows.clear();
  ASSERT_EQ(Ask("c", 1014.0).lease->point.task_id, 1);
  EXPECT_EQ(dispatcher->OnResult(failed, 1015.0).verdict, Verdict::kFailureRecorded);
  EXPECT_EQ(Task(1).state, storage::TaskState::kFailed);
  ASSERT_EQ(Ask("d", 1016.0).lease->point.task_id, 2);
  dispatcher->Tick(1027.0);
  EXPECT_EQ(Task(2).state, storage::TaskState::kFailed);
  EXPECT_TRUE(dispatcher->TakeNotCounted().empty()) << "only the inherited lease goes uncounted";
}

TEST_F(DispatcherRestartTest, AnAdoptedLeaseIsCountedWhenItsWorkerIsLost) {
  ASSERT_TRUE(Ask("a", 1000.0).lease);
  ASSERT_TRUE(Ask("b", 1000.0).lease);
  Restart(1001.0, 1);
  // Both report their tasks: adopted. "a" then crashes, "b" stops and its lease runs out.
  EXPECT_TRUE(dispatcher->OnHeartbeat("a", dispatcher->table().table_id, 0, 1, 1002.0));
  EXPECT_TRUE(dispatcher->OnHeartbeat("b", dispatcher->table().table_id, 1, 1, 1002.0));
  EXPECT_EQ(dispatcher->OnWorkerLost("a").failed.size(), 1u);
  EXPECT_EQ(Task(0).state, storage::TaskState::kFailed);
  EXPECT_EQ(dispatcher->Tick(1013.0).failed.size(), 1u);
  EXPECT_EQ(Task(1).state, storage::TaskState::kFailed);
  EXPECT_TRUE(dispatcher->TakeNotCounted().empty());
}

TEST_F(DispatcherTest, ResultsForAnotherTableBuildOrScenarioAreRejected) {
  ASSERT_TRUE(Ask("a", 1000.0).lease);
  ResultSubmission other_table = Result("a", 0, 1);
  other_table.table_id += 1;
  EXPECT_EQ(dispatcher->OnResult(other_table, 1001.0).verdict, Verdict::kRejected);
  EXPECT_EQ(Task(0).state, storage::TaskState::kLeased) << "nothing recorded for another table";
  ResultSubmission other_build = Result("x", 0, 1);
  other_build.build_version = "build-0";
  EXPECT_EQ(dispatcher->OnResult(other_build, 1001.0).verdict, Verdict::kRejected);
  EXPECT_EQ(Task(0).state, storage::TaskState::kLeased) << "x does not hold the lease";
  ResultSubmission other_scenario = Result("a", 0, 1);
  other_scenario.scenario_hash = "ffff";
  const ResultDecision d = dispatcher->OnResult(other_scenario, 1001.0);
  EXPECT_EQ(d.verdict, Verdict::kRejected);
  EXPECT_EQ(Task(0).state, storage::TaskState::kPending) << "the holder's bad result costs its attempt";
  EXPECT_EQ(dispatcher->OnResult(Result("a", 0, 7), 1002.0).verdict, Verdict::kRejected) << "attempt never handed out";
  EXPECT_EQ(db.StartsOf(dispatcher->table().table_id, 0).size(), 0u);
}

TEST_F(DispatcherTest, FinishedWhenEveryTaskIsDoneOrFailed) {
  EXPECT_FALSE(dispatcher->Finished());
  for (int i = 0; i < 3; ++i) {
    const WorkDecision d = Ask("a", 1000.0 + i);
    ASSERT_TRUE(d.lease);
    if (i == 2) {
      ResultSubmission failed = Result("a", d.lease->point.task_id, 1);
      failed.error = "x";
      failed.rows.clear();
      dispatcher->OnResult(failed, 1000.5 + i);
      ASSERT_TRUE(Ask("a", 1000.6 + i).lease);
      failed.attempt = 2;
      dispatcher->OnResult(failed, 1000.7 + i);
    } else {
      EXPECT_EQ(dispatcher->OnResult(Result("a", d.lease->point.task_id, 1), 1000.5 + i).verdict, Verdict::kCommitted);
    }
  }
  EXPECT_TRUE(dispatcher->Finished());
  const storage::TableProgress p = dispatcher->Progress();
  EXPECT_EQ(p.done, 2);
  EXPECT_EQ(p.failed, 1);
}

}  // namespace
}  // namespace spingrasp::coordinator
