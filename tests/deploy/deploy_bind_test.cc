// Bound to the cluster interface (beyond loopback): the coordinator and the planning
// daemon in one network namespace, a worker in another (netns_lab: each node's veth end is eth0 with
// its own 10.77.0.x address), all on deploy/cyclonedds-cluster.xml with SPINGRASP_DDS_INTERFACE=eth0
// and the coordinator's address as the peer. Every UDP socket each process holds, read in its own
// namespace (what `ip netns exec <ns> ss -lunp` shows), is bound to its node's address, none to
// 0.0.0.0 (which Cyclone 0.10 binds to by itself), and the table still completes across the
// namespaces. An interface that does not exist, or has no IPv4 address, stops a process with an
// error naming it rather than leaving it on 0.0.0.0.
//
// Needs root and iproute2; skipped with the reason otherwise. Bounded by a hard deadline that kills
// the processes and removes the namespaces.
#include <csignal>
#include <map>

#include "tests/deploy/deploy_support.h"
#include "tests/deploy/netns_lab.h"
#include "tests/deploy/udp_sockets.h"
#include "tests/integration/table_support.h"
#include "tests/services/small_table.h"

namespace spingrasp::integration {
namespace {

using deploy_test::DeployPaths;
using deploy_test::NetnsLab;
using deploy_test::UdpSocketsOf;

constexpr unsigned kHardDeadlineS = 200;

class DeployBindTest : public ::testing::Test {
 protected:
  void TearDown() override {
    if (HasFailure()) DumpLogs({coordinator.get(), worker.get(), daemon.get()});
    coordinator.reset();
    worker.reset();
    daemon.reset();
    lab.reset();
  }

  void SetUp() override {
    if (const auto why = NetnsLab::Unavailable()) GTEST_SKIP() << "network namespaces unavailable: " << *why;
    lab = std::make_unique<NetnsLab>(std::vector<std::string>{"coord", "w1"});
    lab->ArmHardDeadline(kHardDeadlineS);
    // Peers by the coordinator's address: on its own node too, where "localhost" would reach nothing
    // now that every socket there is bound to 10.77.0.1.
    env = {"CYCLONEDDS_URI=file://" + TestEnv::Source("deploy/cyclonedds-cluster.xml"), "SPINGRASP_DDS_INTERFACE=eth0",
           "SPINGRASP_DDS_PEER_COORDINATOR=" + lab->Address("coord"), "SPINGRASP_DDS_LEASE=5 s"};
  }

  std::unique_ptr<Process> Start(const std::string& node, std::vector<std::string> argv, const std::string& log_name,
                                 std::vector<std::string> extra_env = {}) {
    // `extra_env` replaces the cluster environment's entries of the same names (Process passes the
    // first of two).
    std::vector<std::string> full_env = extra_env;
    const auto name_of = [](const std::string& entry) { return entry.substr(0, entry.find('=')); };
    for (const std::string& e : env) {
      bool replaced = false;
      for (const std::string& x : extra_env) replaced = replaced || name_of(x) == name_of(e);
      if (!replaced) full_env.push_back(e);
    }
    auto p = std::make_unique<Process>(lab->In(node, std::move(argv)), TestEnv::Dir() + "/" + log_name + ".log",
                                       full_env);
    NetnsLab::RegisterPid(p->pid());
    return p;
  }

  std::vector<std::string> WorkerArgs(const std::string& id) const {
    return {TestEnv::WorkerPath(), "--domain", std::to_string(TestEnv::Domain()), "--worker-id", id};
  }

  std::unique_ptr<NetnsLab> lab;
  std::vector<std::string> env;
  std::unique_ptr<Process> coordinator, worker, daemon;
};

TEST_F(DeployBindTest, EveryProcessHoldsOnlySocketsOnItsInterfaceAndTheTableCompletes) {
  const std::string daemon_db = TestEnv::Dir() + "/bind_daemon.db";
  std::remove(daemon_db.c_str());
  services::testing::MakeSmallTable(daemon_db, false);
  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/bind.db";
  std::remove(args.db.c_str());
  args.starts = 1;
  coordinator = Start("coord", args.Args(), "bind_coordinator");
  daemon = Start("coord", {DeployPaths::Daemon(), "--db", daemon_db, "--domain", std::to_string(TestEnv::Domain())},
                 "bind_daemon");
  worker = Start("w1", WorkerArgs("bind-w1"), "bind_w1");
  const std::vector<std::pair<Process*, std::string>> processes = {
      {coordinator.get(), "coord"}, {daemon.get(), "coord"}, {worker.get(), "w1"}};

  // A participant holds a discovery and a data socket per participant index and a transmit socket:
  // wait until each process holds three, then every one must be on its node's address.
  std::map<pid_t, std::vector<std::string>> sockets;
  ASSERT_TRUE(WaitUntil(
      [&] {
        bool all = true;
        for (const auto& [p, node] : processes) {
          sockets[p->pid()] = UdpSocketsOf(p->pid());
          all = all && sockets[p->pid()].size() >= 3;
        }
        return all;
      },
      Seconds(60)))
      << "a process did not open its DDS sockets";
  for (const auto& [p, node] : processes) {
    const std::string own = deploy_test::KernelHex(lab->Address(node)) + ":";
    for (const std::string& local : sockets[p->pid()]) {
      EXPECT_EQ(local.substr(0, own.size()), own)
          << p->log_path() << " (in " << node << ", " << lab->Address(node) << ") holds a UDP socket bound to "
          << local << " (kernel hex; 00000000 is 0.0.0.0)";
    }
  }

  // Discovery across the namespaces still works with every socket on the interface: the worker
  // builds the whole table.
  ASSERT_TRUE(WaitUntil([&] { return coordinator->Exited(); }, Seconds(150))) << "the table was not completed";
  EXPECT_EQ(coordinator->WaitExit(Seconds(1)), std::optional<int>(0));
  EXPECT_EQ(QueryInt(args.db, "SELECT count(*) FROM tasks WHERE state = 'done'"), 4);
  EXPECT_EQ(QueryInt(args.db, "SELECT count(*) FROM tasks WHERE worker = 'bind-w1'"), 4);
  // And nothing opened later (a new participant index, a reconnect) went to 0.0.0.0 either.
  for (Process* p : {daemon.get(), worker.get()}) {
    for (const std::string& local : UdpSocketsOf(p->pid())) EXPECT_NE(local.substr(0, 9), "00000000:") << p->log_path();
  }
  ExpectCleanStop({worker.get(), daemon.get()});
}

TEST_F(DeployBindTest, AnInterfaceThatIsMissingOrHasNoIpv4AddressStopsTheProcessNamingIt) {
  // No such interface in w1's namespace (the host's own eth0 is not visible there either).
  worker = Start("w1", WorkerArgs("bind-missing"), "bind_missing", {"SPINGRASP_DDS_INTERFACE=sgnosuch0"});
  EXPECT_EQ(worker->WaitExit(Seconds(60)), std::optional<int>(3)) << "3: a DDS participant could not be made";
  EXPECT_FALSE(LinesWith(worker->Log(), "'sgnosuch0', which does not exist on this host").empty()) << worker->Log();
  // An interface without an IPv4 address: a veth end in w1's namespace that the lab never addressed.
  std::string out;
  ASSERT_EQ(deploy_test::RunScript({deploy_test::IpPath(), "-n", lab->Namespace("w1"), "link", "add", "sgnov4", "type",
                                    "veth", "peer", "name", "sgnov4p"},
                                   &out),
            0)
      << out;
  worker = Start("w1", WorkerArgs("bind-no-ipv4"), "bind_no_ipv4", {"SPINGRASP_DDS_INTERFACE=sgnov4"});
  EXPECT_EQ(worker->WaitExit(Seconds(60)), std::optional<int>(3));
  EXPECT_FALSE(LinesWith(worker->Log(), "'sgnov4', which has no IPv4 address on this host").empty()) << worker->Log();
}

}  // namespace
}  // namespace spingrasp::integration
