// A small real table for the tests of the executables that read one (the daemon, the tools): the
// reference scenario and two done grid points with one feasible start each (zero p1 of the right
// size: loadable, not a planned manoeuvre), optionally with task 1's p1 made not a list of numbers.
#pragma once

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <string>

#include "planner/model/scenario.h"
#include "protocol/result_codec.h"
#include "services/common/plan_service.h"
#include "storage/database.h"
#include "tests/services/command_support.h"

namespace spingrasp::services::testing {

// A database with the reference scenario and a done table of two grid points, one feasible start
// each; task 1's stored p1 is then made not a list of numbers (a "non-numeric p1").
inline void MakeSmallTable(const std::string& path, bool bad_row) {
  const Scenario scenario = LoadScenario(testing::SourcePath("scenarios/reference/scenario.yaml"));
  storage::Database db(path);
  db.PutScenario(scenario.content_hash, scenario.name, scenario.content);
  storage::TableSpec spec;
  spec.name = "t";
  spec.scenario_hash = scenario.content_hash;
  spec.grid_name = "two";
  spec.starts_per_task = 1;
  spec.build_version = "test";
  spec.seed = 1;
  const std::int64_t table = db.CreateTable(spec, {{0, 30, 0, 45, 4}, {1, 30, 0, 0, 4}});
  for (int k = 0; k < 2; ++k) {
    const auto lease = db.LeaseNextPending(table, "w", 2e9, 1e9);
    ASSERT_TRUE(lease);
    storage::StartRow row;
    row.seed = 7;
    row.approach_status = "solved";
    row.stabilisation_status = "not_planned";
    row.feasible = true;
    row.gamma_energy = 1.0;
    row.gamma_margin = 0.5;
    row.p1.assign(static_cast<std::size_t>(protocol::P1Size(scenario)), 0.0);
    db.CommitResult(table, lease->point.task_id, "w", lease->attempt, {row}, {1e9, 1.0});
  }
  if (!bad_row) return;
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "UPDATE starts SET p1 = '[0, \"nan\"]' WHERE task_id = 1", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
}

}  // namespace spingrasp::services::testing
