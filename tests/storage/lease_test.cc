// The task queue's state machine: pending -> leased -> done, lease expiry and renewal, bounded
// retries, lost workers, coordinator restart; plus a seeded random schedule checked against an
// independent model of the rules.
#include <algorithm>
#include <map>
#include <random>

#include <gtest/gtest.h>

#include "storage/database.h"
#include "test_support.h"

namespace spingrasp::storage {
namespace {

using testing::ThrowsWith;

class LeaseTest : public ::testing::Test {
 protected:
  void SetUp() override { table_id_ = testing::MakeTable(db_, 5); }

  TaskRecord Get(std::int64_t task_id) {
    const auto task = db_.Task(table_id_, task_id);
    EXPECT_TRUE(task) << "task " << task_id;
    return task.value_or(TaskRecord{});
  }
  std::vector<StartRow> Starts() { return testing::SampleStarts(3, rng_); }

  Database db_{":memory:"};
  std::int64_t table_id_ = 0;
  std::mt19937_64 rng_{42};
};

TEST_F(LeaseTest, PendingToLeasedToDone) {
  const auto lease = db_.LeaseNextPending(table_id_, "w1", 130.0, 100.0);
  ASSERT_TRUE(lease);
  EXPECT_EQ(lease->table_id, table_id_);
  EXPECT_EQ(lease->point.task_id, 0);
  EXPECT_EQ(lease->attempt, 1);
  EXPECT_EQ(lease->worker, "w1");
  EXPECT_EQ(lease->lease_deadline, 130.0);
  const GridPoint expected = testing::SamplePoints(1)[0];
  EXPECT_EQ(lease->point.phi1_deg, expected.phi1_deg);
  EXPECT_EQ(lease->point.phi2_deg, expected.phi2_deg);
  EXPECT_EQ(lease->point.phi3_deg, expected.phi3_deg);
  EXPECT_EQ(lease->point.spin_deg_s, expected.spin_deg_s);

  TaskRecord task = Get(0);
  EXPECT_EQ(task.state, TaskState::kLeased);
  EXPECT_EQ(task.attempts, 1);
  EXPECT_EQ(task.worker, "w1");
  EXPECT_EQ(task.lease_deadline, 130.0);
  EXPECT_EQ(task.started_at, 100.0);

  ASSERT_EQ(db_.CommitResult(table_id_, 0, "w1", 1, Starts(), CommitTimings{140.0, 35.0}),
            CommitOutcome::kCommitted);
  task = Get(0);
  EXPECT_EQ(task.state, TaskState::kDone);
  EXPECT_EQ(task.result_attempt, 1);
  EXPECT_FALSE(task.lease_deadline);
  EXPECT_EQ(task.finished_at, 140.0);
  EXPECT_EQ(task.elapsed_s, 35.0);
  EXPECT_FALSE(task.error);
  const auto progress = db_.Progress(table_id_);
  EXPECT_EQ(progress.done, 1);
  EXPECT_EQ(progress.pending, 4);
  EXPECT_EQ(progress.mean_elapsed_s, 35.0);
}

TEST_F(LeaseTest, LeasesEveryPendingTaskOnceInTaskOrder) {
  for (int i = 0; i < 5; ++i) {
    const auto lease = db_.LeaseNextPending(table_id_, "w" + std::to_string(i % 2), 200.0, 100.0);
    ASSERT_TRUE(lease);
    EXPECT_EQ(lease->point.task_id, i);
    EXPECT_EQ(lease->attempt, 1);
  }
  EXPECT_FALSE(db_.LeaseNextPending(table_id_, "w0", 200.0, 100.0));
  EXPECT_EQ(db_.Progress(table_id_).leased, 5);
}

TEST_F(LeaseTest, ExpiryReturnsToPendingAndTheNextLeaseIsANewAttempt) {
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w1", 110.0, 100.0));
  EXPECT_TRUE(db_.ExpireLeases(table_id_, 109.5, 3).requeued.empty());
  EXPECT_EQ(Get(0).state, TaskState::kLeased);

  const LeaseSweep sweep = db_.ExpireLeases(table_id_, 110.0, 3);  // deadline <= now: expired.
  ASSERT_EQ(sweep.requeued.size(), 1u);
  EXPECT_TRUE(sweep.failed.empty());
  EXPECT_EQ(sweep.requeued[0].task_id, 0);
  EXPECT_EQ(sweep.requeued[0].attempts, 1);
  EXPECT_EQ(sweep.requeued[0].worker, "w1");
  const TaskRecord task = Get(0);
  EXPECT_EQ(task.state, TaskState::kPending);
  EXPECT_EQ(task.attempts, 1);
  EXPECT_FALSE(task.lease_deadline);
  EXPECT_FALSE(task.error);

  const auto again = db_.LeaseNextPending(table_id_, "w2", 130.0, 120.0);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->point.task_id, 0);
  EXPECT_EQ(again->attempt, 2);
  EXPECT_EQ(Get(0).attempts, 2);
}

TEST_F(LeaseTest, FailsAfterMaxAttemptsWithTheReasonAndTheRunGoesOn) {
  constexpr int kMaxAttempts = 3;
  double now = 100.0;
  for (int attempt = 1; attempt <= kMaxAttempts; ++attempt) {
    const auto lease = db_.LeaseNextPending(table_id_, "w" + std::to_string(attempt), now + 10, now);
    ASSERT_TRUE(lease);
    ASSERT_EQ(lease->point.task_id, 0);  // Task 0 comes back first each time.
    ASSERT_EQ(lease->attempt, attempt);
    now += 20;
    const LeaseSweep sweep = db_.ExpireLeases(table_id_, now, kMaxAttempts);
    ASSERT_EQ(sweep.requeued.size() + sweep.failed.size(), 1u);
    EXPECT_EQ(sweep.failed.size(), attempt == kMaxAttempts ? 1u : 0u);
  }
  const TaskRecord task = Get(0);
  EXPECT_EQ(task.state, TaskState::kFailed);
  EXPECT_EQ(task.attempts, kMaxAttempts);
  ASSERT_TRUE(task.error);
  EXPECT_NE(task.error->find("lease expired"), std::string::npos) << *task.error;
  EXPECT_NE(task.error->find("3 attempts"), std::string::npos) << *task.error;
  EXPECT_NE(task.error->find("w3"), std::string::npos) << *task.error;

  const auto next = db_.LeaseNextPending(table_id_, "w4", now + 10, now);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->point.task_id, 1);
  const auto progress = db_.Progress(table_id_);
  EXPECT_EQ(progress.failed, 1);
  EXPECT_EQ(progress.leased, 1);
  EXPECT_EQ(progress.pending, 3);
}

// TasksInState (what spingrasp-status lists) agrees with Task() read one id at a time.
TEST_F(LeaseTest, TasksInStateListsExactlyTheTasksInThatStateInTaskOrder) {
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w1", 110.0, 100.0));  // task 0
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w2", 110.0, 100.0));  // task 1
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w3", 200.0, 100.0));  // task 2
  ASSERT_TRUE(db_.MarkFailed(table_id_, 1, "solver crashed"));
  db_.ExpireLeases(table_id_, 150.0, 1);  // task 0: its only attempt expired, failed; task 2 still leased
  for (const TaskState state : {TaskState::kPending, TaskState::kLeased, TaskState::kDone, TaskState::kFailed}) {
    SCOPED_TRACE(std::string(ToString(state)));
    std::vector<std::int64_t> expected;
    for (std::int64_t id = 0; id < 5; ++id) {
      if (Get(id).state == state) expected.push_back(id);
    }
    std::vector<std::int64_t> listed;
    for (const TaskRecord& t : db_.TasksInState(table_id_, state)) {
      EXPECT_EQ(t.state, state);
      const TaskRecord one = Get(t.point.task_id);
      EXPECT_EQ(t.attempts, one.attempts);
      EXPECT_EQ(t.worker, one.worker);
      EXPECT_EQ(t.error, one.error);
      EXPECT_EQ(t.lease_deadline, one.lease_deadline);
      listed.push_back(t.point.task_id);
    }
    EXPECT_EQ(listed, expected);
  }
  EXPECT_EQ(db_.TasksInState(table_id_, TaskState::kFailed).size(), 2u);
  EXPECT_TRUE(db_.TasksInState(table_id_ + 1, TaskState::kPending).empty()) << "another table's tasks";
}

TEST_F(LeaseTest, RenewOnlyByTheHolderOfTheCurrentAttempt) {
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w1", 110.0, 100.0));
  EXPECT_FALSE(db_.RenewLease(table_id_, 0, "w2", 1, 150.0));
  EXPECT_FALSE(db_.RenewLease(table_id_, 0, "w1", 2, 150.0));
  EXPECT_FALSE(db_.RenewLease(table_id_, 1, "w1", 1, 150.0));  // Task 1 is pending.
  EXPECT_FALSE(db_.RenewLease(table_id_, 99, "w1", 1, 150.0));
  EXPECT_EQ(Get(0).lease_deadline, 110.0);

  EXPECT_TRUE(db_.RenewLease(table_id_, 0, "w1", 1, 150.0));
  EXPECT_EQ(Get(0).lease_deadline, 150.0);
  EXPECT_TRUE(db_.ExpireLeases(table_id_, 140.0, 3).requeued.empty());  // The renewal holds.

  ASSERT_EQ(db_.ExpireLeases(table_id_, 150.0, 3).requeued.size(), 1u);
  EXPECT_FALSE(db_.RenewLease(table_id_, 0, "w1", 1, 200.0));  // Swept: no longer held.
  const auto again = db_.LeaseNextPending(table_id_, "w2", 170.0, 160.0);
  ASSERT_TRUE(again);
  EXPECT_FALSE(db_.RenewLease(table_id_, 0, "w1", 1, 200.0));
  EXPECT_TRUE(db_.RenewLease(table_id_, 0, "w2", 2, 200.0));

  ASSERT_EQ(db_.CommitResult(table_id_, 0, "w2", 2, Starts(), testing::kTimings),
            CommitOutcome::kCommitted);
  EXPECT_FALSE(db_.RenewLease(table_id_, 0, "w2", 2, 300.0));  // Done: nothing to hold.
}

TEST_F(LeaseTest, ReleaseWorkerTasksRequeuesOnlyThatWorkersLeasesInEveryTable) {
  const std::int64_t other = db_.CreateTable(testing::SampleSpec("other"), testing::SamplePoints(2));
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w1", 200.0, 100.0));  // task 0
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w2", 200.0, 100.0));  // task 1
  ASSERT_TRUE(db_.LeaseNextPending(other, "w1", 200.0, 100.0));      // other task 0
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w1", 200.0, 100.0));  // task 2
  ASSERT_EQ(db_.CommitResult(table_id_, 2, "w1", 1, Starts(), testing::kTimings),
            CommitOutcome::kCommitted);

  const LeaseSweep sweep = db_.ReleaseWorkerTasks("w1", 3);
  ASSERT_EQ(sweep.requeued.size(), 2u);
  EXPECT_TRUE(sweep.failed.empty());
  EXPECT_EQ(sweep.requeued[0].table_id, std::min(table_id_, other));
  EXPECT_EQ(sweep.requeued[1].table_id, std::max(table_id_, other));
  EXPECT_EQ(Get(0).state, TaskState::kPending);
  EXPECT_EQ(Get(1).state, TaskState::kLeased);
  EXPECT_EQ(Get(1).worker, "w2");
  EXPECT_EQ(Get(2).state, TaskState::kDone);
  EXPECT_EQ(db_.Task(other, 0)->state, TaskState::kPending);

  const LeaseSweep last = db_.ReleaseWorkerTasks("w2", 1);  // Attempt limit 1: fails at once.
  ASSERT_EQ(last.failed.size(), 1u);
  ASSERT_TRUE(Get(1).error);
  EXPECT_NE(Get(1).error->find("worker lost"), std::string::npos) << *Get(1).error;
  EXPECT_TRUE(db_.ReleaseWorkerTasks("nobody", 3).requeued.empty());
}

TEST(LeaseRestartTest, ResetLeasedOnStartupRequeuesAndKeepsAttemptNumbersUnique) {
  testing::TempDir dir;
  const std::string path = dir.File("restart.db");
  std::int64_t table_id = 0;
  std::mt19937_64 rng(3);
  {
    Database db(path);
    table_id = testing::MakeTable(db, 3);
    ASSERT_TRUE(db.LeaseNextPending(table_id, "w1", 200.0, 100.0));
    ASSERT_TRUE(db.LeaseNextPending(table_id, "w2", 200.0, 100.0));
    ASSERT_EQ(db.CommitResult(table_id, 1, "w2", 1, testing::SampleStarts(3, rng),
                              testing::kTimings),
              CommitOutcome::kCommitted);
  }  // The coordinator goes away with task 0 leased.
  Database db(path);
  EXPECT_EQ(db.ResetLeasedOnStartup(table_id), 1);
  EXPECT_EQ(db.ResetLeasedOnStartup(table_id), 0);
  const auto task0 = db.Task(table_id, 0);
  EXPECT_EQ(task0->state, TaskState::kPending);
  EXPECT_EQ(task0->attempts, 1);
  EXPECT_EQ(db.Task(table_id, 1)->state, TaskState::kDone);
  const auto lease = db.LeaseNextPending(table_id, "w3", 300.0, 250.0);
  ASSERT_TRUE(lease);
  EXPECT_EQ(lease->point.task_id, 0);
  EXPECT_EQ(lease->attempt, 2);
  // The first attempt's worker survived the restart; its result is still accepted.
  EXPECT_EQ(db.CommitResult(table_id, 0, "w1", 1, testing::SampleStarts(3, rng), testing::kTimings),
            CommitOutcome::kCommitted);
  EXPECT_EQ(db.Task(table_id, 0)->result_attempt, 1);
}

TEST_F(LeaseTest, FailAttemptRequeuesThenFailsAtTheLimit) {
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w1", 200.0, 100.0));
  EXPECT_EQ(db_.FailAttempt(table_id_, 0, "w2", 1, "solver threw", 2), AttemptOutcome::kNotHeld);
  EXPECT_EQ(db_.FailAttempt(table_id_, 0, "w1", 1, "solver threw", 2), AttemptOutcome::kRequeued);
  EXPECT_EQ(Get(0).state, TaskState::kPending);
  EXPECT_EQ(db_.FailAttempt(table_id_, 0, "w1", 1, "solver threw", 2), AttemptOutcome::kNotHeld);
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w2", 200.0, 100.0));
  EXPECT_EQ(db_.FailAttempt(table_id_, 0, "w2", 2, "solver threw", 2), AttemptOutcome::kFailed);
  const TaskRecord task = Get(0);
  EXPECT_EQ(task.state, TaskState::kFailed);
  ASSERT_TRUE(task.error);
  EXPECT_NE(task.error->find("solver threw"), std::string::npos) << *task.error;
  EXPECT_NE(task.error->find("2 attempts"), std::string::npos) << *task.error;
}

TEST_F(LeaseTest, MarkFailedNeverOverridesDone) {
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w1", 200.0, 100.0));
  ASSERT_EQ(db_.CommitResult(table_id_, 0, "w1", 1, Starts(), testing::kTimings),
            CommitOutcome::kCommitted);
  EXPECT_FALSE(db_.MarkFailed(table_id_, 0, "operator gave up"));
  EXPECT_EQ(Get(0).state, TaskState::kDone);
  EXPECT_TRUE(db_.MarkFailed(table_id_, 1, "operator gave up"));
  EXPECT_EQ(Get(1).state, TaskState::kFailed);
  EXPECT_EQ(Get(1).error, "operator gave up");
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>([&] { db_.MarkFailed(table_id_, 77, "x"); },
                                                {"MarkFailed", "no task 77"}));
}

TEST_F(LeaseTest, UnknownTableIsACallerMistake) {
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db_.LeaseNextPending(table_id_ + 100, "w1", 200.0, 100.0); },
      {"LeaseNextPending", "no table with table_id"}));
  EXPECT_THROW(db_.ExpireLeases(table_id_ + 100, 1.0, 3), std::invalid_argument);
  EXPECT_THROW(db_.Progress(table_id_ + 100), std::invalid_argument);
  EXPECT_THROW(db_.LeaseNextPending(table_id_, "w1", 100.0, 100.0), std::invalid_argument);
  EXPECT_THROW(db_.ExpireLeases(table_id_, 1.0, 0), std::invalid_argument);
}

// A seeded random schedule of every queue operation, compared after each step with a model written
// from the rules in database.h (not from the SQL).
TEST(LeaseModelTest, RandomScheduleMatchesTheModel) {
  constexpr int kTasks = 6;
  constexpr int kMaxAttempts = 3;
  constexpr double kLease = 10.0;
  struct ModelTask {
    TaskState state = TaskState::kPending;
    int attempts = 0;
    std::string worker;
    double deadline = 0;
    std::int64_t duplicates = 0;
  };
  Database db(":memory:");
  const std::int64_t table_id = testing::MakeTable(db, kTasks, 2);
  std::map<std::int64_t, ModelTask> model;
  for (int i = 0; i < kTasks; ++i) model[i] = ModelTask{};
  const std::vector<std::string> workers = {"a", "b", "c"};
  std::mt19937_64 rng(2024);
  const auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<std::uint64_t>(n)); };
  const auto sweep = [&](auto&& matches) {
    for (auto& [id, task] : model) {
      if (task.state == TaskState::kLeased && matches(task)) {
        task.state = task.attempts >= kMaxAttempts ? TaskState::kFailed : TaskState::kPending;
      }
    }
  };
  double now = 1000.0;
  int commits = 0;
  int duplicates = 0;
  for (int step = 0; step < 600; ++step) {
    now += pick(4);
    const std::string& worker = workers[pick(3)];
    const std::int64_t task_id = pick(kTasks);
    ModelTask& task = model[task_id];
    switch (pick(7)) {
      case 0:
      case 1: {
        const auto lease = db.LeaseNextPending(table_id, worker, now + kLease, now);
        auto next = std::find_if(model.begin(), model.end(), [](const auto& entry) {
          return entry.second.state == TaskState::kPending;
        });
        ASSERT_EQ(lease.has_value(), next != model.end()) << "step " << step;
        if (lease) {
          ASSERT_EQ(lease->point.task_id, next->first);
          ModelTask& leased = next->second;
          leased = ModelTask{TaskState::kLeased, leased.attempts + 1, worker, now + kLease,
                             leased.duplicates};
          ASSERT_EQ(lease->attempt, leased.attempts);
        }
        break;
      }
      case 2: {
        const int attempt = 1 + pick(task.attempts + 1);
        const bool held =
            task.state == TaskState::kLeased && task.worker == worker && task.attempts == attempt;
        ASSERT_EQ(db.RenewLease(table_id, task_id, worker, attempt, now + kLease), held);
        if (held) task.deadline = now + kLease;
        break;
      }
      case 3:
        db.ExpireLeases(table_id, now, kMaxAttempts);
        sweep([&](const ModelTask& t) { return t.deadline <= now; });
        break;
      case 4:
        db.ReleaseWorkerTasks(worker, kMaxAttempts);
        sweep([&](const ModelTask& t) { return t.worker == worker; });
        break;
      case 5: {
        const int attempt = pick(task.attempts + 2);  // 0 and attempts + 1 were never handed out.
        const CommitOutcome outcome =
            db.CommitResult(table_id, task_id, worker, attempt, testing::SampleStarts(2, rng),
                            testing::kTimings);
        CommitOutcome expected = CommitOutcome::kCommitted;
        if (attempt < 1 || attempt > task.attempts) {
          expected = CommitOutcome::kUnknownAttempt;
        } else if (task.state == TaskState::kDone) {
          expected = CommitOutcome::kDuplicate;
          ++task.duplicates;
          ++duplicates;
        } else {
          task.state = TaskState::kDone;
          ++commits;
        }
        ASSERT_EQ(outcome, expected) << "step " << step;
        break;
      }
      case 6:
        if (pick(10) == 0) {  // Restarts are rare.
          db.ResetLeasedOnStartup(table_id);
          for (auto& [id, t] : model) {
            if (t.state == TaskState::kLeased) t.state = TaskState::kPending;
          }
        }
        break;
    }
    for (const auto& [id, expected] : model) {
      const auto stored = db.Task(table_id, id);
      ASSERT_TRUE(stored);
      ASSERT_EQ(stored->state, expected.state) << "task " << id << " step " << step;
      ASSERT_EQ(stored->attempts, expected.attempts) << "task " << id << " step " << step;
      ASSERT_EQ(stored->duplicates, expected.duplicates) << "task " << id << " step " << step;
      ASSERT_EQ(stored->lease_deadline.has_value(), expected.state == TaskState::kLeased);
      if (expected.state == TaskState::kLeased) {
        ASSERT_EQ(stored->worker, expected.worker);
        ASSERT_EQ(*stored->lease_deadline, expected.deadline);
      }
      const std::size_t rows = db.StartsOf(table_id, id).size();
      ASSERT_EQ(rows, expected.state == TaskState::kDone ? 2u : 0u) << "task " << id;
    }
  }
  const TableProgress progress = db.Progress(table_id);
  EXPECT_EQ(progress.done, commits);
  EXPECT_EQ(progress.duplicates, duplicates);
  EXPECT_EQ(progress.pending + progress.leased + progress.done + progress.failed, kTasks);
  EXPECT_GT(commits, 0);
  EXPECT_GT(duplicates, 0);
  EXPECT_EQ(db.IntegrityCheck(), "ok");
}

}  // namespace
}  // namespace spingrasp::storage
