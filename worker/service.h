// The worker process: joins a DDS domain, takes scenarios from the coordinator's announcements
// (content hash recomputed), asks for work while idle, runs one task at a time on a solver thread
// (Ipopt with MUMPS is not thread-safe: one solve per process), heartbeats from the DDS thread while
// the solver is busy, and re-sends each result with backoff until the coordinator acknowledges it.
//
// It refuses, with an error result the coordinator counts as a failed attempt, any assignment whose
// build version differs, whose scenario it does not hold, or whose solver options it cannot read:
// a wrong row is worse than no row. On SIGINT/SIGTERM it stops after the current start (a second
// signal exits at once), disposes its status (the coordinator releases its task) and exits 0.
#pragma once

#include <dds/dds.h>

#include <memory>
#include <optional>
#include <string>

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
  bool IsValid(std::string* why) const;
};

inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitInternal = 3;

class WorkerService {
 public:
  // Creates the participant, topics, readers and writers. Throws DdsError, std::invalid_argument.
  explicit WorkerService(WorkerOptions options);
  ~WorkerService();
  const std::string& worker_id() const;
  // Serves until a signal (or max_tasks); returns an exit code.
  int Run();

 private:
  struct Context;
  std::unique_ptr<Context> context_;
};

}  // namespace spingrasp::worker
