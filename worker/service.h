// The worker process: joins a DDS domain, takes scenarios from the coordinator's announcements
// (content hash recomputed), asks for work while idle, runs one task at a time on a solver thread
// (Ipopt with MUMPS is not thread-safe: one solve per process), heartbeats from the DDS thread while
// the solver is busy, and re-sends each result with backoff until the coordinator acknowledges it.
//
// It refuses, with an error result the coordinator counts as a failed attempt, any assignment whose
// build version differs, whose scenario it does not hold, or whose solver options it cannot read:
// a wrong row is worse than no row. On SIGINT/SIGTERM it stops after the current start (a second
// signal exits at once), disposes its status (the coordinator releases its task) and exits 0.
//
// Attempt deadline (protocol/solver_options.h). The assignment carries attempt_timeout_s. The
// coordinator, measuring from the lease, counts the attempt as failed (timed out) at the deadline;
// the worker, measuring from when it received the assignment, abandons it a little later (the
// coordinator is the one authority on the attempt's fate, the worker only has to stay usable). It
// sets the cancel flag (a slow solver stops at its next start), sends no result, and gives the
// solver thread abandon_grace_s to return. A thread that returns is discarded and the worker goes
// on in this process. One that does not is stuck: a C++ thread cannot be killed, and a stuck Ipopt
// solve may hold locks (the planner serialises Ipopt behind a mutex) and half-updated solver state,
// so running the next task beside it is not safe. The worker then says goodbye, deletes its DDS
// participant and re-executes itself (execv of /proc/self/exe with its original argv): the same
// pid, worker id and log, fresh DDS and solver state, and the stuck thread is gone with the old
// image. This was chosen over a child process per attempt, which would need the scenario and every
// start's outcome serialised across a pipe and a fork of a process with DDS threads, and over
// cancelling the thread, which POSIX cannot do safely in C++ code. The number of restarts and of acknowledged tasks (for
// --max-tasks) cross the exec in SPINGRASP_WORKER_REEXEC ("<restarts>,<tasks_done>", internal).
#pragma once

#include <dds/dds.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "worker/task_runner.h"

namespace spingrasp::worker {

struct WorkerOptions {
  dds_domainid_t domain = 0;
  std::string worker_id;     // empty: "<hostname>-<pid>"
  double heartbeat_s = 2.0;  // WorkerStatus period (renews the lease)
  double request_s = 1.0;    // WorkRequest period while idle
  double resend_initial_s = 1.0;  // first re-send of an unacknowledged result; doubles up to resend_max_s
  double resend_max_s = 8.0;
  int max_tasks = 0;         // exit after this many acknowledged results; 0 = no limit
  std::optional<PoisonHook> poison;
  std::optional<HoldHook> hold;  // SPINGRASP_TEST_HOLD_DIR (task_runner.h)
  double abandon_grace_s = 5.0;  // how long a solver thread past its deadline may take to return
  // The command line to re-execute with after a stuck attempt (argv[0] first); empty: exit with
  // runtime::kExitStuck instead, for a supervisor to restart the worker.
  std::vector<std::string> argv;
  int restarts = 0;                 // re-executions so far (from SPINGRASP_WORKER_REEXEC)
  std::uint64_t tasks_done = 0;     // acknowledged before the last re-execution
  bool IsValid(std::string* why) const;
};

// Reads and removes SPINGRASP_WORKER_REEXEC (set by a worker for its re-executed self) into
// options->restarts and options->tasks_done. Throws std::invalid_argument when it is malformed.
void TakeReexecState(WorkerOptions* options);
inline constexpr char kReexecVariable[] = "SPINGRASP_WORKER_REEXEC";


class WorkerService {
 public:
  // Creates the participant, topics, readers and writers. Throws DdsError, std::invalid_argument.
  explicit WorkerService(WorkerOptions options);
  ~WorkerService();
  const std::string& worker_id() const;
  // Serves until a signal (or max_tasks); returns runtime::kExitOk (a stuck attempt that cannot
  // re-execute exits the process with runtime::kExitStuck, see above).
  int Run();

 private:
  struct Context;
  std::unique_ptr<Context> context_;
};

}  // namespace spingrasp::worker
