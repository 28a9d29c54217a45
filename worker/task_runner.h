// One task on a worker: the global search of one grid point, start by start with RunStart (so that a
// stop request takes effect between starts), plus the poison-task test hook. No DDS here.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "planner/model/scenario.h"
#include "planner/search/global_search.h"
#include "protocol/assignment_codec.h"

namespace spingrasp::worker {

// A task as the worker runs it (decoded from a TaskAssignment by protocol/assignment_codec.h).
using TaskSpec = protocol::TaskSpec;

struct TaskRun {
  // start-index order; all n_starts (and n_starts more after a fallback's second pass) unless error
  // or cancelled
  std::vector<StartOutcome> starts;
  bool second_pass = false;          // the table's fallback ran its second pass (SearchResult)
  std::string error;                 // non-empty: the task failed (the solver threw, bad options)
  bool cancelled = false;            // stopped between starts by the cancel flag
  double elapsed_s = 0.0;
  double cpu_s = 0.0;                // CPU time of the solving thread (elapsed_s - cpu_s: waiting for a core)
};

// Test hook (documented in docs/table-service.md): SPINGRASP_TEST_POISON_TASK="phi1,phi2,phi3,spin[,mode]"
// makes every attempt of that grid point fail hard: mode "abort" (default) calls std::abort() as a
// crashing solver would, "throw" throws from inside the task, "hang" never returns and ignores the
// cancel flag, as a solver stuck in a loop would (it sleeps, so it burns no core; only the attempt
// deadline ends it). Matching tolerance 1e-9 deg.
struct PoisonHook {
  enum class Mode { kAbort, kThrow, kHang };
  double key[4] = {0, 0, 0, 0};
  Mode mode = Mode::kAbort;
  // nullopt when the variable is unset; std::invalid_argument when it is set but malformed.
  static std::optional<PoisonHook> FromEnvironment();
  static PoisonHook Parse(const std::string& text);
  bool Matches(const TaskSpec& task) const;
  std::string ToString() const;
};

// Test hook (docs/table-service.md): SPINGRASP_TEST_HOLD_DIR=<folder> holds every attempt after its
// search has finished and before its result is sent: the worker writes <folder>/<worker>.<task>.<attempt>.held
// and waits, heartbeating, until <folder>/<same>.release or <folder>/open exists, or the worker is told to
// stop. A fault test can thus disturb a worker that is certainly inside a task whose result is not yet
// committed, on a machine of any speed, instead of guessing how long a task takes. With
// SPINGRASP_TEST_HOLD_AT=before-search the hold is before the search instead, so that a stop
// while held cancels the search (no start run, nothing sent): a worker stopped mid-task.
struct HoldHook {
  std::string folder;
  bool before_search = false;
  // nullopt when the variable is unset; std::invalid_argument when it names no writable folder.
  static std::optional<HoldHook> FromEnvironment();
  // The base name of the files of one attempt: "<worker>.<task>.<attempt>".
  static std::string AttemptName(const std::string& worker_id, const TaskSpec& task);
  // Writes the .held file, then waits (polling every 10 ms) for a release, the open file or `stop`.
  void Hold(const std::string& worker_id, const TaskSpec& task, const std::atomic<bool>& stop) const;
};

// Runs the table's search of the task (RunSearch: starts 0 .. n_starts-1 in order, and with the
// mating-point fallback, where none is feasible, its second pass), calling `on_start` after each start
// and `on_second_pass` when the second pass begins; checks `cancel` before each start. Exceptions
// from the planner become TaskRun::error (the worker survives a failing task); a poison hook that
// matches aborts the process, throws (then error says so) or never returns.
TaskRun RunTask(const Scenario& scenario, const TaskSpec& task, const std::atomic<bool>& cancel,
                const PoisonHook* poison = nullptr,
                const std::function<void(const StartOutcome&)>& on_start = nullptr,
                const std::function<void(const std::vector<StartOutcome>& first_pass)>& on_second_pass = nullptr);

}  // namespace spingrasp::worker
