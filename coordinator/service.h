// The coordinator process: loads the scenario and the grid, creates or resumes the table, then
// serves it over DDS until every task is done or failed (with exit_when_done) or a SIGINT/SIGTERM
// arrives. One coordinator per DDS domain: workers take work from whoever answers.
//
// Per loop turn (a waitset over the three readers, a stop guard and a 1 s timeout for the sweep):
// results first (commit, then acknowledge), then heartbeats and lost workers, then work requests,
// then expired leases, progress on stderr and the CoordinatorStatus topic.
#pragma once

#include <dds/dds.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coordinator/dispatcher.h"
#include "coordinator/grid.h"
#include "planner/model/scenario.h"
#include "planner/search/global_search.h"
#include "proto/messages.h"
#include "protocol/solver_options.h"
#include "storage/database.h"

namespace spingrasp::coordinator {

struct CoordinatorOptions {
  std::string db_path = "out/spingrasp.db";
  std::string scenario_path = "scenarios/reference/scenario.yaml";
  std::string grid_path = "grids/paper-demo";
  std::string table_name;  // empty: DefaultTableName()
  int starts = 100;
  std::uint64_t seed = 1;
  std::optional<int> max_iterations;  // solver budget override (tests, demos)
  // --mating-point: where the table's search starts the Servicer (TableOptions, MatingPointMode):
  // off, the paper's table, at the Observation Point; free, the mating point an NLP variable at every
  // point; fallback, freed only where the Observation Point's starts find nothing. Part of the
  // table's definition.
  MatingPointMode mating_point = MatingPointMode::kOff;
  // --stage1-stall: the stage-1 stall rule of the table's search (SearchOptions::stage1_stall).
  // Part of the table's definition; tables built before it have it off.
  StallRule stage1_stall = TableStage1StallRule();
  // --linear-solver: the KKT systems' solver of the table's search (SolverOptions::linear_solver).
  // Part of the table's definition; tables built before it have MUMPS.
  SolverOptions::LinearSolver linear_solver = SolverOptions::TableGeneration().linear_solver;
  // Deadline of one attempt [s] (--attempt-timeout-s); nullopt: DefaultAttemptTimeoutS of the
  // table's starts and solver options (protocol/solver_options.h).
  std::optional<double> attempt_timeout_s;
  DispatchOptions dispatch;
  dds_domainid_t domain = 0;
  bool exit_when_done = false;
  double progress_period_s = 10.0;  // a progress line at least this often
};

// "<grid>-s<starts>-seed<seed>" plus "-it<n>" when max_iterations is set, "-mp" with the mating point
// free and "-mpf" with the fallback, "-nostall" with the stage-1 stall rule off and "-stall<W>" with
// another than the default, "-<solver>" with another linear solver than the default, so that runs
// with other settings get their own table instead of a resume conflict.
std::string DefaultTableName(const std::string& grid_name, const CoordinatorOptions& options);

// Everything a run needs, read and checked before the database is opened, so bad input writes nothing.
struct TableSetup {
  Scenario scenario;
  Grid grid;
  storage::TableSpec spec;
  protocol::TableOptions table_options;  // typed once: spec.solver_options is its JSON
  int p1_size = 0;  // approach parameters per start, from the scenario (checked on every result)
  double attempt_timeout_s = 0;  // the deadline of every attempt, > 0
  std::string attempt_timeout_origin;  // how it was chosen, for the log
};

// Throws GridError, ScenarioError or std::invalid_argument, naming the file and the field.
TableSetup PrepareTable(const CoordinatorOptions& options);

// Exit codes of spingrasp-coordinator (runtime/exit_codes.h): kExitOk every task done, kExitNegative
// every task done or failed and some failed, kExitBadInput arguments, grid, scenario or database
// unusable, kExitInternal a DDS or SQLite failure, kExitStopped stopped by a signal before the table
// was finished.

class CoordinatorService {
 public:
  // Opens the database (creating its folder), stores the scenario, creates or resumes the table and
  // puts its leased tasks back to pending. Throws storage errors (ConflictError for a resume with
  // another spec) and std::invalid_argument.
  CoordinatorService(const CoordinatorOptions& options, TableSetup setup);
  ~CoordinatorService();

  const storage::TableInfo& table() const;

  // Serves the table; returns kExitOk, kExitNegative or kExitStopped.
  int Run();

 private:
  struct Context;
  std::unique_ptr<Context> context_;
};

}  // namespace spingrasp::coordinator
