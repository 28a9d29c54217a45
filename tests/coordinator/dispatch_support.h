// Shared by the Dispatcher tests on an in-memory database (tests/coordinator/dispatcher_test.cc and
// the attempt-deadline ones in tests/integration/table_hang_test.cc): a table and results for it.
// Header-only, so that both test folders use it without a library of their own.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "coordinator/dispatcher.h"
#include "storage/database.h"

namespace spingrasp::coordinator::test_support {

// Creates table `name` (grid "g", seed 3, `starts` starts per task) over `points`, with its scenario
// `hash`, in `db`; returns it as stored.
inline storage::TableInfo CreateTestTable(storage::Database& db, const std::string& name, const std::string& hash,
                                          const std::string& build, int starts,
                                          const std::vector<storage::GridPoint>& points) {
  db.PutScenario(hash, "scenario", "content");
  storage::TableSpec spec;
  spec.name = name;
  spec.scenario_hash = hash;
  spec.grid_name = "g";
  spec.starts_per_task = starts;
  spec.seed = 3;
  spec.build_version = build;
  db.CreateTable(spec, points);
  return *db.FindTable(name);
}

// The result of `worker`'s attempt of a task of `table`: one well-formed row per start (iteration
// limit, no stabilisation planned; every p1 entry `p1_step` x the start index).
inline ResultSubmission TestResult(const storage::TableInfo& table, const std::string& worker, std::int64_t task_id,
                                   int attempt, double p1_step) {
  ResultSubmission r;
  r.table_id = table.table_id;
  r.task_id = task_id;
  r.attempt = attempt;
  r.worker = worker;
  r.scenario_hash = table.spec.scenario_hash;
  r.build_version = table.spec.build_version;
  r.elapsed_s = 1.0;
  for (int i = 0; i < table.spec.starts_per_task; ++i) {
    storage::StartRow row;
    row.start_index = i;
    row.seed = 100 + i;
    row.approach_status = "iteration_limit";
    row.stabilisation_status = "not_planned";
    row.p1 = std::vector<double>(14, p1_step * i);
    row.iterations_approach = 5;
    row.time_s = 0.1;
    row.found_order = i;
    r.rows.push_back(row);
  }
  return r;
}

}  // namespace spingrasp::coordinator::test_support
