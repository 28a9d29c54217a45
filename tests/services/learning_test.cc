// A table that learns from its use, end to end: the real spingrasp-daemon with --learn over DDS on
// loopback, a real SQLite table built from a known feasible start. A validated plan far enough from
// every entry becomes an entry with its provenance, a request that could not be planned is noted;
// a restarted daemon finds the learned entry at its key; spingrasp-table turns the failures into a
// grid file the coordinator reads and imports the learned entries as a table; a learned file of
// another scenario is refused naming both hashes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>

#include <chrono>
#include <fstream>
#include <string>
#include <vector>

#include "coordinator/grid.h"
#include "planner/lookup/online_planner.h"
#include "protocol/plan_codec.h"
#include "services/common/plan_client.h"
#include "storage/entry_file.h"
#include "tests/services/command_support.h"
#include "tests/services/test_support.h"
#include "tests/support/known_feasible_start.h"

namespace spingrasp::services {
namespace {

using namespace testing;
using protocol::InitPlanRequest;
using protocol::SetQuaternionState;
using std::chrono::seconds;

constexpr char kTable[] = "learn-test";

const Scenario& Reference() {
  static const Scenario s = LoadScenario(SourceDir() + "/scenarios/reference/scenario.yaml");
  return s;
}

dds::Owned<spingrasp_msg_PlanRequest> RequestAt(const std::string& id, const LookupKey& key, double budget) {
  dds::Owned<spingrasp_msg_PlanRequest> r;
  InitPlanRequest(&r.get(), "learn-client", id, kTable, spingrasp_msg_MODE_PAPER, 100.0, budget, budget + 60.0);
  SetQuaternionState(&r.get(), Reference().target, OnlineRequest::FromKeyAtPaperGraspTime(Reference(), key));
  return r;
}

std::unique_ptr<Process> StartDaemon(const std::string& db, const std::string& learn, const std::string& dir, int n,
                                     dds_domainid_t domain) {
  return std::make_unique<Process>(
      std::vector<std::string>{Executable("spingrasp-daemon"), "--db", db, "--domain", std::to_string(domain),
                               "--learn", learn, "--candidate-threads", "1", "--reply-rate", "20"},
      dir + "/daemon" + std::to_string(n) + ".out", dir + "/daemon" + std::to_string(n) + ".err");
}

TEST(DaemonLearning, AValidatedPlanBecomesAnEntryAndAFailureAGridPoint) {
  const dds_domainid_t domain = TestDomain();
  const std::string dir = TempDir("daemon-learning");
  const std::string db = dir + "/tables.db", learn = dir + "/learn";
  ASSERT_EQ(mkdir(learn.c_str(), 0755), 0);
  const std::vector<TestEntry> entries = BuildTestTable(
      db, kTable, Reference(), {TestPoint{GraspTask::FromDegrees(30, 0, 45, 4), {spingrasp::testing::kKnownFeasibleStart}}},
      false);
  ASSERT_EQ(entries.size(), 1u);
  ASSERT_TRUE(entries[0].real) << "the known feasible start no longer validates: see tests/support/known_feasible_start.h";
  const std::string learned_path = learn + "/" + kTable + ".learned.json";

  // 1. A plan 2 deg and 0.5 deg/s from the entry (the planner reaches it from there), and a request
  // whose budget is too short to start a candidate (a deadline, every time).
  const LookupKey near{30, 0, 47, 3.5}, far{60, 45, 0, -4};
  {
    auto daemon = StartDaemon(db, learn, dir, 1, domain);
    ASSERT_TRUE(daemon->WaitForStderr("ready", seconds(60))) << daemon->Stderr();
    PlanClient client(domain, "learn-client");
    ASSERT_TRUE(client.WaitForDaemon(seconds(30)));
    const auto success = client.Plan(RequestAt("learn-1", near, 120.0).get(), seconds(200));
    ASSERT_TRUE(success) << daemon->Stderr();
    ASSERT_EQ((*success)->status, spingrasp_msg_PLAN_SUCCESS) << dds::GetString((*success)->message);
    const auto failure = client.Plan(RequestAt("learn-2", far, 0.05).get(), seconds(60));
    ASSERT_TRUE(failure) << daemon->Stderr();
    EXPECT_EQ((*failure)->status, spingrasp_msg_PLAN_DEADLINE) << dds::GetString((*failure)->message);
    EXPECT_EQ(daemon->Stop(SIGTERM, std::chrono::milliseconds(60000)), 0) << daemon->Stderr();
    EXPECT_NE(daemon->Stderr().find("learned entry 1 of table 'learn-test'"), std::string::npos) << daemon->Stderr();
  }
  const storage::EntryFile learned = storage::ReadEntryFile(learned_path);
  EXPECT_EQ(learned.scenario_hash, Reference().content_hash);
  ASSERT_EQ(learned.entries.size(), 1u);
  const storage::FileEntry& e = learned.entries[0];
  EXPECT_NEAR(e.key.phi3_deg, near.phi3_deg, 1e-6);
  EXPECT_NEAR(e.key.spin_deg_s, near.spin_deg_s, 1e-6);
  EXPECT_TRUE(e.start.feasible);
  EXPECT_EQ(e.start.p1.size(), static_cast<size_t>(entries[0].outcome.p1.size()));
  EXPECT_EQ(e.provenance["kind"], "online");
  EXPECT_EQ(e.provenance["request_id"], "learn-1");
  EXPECT_EQ(e.provenance["client_id"], "learn-client");
  EXPECT_EQ(e.provenance["from_entry"]["key"][2], 45.0);
  ASSERT_EQ(learned.failed.size(), 1u);
  EXPECT_EQ(learned.failed[0].status, "deadline");
  EXPECT_EQ(learned.failed[0].request_id, "learn-2");
  EXPECT_NEAR(learned.failed[0].key.phi1_deg, far.phi1_deg, 1e-6);
  EXPECT_NEAR(learned.failed[0].key.spin_deg_s, far.spin_deg_s, 1e-6);

  // 2. Restarted, the daemon adds the learned entry: at its key it is the nearest (task id -1).
  {
    auto daemon = StartDaemon(db, learn, dir, 2, domain);
    ASSERT_TRUE(daemon->WaitForStderr("ready", seconds(60))) << daemon->Stderr();
    EXPECT_NE(daemon->Stderr().find("1 learned entries and 1 failed requests"), std::string::npos) << daemon->Stderr();
    EXPECT_NE(daemon->Stderr().find("2 feasible entries"), std::string::npos) << daemon->Stderr();
    PlanClient client(domain, "learn-client");
    ASSERT_TRUE(client.WaitForDaemon(seconds(30)));
    const auto again = client.Plan(RequestAt("learn-3", near, 120.0).get(), seconds(200));
    ASSERT_TRUE(again) << daemon->Stderr();
    EXPECT_EQ((*again)->entry_task_id, -1) << dds::GetString((*again)->message);
    EXPECT_EQ((*again)->status, spingrasp_msg_PLAN_SUCCESS) << dds::GetString((*again)->message);
    EXPECT_EQ(daemon->Stop(SIGTERM, std::chrono::milliseconds(60000)), 0) << daemon->Stderr();
    EXPECT_EQ(daemon->Stderr().find("learned entry 2"), std::string::npos) << "a plan at a learned key is not new";
  }
  EXPECT_EQ(storage::ReadEntryFile(learned_path).entries.size(), 1u);

  // 3. The failures as a grid the coordinator reads; the learned entries as a table of their own.
  const std::string grid = dir + "/failed.yaml";
  const CommandResult failures = RunCommand({"spingrasp-table", "failures", "--file", learned_path, "--out", grid});
  ASSERT_EQ(failures.code, 0) << failures.err;
  const coordinator::Grid g = coordinator::LoadGrid(grid);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_NEAR(g.Points()[0].phi2_deg, far.phi2_deg, 1e-6);
  const CommandResult imported =
      RunCommand({"spingrasp-table", "import", "--db", dir + "/other.db", "--file", learned_path, "--table", "learned",
                  "--scenario", SourceDir() + "/scenarios/reference/scenario.yaml"});
  EXPECT_EQ(imported.code, 0) << imported.err;

  // 4. A learned file of another scenario: the daemon refuses to start, naming both hashes.
  std::string text = Slurp(learned_path);
  const std::string other_hash(64, 'a');
  text.replace(text.find(Reference().content_hash), Reference().content_hash.size(), other_hash);
  std::ofstream(learned_path, std::ios::trunc) << text;
  {
    auto daemon = StartDaemon(db, learn, dir, 3, domain);
    const int code = daemon->Wait(std::chrono::milliseconds(60000));
    EXPECT_EQ(code, 2) << daemon->Stderr();
    EXPECT_NE(daemon->Stderr().find(other_hash), std::string::npos) << daemon->Stderr();
    EXPECT_NE(daemon->Stderr().find(Reference().content_hash), std::string::npos) << daemon->Stderr();
  }
}

}  // namespace
}  // namespace spingrasp::services
