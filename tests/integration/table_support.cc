// Processes, environment and SQL for the table-service integration tests (see table_support.h).
#include "tests/integration/table_support.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "tests/support/dds_test_domain.h"

extern char** environ;

namespace spingrasp::integration {

namespace {

bool dir_created = false;

// Removes the test folder after a run in which every test passed; keeps it (logs, databases) otherwise.
class RemoveDirWhenPassed : public ::testing::Environment {
 public:
  void TearDown() override {
    if (dir_created && ::testing::UnitTest::GetInstance()->Passed()) {
      std::error_code ignored;
      std::filesystem::remove_all(TestEnv::Dir(), ignored);
    }
  }
};

[[maybe_unused]] ::testing::Environment* const kRemoveDir = ::testing::AddGlobalTestEnvironment(new RemoveDirWhenPassed);

}  // namespace

const std::string& TestEnv::Dir() {
  static const std::string dir = [] {
    dir_created = true;
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp != nullptr && *tmp ? tmp : "/tmp") + "/spingrasp-table-XXXXXX";
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    if (mkdtemp(buffer.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + pattern);
    return std::string(buffer.data());
  }();
  return dir;
}

int TestEnv::Domain() {
  static const int domain = spingrasp::testing::UseLoopbackTestDomain(Source("deploy/cyclonedds-loopback.xml"));
  return domain;
}

std::string TestEnv::Source(const std::string& relative) {
  const char* root = std::getenv("SPINGRASP_SOURCE_DIR");
  return std::string(root != nullptr ? root : SPINGRASP_TEST_SOURCE_DIR) + "/" + relative;
}

std::string TestEnv::CoordinatorPath() { return SPINGRASP_COORDINATOR_PATH; }
std::string TestEnv::WorkerPath() { return SPINGRASP_WORKER_PATH; }

Process::Process(std::vector<std::string> argv, std::string log_path, std::vector<std::string> extra_env)
    : argv_(std::move(argv)), log_path_(std::move(log_path)) {
  TestEnv::Domain();  // CYCLONEDDS_URI in this process's environment, inherited below
  // An extra NAME=value replaces the inherited NAME (getenv returns the first match).
  auto name_of = [](const std::string& e) { return e.substr(0, e.find('=')); };
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry(*e);
    bool replaced = false;
    for (const std::string& x : extra_env) replaced = replaced || name_of(x) == name_of(entry);
    if (!replaced) env.push_back(entry);
  }
  for (const std::string& e : extra_env) env.push_back(e);
  std::vector<char*> c_argv, c_env;
  for (std::string& a : argv_) c_argv.push_back(a.data());
  c_argv.push_back(nullptr);
  for (std::string& e : env) c_env.push_back(e.data());
  c_env.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path_.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  const int rc = posix_spawn(&pid_, c_argv[0], &actions, nullptr, c_argv.data(), c_env.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("posix_spawn " + argv_[0] + ": " + std::strerror(rc));
}

Process::~Process() {
  if (!Exited()) {
    kill(pid_, SIGCONT);  // a stopped process must run to die
    kill(pid_, SIGKILL);
    waitpid(pid_, &status_, 0);
  }
}

void Process::Signal(int signal) const {
  if (!exited_) kill(pid_, signal);
}

bool Process::Exited() {
  if (exited_) return true;
  const pid_t r = waitpid(pid_, &status_, WNOHANG);
  if (r == pid_) exited_ = true;
  return exited_;
}

std::optional<int> Process::WaitExit(Seconds timeout) {
  WaitUntil([&] { return Exited(); }, timeout);
  if (!exited_ || !WIFEXITED(status_)) return std::nullopt;
  return WEXITSTATUS(status_);
}

std::string Process::Log() const { return ReadFile(log_path_); }

std::vector<std::string> CoordinatorArgs::Args() const {
  std::vector<std::string> a = {TestEnv::CoordinatorPath(), "--db", db, "--grid", grid, "--scenario", scenario,
                                "--table", table, "--starts", std::to_string(starts), "--max-iterations",
                                std::to_string(max_iterations), "--seed", std::to_string(seed), "--max-attempts",
                                std::to_string(max_attempts), "--lease-s", std::to_string(lease_s), "--domain",
                                std::to_string(TestEnv::Domain()), "--progress-s", "5"};
  if (attempt_timeout_s) {
    std::ostringstream timeout;
    timeout.precision(17);
    timeout << *attempt_timeout_s;
    a.insert(a.end(), {"--attempt-timeout-s", timeout.str()});
  }
  if (!mating_point.empty()) a.insert(a.end(), {"--mating-point", mating_point});
  if (exit_when_done) a.push_back("--exit-when-done");
  return a;
}

std::unique_ptr<Process> StartCoordinator(const CoordinatorArgs& args, const std::string& log_name,
                                          std::vector<std::string> extra_env) {
  return std::make_unique<Process>(args.Args(), TestEnv::Dir() + "/" + log_name + ".log", std::move(extra_env));
}

std::unique_ptr<Process> StartWorker(const std::string& worker_id, std::vector<std::string> extra_env) {
  return std::make_unique<Process>(
      std::vector<std::string>{TestEnv::WorkerPath(), "--domain", std::to_string(TestEnv::Domain()), "--worker-id",
                               worker_id, "--heartbeat-s", "0.5", "--resend-max-s", "2"},
      TestEnv::Dir() + "/" + worker_id + ".log", std::move(extra_env));
}

HoldGate::HoldGate(std::string folder) : folder_(std::move(folder)) {
  if (mkdir(folder_.c_str(), 0755) != 0 && errno != EEXIST) {
    throw std::runtime_error("mkdir " + folder_ + ": " + std::strerror(errno));
  }
}

std::string HoldGate::Env() const { return "SPINGRASP_TEST_HOLD_DIR=" + folder_; }

std::vector<std::string> HoldGate::Held() const {
  std::vector<std::string> held;
  DIR* dir = opendir(folder_.c_str());
  if (dir == nullptr) return held;
  const std::string suffix = ".held";
  while (const dirent* entry = readdir(dir)) {
    const std::string name = entry->d_name;
    if (name.size() <= suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    const std::string attempt = name.substr(0, name.size() - suffix.size());
    if (!FileExists(folder_ + "/" + attempt + ".release")) held.push_back(attempt);
  }
  closedir(dir);
  std::sort(held.begin(), held.end());
  return held;
}

std::optional<std::string> HoldGate::WaitHeld(Seconds timeout, const std::string& worker_id) const {
  std::optional<std::string> found;
  WaitUntil(
      [&] {
        for (const std::string& attempt : Held()) {
          if (worker_id.empty() || WorkerOf(attempt) == worker_id) {
            found = attempt;
            return true;
          }
        }
        return false;
      },
      timeout);
  return found;
}

void HoldGate::Release(const std::string& attempt) const { std::ofstream(folder_ + "/" + attempt + ".release").put('\n'); }

void HoldGate::Forget(const std::string& worker_id) const {
  for (const std::string& attempt : Held()) {
    if (WorkerOf(attempt) == worker_id) std::remove((folder_ + "/" + attempt + ".held").c_str());
  }
}

void HoldGate::Open() const { std::ofstream(folder_ + "/open").put('\n'); }

// "<worker>.<task>.<attempt>": the worker id is what comes before the last two dots.
std::string HoldGate::WorkerOf(const std::string& attempt) {
  const size_t last = attempt.rfind('.');
  const size_t task = last == std::string::npos || last == 0 ? std::string::npos : attempt.rfind('.', last - 1);
  return task == std::string::npos ? attempt : attempt.substr(0, task);
}

std::string HoldGate::TaskOf(const std::string& attempt) {
  const size_t last = attempt.rfind('.');
  const size_t task = WorkerOf(attempt).size();
  return task >= last ? std::string() : attempt.substr(task + 1, last - task - 1);
}

bool WaitUntil(const std::function<bool()>& condition, Seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    try {
      if (condition()) return true;
    } catch (const std::exception&) {
      // Not yet (e.g. the database the condition reads is not created yet): poll again.
    }
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

bool FileExists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

std::vector<std::string> LinesWith(const std::string& text, const std::string& needle) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find(needle) != std::string::npos) out.push_back(line);
  }
  return out;
}

std::vector<std::vector<std::string>> Query(const std::string& db, const std::string& sql) {
  sqlite3* handle = nullptr;
  if (sqlite3_open_v2(db.c_str(), &handle, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string message = handle ? sqlite3_errmsg(handle) : "out of memory";
    sqlite3_close(handle);
    throw std::runtime_error("open " + db + ": " + message);
  }
  std::unique_ptr<sqlite3, int (*)(sqlite3*)> guard(handle, sqlite3_close);
  sqlite3_busy_timeout(handle, 5000);
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(handle, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
    throw std::runtime_error("prepare '" + sql + "': " + sqlite3_errmsg(handle));
  }
  std::unique_ptr<sqlite3_stmt, int (*)(sqlite3_stmt*)> stmt_guard(stmt, sqlite3_finalize);
  std::vector<std::vector<std::string>> rows;
  for (;;) {
    const int rc = sqlite3_step(stmt);
    if (rc == SQLITE_DONE) break;
    if (rc != SQLITE_ROW) throw std::runtime_error("step '" + sql + "': " + sqlite3_errmsg(handle));
    std::vector<std::string> row;
    for (int i = 0; i < sqlite3_column_count(stmt); ++i) {
      if (sqlite3_column_type(stmt, i) == SQLITE_FLOAT) {
        // SQLite's own text form keeps 15 digits; 17 make std::stod give back the same double.
        char buffer[40];
        std::snprintf(buffer, sizeof buffer, "%.17g", sqlite3_column_double(stmt, i));
        row.emplace_back(buffer);
        continue;
      }
      const unsigned char* text = sqlite3_column_text(stmt, i);
      row.emplace_back(text == nullptr ? "NULL" : reinterpret_cast<const char*>(text));
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

long long QueryInt(const std::string& db, const std::string& sql) {
  const auto rows = Query(db, sql);
  if (rows.empty() || rows[0].empty() || rows[0][0] == "NULL") return 0;
  return std::stoll(rows[0][0]);
}

void DumpLogs(const std::vector<const Process*>& processes) {
  for (const Process* p : processes) {
    if (p == nullptr) continue;
    std::cerr << "----- " << p->log_path() << "\n" << p->Log() << "\n";
  }
}

void ExpectCleanStop(const std::vector<Process*>& processes, const std::string& context, Seconds timeout) {
  for (Process* p : processes) p->Signal(SIGTERM);
  for (Process* p : processes) {
    EXPECT_EQ(p->WaitExit(timeout), std::optional<int>(0)) << p->log_path() << (context.empty() ? "" : ": ") << context;
  }
}

void TableTest::TearDown() {
  if (!HasFailure()) return;
  std::vector<const Process*> all = {coordinator.get()};
  for (const auto& w : workers) all.push_back(w.get());
  DumpLogs(all);
}

Process& TableTest::AddWorker(const std::string& worker_id, std::vector<std::string> extra_env) {
  workers.push_back(StartWorker(worker_id, std::move(extra_env)));
  return *workers.back();
}

void TableTest::ExpectWorkersStopCleanly(const std::string& context) {
  std::vector<Process*> all;
  for (const auto& w : workers) all.push_back(w.get());
  ExpectCleanStop(all, context);
}

namespace {

// Shortest text that reads back as `v` ("30", "-4", "0.5").
std::string Number(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

}  // namespace

std::string PoisonEnv(const GridPoint& point, const std::string& mode) {
  return "SPINGRASP_TEST_POISON_TASK=" + Number(point.phi1_deg) + "," + Number(point.phi2_deg) + "," +
         Number(point.phi3_deg) + "," + Number(point.spin_deg_s) + "," + mode;
}

std::vector<TaskRow> TasksAt(const std::string& db, const GridPoint& point) {
  std::vector<TaskRow> out;
  for (const auto& r : Query(db, "SELECT task_id, state, attempts, error FROM tasks WHERE phi1_deg = " +
                                     Number(point.phi1_deg) + " AND phi2_deg = " + Number(point.phi2_deg) +
                                     " AND phi3_deg = " + Number(point.phi3_deg) +
                                     " AND spin_deg_s = " + Number(point.spin_deg_s))) {
    out.push_back({r[0], r[1], r[2], r[3]});
  }
  return out;
}

std::optional<TaskRow> ExpectOnlyTaskFailed(const std::string& db, const GridPoint& point, int attempts, int tasks,
                                            int starts) {
  const std::vector<TaskRow> rows = TasksAt(db, point);
  EXPECT_EQ(rows.size(), 1u);
  if (rows.size() != 1) return std::nullopt;
  const TaskRow& failed = rows[0];
  EXPECT_EQ(failed.state, "failed");
  EXPECT_EQ(failed.attempts, std::to_string(attempts));
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts WHERE task_id = " + failed.task_id), 0);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done'"), tasks - 1);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts"), (tasks - 1) * starts);
  return failed;
}

void ExpectOneRowPerStart(const std::string& db, size_t tasks, int starts) {
  const auto per_task = Query(db, "SELECT task_id, count(*), count(DISTINCT start_index), min(start_index), "
                                  "max(start_index) FROM starts GROUP BY task_id ORDER BY task_id");
  ASSERT_EQ(per_task.size(), tasks);
  for (const auto& row : per_task) {
    EXPECT_EQ(row[1], std::to_string(starts)) << "task " << row[0];
    EXPECT_EQ(row[2], std::to_string(starts)) << "task " << row[0];
    EXPECT_EQ(row[3], "0") << "task " << row[0];
    EXPECT_EQ(row[4], std::to_string(starts - 1)) << "task " << row[0];
  }
}

}  // namespace spingrasp::integration
