// The example C client (services/examples/c_client) against the real daemon: spingrasp-table import
// of the shipped entries into a real SQLite file, spingrasp-daemon serving it over Cyclone DDS on
// loopback (a domain id of this test process), and spingrasp-c-client run as a process. It is the
// client that docs/client-protocol.md describes, written with Cyclone's C API and the IDL's C types
// only, so this test keeps the document's protocol and the daemon's in step:
// - a request at an entry's key at the grasp time (sent as an epoch quaternion and angular
//   velocity the client computes itself) is answered with a success planned from that entry, at
//   distance 0 from it;
// - the client's epoch state is the one the planner's own conversion gives for that key;
// - the same key sent as it is (kind TARGET_KEY_AT_GRASP) is planned from the same entry, the reply
//   echoing that key and the epoch, its trajectory in three phase spans at the scenario's times;
// - a request whose phi2 is outside [-90, 90] is answered bad-request naming the field;
// - a request id used again for another request is refused naming the field that differs, while a
//   copy of the first request still gets its cached reply.
// Every wait is for an event (the daemon's "ready", the client's exit after its reply), never a sleep.
#include <gtest/gtest.h>

#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "planner/lookup/online_planner.h"
#include "planner/model/scenario.h"
#include "protocol/plan_codec.h"
#include "tests/services/command_support.h"
#include "tests/services/test_support.h"

namespace spingrasp::services::testing {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr char kTable[] = "shipped";
// An entry of scenarios/reference/tables/protocol-dense-s10-seed5-mpf.json (its key).
constexpr double kEntryKey[4] = {30.0, 0.0, 45.0, 4.0};

SharedDaemon* shared = nullptr;

// The value of the line "name: value" of a client's output ("" when there is none).
std::string Field(const std::string& output, const std::string& name) {
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(name + ": ", 0) == 0) return line.substr(name.size() + 2);
  }
  return "";
}

std::vector<double> Numbers(const std::string& text) {
  std::istringstream in(text);
  std::vector<double> out;
  for (double v; in >> v;) out.push_back(v);
  return out;
}

struct ClientRun {
  int code = -1;
  std::string out, err;
};

// Runs spingrasp-c-client with `args` on the test's domain to its end: it exits once it has its
// reply (or after its own --timeout, which is generous: reaching it is a failure, not a measure).
ClientRun RunClient(const std::string& tag, std::vector<std::string> args) {
  args.insert(args.begin(), {Executable("spingrasp-c-client"), "--domain", std::to_string(shared->domain),
                             "--table", kTable, "--client-id", "c-" + tag, "--request-id", tag, "--timeout", "300"});
  Process client(args, shared->dir + "/" + tag + ".out", shared->dir + "/" + tag + ".err");
  ClientRun run;
  run.code = client.Wait(milliseconds(400000));
  run.out = client.Stdout();
  run.err = client.Stderr();
  return run;
}

class CClientTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { StartSharedDaemon("c-client-test", kTable, &shared); }
  static void TearDownTestSuite() { StopSharedDaemon(&shared); }
};

TEST_F(CClientTest, KeyAtGraspTimeOfAnEntryIsPlannedFromThatEntry) {
  const ClientRun run = RunClient("at-entry", {"--key-at-grasp", "--budget", "120", "30", "0", "45", "4"});
  ASSERT_EQ(run.code, 0) << run.out << run.err << shared->daemon->Stderr();
  EXPECT_EQ(Field(run.out, "status"), "success (1)") << run.out;
  // Paper mode grasps at the scenario's grasp time after the epoch.
  const Scenario scenario = LoadScenario(SourceDir() + "/scenarios/reference/scenario.yaml");
  EXPECT_NEAR(std::stod(Field(run.out, "grasp_time_s")), scenario.phases.GraspTime(), 1e-6) << run.out;
  // The nearest entry of the key the daemon computed from the client's state is the entry asked for.
  const std::string entry = Field(run.out, "entry");
  const std::vector<double> key = Numbers(entry.substr(entry.find("key ") + 4));
  ASSERT_EQ(key.size(), 4u) << run.out;
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(key[i], kEntryKey[i], 1e-9) << run.out;
  // The reply says how far the request's key was from that entry: at the key, no distance.
  EXPECT_NEAR(std::stod(Field(run.out, "entry_distance")), 0.0, 1e-6) << run.out;
  EXPECT_GT(std::stoi(Field(run.out, "trajectory_samples")), 2) << run.out;
  const std::vector<double> times = Numbers(Field(run.out, "trajectory_t_s"));
  ASSERT_EQ(times.size(), 2u) << run.out;
  EXPECT_LT(times[0], scenario.phases.GraspTime());
  EXPECT_GT(times[1], scenario.phases.GraspTime());
  EXPECT_NE(shared->daemon->Stderr().find("request c-at-entry/at-entry: success reply written"), std::string::npos)
      << shared->daemon->Stderr();
}

TEST_F(CClientTest, KeyKindIsPlannedFromThatEntryAndEchoed) {
  const ClientRun run =
      RunClient("send-key", {"--key-at-grasp", "--send-key", "--epoch", "1800000000", "--deadline", "1e6", "--budget",
                             "120", "30", "0", "45", "4"});
  ASSERT_EQ(run.code, 0) << run.out << run.err << shared->daemon->Stderr();
  EXPECT_EQ(Field(run.out, "request_quaternion_wxyz"), "") << "the key is sent as it is";
  EXPECT_EQ(std::stod(Field(run.out, "epoch_unix_s")), 1800000000.0);
  const Scenario scenario = LoadScenario(SourceDir() + "/scenarios/reference/scenario.yaml");
  const std::string request_key = Field(run.out, "request_key");
  const std::vector<double> key = Numbers(request_key.substr(0, request_key.find(" at ")));
  ASSERT_EQ(key.size(), 4u) << run.out;
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(key[i], kEntryKey[i], 1e-9) << run.out;
  EXPECT_NEAR(std::stod(request_key.substr(request_key.find(" at ") + 4)), scenario.phases.GraspTime(), 1e-9);
  const std::string entry = Field(run.out, "entry");
  const std::vector<double> entry_key = Numbers(entry.substr(entry.find("key ") + 4));
  ASSERT_EQ(entry_key.size(), 4u) << run.out;
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(entry_key[i], kEntryKey[i], 1e-9) << run.out;
  // Three spans, "phase: NAME START END FIRST COUNT", at the scenario's phase times, covering the samples.
  std::istringstream in(run.out);
  std::vector<std::string> names;
  long next = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("phase: ", 0) != 0) continue;
    std::istringstream f(line.substr(7));
    std::string name;
    double start = 0, end = 0;
    long first = 0, count = 0;
    f >> name >> start >> end >> first >> count;
    names.push_back(name);
    EXPECT_EQ(first, next) << line;
    next = first + count;
    const PhaseTimes& p = scenario.phases;
    if (name == "approach") {
      EXPECT_NEAR(end, p.t0 + p.approach, 1e-6) << line;
    }
    if (name == "tracking") {
      EXPECT_NEAR(end, p.GraspTime(), 1e-6) << line;
    }
    if (name == "stabilisation") {
      EXPECT_NEAR(end, p.GraspTime() + p.stabilisation, 1e-6) << line;
    }
  }
  EXPECT_EQ(names, (std::vector<std::string>{"approach", "tracking", "stabilisation"})) << run.out;
  EXPECT_EQ(next, std::stol(Field(run.out, "trajectory_samples"))) << run.out;
}

// The client computes its epoch state by the document's formula in C; the planner's conversion of
// the same key (what spingrasp-plan --key-at-grasp sends) must give the same quaternion and rate.
TEST_F(CClientTest, ClientsEpochStateIsThePlannersConversionOfTheKey) {
  const ClientRun run = RunClient("state", {"--key-at-grasp", "--budget", "120", "30", "0", "45", "4"});
  ASSERT_EQ(run.code, 0) << run.out << run.err;
  const Scenario scenario = LoadScenario(SourceDir() + "/scenarios/reference/scenario.yaml");
  const OnlineRequest state = OnlineRequest::FromKeyAtPaperGraspTime(
      scenario, LookupKey{kEntryKey[0], kEntryKey[1], kEntryKey[2], kEntryKey[3]}, 100.0);
  dds::Owned<spingrasp_msg_PlanRequest> expected;
  protocol::SetQuaternionState(&expected.get(), scenario.target, state);
  std::vector<double> q = Numbers(Field(run.out, "request_quaternion_wxyz"));
  const std::vector<double> w = Numbers(Field(run.out, "request_omega_rad_s"));
  ASSERT_EQ(q.size(), 4u) << run.out;
  ASSERT_EQ(w.size(), 3u) << run.out;
  // q and -q are one orientation.
  const double sign = q[0] * expected->orientation_wxyz[0] < 0 ? -1.0 : 1.0;
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(sign * q[i], expected->orientation_wxyz[i], 1e-9) << i;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(w[i], expected->angular_velocity_rad_s[i], 1e-9) << i;
}

TEST_F(CClientTest, OutOfRangeAngleIsABadRequestNamingTheField) {
  const ClientRun run = RunClient("bad-phi2", {"30", "120", "45", "4"});
  EXPECT_EQ(run.code, 1) << run.out << run.err;
  EXPECT_EQ(Field(run.out, "status"), "bad-request (4)") << run.out;
  EXPECT_NE(Field(run.out, "message").find("PlanRequest.phi2_deg"), std::string::npos) << run.out;
  EXPECT_EQ(Field(run.out, "entry_distance"), "-1") << "no entry is looked up for a bad request: " << run.out;
  EXPECT_TRUE(shared->daemon->Running()) << shared->daemon->Stderr();
}

TEST_F(CClientTest, RequestIdReusedForAnotherRequestIsRefusedNamingTheField) {
  // One epoch for all three runs, so that the first and the second are the same request.
  const std::vector<std::string> first = {"--client-id", "c-reused", "--request-id", "reused", "--epoch",
                                          "1800000000", "--deadline", "1e6", "--key-at-grasp", "--budget", "120",
                                          "30", "0", "45", "4"};
  const ClientRun planned = RunClient("reused-first", first);
  ASSERT_EQ(planned.code, 0) << planned.out << planned.err << shared->daemon->Stderr();
  const ClientRun copy = RunClient("reused-copy", first);
  EXPECT_EQ(copy.code, 0) << copy.out << copy.err;
  EXPECT_EQ(Field(copy.out, "status"), "success (1)") << copy.out;
  EXPECT_EQ(Field(copy.out, "solve_s"), Field(planned.out, "solve_s")) << "not the cached reply";
  std::vector<std::string> other = first;
  other[other.size() - 2] = "30";  // phi3 30 instead of 45
  const ClientRun refused = RunClient("reused-other", other);
  EXPECT_EQ(refused.code, 1) << refused.out << refused.err;
  EXPECT_EQ(Field(refused.out, "status"), "bad-request (4)") << refused.out;
  const std::string message = Field(refused.out, "message");
  EXPECT_NE(message.find("PlanRequest.request_id: 'reused'"), std::string::npos) << message;
  EXPECT_NE(message.find("another orientation_wxyz["), std::string::npos) << message;
  // The refusal did not replace the cached reply: the first request is still answered as it was.
  const ClientRun again = RunClient("reused-again", first);
  EXPECT_EQ(Field(again.out, "status"), "success (1)") << again.out;
  EXPECT_EQ(Field(again.out, "solve_s"), Field(planned.out, "solve_s"));
  const std::string log = shared->daemon->Stderr();
  EXPECT_EQ(CountOccurrences(log, "request c-reused/reused: computing"), 1) << log;
}

}  // namespace
}  // namespace spingrasp::services::testing
