// A bounded chaos test (issue 17 item 8, docs/reliability.md points 1, 2, 3, 5 and 6 together): the
// tiny table is built once undisturbed, and once while a seeded schedule kill -9s workers and the
// coordinator at random moments (each restarted at once, as a supervisor would). Every task must
// end done, every (task, start) stored exactly once, the stored rows equal to the undisturbed build's
// (results are deterministic: same seed, same rows, whichever attempt or worker committed them), and
// the database intact. The schedule is bounded (a fixed number of kills), so the test ends.
#include <csignal>
#include <iostream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/integration/table_support.h"

namespace spingrasp::integration {
namespace {

// What a start's row says, without the run's own measurements (time_s, found_order).
constexpr char kRows[] =
    "SELECT task_id, start_index, seed, approach_status, stabilisation_status, feasible, quote(gamma_energy), "
    "quote(gamma_margin), p1, quote(p3), iterations_approach, iterations_stabilisation, quote(worst_violation) "
    "FROM starts ORDER BY task_id, start_index";

class TableChaosTest : public TableTest {};

TEST_F(TableChaosTest, RandomKillsOfWorkersAndTheCoordinatorChangeNoRow) {
  CoordinatorArgs args;
  args.table = "chaos";
  args.starts = 3;
  args.max_iterations = 60;  // a task of some seconds, so that the kills fall inside the build
  args.max_attempts = 50;  // kills cost attempts; none may fail a task here
  args.lease_s = 3.0;

  // 1. Undisturbed.
  args.db = TestEnv::Dir() + "/calm.db";
  AddWorker("calm-w1");
  AddWorker("calm-w2");
  coordinator = StartCoordinator(args, "calm_coordinator");
  ASSERT_EQ(coordinator->WaitExit(Seconds(200)), std::optional<int>(0)) << coordinator->Log();
  ExpectWorkersStopCleanly("undisturbed build");
  workers.clear();
  const auto calm = Query(args.db, kRows);
  ASSERT_EQ(calm.size(), 12u);

  // 2. Disturbed: 8 kills at seeded moments, each of the coordinator (1 in 3) or of a worker.
  args.db = TestEnv::Dir() + "/chaos.db";
  std::mt19937 rng(20261220);
  std::vector<std::string> ids = {"chaos-w1", "chaos-w2"};
  for (const std::string& id : ids) AddWorker(id);
  int restarts = 0;
  coordinator = StartCoordinator(args, "chaos_coordinator_0");
  int coordinator_kills = 0, worker_kills = 0;
  for (int event = 0; event < 8; ++event) {
    std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(200, 1500)(rng)));
    if (coordinator->Exited()) break;  // the table is complete: nothing left to disturb
    if (std::uniform_int_distribution<int>(0, 2)(rng) == 0) {
      coordinator->Signal(SIGKILL);
      coordinator->WaitExit(Seconds(30));
      coordinator = StartCoordinator(args, "chaos_coordinator_" + std::to_string(++restarts));
      ++coordinator_kills;
    } else {
      const std::size_t k = std::uniform_int_distribution<std::size_t>(0, ids.size() - 1)(rng);
      workers[k]->Signal(SIGKILL);
      workers[k]->WaitExit(Seconds(30));
      workers[k] = StartWorker(ids[k]);
      ++worker_kills;
    }
  }
  std::cerr << "chaos: " << coordinator_kills << " coordinator kills, " << worker_kills << " worker kills\n";
  ASSERT_EQ(coordinator->WaitExit(Seconds(240)), std::optional<int>(0)) << coordinator->Log();
  ExpectWorkersStopCleanly("disturbed build");

  const std::string& db = args.db;
  std::cerr << "chaos: " << QueryInt(db, "SELECT sum(attempts) FROM tasks") << " attempts for 4 tasks, "
            << QueryInt(db, "SELECT sum(duplicates) FROM tasks") << " duplicate results dropped\n";
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done'"), 4);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts"), 12);
  EXPECT_EQ(QueryInt(db, "SELECT count(DISTINCT task_id * 1000 + start_index) FROM starts"), 12);
  EXPECT_EQ(Query(db, "PRAGMA integrity_check"), (std::vector<std::vector<std::string>>{{"ok"}}));
  const auto chaos = Query(db, kRows);
  EXPECT_EQ(chaos, calm) << "the disturbed build stored other rows than the undisturbed one";
  EXPECT_GT(coordinator_kills + worker_kills, 0);
}

}  // namespace
}  // namespace spingrasp::integration
