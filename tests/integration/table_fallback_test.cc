// The mating-point fallback end to end: a real coordinator (--mating-point fallback) and two real
// workers over Cyclone DDS on loopback build a two-point table in a real SQLite file, at the full
// table-generation solver budget, so that both branches of the fallback happen for real (not with a
// first pass forced to fail; planner/search's search_test does that on a made-up geometry):
// - (30, 45, 270, +4): a start from the Observation Point is feasible, so one pass is stored;
// - (60, 45, 270, +4): neither of 2 starts from the Observation Point is feasible (none of 20 on this
//   seed: docs/history/2026-12-21-coverage-solar-wings.md), so the same 2 draws run again with the
//   mating point free, stored as start_index 2 and 3, and one of them is feasible.
// Table seed 2, 2 starts: about 10 CPU-s in the workers and as much again for the in-process
// reference below. The rows are not copied from a run: they are compared with the same search run
// in this process, and the test first checks that this reference still falls back where it should
// (a change of the solver can move a point; then pick another with build/bin/region_scan, e.g.
// `region_scan run --csv F --seed 2 --starts 2 --points "..."` with and without --mating-point).
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "planner/model/scenario.h"
#include "planner/search/global_search.h"
#include "planner/search/search_json.h"
#include "storage/database.h"
#include "tests/integration/table_support.h"

namespace spingrasp::integration {
namespace {

constexpr int kStarts = 2;
constexpr std::uint64_t kSeed = 2;

class TableFallbackTest : public TableTest {};

TEST_F(TableFallbackTest, OnlyThePointTheObservationPointCannotReachFallsBackAndItsEntryHasAMatingPoint) {
  const std::string grid = TestEnv::Dir() + "/fallback-grid";
  {
    std::ofstream out(grid);
    out << "format: spingrasp-grid 1\nname: fallback-pair\ncartesian:\n  points: [[30, 45], [60, 45]]\n"
           "phi3_deg: [270]\nspin_deg_s: [4]\n";
  }
  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/fallback.db";
  args.grid = grid;
  args.starts = kStarts;
  args.seed = kSeed;
  args.max_iterations = SolverOptions::TableGeneration().max_iterations;  // the preset's, as region_scan
  args.mating_point = "fallback";
  args.lease_s = 6.0;

  // The reference first: if the points no longer exercise both branches, the table would prove little.
  const Scenario scenario = LoadScenario(args.scenario);
  SearchOptions options;
  options.starts = kStarts;
  options.seed = kSeed;
  SetMatingPointMode(MatingPointMode::kFallback, &options);
  options.stage1_stall = TableStage1StallRule();  // the coordinator's default
  const SearchResult found = RunSearch(scenario, GraspTask::FromDegrees(30, 45, 270, 4), options);
  const SearchResult fell_back = RunSearch(scenario, GraspTask::FromDegrees(60, 45, 270, 4), options);
  ASSERT_FALSE(found.second_pass) << "(30, 45, 270, +4) no longer has a feasible start from the Observation "
                                     "Point within 2 starts: "
                                  << found.SummaryLine();
  ASSERT_GT(found.feasible_count, 0);
  ASSERT_TRUE(fell_back.second_pass) << "(60, 45, 270, +4) now has a feasible start from the Observation Point: "
                                     << fell_back.SummaryLine();
  ASSERT_GT(fell_back.feasible_count, 0) << "the mating point no longer reaches (60, 45, 270, +4) within 2 starts: "
                                         << fell_back.SummaryLine();

  Process& w1 = AddWorker("fallback-w1");
  Process& w2 = AddWorker("fallback-w2");
  coordinator = StartCoordinator(args, "fallback_coordinator");
  ASSERT_TRUE(WaitUntil([&] { return coordinator->Exited(); }, Seconds(220)));
  ASSERT_EQ(coordinator->WaitExit(Seconds(1)), std::optional<int>(0)) << "the coordinator did not finish the table";
  ExpectWorkersStopCleanly();

  const std::string& db = args.db;
  EXPECT_EQ(Query(db, "PRAGMA integrity_check"), (std::vector<std::vector<std::string>>{{"ok"}}));
  EXPECT_EQ(Query(db, "SELECT name, search_passes, json_extract(solver_options, '$.free_mating_point'), status "
                      "FROM tables"),
            (std::vector<std::vector<std::string>>{{"test", "2", "fallback", "complete"}}));
  const std::string coordinator_log = coordinator->Log();
  EXPECT_EQ(LinesWith(coordinator_log, "task 1 fell back to the mating point: no start of 2").size(), 1u)
      << coordinator_log;
  EXPECT_EQ(LinesWith(coordinator_log, "task 0 fell back").size(), 0u);
  EXPECT_FALSE(LinesWith(coordinator_log, "fell back to the mating point at 1").empty());
  EXPECT_EQ(LinesWith(w1.Log() + w2.Log(), "running them again with the mating point free").size(), 1u);

  // Every stored row equals the reference's start, the second pass's with its mating point.
  const auto tasks = Query(db, "SELECT task_id, phi1_deg FROM tasks ORDER BY task_id");
  ASSERT_EQ(tasks.size(), 2u);
  for (const auto& t : tasks) {
    const SearchResult& expected = std::stod(t[1]) == 30.0 ? found : fell_back;
    const auto rows = Query(db,
                            "SELECT start_index, seed, approach_status, stabilisation_status, feasible, gamma_margin, "
                            "iterations_approach, p1, mating_point_x, mating_point_z FROM starts WHERE task_id = " +
                                t[0] + " ORDER BY start_index");
    ASSERT_EQ(rows.size(), expected.starts.size()) << "task " << t[0];
    for (size_t i = 0; i < rows.size(); ++i) {
      SCOPED_TRACE("task " + t[0] + " start " + std::to_string(i));
      const StartOutcome& s = expected.starts[i];
      const auto& row = rows[i];
      EXPECT_EQ(std::stoi(row[0]), s.start_index);
      EXPECT_EQ(static_cast<std::uint64_t>(std::stoll(row[1])), s.seed);
      EXPECT_EQ(row[2], ToString(s.approach_status));
      EXPECT_EQ(row[3], StabilisationStatusName(s.stabilisation_status));
      EXPECT_EQ(row[4], s.feasible ? "1" : "0");
      if (Converged(s.approach_status)) {
        EXPECT_EQ(std::stod(row[5]), s.gamma_margin);
      }
      EXPECT_EQ(std::stoi(row[6]), s.iterations_approach);
      const std::vector<double> p1 = nlohmann::json::parse(row[7]).get<std::vector<double>>();
      ASSERT_EQ(p1.size(), static_cast<size_t>(s.p1.size()));
      for (size_t k = 0; k < p1.size(); ++k) EXPECT_EQ(p1[k], s.p1(k)) << "p1[" << k << "]";
      ASSERT_EQ(row[8] != "NULL", s.mating_point.has_value());
      ASSERT_EQ(s.mating_point.has_value(), s.start_index >= kStarts);
      if (s.mating_point) {
        EXPECT_EQ(std::stod(row[8]), (*s.mating_point)(0));
        EXPECT_EQ(std::stod(row[9]), (*s.mating_point)(1));
      }
    }
  }
  // The second pass repeats the first pass's draws: start kStarts + i has the seed of start i.
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts a JOIN starts b ON a.task_id = b.task_id "
                         "AND b.start_index = a.start_index + 2 AND b.seed = a.seed"),
            kStarts);

  // The look-up: the point that fell back is served from its second pass, with the mating point the
  // daemon plans from; the other from the Observation Point, without one.
  storage::Database read(db, storage::DatabaseOptions{storage::OpenMode::kReadOnly});
  const auto entries = read.LookupEntries(read.FindTable("test")->table_id);
  ASSERT_EQ(entries.size(), 2u);
  for (const storage::LookupEntry& e : entries) {
    const bool second = e.key.phi1_deg == 60.0;
    const SearchResult& expected = second ? fell_back : found;
    ASSERT_GE(expected.best_by_margin, 0);
    const StartOutcome& best = expected.starts[expected.best_by_margin];
    EXPECT_EQ(e.start_index, best.start_index);
    EXPECT_EQ(e.start_index >= kStarts, second);
    ASSERT_EQ(e.mating_point.has_value(), second);
    if (second) {
      EXPECT_EQ(e.mating_point->x, (*best.mating_point)(0));
      EXPECT_EQ(e.mating_point->z, (*best.mating_point)(1));
    }
  }
}

}  // namespace
}  // namespace spingrasp::integration
