// The daemon's client protocol (docs/client-protocol.md) against the real daemon: spingrasp-table
// import of the shipped entries into a real SQLite file, spingrasp-daemon serving it over Cyclone DDS
// on loopback (this test process's domain), clients in this process (services::PlanClient, one DDS
// participant each) and spingrasp-plan as a process.
// - The key kind (TARGET_KEY_AT_GRASP) and the quaternion epoch state of the same Target are one
//   request to the planner: the same entry, the same echoed key, the same plan.
// - Every reply echoes the request's epoch and, whenever its state can be read, its key at the
//   paper-mode grasp time, beside entry_distance: a success, a deadline, bad requests.
// - A success's phase spans follow the scenario's phase times, and spingrasp-plan --reply-csv
//   writes each sample's phase.
// - Replies go to their own client only: two clients at once each take only their own replies.
// Every wait is for an event (the daemon's "ready", a reply, a process's exit), never a sleep.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "planner/lookup/online_planner.h"
#include "planner/model/scenario.h"
#include "proto/validate.h"
#include "protocol/plan_codec.h"
#include "services/common/plan_client.h"
#include "tests/services/command_support.h"
#include "tests/services/test_support.h"

namespace spingrasp::services::testing {
namespace {

using namespace spingrasp::protocol;
using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr char kTable[] = "shipped";
// An entry of scenarios/reference/tables/protocol-dense-s10-seed5-mpf.json (its key).
const LookupKey kEntry{30.0, 0.0, 45.0, 4.0};

const Scenario& Reference() {
  static const Scenario s = LoadScenario(SourceDir() + "/scenarios/reference/scenario.yaml");
  return s;
}

SharedDaemon* shared = nullptr;

class ClientProtocolTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { StartSharedDaemon("client-protocol-test", kTable, &shared); }
  static void TearDownTestSuite() { StopSharedDaemon(&shared); }

  static dds::Owned<spingrasp_msg_PlanRequest> Request(const std::string& client, const std::string& id,
                                                       double budget = 120.0) {
    dds::Owned<spingrasp_msg_PlanRequest> r;
    InitPlanRequest(&r.get(), client, id, kTable, spingrasp_msg_MODE_PAPER, 100.0, budget, budget + 60.0);
    return r;
  }

  static dds::Owned<spingrasp_msg_PlanReply> Plan(PlanClient& client, const spingrasp_msg_PlanRequest& r) {
    auto reply = client.Plan(r, seconds(400));
    EXPECT_TRUE(reply.has_value()) << "no reply to " << dds::GetString(r.request_id) << "\n" << shared->daemon->Stderr();
    return reply ? std::move(*reply) : dds::Owned<spingrasp_msg_PlanReply>();
  }
};

void ExpectKey(const spingrasp_msg_PlanReply& reply, const LookupKey& key, double tolerance) {
  ASSERT_TRUE(reply.request_key_known) << dds::GetString(reply.message);
  EXPECT_NEAR(reply.request_key[0], key.phi1_deg, tolerance);
  EXPECT_NEAR(reply.request_key[1], key.phi2_deg, tolerance);
  EXPECT_NEAR(reply.request_key[2], key.phi3_deg, tolerance);
  EXPECT_NEAR(reply.request_key[3], key.spin_deg_s, tolerance);
  EXPECT_EQ(reply.request_key_time_s, Reference().phases.GraspTime());
}

TEST_F(ClientProtocolTest, KeyKindAndEpochStateOfOneTargetGetTheSamePlan) {
  PlanClient client(shared->domain, "kinds");
  auto by_key = Request("kinds", "by-key");
  SetKeyAtGraspState(&by_key.get(), kEntry, Reference().phases.GraspTime());
  auto by_state = Request("kinds", "by-state");
  SetQuaternionState(&by_state.get(), Reference().target, OnlineRequest::FromKeyAtPaperGraspTime(Reference(), kEntry));
  const auto a = Plan(client, by_key.get());
  const auto b = Plan(client, by_state.get());
  ASSERT_EQ(a->status, spingrasp_msg_PLAN_SUCCESS) << dds::GetString(a->message);
  ASSERT_EQ(b->status, spingrasp_msg_PLAN_SUCCESS) << dds::GetString(b->message);
  EXPECT_EQ(dds::ValidatePlanReply(a.get()), "");
  // The key kind's key is echoed as sent; the quaternion's is the same Target's, so the same.
  ExpectKey(a.get(), kEntry, 1e-9);
  ExpectKey(b.get(), kEntry, 1e-7);
  EXPECT_EQ(a->entry_task_id, b->entry_task_id);
  EXPECT_LT(a->entry_distance, 1e-6);
  // One planner input: the same warm start, the same solve.
  const std::vector<double> p1a = dds::ToVector(a->p1), p1b = dds::ToVector(b->p1);
  ASSERT_EQ(p1a.size(), p1b.size());
  for (size_t i = 0; i < p1a.size(); ++i) EXPECT_NEAR(p1a[i], p1b[i], 1e-6) << "p1[" << i << "]";
  EXPECT_EQ(a->trajectory._length, b->trajectory._length);
  EXPECT_EQ(client.received().foreign_replies, 0);
}

TEST_F(ClientProtocolTest, EveryReplyEchoesTheEpochAndTheKey) {
  PlanClient client(shared->domain, "echo");
  // A bad request whose state is readable (its budget is over the daemon's limit): the key is
  // echoed with the refusal; the key at another time is the spin's earlier orientation.
  auto bad_budget = Request("echo", "bad-budget", 1e6);
  SetKeyAtGraspState(&bad_budget.get(), kEntry, 20.0);
  const auto refused = Plan(client, bad_budget.get());
  EXPECT_EQ(refused->status, spingrasp_msg_PLAN_BAD_REQUEST);
  EXPECT_NE(std::string(dds::GetString(refused->message)).find("PlanRequest.time_budget_s"), std::string::npos);
  EXPECT_EQ(refused->epoch_unix_s, bad_budget->epoch_unix_s);
  EXPECT_EQ(refused->entry_distance, -1.0);
  const GraspTask task = GraspTask::FromDegrees(kEntry.phi1_deg, kEntry.phi2_deg, kEntry.phi3_deg, kEntry.spin_deg_s);
  const TargetMotion motion = TargetMotion::FromCardan(Reference().target, task.phi, 20.0, task.spin_rate);
  ExpectKey(refused.get(), LookupKey::FromTask(TaskAt(Reference().target, motion, Reference().phases.GraspTime())),
            1e-9);
  // A deadline already past: no entry looked up, the key still echoed.
  auto late = Request("echo", "late", 10.0);
  SetKeyAtGraspState(&late.get(), kEntry, Reference().phases.GraspTime());
  late->deadline_unix_s = late->epoch_unix_s - 1.0;
  const auto deadline = Plan(client, late.get());
  EXPECT_EQ(deadline->status, spingrasp_msg_PLAN_DEADLINE) << dds::GetString(deadline->message);
  EXPECT_EQ(deadline->epoch_unix_s, late->epoch_unix_s);
  ExpectKey(deadline.get(), kEntry, 1e-9);
  // An unknown table: its Target is unknown, so is the key; the epoch is echoed.
  auto unknown = Request("echo", "unknown-table");
  SetKeyAtGraspState(&unknown.get(), kEntry, Reference().phases.GraspTime());
  dds::SetString(unknown->table_name, "no-such-table", "PlanRequest.table_name");
  const auto no_table = Plan(client, unknown.get());
  EXPECT_EQ(no_table->status, spingrasp_msg_PLAN_BAD_REQUEST);
  EXPECT_FALSE(no_table->request_key_known);
  EXPECT_EQ(no_table->epoch_unix_s, unknown->epoch_unix_s);
  // A Cardan state at the epoch: its key at the grasp time is the planner's conversion of it.
  auto cardan = Request("echo", "cardan", 1e6);
  SetCardanState(&cardan.get(), 30, 0, 45, 4);
  const auto at_epoch = Plan(client, cardan.get());
  const OnlineRequest state = OnlineRequest::FromCardanAtEpoch(Reference().target, 30, 0, 45, 4);
  ExpectKey(at_epoch.get(),
            LookupKey::FromTask(TaskAt(Reference().target, state.Motion(Reference().target), Reference().phases.GraspTime())),
            1e-9);
  for (const auto* reply : {&refused, &deadline, &no_table, &at_epoch}) {
    EXPECT_EQ(dds::ValidatePlanReply((*reply).get()), "");
  }
}

// The spans of a success against the scenario's phase times, and spingrasp-plan's --reply-csv: a
// phase per sample, the one its time falls in (a boundary instant the earlier phase's).
TEST_F(ClientProtocolTest, PhasesOfASuccessAndSpingraspPlansReplyCsv) {
  const std::string csv_path = shared->dir + "/reply.csv";
  const CommandResult run = RunProgram(
      Executable("spingrasp-plan"),
      {"spingrasp-plan", "--domain", std::to_string(shared->domain), "--table", kTable, "--client-id", "phases",
       "--phi", "30", "0", "45", "--spin", "4", "--key-at-grasp", "--send-key", "--scenario",
       SourceDir() + "/scenarios/reference/scenario.yaml", "--budget", "120", "--timeout", "400", "--reply-csv",
       csv_path});
  ASSERT_EQ(run.code, 0) << run.out << run.err;
  EXPECT_NE(run.out.find("phase: tracking 10 to 12.5 s"), std::string::npos) << run.out;
  const PhaseTimes& times = Reference().phases;
  std::istringstream in(ReadFile(csv_path));
  int rows = 0;
  std::vector<std::string> seen;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line.rfind("t_s,", 0) == 0) continue;
    const double t = std::stod(line.substr(0, line.find(',')));
    const std::string phase = line.substr(line.find(',') + 1, line.find(',', line.find(',') + 1) - line.find(',') - 1);
    const std::string expected = t <= times.t0 + times.approach + 1e-9 ? "approach"
                                 : t <= times.GraspTime() + 1e-9        ? "tracking"
                                                                        : "stabilisation";
    EXPECT_EQ(phase, expected) << line;
    if (seen.empty() || seen.back() != phase) seen.push_back(phase);
    ++rows;
  }
  EXPECT_GT(rows, 100);
  EXPECT_EQ(seen, (std::vector<std::string>{"approach", "tracking", "stabilisation"}));
  EXPECT_NE(run.out.find("received: 1 replies"), std::string::npos) << run.out;
}

// Two clients at once: each takes only its own replies. Each then plans once more: with one writer
// for every client (reliable, in order) the other's reply would have reached this reader before
// this client's second reply, so a reply partition that leaked would show here.
TEST_F(ClientProtocolTest, TwoClientsAtOnceEachGetOnlyTheirOwnReplies) {
  PlanClient a(shared->domain, "pair-a"), b(shared->domain, "pair-b");
  ASSERT_TRUE(a.WaitForDaemon(seconds(60)));
  ASSERT_TRUE(b.WaitForDaemon(seconds(60)));
  auto ra = Request("pair-a", "first", 10.0);
  SetKeyAtGraspState(&ra.get(), kEntry, Reference().phases.GraspTime());
  auto rb = Request("pair-b", "first", 10.0);
  SetKeyAtGraspState(&rb.get(), LookupKey{30, 0, 45, -4}, Reference().phases.GraspTime());
  a.Send(ra.get());
  b.Send(rb.get());
  const auto reply_a = a.AwaitReply("first", seconds(400));
  const auto reply_b = b.AwaitReply("first", seconds(400));
  ASSERT_TRUE(reply_a && reply_b) << shared->daemon->Stderr();
  auto again_a = Request("pair-a", "second", 1e6);  // refused at once: a reply written after both
  auto again_b = Request("pair-b", "second", 1e6);
  EXPECT_TRUE(a.Plan(again_a.get(), seconds(120)).has_value());
  EXPECT_TRUE(b.Plan(again_b.get(), seconds(120)).has_value());
  for (const PlanClient* c : {&a, &b}) {
    EXPECT_EQ(c->received().foreign_replies, 0) << c->client_id();
    EXPECT_EQ(c->received().replies, 2) << c->client_id();
  }
  EXPECT_EQ(std::string(dds::GetString((*reply_a)->client_id)), "pair-a");
  EXPECT_EQ(std::string(dds::GetString((*reply_b)->client_id)), "pair-b");
}

}  // namespace
}  // namespace spingrasp::services::testing
