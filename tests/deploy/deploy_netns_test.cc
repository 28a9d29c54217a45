// Multi-host deployment in network namespaces made by the test: the coordinator,
// two workers and the planning daemon each in its own namespace (its own IP stack, eth0 on a shared
// bridge), all on deploy/cyclonedds-cluster.xml (no multicast, unicast Peers, participant index
// auto). A worker's link goes down while it holds a task, for longer than the task lease and the DDS
// participant lease, then comes back: every task must end done exactly once. Then spingrasp-status
// lists the live workers across namespaces, and a client in a worker's namespace asks the daemon in
// its own namespace for a plan at the key of an entry known to be feasible (the known feasible start
// of (30, 0, 45, +4), tests/support/known_feasible_start.h, written by the daemon test's BuildTestTable into a database of its own, because the tiny table's
// 5-iteration starts are never feasible): the reply must be a success that the client's own
// re-simulation validates.
//
// Needs root and iproute2; skipped with the reason otherwise. Bounded: a hard deadline kills the
// processes and removes the namespaces before ctest's timeout could leave them behind.
#include <csignal>
#include <thread>

#include "tests/deploy/deploy_support.h"
#include "tests/deploy/netns_lab.h"
#include "planner/model/scenario.h"
#include "tests/integration/table_support.h"
#include "tests/services/test_support.h"
#include "tests/support/known_feasible_start.h"

namespace spingrasp::integration {
namespace {

using deploy_test::DeployPaths;
using deploy_test::NetnsLab;

constexpr double kLeaseS = 4.0;        // coordinator --lease-s
constexpr char kDdsLease[] = "4 s";    // participant lease (SPINGRASP_DDS_LEASE in the cluster config)
constexpr double kPartitionS = 12.0;   // > both leases, with margin for a loaded machine
constexpr unsigned kHardDeadlineS = 230;

class DeployNetnsTest : public ::testing::Test {
 protected:
  void TearDown() override {
    if (HasFailure()) DumpLogs({coordinator.get(), w1.get(), w2.get(), daemon.get()});
    // Processes first (they run inside the namespaces), then the lab.
    coordinator.reset();
    w1.reset();
    w2.reset();
    daemon.reset();
    lab.reset();
  }

  std::unique_ptr<Process> Start(const std::string& node, std::vector<std::string> argv, const std::string& log_name,
                                 const std::vector<std::string>& extra_env = {}) {
    std::vector<std::string> process_env = env;
    process_env.insert(process_env.end(), extra_env.begin(), extra_env.end());
    auto p = std::make_unique<Process>(lab->In(node, std::move(argv)), TestEnv::Dir() + "/" + log_name + ".log",
                                       process_env);
    NetnsLab::RegisterPid(p->pid());
    return p;
  }

  std::unique_ptr<Process> Worker(const std::string& node, const std::string& id,
                                  const std::vector<std::string>& extra_env = {}) {
    return Start(node,
                 {TestEnv::WorkerPath(), "--domain", std::to_string(TestEnv::Domain()), "--worker-id", id,
                  "--heartbeat-s", "0.5", "--resend-max-s", "2"},
                 id, extra_env);
  }

  std::unique_ptr<NetnsLab> lab;
  std::vector<std::string> env;
  std::unique_ptr<Process> coordinator, w1, w2, daemon;
};

TEST_F(DeployNetnsTest, TinyTableAcrossNamespacesSurvivesAPartitionAndTheDaemonAnswers) {
  if (const auto why = NetnsLab::Unavailable()) GTEST_SKIP() << "network namespaces unavailable: " << *why;
  // The entry the daemon serves, computed before any namespace exists (tens of seconds).
  const std::string served_db = TestEnv::Dir() + "/netns_served.db";
  std::remove(served_db.c_str());
  const std::string scenario_path = TestEnv::Source("scenarios/reference/scenario.yaml");
  {
    const Scenario scenario = LoadScenario(scenario_path);
    const auto entries = services::testing::BuildTestTable(
        served_db, "served", scenario, {services::testing::TestPoint{GraspTask::FromDegrees(30, 0, 45, 4), {spingrasp::testing::kKnownFeasibleStart}}},
        /*synthetic_fallback=*/false);
    ASSERT_EQ(entries.size(), 1u) << "the known feasible start of (30, 0, 45, +4) is no longer feasible: see "
                                     "tests/support/known_feasible_start.h";
  }
  lab = std::make_unique<NetnsLab>(std::vector<std::string>{"coord", "w1", "w2", "daemon"});
  lab->ArmHardDeadline(kHardDeadlineS);
  env = {"CYCLONEDDS_URI=file://" + TestEnv::Source("deploy/cyclonedds-cluster.xml"),
         "SPINGRASP_DDS_INTERFACE=eth0",
         "SPINGRASP_DDS_PEER_COORDINATOR=" + lab->Address("coord"),
         "SPINGRASP_DDS_PEER_DAEMON=" + lab->Address("daemon"),
         std::string("SPINGRASP_DDS_LEASE=") + kDdsLease};

  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/netns.db";
  args.lease_s = kLeaseS;
  args.starts = 3;
  coordinator = Start("coord", args.Args(), "netns_coordinator");
  // ns-w1 holds its first attempt (the hold hook) until the partition is over, so the link goes down
  // while it holds a lease, whatever the machine's speed; ns-w2 is never held.
  const HoldGate gate(TestEnv::Dir() + "/netns-hold");
  w1 = Worker("w1", "ns-w1", {gate.Env()});
  w2 = Worker("w2", "ns-w2");
  ASSERT_TRUE(WaitUntil([&] { return QueryInt(args.db, "SELECT count(*) FROM tasks") == 4; }, Seconds(60)))
      << "the coordinator did not create the table";
  daemon = Start("daemon", {DeployPaths::Daemon(), "--db", served_db, "--domain", std::to_string(TestEnv::Domain()),
                            "--refresh", "1"},
                 "netns_daemon");

  // The partition: w1's link goes down while it holds a lease.
  const std::optional<std::string> held = gate.WaitHeld(Seconds(120), "ns-w1");
  ASSERT_TRUE(held) << "ns-w1 never held a task across the namespaces";
  const long long task = std::stoll(HoldGate::TaskOf(*held));
  ASSERT_EQ(QueryInt(args.db, "SELECT count(*) FROM tasks WHERE state = 'leased' AND worker = 'ns-w1' AND task_id = " +
                                  std::to_string(task)),
            1);
  lab->SetLink("w1", false);
  const auto cut_at = std::chrono::steady_clock::now();
  // The coordinator gives the task back (lease expired or ns-w1's participant lost) while cut off.
  const std::string requeued = "task " + std::to_string(task) + " (attempt 1 of ns-w1) requeued";
  EXPECT_TRUE(WaitUntil([&] { return !LinesWith(coordinator->Log(), requeued).empty(); }, Seconds(kPartitionS)))
      << "no '" << requeued << "' while ns-w1 was cut off";
  std::this_thread::sleep_until(cut_at + std::chrono::duration_cast<std::chrono::steady_clock::duration>(Seconds(kPartitionS)));
  lab->SetLink("w1", true);
  gate.Open();  // ns-w1's late result of its requeued attempt: a duplicate

  ASSERT_TRUE(WaitUntil([&] { return coordinator->Exited(); }, Seconds(150))) << "the table was not completed";
  EXPECT_EQ(coordinator->WaitExit(Seconds(1)), std::optional<int>(0));
  const std::string& db = args.db;
  EXPECT_EQ(Query(db, "PRAGMA integrity_check"), (std::vector<std::vector<std::string>>{{"ok"}}));
  // Exactly once: every task done with one committed attempt and one row per start index.
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done' AND result_attempt IS NOT NULL"), 4);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts"), 4 * args.starts);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM (SELECT task_id FROM starts GROUP BY task_id HAVING count(*) = " +
                             std::to_string(args.starts) + " AND count(DISTINCT start_index) = " +
                             std::to_string(args.starts) + ")"),
            4);
  // The partitioned task went back to pending; whichever attempt's result came first was committed:
  // another worker's (the late one of ns-w1 then a counted duplicate), ns-w1's late one (the other
  // attempt's then a duplicate), or, when no other worker was free to take it, ns-w1's after the heal.
  const auto partitioned =
      Query(db, "SELECT attempts, result_attempt, worker, duplicates FROM tasks WHERE task_id = " + std::to_string(task));
  ASSERT_EQ(partitioned.size(), 1u);
  if (partitioned[0][0] == "1") {
    EXPECT_EQ(partitioned[0][1], "1");
    EXPECT_EQ(partitioned[0][2], "ns-w1");
  }
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE duplicates > attempts - 1"), 0)
      << "more duplicates than extra attempts";
  // Both workers, each in its own namespace, took part: the coordinator heard each one's work request
  // (a task assigned to it). Not "joined" (its first status): the link may be cut before ns-w1's first
  // status arrives, and the other worker can finish the table before the heal (seen once in 20 runs).
  for (const char* w : {"ns-w1", "ns-w2"})
    EXPECT_FALSE(LinesWith(coordinator->Log(), std::string("to '") + w + "' (lease").empty()) << w << " was never assigned a task";

  // After the heal both workers are alive again and heard from the coordinator's namespace.
  std::string status;
  bool both_live = false;
  WaitUntil(
      [&] {
        // The cluster environment, as the other processes have it (RunScript passes this process's).
        std::vector<std::string> argv = {"/usr/bin/env"};
        argv.insert(argv.end(), env.begin(), env.end());
        argv.insert(argv.end(), {DeployPaths::Status(), "--db", db, "--live-s", "3", "--domain",
                                 std::to_string(TestEnv::Domain())});
        deploy_test::RunScript(lab->In("coord", argv), &status);
        both_live = status.find("worker 'ns-w1'") != std::string::npos &&
                    status.find("worker 'ns-w2'") != std::string::npos;
        return both_live;
      },
      Seconds(30));
  EXPECT_TRUE(both_live) << status;
  EXPECT_NE(status.find("4/4 done"), std::string::npos) << status;

  // A client in w2's namespace asks the daemon in its own namespace, near the served entry, and
  // re-checks the returned plan by its own re-simulation (exit 0 = a validated success).
  ASSERT_TRUE(WaitUntil([&] { return !LinesWith(daemon->Log(), "table 'served'").empty(); }, Seconds(30)))
      << "the daemon did not load the served table";
  std::string plan;
  int plan_code = -1;
  {
    Process client(lab->In("w2", {DeployPaths::Plan(), "--domain", std::to_string(TestEnv::Domain()), "--table",
                                  "served", "--phi", "30", "0", "45", "--spin", "4", "--key-at-grasp", "--mode", "paper", "--budget",
                                  "20", "--timeout", "90", "--client-id", "ns-client", "--scenario", scenario_path,
                                  "--recheck"}),
                   TestEnv::Dir() + "/netns_plan.log", env);
    NetnsLab::RegisterPid(client.pid());
    const auto code = client.WaitExit(Seconds(120));
    plan_code = code ? *code : -1;
    plan = client.Log();
  }
  EXPECT_EQ(plan_code, 0) << "spingrasp-plan (0 = validated success, 1 = not a success, 4 = no reply):\n" << plan;
  EXPECT_FALSE(LinesWith(daemon->Log(), "reply written").empty()) << daemon->Log();

  for (Process* p : {w1.get(), w2.get(), daemon.get()}) p->Signal(SIGTERM);
  EXPECT_EQ(w1->WaitExit(Seconds(30)), std::optional<int>(0));
  EXPECT_EQ(w2->WaitExit(Seconds(30)), std::optional<int>(0));
  EXPECT_EQ(daemon->WaitExit(Seconds(30)), std::optional<int>(0));
}

}  // namespace
}  // namespace spingrasp::integration
