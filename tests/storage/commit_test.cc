// Exactly-once commit: duplicates counted and dropped, late results from expired leases, stale
// attempts, concurrent committers on separate connections, bit-exact round trip of a result.
#include <limits>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "storage/database.h"
#include "test_support.h"

namespace spingrasp::storage {
namespace {

using testing::SameStarts;
using testing::ThrowsWith;

class CommitTest : public ::testing::Test {
 protected:
  void SetUp() override { table_id_ = testing::MakeTable(db_, 3); }
  std::vector<StartRow> Starts() { return testing::SampleStarts(3, rng_); }
  TaskRecord Get(std::int64_t task_id) { return db_.Task(table_id_, task_id).value(); }

  Database db_{":memory:"};
  std::int64_t table_id_ = 0;
  std::mt19937_64 rng_{99};
};

TEST_F(CommitTest, SecondCommitOfTheSameTaskIsADuplicateAndChangesNothing) {
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w1", 200.0, 100.0));
  const auto first = Starts();
  const auto second = Starts();  // Different values: must not replace the first.
  ASSERT_EQ(db_.CommitResult(table_id_, 0, "w1", 1, first, testing::kTimings),
            CommitOutcome::kCommitted);
  EXPECT_EQ(db_.CommitResult(table_id_, 0, "w1", 1, second, CommitTimings{2000.0, 99.0}),
            CommitOutcome::kDuplicate);
  EXPECT_TRUE(SameStarts(first, db_.StartsOf(table_id_, 0)));
  const TaskRecord task = Get(0);
  EXPECT_EQ(task.duplicates, 1);
  EXPECT_EQ(task.finished_at, testing::kTimings.finished_at);
  EXPECT_EQ(task.elapsed_s, testing::kTimings.elapsed_s);
  EXPECT_EQ(db_.Progress(table_id_).duplicates, 1);
  EXPECT_EQ(db_.Progress(table_id_).done, 1);
}

TEST_F(CommitTest, StaleAttemptAfterAnotherCommittedIsADuplicate) {
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w1", 110.0, 100.0));
  ASSERT_EQ(db_.ExpireLeases(table_id_, 120.0, 3).requeued.size(), 1u);
  const auto rerun = db_.LeaseNextPending(table_id_, "w2", 140.0, 120.0);
  ASSERT_TRUE(rerun);
  ASSERT_EQ(rerun->attempt, 2);
  const auto rows = Starts();
  ASSERT_EQ(db_.CommitResult(table_id_, 0, "w2", 2, rows, testing::kTimings),
            CommitOutcome::kCommitted);
  EXPECT_EQ(db_.CommitResult(table_id_, 0, "w1", 1, Starts(), testing::kTimings),
            CommitOutcome::kDuplicate);
  const TaskRecord task = Get(0);
  EXPECT_EQ(task.result_attempt, 2);
  EXPECT_EQ(task.worker, "w2");
  EXPECT_EQ(task.duplicates, 1);
  EXPECT_TRUE(SameStarts(rows, db_.StartsOf(table_id_, 0)));
}

TEST_F(CommitTest, LateResultFromAnExpiredLeaseIsAcceptedAndTheRerunIsADuplicate) {
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w1", 110.0, 100.0));
  ASSERT_EQ(db_.ExpireLeases(table_id_, 120.0, 3).requeued.size(), 1u);
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w2", 140.0, 120.0));
  const auto late = Starts();
  ASSERT_EQ(db_.CommitResult(table_id_, 0, "w1", 1, late, testing::kTimings),
            CommitOutcome::kCommitted);
  EXPECT_FALSE(db_.RenewLease(table_id_, 0, "w2", 2, 160.0));  // The re-run holds nothing now.
  EXPECT_EQ(db_.CommitResult(table_id_, 0, "w2", 2, Starts(), testing::kTimings),
            CommitOutcome::kDuplicate);
  const TaskRecord task = Get(0);
  EXPECT_EQ(task.state, TaskState::kDone);
  EXPECT_EQ(task.result_attempt, 1);
  EXPECT_EQ(task.worker, "w1");
  EXPECT_EQ(task.duplicates, 1);
  EXPECT_TRUE(SameStarts(late, db_.StartsOf(table_id_, 0)));
}

TEST_F(CommitTest, ResultForAFailedTaskIsStillAccepted) {
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w1", 110.0, 100.0));
  ASSERT_EQ(db_.ExpireLeases(table_id_, 120.0, 1).failed.size(), 1u);
  ASSERT_EQ(Get(0).state, TaskState::kFailed);
  ASSERT_EQ(db_.CommitResult(table_id_, 0, "w1", 1, Starts(), testing::kTimings),
            CommitOutcome::kCommitted);
  const TaskRecord task = Get(0);
  EXPECT_EQ(task.state, TaskState::kDone);
  EXPECT_FALSE(task.error);
}

TEST_F(CommitTest, UnknownTaskOrAttemptStoresNothing) {
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w1", 200.0, 100.0));
  EXPECT_EQ(db_.CommitResult(table_id_, 99, "w1", 1, Starts(), testing::kTimings),
            CommitOutcome::kUnknownTask);
  EXPECT_EQ(db_.CommitResult(table_id_ + 1, 0, "w1", 1, Starts(), testing::kTimings),
            CommitOutcome::kUnknownTask);
  EXPECT_EQ(db_.CommitResult(table_id_, 0, "w1", 0, Starts(), testing::kTimings),
            CommitOutcome::kUnknownAttempt);
  EXPECT_EQ(db_.CommitResult(table_id_, 0, "w1", 2, Starts(), testing::kTimings),
            CommitOutcome::kUnknownAttempt);
  EXPECT_EQ(db_.CommitResult(table_id_, 1, "w1", 1, Starts(), testing::kTimings),
            CommitOutcome::kUnknownAttempt);  // Task 1 was never leased.
  for (std::int64_t task_id : {0, 1, 2}) {
    EXPECT_TRUE(db_.StartsOf(table_id_, task_id).empty());
    EXPECT_EQ(Get(task_id).duplicates, 0);
  }
  EXPECT_EQ(Get(0).state, TaskState::kLeased);
}

TEST_F(CommitTest, IncompleteOrOutOfRangeResultIsRejectedWithNothingWritten) {
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w1", 200.0, 100.0));
  auto rows = Starts();
  rows.pop_back();
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db_.CommitResult(table_id_, 0, "w1", 1, rows, testing::kTimings); },
      {"CommitResult", "2 starts", "0..2"}));
  rows = Starts();
  rows[2].start_index = 5;
  EXPECT_THROW(db_.CommitResult(table_id_, 0, "w1", 1, rows, testing::kTimings),
               std::invalid_argument);
  rows[2].start_index = 1;
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db_.CommitResult(table_id_, 0, "w1", 1, rows, testing::kTimings); },
      {"starts[2].start_index 1 is repeated"}));
  EXPECT_TRUE(db_.StartsOf(table_id_, 0).empty());
  EXPECT_EQ(Get(0).state, TaskState::kLeased);
  EXPECT_EQ(db_.CommitResult(table_id_, 0, "w1", 1, Starts(), testing::kTimings),
            CommitOutcome::kCommitted);
}

TEST_F(CommitTest, RoundTripIsBitExact) {
  ASSERT_TRUE(db_.LeaseNextPending(table_id_, "w1", 200.0, 100.0));
  std::vector<StartRow> rows = Starts();
  std::uniform_real_distribution<double> wide(-1e6, 1e6);
  for (double& value : rows[0].p1) value = wide(rng_) * 1e-7;
  rows[0].p1.push_back(std::numeric_limits<double>::denorm_min());
  rows[0].p1.push_back(-0.0);
  rows[0].p1.push_back(std::numeric_limits<double>::max());
  rows[0].p1.push_back(0.1 + 0.2);
  rows[0].seed = std::numeric_limits<std::uint64_t>::max();  // Needs the sign bit in SQLite.
  rows[1].feasible = false;
  rows[1].gamma_energy.reset();
  rows[1].gamma_margin.reset();
  rows[1].worst_violation.reset();
  rows[1].p3.reset();
  rows[1].stabilisation_status = "not_planned";
  rows[2].p1.clear();
  rows[2].p3 = std::vector<double>{};
  rows[0].mating_point = MatingPoint{0.1 + 0.2, -std::numeric_limits<double>::denorm_min()};
  rows[2].mating_point = MatingPoint{-0.35, std::numeric_limits<double>::max()};
  ASSERT_EQ(db_.CommitResult(table_id_, 0, "w1", 1, rows, testing::kTimings),
            CommitOutcome::kCommitted);
  EXPECT_TRUE(SameStarts(rows, db_.StartsOf(table_id_, 0)));
}

// Several coordinators' connections committing the same tasks at once: every task is stored once
// and every other attempt is counted as a duplicate.
// A table of search_passes 2 (the mating-point fallback): a result holds the first pass's indices
// 0..N-1, and where none of them is feasible may hold the second pass's N..2N-1; the look-up then
// picks over both and returns the second pass's mating point. Every other shape is refused whole.
TEST(CommitTwoPassesTest, TheSecondPassIsStoredOnlyWholeAndOnlyAfterAFirstPassWithNothingFeasible) {
  Database db(":memory:");
  db.PutScenario(testing::kScenarioHash, "reference", testing::kScenarioContent);
  TableSpec spec = testing::SampleSpec("fallback", 2);
  spec.search_passes = 2;
  const std::int64_t table_id = db.CreateTable(spec, testing::SamplePoints(3));
  EXPECT_EQ(db.FindTable("fallback")->spec.search_passes, 2);
  std::mt19937_64 rng(5);
  const auto lease = [&](std::int64_t task_id) {
    const auto l = db.LeaseNextPending(table_id, "w", 1e9, 1.0);
    EXPECT_TRUE(l && l->point.task_id == task_id);
    return l ? l->attempt : 0;
  };
  // Task 0: nothing feasible from the Observation Point, the second pass finds a start.
  std::vector<StartRow> first = testing::SampleStarts(2, rng);
  for (StartRow& r : first) r.feasible = false;
  std::vector<StartRow> second = testing::SampleStarts(2, rng);
  for (StartRow& r : second) {
    r.start_index += 2;
    r.mating_point = MatingPoint{0.25, -0.125 * r.start_index};
  }
  std::vector<StartRow> both = first;
  both.insert(both.end(), second.begin(), second.end());
  const int attempt = lease(0);
  std::vector<StartRow> partial = both;
  partial.pop_back();
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db.CommitResult(table_id, 0, "w", attempt, partial, testing::kTimings); }, {"after a second pass 2..3"}));
  std::vector<StartRow> beyond = both;
  beyond.back().start_index = 4;
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db.CommitResult(table_id, 0, "w", attempt, beyond, testing::kTimings); }, {"start_index 4", "0..3"}));
  std::vector<StartRow> found_first = both;
  found_first[1].feasible = true;
  found_first[1].gamma_margin = found_first[1].gamma_energy = 1.0;
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db.CommitResult(table_id, 0, "w", attempt, found_first, testing::kTimings); }, {"second pass", "feasible"}));
  EXPECT_TRUE(db.StartsOf(table_id, 0).empty()) << "a refused result wrote rows";
  ASSERT_EQ(db.CommitResult(table_id, 0, "w", attempt, both, testing::kTimings), CommitOutcome::kCommitted);
  EXPECT_TRUE(SameStarts(both, db.StartsOf(table_id, 0)));

  // Task 1: found in the first pass, one pass stored.
  std::vector<StartRow> found = testing::SampleStarts(2, rng);
  ASSERT_EQ(db.CommitResult(table_id, 1, "w", lease(1), found, testing::kTimings), CommitOutcome::kCommitted);

  const TableProgress progress = db.Progress(table_id);
  EXPECT_EQ(progress.done, 2);
  EXPECT_EQ(progress.second_pass_points, 1);
  EXPECT_EQ(progress.feasible_points, 2);
  const auto entries = db.LookupEntries(table_id, LookupRule::kBestMargin);
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_GE(entries[0].start_index, 2);
  EXPECT_EQ(entries[0].feasible_starts, 2);
  ASSERT_TRUE(entries[0].mating_point);
  EXPECT_EQ(*entries[0].mating_point, *second[entries[0].start_index - 2].mating_point);
  EXPECT_LT(entries[1].start_index, 2);
  EXPECT_FALSE(entries[1].mating_point);
  const auto first_found = db.LookupEntries(table_id, LookupRule::kFirstFound);
  ASSERT_EQ(first_found.size(), 2u);
  EXPECT_EQ(first_found[0].start_index, 2);

  TableSpec bad = spec;
  bad.name = "three";
  bad.search_passes = 3;
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>([&] { db.CreateTable(bad, testing::SamplePoints(1)); },
                                                {"search_passes is 3"}));
}

TEST(CommitConcurrencyTest, ConcurrentCommittersStoreEachTaskOnce) {
  testing::TempDir dir;
  const std::string path = dir.File("concurrent.db");
  constexpr int kTasks = 8;
  constexpr int kThreads = 4;
  std::int64_t table_id = 0;
  {
    Database db(path);
    table_id = testing::MakeTable(db, kTasks);
    for (int i = 0; i < kTasks; ++i) ASSERT_TRUE(db.LeaseNextPending(table_id, "w", 1e9, 1.0));
  }
  std::vector<int> committed(kThreads, 0);
  std::vector<int> duplicate(kThreads, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      DatabaseOptions options;
      options.busy_timeout_ms = 60000;
      Database db(path, options);
      std::mt19937_64 rng(static_cast<std::uint64_t>(t));
      for (int i = 0; i < kTasks; ++i) {
        const int task_id = (i + 3 * t) % kTasks;  // Each thread in its own order.
        const auto outcome = db.CommitResult(table_id, task_id, "w" + std::to_string(t), 1,
                                             testing::SampleStarts(3, rng), testing::kTimings);
        (outcome == CommitOutcome::kCommitted ? committed : duplicate)[t]++;
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  int total_committed = 0;
  int total_duplicate = 0;
  for (int t = 0; t < kThreads; ++t) {
    total_committed += committed[t];
    total_duplicate += duplicate[t];
  }
  EXPECT_EQ(total_committed, kTasks);
  EXPECT_EQ(total_duplicate, kTasks * (kThreads - 1));
  Database db(path);
  const TableProgress progress = db.Progress(table_id);
  EXPECT_EQ(progress.done, kTasks);
  EXPECT_EQ(progress.duplicates, kTasks * (kThreads - 1));
  testing::RawDb raw(path);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM starts"), kTasks * 3);
  EXPECT_EQ(db.IntegrityCheck(), "ok");
}

}  // namespace
}  // namespace spingrasp::storage
