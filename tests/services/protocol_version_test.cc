// Peers of plan protocol version 1 (proto/plan_v1.idl: the types clients and daemons had before
// protocol versions) and version 2 refuse each other with an error naming both versions, over real
// Cyclone DDS on loopback (this process's domain):
// - a version-2 client (spingrasp-plan, spingrasp-c-client) facing only a version-1 daemon's request
//   reader (this test's, of the version-1 types: what such a daemon creates) says so and exits 1,
//   without writing a request the daemon could not read;
// - a version-1 client (this test, with the version-1 types and that version's USER_DATA
//   addressing) facing the real spingrasp-daemon gets a version-1 reply it can read: its
//   PLAN_BAD_REQUEST (3), naming both versions; nothing is planned.
// One test, in that order: the first part needs a domain without a version-2 daemon.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "proto/messages.h"
#include "runtime/clock.h"
#include "tests/services/command_support.h"
#include "tests/services/test_support.h"

namespace spingrasp::services::testing {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr char kTable[] = "shipped";

TEST(ProtocolVersions, Version1AndVersion2PeersRefuseEachOtherNamingBothVersions) {
  const dds_domainid_t domain = TestDomain();
  const std::string dir = TempDir("protocol-version-test");
  const std::string version = std::to_string(spingrasp_msg_PLAN_PROTOCOL_VERSION);
  {
    // What a version-1 daemon has on the request topic: a reader of the version-1 type.
    dds::Participant old_daemon(domain);
    dds::Topic<spingrasp_msg_v1_PlanRequest> topic(old_daemon);
    dds::Reader<spingrasp_msg_v1_PlanRequest> reader(old_daemon, topic);
    Process plan({Executable("spingrasp-plan"), "--domain", std::to_string(domain), "--table", kTable, "--phi", "30",
                  "0", "45", "--spin", "4", "--resend", "1", "--timeout", "120"},
                 dir + "/plan.out", dir + "/plan.err");
    EXPECT_EQ(plan.Wait(milliseconds(150000)), 1) << plan.Stdout() << plan.Stderr();
    EXPECT_NE(plan.Stderr().find("speaks plan protocol 1"), std::string::npos) << plan.Stderr();
    EXPECT_NE(plan.Stderr().find("this client speaks plan protocol " + version), std::string::npos) << plan.Stderr();
    // The C client reports it once its time is up.
    Process c_client({Executable("spingrasp-c-client"), "--domain", std::to_string(domain), "--table", kTable,
                      "--timeout", "3", "30", "0", "45", "4"},
                     dir + "/c.out", dir + "/c.err");
    EXPECT_EQ(c_client.Wait(milliseconds(60000)), 3) << c_client.Stdout() << c_client.Stderr();
    EXPECT_NE(c_client.Stderr().find("speaks plan protocol 1"), std::string::npos) << c_client.Stderr();
    EXPECT_NE(c_client.Stderr().find("this client speaks plan protocol " + version), std::string::npos)
        << c_client.Stderr();
    EXPECT_TRUE(reader.Take().empty()) << "a version-2 client wrote to a version-1 daemon";
  }

  const std::string db = dir + "/tables.db";
  ImportShippedEntries(db, kTable);
  if (HasFatalFailure()) return;
  Process daemon({Executable("spingrasp-daemon"), "--db", db, "--domain", std::to_string(domain)}, dir + "/daemon.out",
                 dir + "/daemon.err");
  ASSERT_TRUE(daemon.WaitForStderr("ready", seconds(120))) << daemon.Stderr();
  {
    // A version-1 client: its types, its reply reader addressed by USER_DATA = the client id.
    dds::Participant old_client(domain);
    dds::Topic<spingrasp_msg_v1_PlanRequest> request_topic(old_client);
    dds::Topic<spingrasp_msg_v1_PlanReply> reply_topic(old_client);
    dds::Writer<spingrasp_msg_v1_PlanRequest> writer(old_client, request_topic);
    dds::Reader<spingrasp_msg_v1_PlanReply> reader(
        old_client, reply_topic, dds::MessageTraits<spingrasp_msg_v1_PlanReply>::DefaultQos().UserData("old-client"));
    dds::WaitSet waitset(old_client);
    dds::ReadCondition ready(reader);
    waitset.Attach(ready, 1);
    ASSERT_TRUE(dds::WaitForReaders(writer, 1, seconds(60)));
    dds::Owned<spingrasp_msg_v1_PlanRequest> request;
    dds::SetString(request->client_id, "old-client", "client_id");
    dds::SetString(request->request_id, "r1", "request_id");
    dds::SetString(request->table_name, kTable, "table_name");
    request->kind = spingrasp_msg_v1_TARGET_CARDAN;
    request->orientation_wxyz[0] = 1.0;
    request->phi1_deg = 30;
    request->phi3_deg = 45;
    request->spin_deg_s = 4;
    request->epoch_unix_s = runtime::UnixNow();
    request->prediction_window_s = 100;
    request->time_budget_s = 5;
    request->deadline_unix_s = request->epoch_unix_s + 60;
    writer.Write(request.get());
    std::vector<dds::Owned<spingrasp_msg_v1_PlanReply>> replies;
    const auto end = std::chrono::steady_clock::now() + seconds(60);
    while (replies.empty() && std::chrono::steady_clock::now() < end) {
      waitset.Wait(std::chrono::duration_cast<dds::Duration>(seconds(5)));
      replies = reader.Take();
    }
    ASSERT_EQ(replies.size(), 1u) << daemon.Stderr();
    const spingrasp_msg_v1_PlanReply& reply = replies.front().get();
    EXPECT_EQ(std::string(dds::GetString(reply.request_id)), "r1");
    EXPECT_EQ(reply.status, spingrasp_msg_v1_PLAN_BAD_REQUEST);
    const std::string message(dds::GetString(reply.message));
    EXPECT_NE(message.find("this client speaks plan protocol 1"), std::string::npos) << message;
    EXPECT_NE(message.find("this daemon speaks plan protocol " + version), std::string::npos) << message;
  }
  EXPECT_EQ(daemon.Stderr().find(": computing"), std::string::npos) << daemon.Stderr();
  StopDaemonAndTidyUp(&daemon, dir, true);
}

}  // namespace
}  // namespace spingrasp::services::testing
