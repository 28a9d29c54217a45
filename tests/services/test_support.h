// Shared by the services tests: the DDS test environment (loopback config, one domain per process),
// a real spingrasp-daemon (or client) process with its stderr captured, and a small table database
// built through storage's API from real global-search starts.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "planner/model/scenario.h"
#include "planner/search/global_search.h"
#include "proto/messages.h"
#include "tests/support/unprivileged_user.h"

namespace spingrasp::services::testing {

// Sets CYCLONEDDS_URI to deploy/cyclonedds-loopback.xml and returns a domain id from the pid
// (tests/support/dds_test_domain.h: parallel test processes and local jobs do not meet). Call
// before the first participant.
dds_domainid_t TestDomain();
std::string SourceDir();
std::string BinaryDir();
std::string Executable(const std::string& name);  // <build>/bin/<name>
// A fresh temporary directory (removed by nobody: ctest's machine keeps /tmp small enough).
std::string TempDir(const std::string& tag);

// A child process (fork + exec) whose stdout and stderr go to files; with `run_as`, as that user
// (spingrasp::testing::UnprivilegedUser: a process that cannot write a folder).
class Process {
 public:
  Process(const std::vector<std::string>& argv, const std::string& stdout_path, const std::string& stderr_path,
          const std::optional<spingrasp::testing::UserIds>& run_as = std::nullopt);
  ~Process();  // SIGKILL if still running
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  bool Running();
  // Sends `signal` and waits up to `timeout` for the exit; returns the exit code (128 + signal if it
  // died of one), or -1 if it did not exit in time (then it is killed).
  int Stop(int signal, std::chrono::milliseconds timeout);
  // Waits for the exit without signalling; -1 on timeout.
  int Wait(std::chrono::milliseconds timeout);
  std::string Stdout() const;
  std::string Stderr() const;
  // Waits until stderr contains `text`; false on timeout or if the process exited first.
  bool WaitForStderr(const std::string& text, std::chrono::milliseconds timeout);

 private:
  pid_t pid_ = -1;
  int status_ = 0;
  bool exited_ = false;
  std::string stdout_path_, stderr_path_;
};

// The end of a suite that ran a daemon: stops it with SIGTERM (a failure unless it exits 0), prints
// its log when `print_log`, and removes `dir` unless a test failed (then says where it is kept).
void StopDaemonAndTidyUp(Process* daemon, const std::string& dir, bool print_log);

// Imports the shipped reference entries (scenarios/reference/tables/protocol-dense-s10-seed5-mpf.json)
// as `table` into the database `db`. Fails the calling test if the import fails.
void ImportShippedEntries(const std::string& db, const std::string& table);

// The daemon a suite shares: spingrasp-daemon on the shipped entries, its folder and domain.
struct SharedDaemon {
  std::string dir;
  dds_domainid_t domain = 0;
  std::unique_ptr<Process> daemon;
};

// The start of such a suite: a new folder (TempDir(tag)) and domain, the shipped entries imported as
// `table` into its tables.db and spingrasp-daemon started on it (--reply-rate 20), waited for until
// "ready". Fails the calling test, leaving *shared as far as it got, if either fails.
void StartSharedDaemon(const std::string& tag, const std::string& table, SharedDaemon** shared);
// Its end: StopDaemonAndTidyUp, then *shared deleted and null.
void StopSharedDaemon(SharedDaemon** shared);

std::string ReadFile(const std::string& path);
int CountOccurrences(const std::string& text, const std::string& needle);

// One grid point of the test table: the global-search starts to try, in order, and their budget.
struct TestPoint {
  GraspTask task;
  std::vector<int> starts;     // RunStart indices (table seed 1, as SearchOptions' default)
  SolverOptions solver = SolverOptions::TableGeneration();
};

// How a point's entry came about.
struct TestEntry {
  GraspTask task;
  bool real = false;        // a start the dense validator passed (RunStart feasible)
  StartOutcome outcome;     // the start stored as the entry (outcome.start_index: its RunStart index)
};

// A table named `table` in a new database at `db_path` (the reference scenario, one task per point,
// ONE start per task). Each point runs its starts in turn until one is feasible and stores that one as
// the task's single start (row start_index 0; its seed and everything else as RunStart computed them
// for its own index). A point with no feasible start gets, when `synthetic_fallback`, its best
// converged (else least violated) start stored as feasible: a SYNTHETIC entry (the real p1 of a real
// solve that the validator did not pass), so the DDS paths can be tested while the solver is tuned.
// Returns the entries in point order.
std::vector<TestEntry> BuildTestTable(const std::string& db_path, const std::string& table, const Scenario& scenario,
                                      const std::vector<TestPoint>& points, bool synthetic_fallback);

}  // namespace spingrasp::services::testing
