// Shared by the table-service integration tests: real spingrasp-coordinator and spingrasp-worker
// processes (paths compiled in from $<TARGET_FILE:...>), their logs, a DDS domain and a temporary
// folder per test process, and read-only SQL on the database the coordinator writes.
//
// Waits are bounded ("until X or the deadline"), never timed assertions: a deadline only turns a
// hang into a failure with the logs attached.
#pragma once

#include <gtest/gtest.h>
#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "proto/dds.h"

namespace spingrasp::integration {

using Seconds = std::chrono::duration<double>;

// The folder of this test process (created on first use under $TMPDIR; removed after a run in which
// every test passed, kept with its logs and databases otherwise),
// the DDS domain (CYCLONEDDS_URI set to deploy/cyclonedds-loopback.xml) and repository paths.
struct TestEnv {
  static const std::string& Dir();
  static int Domain();
  static std::string Source(const std::string& relative);  // <repo>/<relative>
  static std::string CoordinatorPath();
  static std::string WorkerPath();
};

// A child process with stdout and stderr appended to `log_path`. Killed (SIGKILL) on destruction.
// `extra_env` entries (NAME=value) are added to this process's environment, replacing inherited ones.
class Process {
 public:
  Process(std::vector<std::string> argv, std::string log_path, std::vector<std::string> extra_env = {});
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  const std::string& log_path() const { return log_path_; }
  void Signal(int signal) const;
  // Whether the process has exited (reaps it); exit_status() is then its wait status.
  bool Exited();
  // Waits up to `timeout` for the exit; returns the exit code, or nullopt (still running, or killed
  // by a signal: see exit_status()).
  std::optional<int> WaitExit(Seconds timeout);
  int exit_status() const { return status_; }
  std::string Log() const;

 private:
  std::vector<std::string> argv_;
  std::string log_path_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = 0;
};

// Arguments of a coordinator run; Args() turns them into argv.
struct CoordinatorArgs {
  std::string db;
  std::string grid = TestEnv::Source("grids/tiny");
  std::string scenario = TestEnv::Source("scenarios/reference/scenario.yaml");
  std::string table = "test";
  int starts = 2;
  int max_iterations = 5;
  std::uint64_t seed = 7;
  int max_attempts = 3;
  double lease_s = 4.0;
  std::optional<double> attempt_timeout_s;  // --attempt-timeout-s; nullopt: the coordinator's default
  std::string mating_point;                 // --mating-point MODE; empty: not given (off)
  bool exit_when_done = true;
  std::vector<std::string> Args() const;
};

// `extra_env` as for Process (e.g. another CYCLONEDDS_URI).
std::unique_ptr<Process> StartCoordinator(const CoordinatorArgs& args, const std::string& log_name,
                                          std::vector<std::string> extra_env = {});
std::unique_ptr<Process> StartWorker(const std::string& worker_id, std::vector<std::string> extra_env = {});

// Polls `condition` every 100 ms until it is true or `timeout` passes; returns its last value. An
// exception from `condition` (a database not created yet) counts as false.
bool WaitUntil(const std::function<bool()>& condition, Seconds timeout);

std::string ReadFile(const std::string& path);
bool FileExists(const std::string& path);
// Log lines containing `needle`.
std::vector<std::string> LinesWith(const std::string& text, const std::string& needle);

// Read-only SQL on a database file (a fresh connection per call, so the coordinator's commits show).
// Each row's columns as text (NULL as "NULL"; REAL with 17 digits, so std::stod returns it exactly).
std::vector<std::vector<std::string>> Query(const std::string& db, const std::string& sql);
// The first column of the first row as an integer; 0 when there is no row.
long long QueryInt(const std::string& db, const std::string& sql);

// Attaches every process log to the failure output (called by the tests' TearDown on failure).
void DumpLogs(const std::vector<const Process*>& processes);

// Sends SIGTERM to each process (all first, so that they stop together), then expects each to exit
// with code 0 within `timeout`; `context` goes with a failure.
void ExpectCleanStop(const std::vector<Process*>& processes, const std::string& context = {},
                     Seconds timeout = Seconds(60));

// A fixture owning a test's coordinator and workers: their logs go with a failure.
class TableTest : public ::testing::Test {
 protected:
  void TearDown() override;
  // Starts a worker (StartWorker) that the fixture owns.
  Process& AddWorker(const std::string& worker_id, std::vector<std::string> extra_env = {});
  // ExpectCleanStop of every worker.
  void ExpectWorkersStopCleanly(const std::string& context = {});

  std::unique_ptr<Process> coordinator;
  std::vector<std::unique_ptr<Process>> workers;
};

// A writer or a reader with its own topic, for a test that plays the coordinator or a worker over
// DDS (the topic is made first and deleted last).
template <typename T>
struct OwnTopic {
  explicit OwnTopic(const dds::Participant& participant) : topic(participant) {}
  dds::Topic<T> topic;
};
template <typename T>
class TopicWriter : private OwnTopic<T>, public dds::Writer<T> {
 public:
  explicit TopicWriter(const dds::Participant& participant)
      : OwnTopic<T>(participant), dds::Writer<T>(participant, this->topic) {}
};
template <typename T>
class TopicReader : private OwnTopic<T>, public dds::Reader<T> {
 public:
  explicit TopicReader(const dds::Participant& participant)
      : OwnTopic<T>(participant), dds::Reader<T>(participant, this->topic) {}
};

// A grid point, as the tasks table and the worker's poison hook name it.
struct GridPoint {
  double phi1_deg, phi2_deg, phi3_deg, spin_deg_s;
};
// SPINGRASP_TEST_POISON_TASK=phi1,phi2,phi3,spin,mode: the worker's test hook that makes the task
// at `point` always fail that way (abort, throw or hang).
std::string PoisonEnv(const GridPoint& point, const std::string& mode);

// The workers' hold hook (SPINGRASP_TEST_HOLD_DIR, worker/task_runner.h) seen from the test: a worker
// started with Env() stops each attempt after its search and before its result is sent, until the
// test releases that attempt or opens the gate. A disturbance made while an attempt is held lands
// inside a task whose result is not committed, on a fast machine as on a slow one.
class HoldGate {
 public:
  explicit HoldGate(std::string folder);  // creates the folder
  std::string Env() const;                // "SPINGRASP_TEST_HOLD_DIR=<folder>"
  // The attempts held now and not released ("<worker>.<task>.<attempt>"), in name order.
  std::vector<std::string> Held() const;
  // Waits until an attempt is held (of `worker_id` when given); the first one's name, or nullopt.
  std::optional<std::string> WaitHeld(Seconds timeout, const std::string& worker_id = {}) const;
  void Release(const std::string& attempt) const;
  // Forgets the held attempts of a worker process that has been killed (they are nobody's now).
  void Forget(const std::string& worker_id) const;
  void Open() const;  // every attempt, held now or later, goes on
  static std::string WorkerOf(const std::string& attempt);
  static std::string TaskOf(const std::string& attempt);

 private:
  std::string folder_;
};

// A row of the tasks table, the columns the fault tests read (as Query gives them: error "NULL").
struct TaskRow {
  std::string task_id, state, attempts, error;
};
// The task rows at `point` (one, in a table of a grid without repeated points).
std::vector<TaskRow> TasksAt(const std::string& db, const GridPoint& point);

// The end of a table of `tasks` tasks in which the one at `point` failed: its row says failed after
// `attempts` attempts and it has no starts; every other task is done, with its `starts` rows.
// Returns the failed task's row (nullopt if there is not exactly one) for the caller's checks of
// its reason.
std::optional<TaskRow> ExpectOnlyTaskFailed(const std::string& db, const GridPoint& point, int attempts, int tasks,
                                            int starts);

// Exactly one committed row per (task, start): `tasks` tasks have starts, each the indices
// 0..starts-1 once.
void ExpectOneRowPerStart(const std::string& db, size_t tasks, int starts);

}  // namespace spingrasp::integration
