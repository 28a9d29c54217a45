// spingrasp-coordinator: builds one look-up table with workers over DDS (docs/table-service.md).
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "coordinator/service.h"
#include "coordinator/writer_lock.h"
#include "proto/bind_address.h"
#include "proto/dds.h"
#include "protocol/build_version.h"
#include "runtime/cli_main.h"
#include "runtime/data_files.h"
#include "runtime/exit_codes.h"
#include "runtime/log_option.h"
#include "runtime/choice_option.h"
#include "storage/database_exit.h"
#include "storage/errors.h"

namespace spingrasp::coordinator {
namespace {

using runtime::kExitBadInput;

constexpr char kDescription[] =
    "spingrasp-coordinator: builds a look-up table. Loads a scenario and a grid file, creates (or\n"
    "resumes) the table in a SQLite database, announces the scenario on DDS and hands one grid point\n"
    "(task) at a time to each spingrasp-worker that asks, with a lease the worker's heartbeats renew.\n"
    "A task whose worker dies, hangs or is cut off goes back to pending when its lease expires or\n"
    "the worker's DDS liveliness is lost, or when the attempt runs past its deadline (a stuck solver:\n"
    "--attempt-timeout-s); after --max-attempts failed attempts it is marked failed with the reason.\n"
    "Each result is committed once (exactly once per task and start) before it is acknowledged.\n"
    "Kill it at any time and start it again with the same arguments: it resumes the table.\n"
    "One coordinator per DDS domain.";

constexpr char kFooter[] =
    "Exit codes: 0 table complete, 1 complete but some tasks failed, 2 bad arguments or input files, an\n"
    "unusable database file, or another coordinator holding the database file (by any path; nothing written),\n"
    "3 internal (DDS/SQLite) error, 4 stopped by SIGINT/SIGTERM before completion (docs/exit-codes.md).\n"
    "Grid file format: coordinator/grid.h. Example SQL: docs/table-service.md. Table state at any time:\n"
    "spingrasp-status --db FILE.";

int Run(int argc, char** argv) {
  CLI::App app{std::string(kDescription) + "\n" + dds::kConfigurationHelp};
  app.footer(std::string(kFooter) + "\n" + runtime::DataFileHelp());
  CoordinatorOptions o;
  app.add_option("--db", o.db_path, "SQLite database (created with its folder if missing)")->capture_default_str();
  app.add_option("--scenario", o.scenario_path, "scenario YAML (names its URDF)")->capture_default_str();
  app.add_option("--grid", o.grid_path, "grid file: grids/paper-demo (64 points), grids/full-560, grids/protocol-dense (320, the online protocol's region), grids/tiny")
      ->capture_default_str();
  app.add_option("--table", o.table_name,
                 "table name (default: <grid>-s<starts>-seed<seed>[-it<max-iterations>][-mp|-mpf]); an existing "
                 "table is resumed if scenario, grid, starts, seed, solver options, --mating-point, --stage1-stall and --linear-solver are equal")
      ->check(runtime::PlainText());
  app.add_option("--starts", o.starts, "random starts per grid point")
      ->check(runtime::Integer(1, spingrasp_msg_MAX_STARTS))
      ->capture_default_str();
  app.add_option("--seed", o.seed, "table seed (each start's seed derives from it, the grid point and the start index)")
      ->check(runtime::Unsigned())
      ->capture_default_str();
  app.add_option("--max-attempts", o.dispatch.max_attempts,
                 "attempts per task (crashed, timed-out or failed runs) before it is marked failed")
      ->check(runtime::Integer(1, 100))
      ->capture_default_str();
  app.add_option("--lease-s", o.dispatch.lease_s,
                 "lease length [s]; workers heartbeat every --heartbeat-s (default 2 s): keep the lease >= 4 of "
                 "their heartbeats, or it expires between them")
      ->check(runtime::Real(2.0, 86400.0))
      ->capture_default_str();
  double attempt_timeout_s = 0.0;
  app.add_option("--attempt-timeout-s", attempt_timeout_s,
                 "deadline of one attempt of a task [s], from its lease, whatever the heartbeats say: an "
                 "attempt past it counts as failed (timed out) and its worker abandons it. Default: starts "
                 "(twice them with --mating-point fallback) x 3 solves x the solver's max_cpu_time_s x 2 + "
                 "60 s (the whole CPU budget on a loaded host). 1..1e7")
      ->check(runtime::Real(1.0, 1e7));
  app.add_option("--domain", o.domain, "DDS domain id (0..230)")->check(runtime::Integer(0, 230))->capture_default_str();
  // 0 is the preset, as in deploy/run-local.sh and deploy/spingrasp.slurm, so that one command line
  // carries over between them; the preset's tables keep names without -it<N>.
  int max_iterations = 0;
  app.add_option("--max-iterations", max_iterations,
                 "solver iteration budget per start: 0 (the default) is the table-generation preset's (" +
                     std::to_string(SolverOptions::TableGeneration().max_iterations) +
                     " iterations, no -it<N> in the default table name); 1..100000 sets it (small values "
                     "for tests and demos; the default table name gets -it<N>)")
      ->check(runtime::Integer(0, 100000))
      ->capture_default_str();
  std::string mating_point = ToString(MatingPointMode::kOff);
  runtime::AddChoiceOption(app, "--mating-point", mating_point, {"off", "free", "fallback"},
                           ToString(MatingPointMode::kFree),
                           std::string(kMatingPointModesHelp) +
                               ". Part of the table's definition (a resume must repeat it); the default "
                               "table name gets -mp (free) or -mpf (fallback)");
  std::string stage1_stall = StallRuleText(o.stage1_stall);
  app.add_option("--stage1-stall", stage1_stall,
                 "stop a start's first approach stage once it has stalled: W,REDUCTION,INFEASIBILITY stops it "
                 "when the least primal infeasibility of its last W iterations is above INFEASIBILITY and "
                 "above REDUCTION x the least before them; off runs it to its iteration limit. Part of the "
                 "table's definition: tables built before the rule existed have it off, so resume them with "
                 "--stage1-stall off (and their --table name); the default table name gets -nostall (off) or "
                 "-stall<W> (another rule)")
      ->check(runtime::ParsedBy([](const std::string& text) { StallRuleFromText(text); }, "off or W,REDUCTION,INFEASIBILITY"))
      ->capture_default_str();
  std::string linear_solver = ToString(o.linear_solver);
  app.add_option("--linear-solver", linear_solver,
                 "the KKT systems' linear solver of every start's NLPs: kkt-ldl, sparse 1x1 and 2x2 pivots "
                 "with a dense Bunch-Kaufman tail (docs/numerics.md), or mumps, Ipopt's MUMPS. Part of the "
                 "table's definition: tables built before the option existed used mumps, so resume them with "
                 "--linear-solver mumps (and their --table name); the default table name gets -<solver> for "
                 "the other one")
      ->check(CLI::IsMember(LinearSolverNames()))
      ->capture_default_str();
  app.add_flag("--exit-when-done", o.exit_when_done, "exit once every task is done or failed (else serve until SIGINT)");
  app.add_option("--progress-s", o.progress_period_s, "print a progress line at least this often [s]")
      ->check(runtime::Real(0.5, 86400.0))
      ->capture_default_str();
  logging::AddLogFormatOption(app);
  bool version = false;
  app.add_flag("--version", version, "print the build version (workers must have the same) and exit");
  if (const auto code = runtime::ParseCommandLine(app, argc, argv)) return *code;
  if (version) {
    std::cout << protocol::BuildVersion() << "\n";
    return 0;
  }
  o.scenario_path = runtime::FindDataFile(o.scenario_path);
  o.grid_path = runtime::FindDataFile(o.grid_path);
  if (max_iterations > 0) o.max_iterations = max_iterations;
  o.mating_point = *MatingPointModeFromString(mating_point);  // checked by the option's validator
  o.stage1_stall = StallRuleFromText(stage1_stall);  // likewise
  o.linear_solver = *LinearSolverFromString(linear_solver);  // likewise
  if (app.count("--attempt-timeout-s") > 0) o.attempt_timeout_s = attempt_timeout_s;  // checked by PrepareTable

  TableSetup setup;
  try {
    setup = PrepareTable(o);
  } catch (const std::exception& e) {
    // GridError, ScenarioError and std::invalid_argument all name the file and the field.
    std::cerr << "spingrasp-coordinator: " << e.what() << "\n";
    return kExitBadInput;
  }
  // One writer per database, taken before the database is opened (a second coordinator must not
  // touch the first one's leases).
  std::unique_ptr<WriterLock> lock;
  try {
    const std::filesystem::path folder = std::filesystem::path(o.db_path).parent_path();
    if (!folder.empty()) std::filesystem::create_directories(folder);
    lock = std::make_unique<WriterLock>(o.db_path, setup.spec.name);
  } catch (const std::exception& e) {
    std::cerr << "spingrasp-coordinator: " << e.what() << "\n";
    return kExitBadInput;
  }
  std::unique_ptr<CoordinatorService> service;
  try {
    service = std::make_unique<CoordinatorService>(o, std::move(setup));
  } catch (const storage::ConflictError& e) {
    std::cerr << "spingrasp-coordinator: " << o.db_path << ": " << e.what()
              << "\n(use --table to build a new table with these settings)\n";
    return kExitBadInput;
  } catch (const storage::SchemaError& e) {
    std::cerr << "spingrasp-coordinator: " << o.db_path << ": " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "spingrasp-coordinator: " << e.what() << "\n";
    return kExitBadInput;
  }
  return service->Run();
}

}  // namespace
}  // namespace spingrasp::coordinator

int main(int argc, char** argv) {
  return spingrasp::runtime::RunServiceMain<spingrasp::dds::DdsError>("spingrasp-coordinator", "DDS", [&] {
    // An unusable database file is bad input (2) as in every tool; any other database error from
    // the running service is internal (3), and says so.
    try {
      return spingrasp::storage::WithDatabaseExitCodes("spingrasp-coordinator",
                                                        [&] { return spingrasp::coordinator::Run(argc, argv); });
    } catch (const spingrasp::storage::StorageError& e) {
      std::cerr << "spingrasp-coordinator: database error: " << e.what() << "\n";
      return spingrasp::runtime::kExitInternal;
    }
  });
}
