// A bounded chaos test (docs/reliability.md points 1, 2, 3, 5 and 6 together): the tiny table is
// built once undisturbed, and once while a seeded schedule kill -9s workers and the coordinator (each
// restarted at once, as a supervisor would). Every task must end done, every (task, start) stored
// exactly once, the stored rows equal to the undisturbed build's (results are deterministic: same
// seed, same rows, whichever attempt or worker committed them), and the database intact.
//
// The kills are placed by event, not by the clock: the disturbed build's workers hold each attempt
// after its search, before its result is sent (the hold hook), so every kill falls while a worker is
// inside a task and the table cannot be complete. Some held attempts are released just before a
// kill, so that a commit races it. The schedule is the same on any machine: 8 kills.
#include <csignal>
#include <iostream>
#include <random>
#include <string>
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
  args.max_iterations = 20;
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

  // 2. Disturbed: 8 kills, each of the coordinator (1 in 3) or of a worker, each while an attempt is held.
  args.db = TestEnv::Dir() + "/chaos.db";
  const HoldGate gate(TestEnv::Dir() + "/chaos-hold");
  std::mt19937 rng(20261220);
  std::vector<std::string> ids = {"chaos-w1", "chaos-w2"};
  for (const std::string& id : ids) AddWorker(id, {gate.Env()});
  int restarts = 0;
  coordinator = StartCoordinator(args, "chaos_coordinator_0");
  constexpr int kKills = 8;
  // At most 2 of the 4 tasks are let through while the kills go on, so that an attempt is always
  // about to be held: the table cannot complete before the last kill.
  constexpr int kMaxReleased = 2;
  int coordinator_kills = 0, worker_kills = 0, released = 0;
  for (int event = 0; event < kKills; ++event) {
    const std::optional<std::string> held = gate.WaitHeld(Seconds(180));
    ASSERT_TRUE(held) << "no worker held an attempt before kill " << event + 1;
    ASSERT_FALSE(coordinator->Exited()) << "the table completed with attempts held";
    if (released < kMaxReleased && std::uniform_int_distribution<int>(0, 1)(rng) == 1) {
      gate.Release(*held);  // its result goes out now and races the kill below
      ++released;
    }
    if (std::uniform_int_distribution<int>(0, 2)(rng) == 0) {
      coordinator->Signal(SIGKILL);
      coordinator->WaitExit(Seconds(30));
      coordinator = StartCoordinator(args, "chaos_coordinator_" + std::to_string(++restarts));
      ++coordinator_kills;
    } else {
      const std::size_t k = std::uniform_int_distribution<std::size_t>(0, ids.size() - 1)(rng);
      workers[k]->Signal(SIGKILL);
      ASSERT_TRUE(WaitUntil([&] { return workers[k]->Exited(); }, Seconds(30)));
      gate.Forget(ids[k]);
      workers[k] = StartWorker(ids[k], {gate.Env()});
      ++worker_kills;
    }
  }
  std::cerr << "chaos: " << coordinator_kills << " coordinator kills, " << worker_kills << " worker kills, "
            << released << " held attempts released just before a kill\n";
  gate.Open();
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
  EXPECT_EQ(coordinator_kills + worker_kills, kKills);
  EXPECT_GT(coordinator_kills, 0) << "the seeded schedule no longer kills the coordinator";
  EXPECT_GT(worker_kills, 0) << "the seeded schedule no longer kills a worker";
}

}  // namespace
}  // namespace spingrasp::integration
