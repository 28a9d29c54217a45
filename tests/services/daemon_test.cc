// End-to-end tests of spingrasp-daemon: the real daemon process over real Cyclone DDS on loopback
// (deploy/cyclonedds-loopback.xml, a domain id per test process), a real SQLite table built through
// storage's API from real RunStart outcomes, and the real spingrasp-plan client. docs/reliability.md items 9 and 10:
// malformed input -> bad-request and the daemon keeps serving; a repeated request id computed once;
// several clients answered; one client's flood delays another's request by at most one plan (the
// fair queue, by its position in the queue); deadlines; only a validated plan is a success; clean
// stop on SIGTERM.
//
// The table's entries (BuildTestTable): (30, 0, 45, 4) deg, deg/s from RunStart of the known feasible
// start (tests/support/known_feasible_start.h) with the table budget, which the global-search test knows to validate (REAL); (30, 0, 0, -4) from start 0
// with a small budget, normally not validated and then stored as a SYNTHETIC entry (a real solve's p1,
// marked feasible) so that the failure paths are exercised. The success test asserts that the first
// entry is real (if the known start stops validating after planner changes, that test fails and names
// tests/support/known_feasible_start.h).
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <thread>

#include "planner/lookup/online_planner.h"
#include "planner/search/search_json.h"
#include "planner/validation/independent_check.h"
#include "proto/validate.h"
#include "protocol/plan_codec.h"
#include "services/common/plan_client.h"
#include "services/common/plan_service.h"
#include "tests/services/test_support.h"
#include "tests/support/known_feasible_start.h"

namespace spingrasp::services::testing {
namespace {

using namespace spingrasp::protocol;

using std::chrono::milliseconds;
using std::chrono::seconds;
constexpr char kTable[] = "online-test";

const Scenario& Reference() {
  static const Scenario s = LoadScenario(SourceDir() + "/scenarios/reference/scenario.yaml");
  return s;
}

// The reachable point's start the search test knows to be feasible; SPINGRASP_TEST_REAL_START
// picks another if the planner changes.
int RealStart() {
  const char* s = std::getenv("SPINGRASP_TEST_REAL_START");
  return s != nullptr ? std::atoi(s) : spingrasp::testing::kKnownFeasibleStart;
}

struct Shared {
  std::string dir, db_path;
  std::vector<TestEntry> entries;
  std::unique_ptr<Process> daemon;
  std::unique_ptr<PlanClient> client;
};
Shared* shared = nullptr;

class DaemonTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    shared = new Shared;
    const dds_domainid_t domain = TestDomain();
    shared->dir = TempDir("daemon-test");
    shared->db_path = shared->dir + "/tables.db";
    // A reachable point with a known feasible start (full table budget), and a point given one
    // start with a small budget, whose entry is synthetic unless that start happens to validate.
    TestPoint reachable{GraspTask::FromDegrees(30, 0, 45, 4), {RealStart()}};
    TestPoint quick{GraspTask::FromDegrees(30, 0, 0, -4), {0}};
    quick.solver.max_iterations = 40;
    quick.solver.max_cpu_time_s = 8.0;
    shared->entries = BuildTestTable(shared->db_path, kTable, Reference(), {reachable, quick}, true);
    for (const TestEntry& e : shared->entries) {
      std::cout << "[ table    ] entry " << e.task.ToString() << " from start " << e.outcome.start_index << ": "
                << (e.real ? "REAL (validated)" : "SYNTHETIC (not validated)") << ", approach "
                << ToString(e.outcome.approach_status) << ", stabilisation "
                << StabilisationStatusName(e.outcome.stabilisation_status) << ", " << e.outcome.time_s << " s\n";
    }
    // The hold hook (OneClientsFloodDelaysAnotherClientByOnePlan) holds only while <dir>/hold exists.
    setenv("SPINGRASP_TEST_HOLD_DIR", shared->dir.c_str(), 1);
    shared->daemon = std::make_unique<Process>(
        std::vector<std::string>{Executable("spingrasp-daemon"), "--db", shared->db_path, "--domain",
                                 std::to_string(domain), "--refresh", "1", "--reply-rate", "20",
                                 "--max-queued-per-client", "2"},
        shared->dir + "/daemon.out", shared->dir + "/daemon.err");
    unsetenv("SPINGRASP_TEST_HOLD_DIR");
    ASSERT_TRUE(shared->daemon->WaitForStderr("ready", seconds(60))) << shared->daemon->Stderr();
    shared->client = std::make_unique<PlanClient>(domain, "test-client");
    ASSERT_TRUE(shared->client->WaitForDaemon(seconds(20)));
  }
  static void TearDownTestSuite() {
    if (shared == nullptr) return;
    shared->client.reset();
    if (shared->daemon) {
      const int code = shared->daemon->Stop(SIGTERM, seconds(60));
      EXPECT_EQ(code, 0) << shared->daemon->Stderr();
      EXPECT_NE(shared->daemon->Stderr().find("stopping on signal 15"), std::string::npos);
      std::cout << "[ daemon   ] log:\n" << shared->daemon->Stderr();
    }
    // Keep the database and logs of a failed run (or with SPINGRASP_TEST_KEEP set) for a look.
    if (!::testing::UnitTest::GetInstance()->Failed() && std::getenv("SPINGRASP_TEST_KEEP") == nullptr) {
      std::filesystem::remove_all(shared->dir);
    } else {
      std::cout << "[ kept     ] " << shared->dir << "\n";
    }
    delete shared;
    shared = nullptr;
  }

  static dds::Owned<spingrasp_msg_PlanRequest> ValidRequest(const std::string& id, double budget = 1.0,
                                                            const std::string& client = "test-client") {
    dds::Owned<spingrasp_msg_PlanRequest> r;
    InitPlanRequest(&r.get(), client, id, kTable, spingrasp_msg_MODE_PAPER, 100.0, budget, budget + 30.0);
    SetCardanState(&r.get(), 35, 5, 10, 2);
    return r;
  }

  static dds::Owned<spingrasp_msg_PlanReply> SendAndAwait(const spingrasp_msg_PlanRequest& r, seconds timeout = seconds(60)) {
    shared->client->Send(r);
    auto reply = shared->client->AwaitReply(std::string(dds::GetString(r.request_id)), timeout);
    EXPECT_TRUE(reply.has_value()) << "no reply to " << dds::GetString(r.request_id);
    return reply ? std::move(*reply) : dds::Owned<spingrasp_msg_PlanReply>();
  }
};

TEST_F(DaemonTest, MalformedRequestsGetBadRequestAndTheDaemonKeepsServing) {
  struct Case {
    std::string id, field;
    std::function<void(spingrasp_msg_PlanRequest&)> spoil;
  };
  const std::vector<Case> cases = {
      {"bad-nan", "phi1_deg", [](auto& r) { r.phi1_deg = std::nan(""); }},
      {"bad-inf-budget", "time_budget_s", [](auto& r) { r.time_budget_s = INFINITY; }},
      {"bad-phi2", "phi2_deg", [](auto& r) { r.phi2_deg = 120; }},
      {"bad-spin", "spin_deg_s", [](auto& r) { r.spin_deg_s = 1000; }},
      {"bad-quaternion", "orientation_wxyz",
       [](auto& r) {
         r.kind = spingrasp_msg_TARGET_QUATERNION;
         r.orientation_wxyz[0] = 2.0;
       }},
      {"bad-tumbling", "target state",
       [](auto& r) {
         r.kind = spingrasp_msg_TARGET_QUATERNION;
         r.angular_velocity_rad_s[0] = 0.03;
         r.angular_velocity_rad_s[1] = 0.04;
       }},
      {"bad-window", "prediction_window_s", [](auto& r) { r.prediction_window_s = 5.0; }},
      {"bad-negative-deadline", "deadline_unix_s", [](auto& r) { r.deadline_unix_s = -1.0; }},
      {"bad-unknown-table", "unknown table", [](auto& r) { dds::SetString(r.table_name, "no-such-table", "t"); }},
      {"bad-empty-table", "table_name", [](auto& r) { dds::SetString(r.table_name, "", "t"); }},
  };
  for (const Case& c : cases) {
    dds::Owned<spingrasp_msg_PlanRequest> r = ValidRequest(c.id);
    c.spoil(r.get());
    const auto reply = SendAndAwait(r.get(), seconds(30));
    EXPECT_EQ(reply->status, spingrasp_msg_PLAN_BAD_REQUEST) << c.id << ": " << dds::GetString(reply->message);
    EXPECT_NE(std::string(dds::GetString(reply->message)).find(c.field), std::string::npos)
        << c.id << ": " << dds::GetString(reply->message);
    EXPECT_EQ(ValidatePlanReplyWithoutStabilisation(reply.get()), "") << c.id;
    EXPECT_TRUE(shared->daemon->Running()) << c.id;
  }
  // Oversize strings and enum values outside the IDL never reach the daemon: the setter refuses the
  // string, dds_write the enum (and a peer's deserializer would drop either).
  dds::Owned<spingrasp_msg_PlanRequest> r = ValidRequest("bad-oversize");
  EXPECT_THROW(dds::SetString(r->request_id, std::string(200, 'x'), "PlanRequest.request_id"), std::invalid_argument);
  r->mode = static_cast<spingrasp_msg_PlanMode>(7);
  EXPECT_THROW(shared->client->Send(r.get()), dds::DdsError);
  // Still serving: a valid request gets a planned answer (whatever its outcome), not bad-request.
  const auto ok = SendAndAwait(ValidRequest("after-bad-input").get());
  EXPECT_NE(ok->status, spingrasp_msg_PLAN_BAD_REQUEST) << dds::GetString(ok->message);
  EXPECT_NE(ok->status, spingrasp_msg_PLAN_INTERNAL_ERROR) << dds::GetString(ok->message);
  EXPECT_TRUE(shared->daemon->Running());
}

TEST_F(DaemonTest, RepeatedRequestIdIsComputedOnce) {
  const dds::Owned<spingrasp_msg_PlanRequest> r = ValidRequest("repeat-1");
  const auto first = SendAndAwait(r.get());
  const auto second = SendAndAwait(r.get());
  const auto third = SendAndAwait(r.get());
  for (const auto* again : {&second, &third}) {
    EXPECT_EQ((*again)->status, first->status);
    EXPECT_EQ(std::string(dds::GetString((*again)->message)), std::string(dds::GetString(first->message)));
    // The cached reply, bit for bit: a recomputation would have other timings.
    EXPECT_EQ((*again)->solve_s, first->solve_s);
    EXPECT_EQ((*again)->lookup_s, first->lookup_s);
    EXPECT_EQ(dds::ToVector((*again)->p1), dds::ToVector(first->p1));
  }
  const std::string log = shared->daemon->Stderr();
  EXPECT_EQ(CountOccurrences(log, "request test-client/repeat-1: computing"), 1) << log;
  EXPECT_GE(CountOccurrences(log, "request test-client/repeat-1: repeated"), 2) << log;
}

TEST_F(DaemonTest, SeveralClientsAtOnceAreAllAnswered) {
  std::vector<std::unique_ptr<Process>> clients;
  const std::string domain = std::to_string(TestDomain());
  for (int i = 0; i < 3; ++i) {
    clients.push_back(std::make_unique<Process>(
        std::vector<std::string>{Executable("spingrasp-plan"), "--table", kTable, "--domain", domain, "--client-id",
                                 "concurrent-" + std::to_string(i), "--request-id", "c", "--phi",
                                 std::to_string(32 + 5 * i), "5", std::to_string(10 * i), "--spin", "3", "--budget",
                                 "1.5", "--timeout", "90"},
        shared->dir + "/client" + std::to_string(i) + ".out", shared->dir + "/client" + std::to_string(i) + ".err"));
  }
  for (int i = 0; i < 3; ++i) {
    const int code = clients[i]->Wait(seconds(120));
    // 0: success, 1: another status; 4 would be no reply.
    EXPECT_TRUE(code == 0 || code == 1) << "client " << i << " exit " << code << "\n"
                                        << clients[i]->Stdout() << clients[i]->Stderr();
    EXPECT_NE(clients[i]->Stdout().find("status: "), std::string::npos) << clients[i]->Stdout();
    EXPECT_EQ(clients[i]->Stdout().find("status: bad-request"), std::string::npos) << clients[i]->Stdout();
  }
  const std::string log = shared->daemon->Stderr();
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(CountOccurrences(log, "request concurrent-" + std::to_string(i) + "/c: computing"), 1) << log;
  }
}

// Six requests from a client that never reads its replies, against the daemon's cap of 2
// (SetUpTestSuite): those over the cap are refused at once, and another client's request then waits
// for one of the flood's, not for both as in a FIFO. The daemon's hold hook keeps it from planning
// while the queue fills, so the positions it logs do not depend on how fast it plans.
TEST_F(DaemonTest, OneClientsFloodDelaysAnotherClientByOnePlan) {
  const std::string hold = shared->dir + "/hold";
  { std::ofstream(hold) << "hold\n"; }
  PlanClient flood(TestDomain(), "flood");
  ASSERT_TRUE(flood.WaitForDaemon(seconds(20)));
  for (int i = 1; i <= 6; ++i) flood.Send(ValidRequest("f" + std::to_string(i), 1.0, "flood").get());
  // Each of the six is queued or refused once the daemon has taken it.
  const auto flood_handled = [] {
    const std::string log = shared->daemon->Stderr();
    int n = 0;
    for (int i = 1; i <= 6; ++i) {
      const std::string name = "request flood/f" + std::to_string(i) + ": ";
      n += log.find(name + "queued, ") != std::string::npos || log.find(name + "bad-request: ") != std::string::npos;
    }
    return n;
  };
  const auto end = std::chrono::steady_clock::now() + seconds(60);
  while (flood_handled() < 6 && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(milliseconds(20));
  ASSERT_EQ(flood_handled(), 6) << shared->daemon->Stderr();
  EXPECT_EQ(CountOccurrences(shared->daemon->Stderr(),
                             "bad-request: client 'flood' has 2 requests queued (the daemon's --max-queued-per-client)"),
            4)
      << shared->daemon->Stderr();

  shared->client->Send(ValidRequest("fair-b").get());
  const std::string queued = "request test-client/fair-b: queued, ";
  ASSERT_TRUE(shared->daemon->WaitForStderr(queued, seconds(60))) << shared->daemon->Stderr();
  std::remove(hold.c_str());
  const auto reply = shared->client->AwaitReply("fair-b", seconds(60));
  ASSERT_TRUE(reply.has_value());
  EXPECT_NE((*reply)->status, spingrasp_msg_PLAN_BAD_REQUEST) << dds::GetString((*reply)->message);
  const std::string log = shared->daemon->Stderr();
  const std::size_t at = log.find(queued);
  EXPECT_EQ(log.substr(at + queued.size(), 30), "1 planned before it (3 queued)");
  // And planned in that order: one of the flood's, then the other client's, then the flood's other.
  std::vector<std::string> computed;
  for (std::size_t p = log.find(": computing", at); p != std::string::npos; p = log.find(": computing", p + 1)) {
    const std::size_t begin = log.rfind("request ", p) + 8;
    computed.push_back(log.substr(begin, p - begin));
  }
  ASSERT_GE(computed.size(), 2u) << log;
  EXPECT_EQ(computed[0].rfind("flood/", 0), 0u) << log;
  EXPECT_EQ(computed[1], "test-client/fair-b") << log;
}

// A client re-sends its request until the reply comes; a repeat that arrives while the first is still
// queued (held here by the hold hook, so the repeat surely finds it queued) is the same request:
// planned once, answered once, never refused as a reused id.
TEST_F(DaemonTest, ARepeatWhileQueuedIsTheSameRequest) {
  const std::string hold = shared->dir + "/hold";
  { std::ofstream(hold) << "hold\n"; }
  const dds::Owned<spingrasp_msg_PlanRequest> r = ValidRequest("while-queued");
  shared->client->Send(r.get());
  ASSERT_TRUE(shared->daemon->WaitForStderr("request test-client/while-queued: queued, ", seconds(60)))
      << shared->daemon->Stderr();
  shared->client->Send(r.get());
  ASSERT_TRUE(shared->daemon->WaitForStderr("request test-client/while-queued: repeated while queued", seconds(60)))
      << shared->daemon->Stderr();
  std::remove(hold.c_str());
  const auto reply = shared->client->AwaitReply("while-queued", seconds(60));
  ASSERT_TRUE(reply.has_value());
  EXPECT_NE((*reply)->status, spingrasp_msg_PLAN_BAD_REQUEST) << dds::GetString((*reply)->message);
  EXPECT_EQ(CountOccurrences(shared->daemon->Stderr(), "request test-client/while-queued: computing"), 1);
}

TEST_F(DaemonTest, TooShortDeadlineOrBudgetGivesDeadline) {
  // The deadline is before the daemon's margin: no time to plan at all.
  dds::Owned<spingrasp_msg_PlanRequest> r = ValidRequest("deadline-1", 10.0);
  r->deadline_unix_s = UnixNow() + 0.05;
  const auto reply = SendAndAwait(r.get());
  EXPECT_EQ(reply->status, spingrasp_msg_PLAN_DEADLINE) << dds::GetString(reply->message);
  EXPECT_FALSE(std::string(dds::GetString(reply->message)).empty());
  // A budget too small for one solve and its validation.
  dds::Owned<spingrasp_msg_PlanRequest> tiny = ValidRequest("deadline-2", 0.01);
  const auto tiny_reply = SendAndAwait(tiny.get());
  EXPECT_EQ(tiny_reply->status, spingrasp_msg_PLAN_DEADLINE) << dds::GetString(tiny_reply->message);
  EXPECT_NE(std::string(dds::GetString(tiny_reply->message)).find("budget"), std::string::npos);
  EXPECT_EQ(ValidatePlanReplyWithoutStabilisation(tiny_reply.get()), "");
}

// A trial next to a table entry: exactly at its key (paper mode) and 3 deg away in phi3. Success
// only with a plan that the client's own re-simulation validates, by the dense validator and by the
// independent route. At distance 0 the entry is a validated plan (the known feasible start: asserted
// to be REAL) and the warm start starts on it, so that trial must succeed; its budget is generous so
// that a loaded machine does not turn it into a deadline. 3 deg away success is not guaranteed: either
// outcome is checked for what it must carry.
TEST_F(DaemonTest, NearEntryTrialSucceedsOnlyWithAValidatedPlan) {
  ASSERT_FALSE(shared->entries.empty());
  const TestEntry& entry = shared->entries.front();
  ASSERT_TRUE(entry.real) << "the known feasible start no longer validates: update tests/support/known_feasible_start.h";
  const LookupKey key = LookupKey::FromTask(entry.task);
  int successes_at_key = 0;
  for (double offset : {0.0, 3.0}) {
    const LookupKey query{key.phi1_deg, key.phi2_deg, key.phi3_deg + offset, key.spin_deg_s};
    const OnlineRequest state = OnlineRequest::FromKeyAtPaperGraspTime(Reference(), query);
    dds::Owned<spingrasp_msg_PlanRequest> r;
    const double budget = offset == 0.0 ? 120.0 : 20.0;
    InitPlanRequest(&r.get(), "test-client", "near-" + std::to_string(offset), kTable, spingrasp_msg_MODE_PAPER, 100.0,
                    budget, budget + 40.0);
    SetQuaternionState(&r.get(), Reference().target, state);
    const auto reply = SendAndAwait(r.get(), seconds(static_cast<int>(budget) + 70));
    EXPECT_EQ(dds::ValidatePlanReply(reply.get()), "");  // a success carries p1, p3 and a trajectory
    std::cout << "[ near     ] offset " << offset << " deg: " << dds::ToString(reply->status) << " "
              << dds::GetString(reply->message) << " (solve " << reply->solve_s << " s, validation "
              << reply->validation_s << " s)\n";
    EXPECT_NEAR(reply->entry_key[0], key.phi1_deg, 1e-9);
    EXPECT_NEAR(reply->entry_key[2], key.phi3_deg, 1e-9);
    if (reply->status == spingrasp_msg_PLAN_SUCCESS) {
      if (offset == 0.0) ++successes_at_key;
      const Recheck check = RecheckReply(Reference(), state, reply.get());
      EXPECT_TRUE(check.feasible) << check.BriefReport();
      EXPECT_GT(check.samples_compared, 10);
      EXPECT_LT(check.max_joint_error_rad, 1e-6) << check.BriefReport();
      EXPECT_NEAR(reply->grasp_time_s, Reference().phases.GraspTime(), 1e-9);  // paper mode
      EXPECT_TRUE(check.report.stabilisation_checked && check.report.stabilisation_ok) << check.BriefReport();
      EXPECT_GT(reply->p3._length, 0u);
      ManeuverParameters params;
      params.task = TaskAt(Reference().target, state.Motion(Reference().target), reply->grasp_time_s);
      const std::vector<double> p1 = dds::ToVector(reply->p1), p3 = dds::ToVector(reply->p3);
      params.p1 = Eigen::Map<const Eigen::VectorXd>(p1.data(), static_cast<Eigen::Index>(p1.size()));
      params.p3 = Eigen::Map<const Eigen::VectorXd>(p3.data(), static_cast<Eigen::Index>(p3.size()));
      const IndependentReport independent = IndependentCheck(Reference(), params);
      EXPECT_TRUE(independent.feasible && independent.stabilisation_checked) << independent.BriefReport();
    } else {
      EXPECT_TRUE(reply->status == spingrasp_msg_PLAN_INFEASIBLE || reply->status == spingrasp_msg_PLAN_DEADLINE)
          << dds::ToString(reply->status) << ": " << dds::GetString(reply->message);
      EXPECT_EQ(reply->trajectory._length, 0u);
      EXPECT_EQ(reply->p1._length, 0u);
    }
  }
  EXPECT_EQ(successes_at_key, 1) << "a validated entry queried at its own key did not succeed";
}

// While a writer commits a new table, the daemon's read-only connection holds no read transaction
// between requests (a full WAL checkpoint succeeds) and the daemon picks the table up.
TEST_F(DaemonTest, ReadsInShortTransactionsAndPicksUpNewTables) {
  {
    storage::Database writer(shared->db_path);
    storage::TableSpec spec;
    spec.name = "added-later";
    spec.scenario_hash = Reference().content_hash;
    spec.grid_name = "services-test";
    spec.starts_per_task = 1;
    spec.seed = 2;
    spec.build_version = "test";
    writer.CreateTable(spec, {storage::GridPoint{0, 30, 0, 0, 4}});
  }
  ASSERT_TRUE(shared->daemon->WaitForStderr("table 'added-later'", seconds(30))) << shared->daemon->Stderr();
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(shared->db_path.c_str(), &db), SQLITE_OK);
  sqlite3_busy_timeout(db, 5000);
  int log_frames = -1, checkpointed = -1;
  EXPECT_EQ(sqlite3_wal_checkpoint_v2(db, nullptr, SQLITE_CHECKPOINT_TRUNCATE, &log_frames, &checkpointed), SQLITE_OK)
      << sqlite3_errmsg(db);
  sqlite3_close(db);
  // The new table has no feasible entries yet: a request for it is answered no-entry.
  dds::Owned<spingrasp_msg_PlanRequest> r = ValidRequest("new-table");
  dds::SetString(r->table_name, "added-later", "PlanRequest.table_name");
  const auto reply = SendAndAwait(r.get());
  EXPECT_EQ(reply->status, spingrasp_msg_PLAN_NO_ENTRY) << dds::GetString(reply->message);
}

std::vector<std::vector<std::string>> CsvRows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::istringstream f(line);
    std::string field;
    for (int i = 0; i < 8 && std::getline(f, field, ','); ++i) fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

// The same seed draws the same trials (and, unless a time limit decided, the same outcomes); the
// evaluation also runs against the daemon, re-checking every success by its own simulation.
TEST_F(DaemonTest, EvaluationIsReproducibleBySeed) {
  std::vector<std::vector<std::vector<std::string>>> runs;
  for (int run = 0; run < 2; ++run) {
    const std::string csv = shared->dir + "/eval" + std::to_string(run) + ".csv";
    Process p({Executable("spingrasp-evaluate"), "--db", shared->db_path, "--table", kTable, "--trials", "2", "--seed",
               "5", "--mode", "paper", "--rule", "best-margin", "--budget", "1.5", "--csv", csv},
              csv + ".out", csv + ".err");
    ASSERT_EQ(p.Wait(seconds(120)), 0) << p.Stderr();
    EXPECT_NE(p.Stdout().find("paper"), std::string::npos) << p.Stdout();
    runs.push_back(CsvRows(ReadFile(csv)));
  }
  ASSERT_EQ(runs[0].size(), 2u);
  ASSERT_EQ(runs[1].size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    ASSERT_EQ(runs[0][i].size(), 8u);
    for (size_t c = 0; c < 7; ++c) EXPECT_EQ(runs[0][i][c], runs[1][i][c]) << "row " << i << " column " << c;
    if (runs[0][i][7] != "deadline" && runs[1][i][7] != "deadline") {
      EXPECT_EQ(runs[0][i][7], runs[1][i][7]);
    }
  }
  const std::string csv = shared->dir + "/eval-daemon.csv";
  Process d({Executable("spingrasp-evaluate"), "--db", shared->db_path, "--table", kTable, "--trials", "2", "--seed", "5",
             "--mode", "paper", "--budget", "1.5", "--daemon", "--domain", std::to_string(TestDomain()), "--recheck",
             "--csv", csv},
            csv + ".out", csv + ".err");
  ASSERT_EQ(d.Wait(seconds(180)), 0) << d.Stderr();
  const auto rows = CsvRows(ReadFile(csv));
  ASSERT_EQ(rows.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    for (size_t c = 0; c < 5; ++c) EXPECT_EQ(rows[i][c], runs[0][i][c]) << "row " << i << " column " << c;
    EXPECT_NE(rows[i][7], "no-reply");
    EXPECT_NE(rows[i][7], "bad-request");
  }
  EXPECT_EQ(d.Stdout().find("FAILED"), std::string::npos) << d.Stdout();
}

TEST(DaemonStartup, MissingDatabaseOrUnknownTableExitsWithCode2) {
  const std::string dir = TempDir("daemon-startup");
  Process missing({Executable("spingrasp-daemon"), "--db", dir + "/nope.db"}, dir + "/a.out", dir + "/a.err");
  EXPECT_EQ(missing.Wait(seconds(30)), 2);
  EXPECT_NE(missing.Stderr().find("does not exist"), std::string::npos) << missing.Stderr();
  {
    storage::Database db(dir + "/empty.db");
  }
  Process unknown({Executable("spingrasp-daemon"), "--db", dir + "/empty.db", "--table", "x"}, dir + "/b.out",
                  dir + "/b.err");
  EXPECT_EQ(unknown.Wait(seconds(30)), 2);
  EXPECT_NE(unknown.Stderr().find("table 'x' is not in"), std::string::npos) << unknown.Stderr();
  if (!HasFailure()) std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace spingrasp::services::testing
