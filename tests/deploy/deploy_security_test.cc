// DDS Security end to end: deploy/make-security.sh makes two independent CAs in a
// temporary folder; a real coordinator and a real worker with identities of the first CA
// (deploy/cyclonedds-secure.xml over the loopback config) build the tiny table. At the same time
// three outsiders try to take part: a real worker with a certificate of the other CA, a real worker
// with no security configuration, and this test process (no credentials) writing forged
// WorkRequests and TaskResults with the scenario's true hash. None of them may receive a sample,
// get a task, or have a result looked at: the coordinator's log never names them, and every task
// row is committed by the authenticated worker.
#include <csignal>
#include <set>

#include "proto/dds.h"
#include "proto/messages.h"
#include "protocol/build_version.h"
#include "protocol/status_codes.h"
#include "tests/deploy/deploy_support.h"
#include "tests/integration/table_support.h"

namespace spingrasp::integration {
namespace {

using deploy_test::DeployPaths;

class DeploySecurityTest : public ::testing::Test {
 protected:
  void TearDown() override {
    if (HasFailure()) DumpLogs({coordinator.get(), good.get(), rogue.get(), plain.get()});
  }
  std::unique_ptr<Process> coordinator, good, rogue, plain;
};

std::vector<std::string> SecureEnv(const std::string& security_dir, const std::string& identity) {
  return {"CYCLONEDDS_URI=file://" + TestEnv::Source("deploy/cyclonedds-loopback.xml") + ",file://" +
              TestEnv::Source("deploy/cyclonedds-secure.xml"),
          "SPINGRASP_SECURITY_DIR=" + security_dir, "SPINGRASP_IDENTITY=" + identity};
}

std::unique_ptr<Process> Worker(const std::string& id, std::vector<std::string> env) {
  return std::make_unique<Process>(
      std::vector<std::string>{TestEnv::WorkerPath(), "--domain", std::to_string(TestEnv::Domain()), "--worker-id", id,
                               "--heartbeat-s", "0.5", "--resend-max-s", "2"},
      TestEnv::Dir() + "/" + id + ".log", std::move(env));
}

TEST_F(DeploySecurityTest, OnlyTheAuthenticatedWorkerContributes) {
  if (!deploy_test::HaveOpenssl()) GTEST_SKIP() << "openssl is not installed: deploy/make-security.sh needs it";
  const std::string ca = TestEnv::Dir() + "/security";
  const std::string other_ca = TestEnv::Dir() + "/security-other";
  std::string out;
  ASSERT_EQ(deploy_test::RunScript({"/bin/bash", TestEnv::Source("deploy/make-security.sh"), "--out", ca, "--days", "2",
                                    "coordinator", "worker-good", "operator"},
                                   &out),
            0)
      << out;
  // The impostor's certificate names a worker and its permissions are in order, but for another CA.
  ASSERT_EQ(deploy_test::RunScript({"/bin/bash", TestEnv::Source("deploy/make-security.sh"), "--out", other_ca, "--org", "Elsewhere",
                                    "--days", "2", "worker-good"},
                                   &out),
            0)
      << out;
  // The script's own promises: signed documents, keys not readable by others.
  for (const std::string f : {"/governance.p7s", "/identity_ca.pem", "/permissions_ca.pem", "/worker-good/cert.pem",
                              "/worker-good/key.pem", "/worker-good/permissions.p7s", "/coordinator/permissions.p7s"}) {
    EXPECT_TRUE(FileExists(ca + f)) << ca + f;
  }
  EXPECT_EQ(deploy_test::FileMode(ca + "/worker-good/key.pem") & 077, 0) << "a private key readable by others";
  EXPECT_EQ(deploy_test::FileMode(ca + "/ca-private/identity_ca.key") & 077, 0);
  // Run again to add an identity: the CAs, the governance and the existing identities are kept.
  const std::string ca_before = ReadFile(ca + "/identity_ca.pem"), cert_before = ReadFile(ca + "/worker-good/cert.pem");
  ASSERT_EQ(deploy_test::RunScript({"/bin/bash", TestEnv::Source("deploy/make-security.sh"), "--out", ca, "--days", "2",
                                    "worker-good", "daemon"},
                                   &out),
            0)
      << out;
  EXPECT_EQ(ReadFile(ca + "/identity_ca.pem"), ca_before);
  EXPECT_EQ(ReadFile(ca + "/worker-good/cert.pem"), cert_before);
  EXPECT_TRUE(FileExists(ca + "/daemon/permissions.p7s"));
  EXPECT_NE(deploy_test::RunScript({"/bin/bash", TestEnv::Source("deploy/make-security.sh"), "--out", ca, "badrole"}, &out),
            0)
      << "an identity without a role prefix was accepted";
  EXPECT_NE(ReadFile(ca + "/worker-good/permissions.xml").find("<subject_name>CN=worker-good,O=SpinGrasp,C=NL</subject_name>"),
            std::string::npos);

  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/secure.db";
  args.lease_s = 6.0;
  // The outsiders start first, so that they would be served first if they could be.
  rogue = Worker("sec-rogue", SecureEnv(other_ca, "worker-good"));
  plain = Worker("sec-plain", {});
  coordinator = std::make_unique<Process>(args.Args(), TestEnv::Dir() + "/secure_coordinator.log",
                                          SecureEnv(ca, "coordinator"));

  // This process: no credentials, the loopback configuration only.
  dds::Participant intruder(TestEnv::Domain());
  dds::Topic<spingrasp_msg_ScenarioAnnouncement> announcement_topic(intruder);
  dds::Topic<spingrasp_msg_TaskAssignment> assignment_topic(intruder);
  dds::Topic<spingrasp_msg_ResultAck> ack_topic(intruder);
  dds::Topic<spingrasp_msg_WorkRequest> request_topic(intruder);
  dds::Topic<spingrasp_msg_TaskResult> result_topic(intruder);
  dds::Reader<spingrasp_msg_ScenarioAnnouncement> announcement_reader(intruder, announcement_topic);
  dds::Reader<spingrasp_msg_TaskAssignment> assignment_reader(intruder, assignment_topic);
  dds::Reader<spingrasp_msg_ResultAck> ack_reader(intruder, ack_topic);
  dds::Writer<spingrasp_msg_WorkRequest> request_writer(intruder, request_topic);
  dds::Writer<spingrasp_msg_TaskResult> result_writer(intruder, result_topic);

  ASSERT_TRUE(WaitUntil([&] { return !LinesWith(coordinator->Log(), "announced scenario").empty(); }, Seconds(60)))
      << "the secured coordinator did not start";
  std::string hash;
  ASSERT_TRUE(WaitUntil(
      [&] {
        const auto rows = Query(args.db, "SELECT scenario_hash FROM tables WHERE name = 'test'");
        if (!rows.empty()) hash = rows[0][0];
        return !hash.empty();
      },
      Seconds(30)));

  spingrasp_msg_WorkRequest request{};
  dds::SetString(request.worker_id, "sec-intruder", "worker_id");
  dds::SetString(request.build_version, protocol::BuildVersion(), "build_version");
  dds::SetScenarioHashes(request, {hash});
  // Well-formed results for every task, attempt 1: committed at once if the coordinator took them.
  std::vector<dds::Owned<spingrasp_msg_TaskResult>> forged;
  for (int task = 0; task < 4; ++task) {
    dds::Owned<spingrasp_msg_TaskResult> r;
    r->table_id = 1;
    r->task_id = task;
    r->attempt = 1;
    dds::SetString(r->worker_id, "sec-intruder", "worker_id");
    dds::SetString(r->scenario_hash, hash, "scenario_hash");
    dds::SetString(r->build_version, protocol::BuildVersion(), "build_version");
    r->elapsed_s = 1.0;
    spingrasp_msg_StartOutcome* s = dds::ResizeSequence(r->starts, static_cast<uint32_t>(args.starts), "starts");
    for (int i = 0; i < args.starts; ++i) {
      s[i].start_index = i;
      s[i].seed = 1000 + i;
      s[i].approach_status = protocol::WireStatus(SolveStatus::kIterationLimit);
      s[i].stabilisation_status = spingrasp_msg_SOLVE_NOT_PLANNED;
      dds::SetSequence(s[i].p1, std::vector<double>(14, 0.25), "p1");
      s[i].iterations_approach = 5;
      s[i].time_s = 0.5;
      s[i].worst_violation = 0.1;
    }
    forged.push_back(std::move(r));
  }
  // Outsiders only, for 8 s (longer than the lease and several work-request periods).
  size_t announcements = 0, assignments = 0, acks = 0;
  auto attack = [&] {
    request_writer.Write(request);
    for (const auto& r : forged) result_writer.Write(*r);
    announcements += announcement_reader.Take().size();
    assignments += assignment_reader.Take().size();
    acks += ack_reader.Take().size();
  };
  WaitUntil([&] { attack(); return false; }, Seconds(8));
  EXPECT_EQ(QueryInt(args.db, "SELECT count(*) FROM tasks WHERE state <> 'pending' OR attempts > 0"), 0)
      << "an outsider was given a task or had a result committed";

  // Now the authenticated worker; the attack goes on while it works.
  good = Worker("sec-good", SecureEnv(ca, "worker-good"));
  ASSERT_TRUE(WaitUntil([&] { attack(); return coordinator->Exited(); }, Seconds(150)))
      << "the table was not completed by the authenticated worker";
  EXPECT_EQ(coordinator->WaitExit(Seconds(1)), std::optional<int>(0));
  dds::ClearSequence(request.scenario_hashes);

  EXPECT_EQ(announcements, 0u) << "a participant without credentials received the scenario";
  EXPECT_EQ(assignments, 0u);
  EXPECT_EQ(acks, 0u) << "a forged result was looked at";
  const std::string db = args.db;
  EXPECT_EQ(Query(db, "PRAGMA integrity_check"), (std::vector<std::vector<std::string>>{{"ok"}}));
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done'"), 4);
  EXPECT_EQ(Query(db, "SELECT DISTINCT worker FROM tasks"), (std::vector<std::vector<std::string>>{{"sec-good"}}))
      << "a row from someone else than the authenticated worker";
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts"), 4 * args.starts);
  // Forged rows carry seed 1000 + i and p1 of 0.25s: none is stored.
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts WHERE seed BETWEEN 1000 AND 1010"), 0);
  EXPECT_EQ(QueryInt(db, "SELECT sum(duplicates) FROM tasks"), 0);
  const std::string log = coordinator->Log();
  for (const std::string who : {"sec-rogue", "sec-plain", "sec-intruder"}) {
    EXPECT_TRUE(LinesWith(log, who).empty()) << "the coordinator heard from " << who;
  }
  EXPECT_FALSE(LinesWith(log, "worker 'sec-good' joined").empty());
  // The outsiders were running and asking the whole time, and never got the scenario.
  EXPECT_TRUE(LinesWith(rogue->Log(), "holds scenario").empty());
  EXPECT_TRUE(LinesWith(plain->Log(), "holds scenario").empty());
  EXPECT_FALSE(rogue->Exited()) << "the worker with the other CA's certificate died instead of being ignored";
  EXPECT_FALSE(plain->Exited());
  EXPECT_FALSE(LinesWith(good->Log(), "holds scenario").empty());

  // spingrasp-status reads the secured table's database (no DDS needed for it).
  std::string status;
  EXPECT_EQ(deploy_test::RunScript({DeployPaths::Status(), "--db", db}, &status), 0) << status;
  EXPECT_NE(status.find("table 'test'"), std::string::npos) << status;
  EXPECT_NE(status.find("4/4 done"), std::string::npos) << status;

  good->Signal(SIGTERM);
  EXPECT_EQ(good->WaitExit(Seconds(30)), std::optional<int>(0));
}

}  // namespace
}  // namespace spingrasp::integration
