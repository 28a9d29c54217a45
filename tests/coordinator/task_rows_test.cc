// The coordinator's conversions between storage's rows and the protocol's types (coordinator/
// task_rows.h): each one and its inverse give back what they were given, through the wire form of
// the assignment and through a committed and re-read SQLite row as well; names that are no status
// are refused naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "coordinator/task_rows.h"
#include "planner/solver/solve_statuses.h"
#include "proto/validate.h"
#include "storage/database.h"
#include "tests/coordinator/dispatch_support.h"

namespace spingrasp::coordinator {
namespace {

void ExpectSameLease(const storage::Lease& a, const storage::Lease& b) {
  EXPECT_EQ(a.table_id, b.table_id);
  EXPECT_EQ(a.point.task_id, b.point.task_id);
  EXPECT_EQ(a.point.phi1_deg, b.point.phi1_deg);
  EXPECT_EQ(a.point.phi2_deg, b.point.phi2_deg);
  EXPECT_EQ(a.point.phi3_deg, b.point.phi3_deg);
  EXPECT_EQ(a.point.spin_deg_s, b.point.spin_deg_s);
  EXPECT_EQ(a.attempt, b.attempt);
  EXPECT_EQ(a.worker, b.worker);
  EXPECT_EQ(a.lease_deadline, b.lease_deadline);
}

void ExpectSameRecord(const protocol::StartRecord& a, const protocol::StartRecord& b) {
  EXPECT_EQ(a.start_index, b.start_index);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.approach_status, b.approach_status);
  EXPECT_EQ(a.stabilisation_status, b.stabilisation_status);
  EXPECT_EQ(a.feasible, b.feasible);
  EXPECT_EQ(a.gamma_energy, b.gamma_energy);
  EXPECT_EQ(a.gamma_margin, b.gamma_margin);
  EXPECT_EQ(a.p1, b.p1);
  EXPECT_EQ(a.p3, b.p3);
  EXPECT_EQ(a.iterations_approach, b.iterations_approach);
  EXPECT_EQ(a.iterations_stabilisation, b.iterations_stabilisation);
  EXPECT_EQ(a.time_s, b.time_s);
  EXPECT_EQ(a.worst_violation, b.worst_violation);
  ASSERT_EQ(a.mating_point.has_value(), b.mating_point.has_value());
  if (a.mating_point) {
    EXPECT_EQ(*a.mating_point, *b.mating_point);
  }
  EXPECT_EQ(a.found_order, b.found_order);
}

// Records that between them take every status (each approach status once, each stabilisation status
// and "not planned" once) and both sides of every optional field.
std::vector<protocol::StartRecord> VariedRecords(int p1_size) {
  std::vector<protocol::StartRecord> out;
  const int n = static_cast<int>(std::size(kAllSolveStatuses));
  for (int i = 0; i <= n; ++i) {
    protocol::StartRecord r;
    r.start_index = i;
    r.seed = 0xfedcba9876543210ULL - static_cast<std::uint64_t>(i);  // above INT64_MAX: stored by its bits
    r.approach_status = kAllSolveStatuses[i % n];
    if (i < n) r.stabilisation_status = kAllSolveStatuses[n - 1 - i];
    r.feasible = Converged(r.approach_status) && i % 2 == 0;
    if (r.feasible || i % 3 == 0) {
      r.gamma_energy = 0.5 + i;
      r.gamma_margin = 0.125 * i;
    }
    for (int k = 0; k < p1_size; ++k) r.p1.push_back(0.1 * k - i);
    if (i % 2 == 0) r.p3 = std::vector<double>(static_cast<std::size_t>(p1_size), -0.25 * i);
    r.iterations_approach = 10 + i;
    r.iterations_stabilisation = i;
    r.time_s = 0.75 * i;
    if (i % 3 != 1) r.worst_violation = 1e-9 * i;
    if (i % 2 == 1) r.mating_point = Vector2d(0.25 * i, -0.375);
    r.found_order = n - i;
    out.push_back(r);
  }
  return out;
}

TEST(TaskRowsTest, ALeaseBecomesTheAssignmentOfItsTableAndComesBackThroughTheWire) {
  storage::Lease lease;
  lease.table_id = 7;
  lease.point = storage::GridPoint{12, 30.0, -15.0, 45.0, -4.0};
  lease.attempt = 2;
  lease.worker = "host-1234";
  lease.lease_deadline = 1.5e9 + 0.25;
  storage::TableSpec spec;
  spec.scenario_hash = std::string(64, 'a');
  spec.starts_per_task = 5;
  spec.seed = 99;
  protocol::TableOptions options;
  options.mating_point = MatingPointMode::kFallback;
  options.solver.max_iterations = 23;
  spec.solver_options = protocol::TableOptionsToJson(options);

  const protocol::TaskSpec task = AssignmentOf(lease, spec, options, 321.0);
  EXPECT_EQ(task.n_starts, 5);
  EXPECT_EQ(task.seed, 99u);
  EXPECT_EQ(task.scenario_hash, spec.scenario_hash);
  EXPECT_EQ(task.attempt_timeout_s, 321.0);
  EXPECT_EQ(protocol::TableOptionsToJson(task.options), spec.solver_options);
  ExpectSameLease(LeaseOf(task), lease);

  // Through the message: what the worker decodes is the lease, the table's options and the deadline.
  const dds::Owned<spingrasp_msg_TaskAssignment> m = protocol::EncodeAssignment(task);
  EXPECT_EQ(dds::ValidateTaskAssignment(*m), "");
  ExpectSameLease(LeaseOf(protocol::TaskOf(*m)), lease);
  const protocol::TaskBudget budget = protocol::DecodeBudget(*m);
  EXPECT_EQ(budget.attempt_timeout_s, 321.0);
  EXPECT_EQ(protocol::TableOptionsToJson(budget.options), spec.solver_options);
}

TEST(TaskRowsTest, AStartRecordBecomesAStorageRowAndBack) {
  for (const protocol::StartRecord& record : VariedRecords(14)) {
    SCOPED_TRACE("start " + std::to_string(record.start_index));
    const storage::StartRow row = RowOf(record);
    // The names the schema CHECKs.
    EXPECT_TRUE(storage::IsApproachStatus(row.approach_status)) << row.approach_status;
    EXPECT_TRUE(storage::IsStabilisationStatus(row.stabilisation_status)) << row.stabilisation_status;
    EXPECT_EQ(row.stabilisation_status == storage::kNotPlannedStatus, !record.stabilisation_status);
    ASSERT_EQ(row.mating_point.has_value(), record.mating_point.has_value());
    if (row.mating_point) {
      EXPECT_EQ(row.mating_point->x, (*record.mating_point)(0));
      EXPECT_EQ(row.mating_point->z, (*record.mating_point)(1));
    }
    ExpectSameRecord(RecordOf(row), record);
  }
}

// The same round trip through SQLite: the rows commit (storage accepts every converted value) and
// read back as the records they were converted from.
TEST(TaskRowsTest, ConvertedRowsCommitAndReadBackAsTheirRecords) {
  const std::vector<protocol::StartRecord> records = VariedRecords(14);
  storage::Database db(":memory:");
  const storage::TableInfo table = test_support::CreateTestTable(
      db, "t", std::string(64, 'c'), "build", static_cast<int>(records.size()), {storage::GridPoint{0, 1, 2, 3, 4}});
  const auto lease = db.LeaseNextPending(table.table_id, "w", 1e9, 1.0);
  ASSERT_TRUE(lease);
  ASSERT_EQ(db.CommitResult(table.table_id, 0, "w", lease->attempt, RowsOf(records), storage::CommitTimings{2.0, 1.0}),
            storage::CommitOutcome::kCommitted);
  const std::vector<storage::StartRow> stored = db.StartsOf(table.table_id, 0);
  ASSERT_EQ(stored.size(), records.size());
  for (std::size_t i = 0; i < stored.size(); ++i) {
    SCOPED_TRACE("start " + std::to_string(i));
    ExpectSameRecord(RecordOf(stored[i]), records[i]);
  }
}

TEST(TaskRowsTest, ARowWhoseStatusIsNoPlannerStatusIsRefusedNamingTheField) {
  const storage::StartRow good = RowOf(VariedRecords(3).front());
  const std::pair<storage::StartRow, std::string> bad[] = {
      {[&] { storage::StartRow r = good; r.approach_status = "not_planned"; return r; }(),
       "StartRow.approach_status: 'not_planned' is a stabilisation status only"},
      {[&] { storage::StartRow r = good; r.approach_status = "Solved"; return r; }(),
       "StartRow.approach_status: unknown solve status 'Solved'"},
      {[&] { storage::StartRow r = good; r.stabilisation_status = ""; return r; }(),
       "StartRow.stabilisation_status: unknown solve status ''"},
  };
  for (const auto& [row, message] : bad) {
    try {
      RecordOf(row);
      ADD_FAILURE() << "accepted " << row.approach_status << " / " << row.stabilisation_status;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace spingrasp::coordinator
