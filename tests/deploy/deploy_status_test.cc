// Operations: spingrasp-status on a real database written by a real coordinator,
// with a task that fails (the worker's poison hook) and a live worker; and the structured logs
// (--log-format json for the coordinator, SPINGRASP_LOG_FORMAT=json for the worker).
// Expected values come from the database itself (plain SQL) and from what the test set up.
#include <csignal>
#include <sstream>

#include <nlohmann/json.hpp>

#include "tests/deploy/deploy_support.h"
#include "tests/integration/table_support.h"

namespace spingrasp::integration {
namespace {

using deploy_test::DeployPaths;
using deploy_test::RunScript;

class DeployStatusTest : public ::testing::Test {
 protected:
  void TearDown() override {
    if (HasFailure()) DumpLogs({coordinator.get(), worker.get()});
  }
  std::unique_ptr<Process> coordinator, worker;
};

std::vector<nlohmann::json> JsonRecords(const std::string& log, std::string* bad_line) {
  std::vector<nlohmann::json> records;
  std::istringstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    // Only log records count: text records start with the UTC year, JSON ones with '{'. Other
    // output (a solver library's banner on stdout) is neither.
    if (line.empty() || (line[0] != '{' && line.rfind("20", 0) != 0)) continue;
    try {
      records.push_back(nlohmann::json::parse(line));
    } catch (const nlohmann::json::exception&) {
      if (bad_line->empty()) *bad_line = line;
    }
  }
  return records;
}

TEST_F(DeployStatusTest, StatusShowsProgressFailedTasksAndLiveWorkersAndLogsAreJson) {
  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/status.db";
  args.max_attempts = 2;
  std::vector<std::string> argv = args.Args();
  argv.insert(argv.end(), {"--log-format", "json"});
  coordinator = std::make_unique<Process>(argv, TestEnv::Dir() + "/status_coordinator.log");
  // Grid point (30, 0, 45, 4) of grids/tiny throws in every attempt.
  worker = StartWorker("st-w1", {"SPINGRASP_TEST_POISON_TASK=30,0,45,4,throw", "SPINGRASP_LOG_FORMAT=json"});

  // While it runs, the status command already reads the database (read-only, beside the writer).
  ASSERT_TRUE(WaitUntil([&] { return QueryInt(args.db, "SELECT count(*) FROM tasks") == 4; }, Seconds(60)));
  std::string early;
  const int early_code = RunScript({DeployPaths::Status(), "--db", args.db}, &early);
  EXPECT_TRUE(early_code == 0 || early_code == 1) << early;
  EXPECT_NE(early.find("table 'test'"), std::string::npos) << early;

  ASSERT_TRUE(WaitUntil([&] { return coordinator->Exited(); }, Seconds(150)));
  ASSERT_EQ(coordinator->WaitExit(Seconds(1)), std::optional<int>(1)) << "complete with a failed task is exit 1";
  const auto failed_rows = Query(args.db, "SELECT task_id, attempts, error FROM tasks WHERE state = 'failed'");
  ASSERT_EQ(failed_rows.size(), 1u);
  const long long done = QueryInt(args.db, "SELECT count(*) FROM tasks WHERE state = 'done'");

  // JSON, with the live worker heard on DDS (the worker is idle and heartbeating). One listening
  // window of 3 s may miss it on a loaded machine (discovery, a late heartbeat): ask again until it is
  // heard, for up to a minute, rather than trusting a single window.
  std::string out;
  nlohmann::json status;
  int code = -1;
  ASSERT_TRUE(WaitUntil(
      [&] {
        out.clear();
        code = RunScript({DeployPaths::Status(), "--db", args.db, "--json", "--live-s", "3", "--domain",
                          std::to_string(TestEnv::Domain())},
                         &out);
        if (out.find('{') == std::string::npos) return false;
        status = nlohmann::json::parse(out.substr(out.find('{')));
        return status.contains("live") && status["live"]["workers"].size() >= 1;
      },
      Seconds(60)))
      << "the live worker was never heard\n" << out;
  ASSERT_EQ(code, 1) << "exit 1: a task failed\n" << out;
  ASSERT_EQ(status["tables"].size(), 1u);
  const auto& t = status["tables"][0];
  EXPECT_EQ(t["name"], "test");
  EXPECT_EQ(t["status"], "complete");
  EXPECT_EQ(t["total"], 4);
  EXPECT_EQ(t["done"], done);
  EXPECT_EQ(t["failed"], 1);
  EXPECT_EQ(t["running"], 0);
  ASSERT_EQ(t["failed_tasks"].size(), 1u);
  EXPECT_EQ(std::to_string(t["failed_tasks"][0]["task_id"].get<long long>()), failed_rows[0][0]);
  EXPECT_EQ(std::to_string(t["failed_tasks"][0]["attempts"].get<int>()), failed_rows[0][1]);
  EXPECT_EQ(t["failed_tasks"][0]["reason"], failed_rows[0][2]);
  EXPECT_EQ(t["failed_tasks"][0]["spin_deg_s"], 4.0);
  EXPECT_FALSE(t["failed_tasks"][0]["reason"].get<std::string>().empty());
  ASSERT_TRUE(status.contains("live"));
  ASSERT_EQ(status["live"]["workers"].size(), 1u) << out;
  EXPECT_EQ(status["live"]["workers"][0]["worker"], "st-w1");
  EXPECT_EQ(status["live"]["workers"][0]["state"], "idle");
  // The worker counts every acknowledged attempt, failed ones included; it ran all of them.
  EXPECT_EQ(status["live"]["workers"][0]["tasks_done"].get<long long>(),
            QueryInt(args.db, "SELECT sum(attempts) FROM tasks"));

  // Text: the same facts, the reason verbatim.
  std::string text;
  EXPECT_EQ(RunScript({DeployPaths::Status(), "--db", args.db, "--table", "test"}, &text), 1) << text;
  EXPECT_NE(text.find(std::to_string(done) + "/4 done, 1 failed"), std::string::npos) << text;
  EXPECT_NE(text.find("failed: task " + failed_rows[0][0]), std::string::npos) << text;
  EXPECT_NE(text.find(failed_rows[0][2]), std::string::npos) << text;
  // Bad input: exit 2 with the reason.
  EXPECT_EQ(RunScript({DeployPaths::Status(), "--db", args.db, "--table", "nope"}, &text), 2);
  EXPECT_NE(text.find("no table 'nope'"), std::string::npos) << text;
  EXPECT_EQ(RunScript({DeployPaths::Status(), "--db", TestEnv::Dir() + "/missing.db"}, &text), 2) << text;
  EXPECT_FALSE(FileExists(TestEnv::Dir() + "/missing.db")) << "the status command created a database";
  EXPECT_EQ(RunScript({DeployPaths::Status(), "--live-s", "-1", "--db", args.db}, &text), 2) << text;

  // Structured logs: every coordinator line is a JSON record with the common keys, and the events
  // carry their fields.
  std::string bad;
  const auto records = JsonRecords(coordinator->Log(), &bad);
  EXPECT_TRUE(bad.empty()) << "not a JSON record: " << bad;
  ASSERT_FALSE(records.empty());
  bool assigned = false, progress_total = false, failure = false;
  for (const auto& r : records) {
    for (const char* key : {"time", "component", "level", "event", "msg"}) {
      ASSERT_TRUE(r.contains(key)) << key << " missing in " << r.dump();
    }
    EXPECT_EQ(r["component"], "coordinator");
    if (r["event"] == "task_assigned") assigned = assigned || r.value("worker", "") == "st-w1";
    if (r["event"] == "progress") progress_total = progress_total || r.value("total", -1) == 4;
    if (r["level"] == "warning" && r.value("task_id", -1LL) == std::stoll(failed_rows[0][0])) failure = true;
  }
  EXPECT_TRUE(assigned);
  EXPECT_TRUE(progress_total);
  EXPECT_TRUE(failure) << "the failed attempts were not logged as warnings with their task id";
  const auto worker_records = JsonRecords(worker->Log(), &bad);
  EXPECT_TRUE(bad.empty()) << "not a JSON record: " << bad;
  ASSERT_FALSE(worker_records.empty());
  EXPECT_EQ(worker_records[0]["component"], "worker st-w1");
  long long finished = 0, failed_attempts = 0;
  for (const auto& r : worker_records) {
    if (r["event"] == "task_finished") ++finished;
    if (r["event"] == "task_failed" && r["level"] == "warning" &&
        r.value("task_id", -1LL) == std::stoll(failed_rows[0][0]) && !r.value("reason", "").empty()) {
      ++failed_attempts;
    }
  }
  EXPECT_EQ(finished, done);
  EXPECT_EQ(failed_attempts, std::stoll(failed_rows[0][1]));

  worker->Signal(SIGTERM);
  EXPECT_EQ(worker->WaitExit(Seconds(30)), std::optional<int>(0));
}

}  // namespace
}  // namespace spingrasp::integration
