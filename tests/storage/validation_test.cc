// Bad input: NaN / inf / negative values and malformed specs throw naming the field and write
// nothing; scenario and table-spec conflicts are refused with what differs.
#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "storage/database.h"
#include "test_support.h"

namespace spingrasp::storage {
namespace {

using testing::ThrowsWith;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(ValidationTest, BadStartValuesAreNamedAndNothingIsWritten) {
  testing::TempDir dir;
  const std::string path = dir.File("bad.db");
  Database db(path);
  const std::int64_t table_id = testing::MakeTable(db, 1, 3);
  ASSERT_TRUE(db.LeaseNextPending(table_id, "w1", 200.0, 100.0));
  std::mt19937_64 rng(1);
  const std::vector<StartRow> good = testing::SampleStarts(3, rng);

  struct Case {
    std::function<void(StartRow&)> spoil;
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](StartRow& r) { r.gamma_margin = kNaN; }, "starts[1].gamma_margin is nan"},
      {[](StartRow& r) { r.gamma_energy = kInf; }, "starts[1].gamma_energy is inf"},
      {[](StartRow& r) { r.time_s = kNaN; }, "starts[1].time_s"},
      {[](StartRow& r) { r.time_s = -0.5; }, "starts[1].time_s is -0.5, must be >= 0"},
      {[](StartRow& r) { r.worst_violation = -kInf; }, "starts[1].worst_violation"},
      {[](StartRow& r) { r.p1[2] = kNaN; }, "starts[1].p1[2]"},
      {[](StartRow& r) { (*r.p3)[0] = kInf; }, "starts[1].p3[0]"},
      {[](StartRow& r) { r.iterations_approach = -1; }, "starts[1].iterations_approach is -1"},
      {[](StartRow& r) { r.iterations_stabilisation = -3; }, "starts[1].iterations_stabilisation"},
      {[](StartRow& r) { r.found_order = -1; }, "starts[1].found_order"},
      {[](StartRow& r) { r.start_index = -1; }, "starts[1].start_index is -1"},
      {[](StartRow& r) { r.approach_status.clear(); }, "starts[1].approach_status is '', not one of solved"},
      {[](StartRow& r) { r.approach_status = "converged"; }, "starts[1].approach_status is 'converged', not one of"},
      // An approach is always attempted: only the stabilisation may be unplanned.
      {[](StartRow& r) { r.approach_status = "not_planned"; }, "starts[1].approach_status is 'not_planned'"},
      {[](StartRow& r) { r.stabilisation_status = "not_run"; },
       "starts[1].stabilisation_status is 'not_run', not one of solved"},
      {[](StartRow& r) { r.gamma_margin.reset(); }, "starts[1].gamma_margin is missing"},
      {[](StartRow& r) { r.mating_point = MatingPoint{kNaN, 0.0}; }, "starts[1].mating_point.x is nan"},
      {[](StartRow& r) { r.mating_point = MatingPoint{0.0, -kInf}; }, "starts[1].mating_point.z is -inf"},
  };
  for (const Case& c : cases) {
    std::vector<StartRow> rows = good;
    c.spoil(rows[1]);
    EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
        [&] { db.CommitResult(table_id, 0, "w1", 1, rows, testing::kTimings); },
        {"CommitResult", c.field}));
  }
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db.CommitResult(table_id, 0, "w1", 1, good, CommitTimings{kNaN, 1.0}); },
      {"timings.finished_at"}));
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db.CommitResult(table_id, 0, "w1", 1, good, CommitTimings{1.0, -2.0}); },
      {"timings.elapsed_s"}));
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db.CommitResult(table_id, 0, "", 1, good, testing::kTimings); }, {"worker is empty"}));

  const auto task = db.Task(table_id, 0);
  EXPECT_EQ(task->state, TaskState::kLeased);
  EXPECT_EQ(task->duplicates, 0);
  EXPECT_TRUE(db.StartsOf(table_id, 0).empty());
  EXPECT_EQ(testing::RawDb(path).Int("SELECT count(*) FROM starts"), 0);
  EXPECT_EQ(db.IntegrityCheck(), "ok");
  EXPECT_EQ(db.CommitResult(table_id, 0, "w1", 1, good, testing::kTimings),
            CommitOutcome::kCommitted);
}

TEST(ValidationTest, BadGridPointsAreNamedAndNoTableIsCreated) {
  Database db(":memory:");
  db.PutScenario(testing::kScenarioHash, "reference", testing::kScenarioContent);
  const TableSpec spec = testing::SampleSpec();
  auto points = testing::SamplePoints(5);
  points[3].phi2_deg = kNaN;
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>([&] { db.CreateTable(spec, points); },
                                                {"CreateTable", "points[3].phi2_deg is nan"}));
  points = testing::SamplePoints(5);
  points[4].spin_deg_s = -kInf;
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>([&] { db.CreateTable(spec, points); },
                                                {"points[4].spin_deg_s"}));
  points = testing::SamplePoints(5);
  points[2].task_id = 0;
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>([&] { db.CreateTable(spec, points); },
                                                {"points[2].task_id 0 is repeated"}));
  points = testing::SamplePoints(5);
  points[1].task_id = -4;
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>([&] { db.CreateTable(spec, points); },
                                                {"points[1].task_id is -4"}));
  points = testing::SamplePoints(5);
  points[4] = points[1];
  points[4].task_id = 40;
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>([&] { db.CreateTable(spec, points); },
                                                {"points[4]", "repeats the key"}));
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>([&] { db.CreateTable(spec, {}); },
                                                {"no points"}));
  EXPECT_TRUE(db.ListTables().empty());
}

TEST(ValidationTest, BadSpecFieldsAreNamed) {
  Database db(":memory:");
  db.PutScenario(testing::kScenarioHash, "reference", testing::kScenarioContent);
  const auto points = testing::SamplePoints(2);
  const auto expect_field = [&](std::function<void(TableSpec&)> spoil, const std::string& field) {
    TableSpec spec = testing::SampleSpec();
    spoil(spec);
    EXPECT_TRUE(ThrowsWith<std::invalid_argument>([&] { db.CreateTable(spec, points); },
                                                  {"CreateTable", field}));
  };
  expect_field([](TableSpec& s) { s.starts_per_task = 0; }, "starts_per_task is 0");
  expect_field([](TableSpec& s) { s.starts_per_task = -5; }, "starts_per_task is -5");
  expect_field([](TableSpec& s) { s.grid_spec["step"] = {1.0, kNaN}; }, "grid_spec.step[1]");
  expect_field([](TableSpec& s) { s.solver_options["tol"] = kInf; }, "solver_options.tol");
  expect_field([](TableSpec& s) { s.name.clear(); }, "name is empty");
  expect_field([](TableSpec& s) { s.build_version.clear(); }, "build_version is empty");
  expect_field([](TableSpec& s) { s.grid_spec["label"] = std::string("\xff\xfe"); }, "grid_spec");
  EXPECT_TRUE(db.ListTables().empty());
}

TEST(ValidationTest, BadQueueArgumentsAreNamed) {
  Database db(":memory:");
  const std::int64_t table_id = testing::MakeTable(db, 1);
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db.LeaseNextPending(table_id, "w1", kNaN, 1.0); }, {"lease_deadline"}));
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db.LeaseNextPending(table_id, "w1", 5.0, kNaN); }, {"now"}));
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db.LeaseNextPending(table_id, "", 5.0, 1.0); }, {"worker is empty"}));
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db.RenewLease(table_id, 0, "w1", 1, kInf); }, {"new_deadline"}));
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db.ExpireLeases(table_id, kNaN, 3); }, {"now"}));
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db.ReleaseWorkerTasks("w1", -1); }, {"max_attempts is -1"}));
  EXPECT_EQ(db.Progress(table_id).pending, 1);
}

TEST(ValidationTest, ScenarioHashWithOtherContentIsAConflict) {
  testing::TempDir dir;
  const std::string path = dir.File("scenario.db");
  Database db(path);
  db.PutScenario("h1", "reference", "content A");
  db.PutScenario("h1", "renamed", "content A");  // Idempotent.
  EXPECT_TRUE(ThrowsWith<ConflictError>([&] { db.PutScenario("h1", "reference", "content B"); },
                                        {"PutScenario", "'h1'", "different content"}));
  const auto stored = db.GetScenario("h1");
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->content, "content A");
  EXPECT_EQ(stored->name, "reference");
  EXPECT_EQ(testing::RawDb(path).Int("SELECT count(*) FROM scenarios"), 1);
  EXPECT_THROW(db.PutScenario("", "x", "y"), std::invalid_argument);
}

TEST(ValidationTest, ResumeReturnsTheTableOnlyForTheSameSpec) {
  Database db(":memory:");
  const std::int64_t table_id = testing::MakeTable(db, 2);
  TableSpec spec = testing::SampleSpec();

  EXPECT_EQ(db.ResumeTable(spec).table_id, table_id);
  spec.build_version = "0.2.0";  // A newer build may resume (informational field).
  spec.grid_spec["phi1_deg"] = {30.0, 60.0};  // Same numbers written as floats.
  EXPECT_EQ(db.ResumeTable(spec).table_id, table_id);

  spec.seed += 1;
  spec.starts_per_task = 7;
  EXPECT_TRUE(ThrowsWith<ConflictError>([&] { db.ResumeTable(spec); },
                                        {"ResumeTable", "'demo'", "seed (stored 20240601, given "
                                         "20240602)",
                                         "starts_per_task (stored 3, given 7)"}));
  spec = testing::SampleSpec();
  spec.grid_spec["phi3_deg"] = {0, 45};
  EXPECT_TRUE(ThrowsWith<ConflictError>([&] { db.ResumeTable(spec); }, {"grid_spec"}));
  spec = testing::SampleSpec();
  spec.scenario_hash = "sha256:other";
  EXPECT_TRUE(ThrowsWith<ConflictError>([&] { db.ResumeTable(spec); }, {"scenario_hash"}));
  spec = testing::SampleSpec();
  spec.solver_options["tol"] = 1e-8;
  EXPECT_TRUE(ThrowsWith<ConflictError>([&] { db.ResumeTable(spec); }, {"solver_options"}));

  EXPECT_TRUE(ThrowsWith<ConflictError>(
      [&] { db.CreateTable(testing::SampleSpec(), testing::SamplePoints(2)); },
      {"CreateTable", "already exists"}));
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>(
      [&] { db.ResumeTable(testing::SampleSpec("nope")); }, {"no table named 'nope'"}));
}

TEST(ValidationTest, TableStatusAndListing) {
  Database db(":memory:");
  const std::int64_t first = testing::MakeTable(db, 1, 3, "first");
  const std::int64_t second = db.CreateTable(testing::SampleSpec("second"), testing::SamplePoints(1));
  db.SetTableStatus(first, TableStatus::kComplete);
  const auto tables = db.ListTables();
  ASSERT_EQ(tables.size(), 2u);
  EXPECT_EQ(tables[0].table_id, first);
  EXPECT_EQ(tables[0].status, TableStatus::kComplete);
  EXPECT_EQ(tables[1].table_id, second);
  EXPECT_EQ(tables[1].status, TableStatus::kBuilding);
  EXPECT_EQ(tables[1].spec.seed, testing::SampleSpec().seed);
  EXPECT_EQ(tables[1].spec.solver_options, testing::SampleSpec().solver_options);
  EXPECT_THROW(db.SetTableStatus(second + 10, TableStatus::kFailed), std::invalid_argument);
}

}  // namespace
}  // namespace spingrasp::storage
