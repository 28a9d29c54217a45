// Test environment, child processes and the test table (test_support.h).
#include "tests/services/test_support.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "planner/lookup/lookup_key.h"
#include "protocol/status_codes.h"
#include "storage/database.h"
#include "tests/services/command_support.h"
#include "tests/support/dds_test_domain.h"

namespace spingrasp::services::testing {

dds_domainid_t TestDomain() {
  static const dds_domainid_t domain = static_cast<dds_domainid_t>(
      spingrasp::testing::UseLoopbackTestDomain(SourceDir() + "/deploy/cyclonedds-loopback.xml"));
  return domain;
}

std::string SourceDir() {
  const char* s = std::getenv("SPINGRASP_SOURCE_DIR");
  return s != nullptr ? s : ".";
}

std::string BinaryDir() {
  const char* s = std::getenv("SPINGRASP_BINARY_DIR");
  return s != nullptr ? s : ".";
}

std::string Executable(const std::string& name) { return BinaryDir() + "/bin/" + name; }

std::string TempDir(const std::string& tag) {
  std::string pattern = "/tmp/spingrasp-" + tag + "-XXXXXX";
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  if (mkdtemp(buffer.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + pattern);
  return buffer.data();
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void ImportShippedEntries(const std::string& db, const std::string& table) {
  const CommandResult imported =
      RunProgram(Executable("spingrasp-table"),
                 {"spingrasp-table", "import", "--db", db, "--file",
                  SourceDir() + "/scenarios/reference/tables/protocol-dense-s10-seed5-mpf.json", "--table", table,
                  "--scenario", SourceDir() + "/scenarios/reference/scenario.yaml"});
  ASSERT_EQ(imported.code, 0) << imported.out << imported.err;
}

void StartSharedDaemon(const std::string& tag, const std::string& table, SharedDaemon** shared) {
  SharedDaemon* s = *shared = new SharedDaemon;
  s->domain = TestDomain();
  s->dir = TempDir(tag);
  const std::string db = s->dir + "/tables.db";
  ImportShippedEntries(db, table);
  if (::testing::Test::HasFatalFailure()) return;
  s->daemon = std::make_unique<Process>(std::vector<std::string>{Executable("spingrasp-daemon"), "--db", db, "--domain",
                                                                 std::to_string(s->domain), "--reply-rate", "20"},
                                        s->dir + "/daemon.out", s->dir + "/daemon.err");
  ASSERT_TRUE(s->daemon->WaitForStderr("ready", std::chrono::seconds(120))) << s->daemon->Stderr();
}

void StopSharedDaemon(SharedDaemon** shared) {
  if (*shared == nullptr) return;
  StopDaemonAndTidyUp((*shared)->daemon.get(), (*shared)->dir, true);
  delete *shared;
  *shared = nullptr;
}

void StopDaemonAndTidyUp(Process* daemon, const std::string& dir, bool print_log) {
  if (daemon != nullptr) {
    EXPECT_EQ(daemon->Stop(SIGTERM, std::chrono::seconds(60)), 0) << daemon->Stderr();
    if (print_log) std::cout << "[ daemon   ] log:\n" << daemon->Stderr();
  }
  if (!::testing::UnitTest::GetInstance()->Failed()) {
    std::filesystem::remove_all(dir);
  } else {
    std::cout << "[ kept     ] " << dir << "\n";
  }
}

int CountOccurrences(const std::string& text, const std::string& needle) {
  int n = 0;
  for (size_t pos = text.find(needle); pos != std::string::npos; pos = text.find(needle, pos + needle.size())) ++n;
  return n;
}

Process::Process(const std::vector<std::string>& argv, const std::string& stdout_path, const std::string& stderr_path,
                 const std::optional<spingrasp::testing::UserIds>& run_as)
    : stdout_path_(stdout_path), stderr_path_(stderr_path) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    const int out = open(stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (out < 0 || err < 0) _exit(126);
    dup2(out, STDOUT_FILENO);
    dup2(err, STDERR_FILENO);
    // After opening the output files, which a user denied the folder could not create.
    if (run_as && !spingrasp::testing::BecomeUser(*run_as)) _exit(90);
    execv(args[0], args.data());
    _exit(127);
  }
}

Process::~Process() {
  if (pid_ > 0 && !exited_) {
    kill(pid_, SIGKILL);
    waitpid(pid_, &status_, 0);
  }
}

bool Process::Running() {
  if (exited_) return false;
  const pid_t r = waitpid(pid_, &status_, WNOHANG);
  if (r == pid_) exited_ = true;
  return !exited_;
}

int Process::Wait(std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (Running()) {
    if (std::chrono::steady_clock::now() > end) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (WIFEXITED(status_)) return WEXITSTATUS(status_);
  if (WIFSIGNALED(status_)) return 128 + WTERMSIG(status_);
  return -1;
}

int Process::Stop(int signal, std::chrono::milliseconds timeout) {
  if (Running()) kill(pid_, signal);
  const int code = Wait(timeout);
  if (code < 0) {
    kill(pid_, SIGKILL);
    waitpid(pid_, &status_, 0);
    exited_ = true;
  }
  return code;
}

std::string Process::Stdout() const { return ReadFile(stdout_path_); }
std::string Process::Stderr() const { return ReadFile(stderr_path_); }

bool Process::WaitForStderr(const std::string& text, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (Stderr().find(text) != std::string::npos) return true;
    if (!Running()) return Stderr().find(text) != std::string::npos;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

namespace {
storage::StartRow ToRow(const StartOutcome& s, bool mark_feasible) {
  storage::StartRow row;
  row.start_index = s.start_index;
  row.seed = s.seed;
  row.approach_status = ToString(s.approach_status);
  row.stabilisation_status = protocol::StatusName(s.stabilisation_status);
  row.feasible = mark_feasible;
  if (mark_feasible || Converged(s.approach_status)) {
    row.gamma_energy = s.gamma_energy;
    row.gamma_margin = s.gamma_margin;
  }
  row.p1.assign(s.p1.data(), s.p1.data() + s.p1.size());
  if (s.p3.size() > 0) row.p3 = std::vector<double>(s.p3.data(), s.p3.data() + s.p3.size());
  row.iterations_stabilisation = s.iterations_stabilisation;
  row.iterations_approach = s.iterations_approach;
  row.time_s = s.time_s;
  if (std::isfinite(s.worst_violation)) row.worst_violation = s.worst_violation;
  row.found_order = s.start_index;
  if (s.mating_point) row.mating_point = storage::MatingPoint{(*s.mating_point)(0), (*s.mating_point)(1)};
  return row;
}
}  // namespace

std::vector<TestEntry> BuildTestTable(const std::string& db_path, const std::string& table, const Scenario& scenario,
                                      const std::vector<TestPoint>& points, bool synthetic_fallback) {
  storage::Database db(db_path);
  db.PutScenario(scenario.content_hash, scenario.name, scenario.content);
  storage::TableSpec spec;
  spec.name = table;
  spec.scenario_hash = scenario.content_hash;
  spec.grid_name = "services-test";
  spec.starts_per_task = 1;
  spec.seed = 1;
  spec.build_version = "test";
  std::vector<storage::GridPoint> grid;
  for (size_t i = 0; i < points.size(); ++i) {
    const LookupKey k = LookupKey::FromTask(points[i].task);
    grid.push_back(storage::GridPoint{static_cast<std::int64_t>(i), k.phi1_deg, k.phi2_deg, k.phi3_deg, k.spin_deg_s});
  }
  const std::int64_t table_id = db.CreateTable(spec, grid);
  std::vector<TestEntry> out;
  for (const TestPoint& point : points) {
    const auto lease = db.LeaseNextPending(table_id, "test", 1e12, 0.0);
    if (!lease) throw std::logic_error("BuildTestTable: no pending task");
    SearchOptions options;
    options.seed = spec.seed;
    options.solver = point.solver;
    std::vector<StartOutcome> starts;
    for (int index : point.starts) {
      starts.push_back(RunStart(scenario, point.task, index, options));
      if (starts.back().feasible) break;
    }
    int chosen = starts.back().feasible ? static_cast<int>(starts.size()) - 1 : -1;
    const bool real = chosen >= 0;
    if (!real) {
      for (int s = 0; s < static_cast<int>(starts.size()); ++s) {
        if (chosen < 0) {
          chosen = s;
          continue;
        }
        const bool converged = Converged(starts[s].approach_status);
        const bool chosen_converged = Converged(starts[chosen].approach_status);
        if ((converged && !chosen_converged) ||
            (converged == chosen_converged && starts[s].worst_violation < starts[chosen].worst_violation)) {
          chosen = s;
        }
      }
    }
    storage::StartRow row = ToRow(starts[chosen], real || synthetic_fallback);
    row.start_index = 0;
    db.CommitResult(table_id, lease->point.task_id, "test", lease->attempt, {row}, storage::CommitTimings{1.0, 1.0});
    if (real || synthetic_fallback) out.push_back(TestEntry{point.task, real, starts[chosen]});
  }
  db.SetTableStatus(table_id, storage::TableStatus::kComplete);
  return out;
}

}  // namespace spingrasp::services::testing
