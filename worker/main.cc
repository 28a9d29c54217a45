// spingrasp-worker: runs look-up-table tasks for a spingrasp-coordinator over DDS
// (docs/table-service.md). Run one per core: each solves one start at a time.
#include <iostream>

#include <CLI/CLI.hpp>

#include "proto/bind_address.h"
#include "proto/dds.h"
#include "protocol/build_version.h"
#include "runtime/cli_main.h"
#include "runtime/exit_codes.h"
#include "runtime/log_option.h"
#include "worker/service.h"

namespace spingrasp::worker {
namespace {

using runtime::kExitBadInput;

constexpr char kDescription[] =
    "spingrasp-worker: joins a DDS domain, takes the scenario from the coordinator's announcement\n"
    "(its SHA-256 recomputed), asks for one task at a time, runs the global search of that grid point\n"
    "(one Ipopt solve at a time: run one worker per core), heartbeats while it runs, and re-sends the\n"
    "result until the coordinator acknowledges that it is committed. Tasks for a scenario it does not\n"
    "hold or from another build version are refused, never run. Each attempt has the deadline the\n"
    "coordinator sends (--attempt-timeout-s there; the coordinator counts the attempt as timed out):\n"
    "2 s past it the worker abandons the attempt, and if the solver thread does not return within 5 s\n"
    "it re-executes itself (same pid, worker id and arguments; fresh DDS and solver state), so a stuck\n"
    "solver costs one attempt, not the worker. Stop with SIGINT/SIGTERM (after the\n"
    "current start; a second signal exits at once).";

constexpr char kFooter[] =
    "Exit codes: 0 stopped (signal or --max-tasks), 2 bad arguments, 3 internal (DDS) error, 5 a stuck\n"
    "attempt it could not re-execute after.\n"
    "Test hook: SPINGRASP_TEST_POISON_TASK=phi1,phi2,phi3,spin[,abort|throw|hang] makes that grid point\n"
    "always fail (abort() like a crashing solver, an exception, or never returning like a solver stuck\n"
    "in a loop, without using a core); SPINGRASP_TEST_HOLD_DIR=FOLDER holds each attempt's result until\n"
    "FOLDER/<worker>.<task>.<attempt>.release or FOLDER/open exists (it writes <...>.held first); for\n"
    "fault tests only.";

int Run(int argc, char** argv) {
  CLI::App app{std::string(kDescription) + "\n" + dds::kConfigurationHelp};
  app.footer(kFooter);
  WorkerOptions o;
  app.add_option("--domain", o.domain, "DDS domain id (0..230), the coordinator's")
      ->check(runtime::Integer(0, 230))
      ->capture_default_str();
  app.add_option("--worker-id", o.worker_id, "unique worker name (default <hostname>-<pid>)")
      ->check(runtime::PlainText());
  app.add_option("--heartbeat-s", o.heartbeat_s, "heartbeat period [s]; the coordinator's --lease-s should be >= 4x")
      ->check(runtime::Real(0.05, 3600.0))
      ->capture_default_str();
  app.add_option("--resend-max-s", o.resend_max_s, "longest wait between re-sends of an unacknowledged result [s]")
      ->check(runtime::Real(1.0, 3600.0))
      ->capture_default_str();
  app.add_option("--max-tasks", o.max_tasks, "exit after this many acknowledged tasks (0: no limit)")
      ->check(runtime::Integer(0, 1000000000))
      ->capture_default_str();
  logging::AddLogFormatOption(app);
  bool version = false;
  app.add_flag("--version", version, "print the build version and exit");
  if (const auto code = runtime::ParseCommandLine(app, argc, argv)) return *code;
  if (version) {
    std::cout << protocol::BuildVersion() << "\n";
    return 0;
  }
  o.argv.assign(argv, argv + argc);
  try {
    TakeReexecState(&o);
    o.poison = PoisonHook::FromEnvironment();
    o.hold = HoldHook::FromEnvironment();
  } catch (const std::invalid_argument& e) {
    std::cerr << "spingrasp-worker: " << e.what() << "\n";
    return kExitBadInput;
  }
  std::string why;
  if (!o.IsValid(&why)) {
    std::cerr << "spingrasp-worker: " << why << "\n";
    return kExitBadInput;
  }
  WorkerService service(o);
  return service.Run();
}

}  // namespace
}  // namespace spingrasp::worker

int main(int argc, char** argv) {
  // Run's own codes (0, 2, and 5 for a stuck attempt) pass through.
  return spingrasp::runtime::RunServiceMain<spingrasp::dds::DdsError>("spingrasp-worker", "DDS", [&] { return spingrasp::worker::Run(argc, argv); });
}
