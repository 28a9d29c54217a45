// End to end: a real coordinator and two real workers over Cyclone DDS on loopback build a tiny
// table (4 grid points x 2 starts, 5 solver iterations) in a real SQLite file. Checked against
// independent paths: the look-up view against plain SQL over the starts, and every stored row
// against the same start run in this process with RunStart (same seed -> identical outcome).
#include <cmath>
#include <csignal>
#include <set>

#include <nlohmann/json.hpp>

#include "planner/model/scenario.h"
#include "planner/search/global_search.h"
#include "planner/search/search_json.h"
#include "proto/messages.h"
#include "proto/validate.h"
#include "tests/integration/table_support.h"

namespace spingrasp::integration {
namespace {

constexpr int kStarts = 2;
constexpr int kMaxIterations = 5;
constexpr std::uint64_t kSeed = 11;

class TableEndToEndTest : public TableTest {};

TEST_F(TableEndToEndTest, TwoWorkersCompleteTinyGridWithRowsEqualToInProcessRuns) {
  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/end_to_end.db";
  args.starts = kStarts;
  args.max_iterations = kMaxIterations;
  args.seed = kSeed;
  args.lease_s = 6.0;
  // A monitor on the coordinator's status topic, as an operator's tool would be.
  dds::Participant participant(TestEnv::Domain());
  dds::Topic<spingrasp_msg_CoordinatorStatus> status_topic(participant);
  dds::Reader<spingrasp_msg_CoordinatorStatus> status_reader(participant, status_topic);
  std::optional<dds::Owned<spingrasp_msg_CoordinatorStatus>> last_status;

  Process& w1 = AddWorker("e2e-w1");
  Process& w2 = AddWorker("e2e-w2");
  coordinator = StartCoordinator(args, "end_to_end_coordinator");
  const bool exited = WaitUntil(
      [&] {
        for (auto& s : status_reader.Take()) last_status = std::move(s);
        return coordinator->Exited();
      },
      Seconds(240));
  ASSERT_TRUE(exited);
  WaitUntil(
      [&] {
        for (auto& s : status_reader.Take()) last_status = std::move(s);
        return last_status && (*last_status)->done == 4;
      },
      Seconds(5));
  ASSERT_EQ(coordinator->WaitExit(Seconds(1)), std::optional<int>(0)) << "the coordinator did not finish the table";
  ASSERT_TRUE(last_status.has_value()) << "no CoordinatorStatus seen";
  EXPECT_EQ(dds::ValidateCoordinatorStatus(**last_status), "");
  EXPECT_EQ(dds::GetString((*last_status)->table_name), "test");
  EXPECT_EQ((*last_status)->done, 4);
  EXPECT_EQ((*last_status)->total, 4);
  EXPECT_EQ((*last_status)->failed, 0);
  EXPECT_EQ((*last_status)->eta_s, 0.0);
  ExpectWorkersStopCleanly();

  const std::string& db = args.db;
  EXPECT_EQ(Query(db, "PRAGMA integrity_check"), (std::vector<std::vector<std::string>>{{"ok"}}));
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tables WHERE name = 'test' AND status = 'complete'"), 1);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks"), 4);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done' AND result_attempt IS NOT NULL"), 4);
  // Exactly one set of starts per task: every index once (the primary key forbids a second row).
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts"), 4 * kStarts);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM (SELECT task_id FROM starts GROUP BY task_id HAVING count(*) = " +
                             std::to_string(kStarts) + " AND min(start_index) = 0 AND max(start_index) = " +
                             std::to_string(kStarts - 1) + ")"),
            4);
  EXPECT_EQ(QueryInt(db, "SELECT sum(duplicates) FROM tasks"), 0);
  // Every worker that committed a task says so in its log, once per task.
  const size_t acked = LinesWith(w1.Log(), "ack committed").size() + LinesWith(w2.Log(), "ack committed").size();
  EXPECT_EQ(acked, 4u);

  // The look-up view has one entry per grid point with a feasible start, and that entry is the
  // feasible start of least Gamma_margin (ties: lowest index), computed here without the view.
  const auto view = Query(db, "SELECT task_id, start_index FROM lookup ORDER BY task_id");
  const auto expected_view = Query(db,
                                   "SELECT s.task_id, (SELECT s2.start_index FROM starts s2 WHERE s2.task_id = s.task_id "
                                   "AND s2.feasible = 1 ORDER BY s2.gamma_margin, s2.start_index LIMIT 1) "
                                   "FROM starts s WHERE s.feasible = 1 GROUP BY s.task_id ORDER BY s.task_id");
  EXPECT_EQ(view, expected_view);

  // The stored rows equal the same starts run in this process.
  const Scenario scenario = LoadScenario(args.scenario);
  SearchOptions options;
  options.starts = kStarts;
  options.seed = kSeed;
  options.solver.max_iterations = kMaxIterations;
  options.stage1_stall = TableStage1StallRule();  // the coordinator's default
  const auto tasks = Query(db, "SELECT task_id, phi1_deg, phi2_deg, phi3_deg, spin_deg_s FROM tasks ORDER BY task_id");
  ASSERT_EQ(tasks.size(), 4u);
  for (const auto& t : tasks) {
    const GraspTask task =
        GraspTask::FromDegrees(std::stod(t[1]), std::stod(t[2]), std::stod(t[3]), std::stod(t[4]));
    const auto rows = Query(db,
                            "SELECT start_index, seed, approach_status, stabilisation_status, feasible, "
                            "gamma_margin, gamma_energy, iterations_approach, p1, worst_violation "
                            "FROM starts WHERE task_id = " + t[0] + " ORDER BY start_index");
    ASSERT_EQ(rows.size(), static_cast<size_t>(kStarts));
    for (int i = 0; i < kStarts; ++i) {
      SCOPED_TRACE("task " + t[0] + " start " + std::to_string(i));
      const StartOutcome expected = RunStart(scenario, task, i, options);
      const auto& row = rows[i];
      EXPECT_EQ(std::stoi(row[0]), i);
      EXPECT_EQ(static_cast<std::uint64_t>(std::stoll(row[1])), expected.seed);
      EXPECT_EQ(row[2], ToString(expected.approach_status));
      EXPECT_EQ(row[3], StabilisationStatusName(expected.stabilisation_status));
      EXPECT_EQ(row[4], expected.feasible ? "1" : "0");
      if (Converged(expected.approach_status)) {
        EXPECT_EQ(std::stod(row[5]), expected.gamma_margin);
        EXPECT_EQ(std::stod(row[6]), expected.gamma_energy);
      } else {
        EXPECT_EQ(row[5], "NULL") << "an unvalidated start has no Gamma_margin";
      }
      EXPECT_EQ(std::stoi(row[7]), expected.iterations_approach);
      const std::vector<double> p1 = nlohmann::json::parse(row[8]).get<std::vector<double>>();
      ASSERT_EQ(p1.size(), static_cast<size_t>(expected.p1.size()));
      for (size_t k = 0; k < p1.size(); ++k) EXPECT_EQ(p1[k], expected.p1(k)) << "p1[" << k << "]";
      if (std::isfinite(expected.worst_violation)) {
        EXPECT_EQ(std::stod(row[9]), expected.worst_violation);
      } else {
        EXPECT_EQ(row[9], "NULL");
      }
    }
  }
}

}  // namespace
}  // namespace spingrasp::integration
