// The loopback configuration binds only to loopback: a real coordinator, worker and
// daemon on deploy/cyclonedds-loopback.xml hold UDP sockets, every one bound to 127.0.0.1 (read from
// /proc/<pid>/fd socket inodes and /proc/net/udp, what `ss -lunp` shows), none to 0.0.0.0; and the
// bind policy (proto/bind_address.h) on the shipped configurations and inline ones: one interface
// without multicast binds its address (127.0.0.1 for lo), an interface the host lacks is an error
// naming it, anything else is left to Cyclone. With CYCLONEDDS_URI unset the same processes hold
// loopback sockets only too (the embedded default), where Cyclone's own default listened on 0.0.0.0.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "proto/bind_address.h"
#include "tests/deploy/udp_sockets.h"
#include "tests/services/command_support.h"
#include "tests/services/small_table.h"
#include "tests/support/dds_test_domain.h"

namespace spingrasp {
namespace {

using services::testing::BinPath;
using services::testing::SourcePath;

std::string LoopbackXml() { return "file://" + SourcePath("deploy/cyclonedds-loopback.xml"); }

// The error a configuration gives, or "" when it gives none.
std::string ErrorOf(const std::string& uri) {
  try {
    dds::BindAddress(uri);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(BindPolicy, TheShippedConfigurations) {
  EXPECT_EQ(dds::BindAddress(LoopbackXml()), std::optional<std::string>("127.0.0.1"));
  EXPECT_EQ(dds::BindAddress(LoopbackXml() + ",file://" + SourcePath("deploy/cyclonedds-secure.xml")),
            std::optional<std::string>("127.0.0.1"));
  // The cluster file names its interface by SPINGRASP_DDS_INTERFACE; a real non-loopback one is
  // deploy_bind_test's (namespaces whose addresses the lab gave).
  const std::string cluster = "file://" + SourcePath("deploy/cyclonedds-cluster.xml");
  setenv("SPINGRASP_DDS_INTERFACE", "lo", 1);
  EXPECT_EQ(dds::BindAddress(cluster), std::optional<std::string>("127.0.0.1"));
  setenv("SPINGRASP_DDS_INTERFACE", "sgnosuch0", 1);
  const std::string error = ErrorOf(cluster);
  EXPECT_NE(error.find("'sgnosuch0', which does not exist on this host"), std::string::npos) << error;
  EXPECT_NE(error.find("lo"), std::string::npos) << "the host's interfaces are not listed: " << error;
  unsetenv("SPINGRASP_DDS_INTERFACE");
  EXPECT_EQ(dds::BindAddress("file:///nonexistent.xml"), std::nullopt);
  EXPECT_EQ(dds::BindAddress(""), std::nullopt);
}

TEST(BindPolicy, InlineConfigurations) {
  const auto inline_xml = [](const std::string& general) {
    return "<CycloneDDS><Domain id=\"any\"><General>" + general + "</General></Domain></CycloneDDS>";
  };
  const auto one = [&](const std::string& interface, const std::string& more = "") {
    return inline_xml("<Interfaces>" + interface + "</Interfaces><AllowMulticast>false</AllowMulticast>" + more);
  };
  const std::optional<std::string> lo("127.0.0.1");
  EXPECT_EQ(dds::BindAddress(one("<NetworkInterface address=\"127.0.0.1\"/>")), lo);
  EXPECT_EQ(dds::BindAddress(one("<NetworkInterface name=\"lo\" address=\"127.0.0.1\"/>")), lo);
  EXPECT_EQ(dds::BindAddress(one("<NetworkInterface address=\"127.0.0.0\"/>")), lo) << "lo's network";
  EXPECT_EQ(dds::BindAddress(inline_xml("<NetworkInterfaceAddress>lo</NetworkInterfaceAddress>"
                                        "<AllowMulticast>false</AllowMulticast>")),
            lo);
  EXPECT_EQ(dds::BindAddress(inline_xml("<NetworkInterfaceAddress>127.0.0.1</NetworkInterfaceAddress>"
                                        "<AllowMulticast>false</AllowMulticast>")),
            lo);
  EXPECT_EQ(dds::BindAddress(one("<NetworkInterface name=\"lo\"/>", "<Transport>udp</Transport>")), lo);
  // Multicast on (or not said off), two interfaces, none, auto, another transport: Cyclone's ANY.
  EXPECT_EQ(dds::BindAddress(inline_xml("<Interfaces><NetworkInterface name=\"lo\"/></Interfaces>")), std::nullopt);
  EXPECT_EQ(dds::BindAddress(one("<NetworkInterface name=\"lo\" multicast=\"true\"/>")), std::nullopt);
  EXPECT_EQ(dds::BindAddress(one("<NetworkInterface name=\"lo\"/><NetworkInterface name=\"sgnosuch0\"/>")),
            std::nullopt);
  EXPECT_EQ(dds::BindAddress(inline_xml("<AllowMulticast>false</AllowMulticast>")), std::nullopt);
  EXPECT_EQ(dds::BindAddress(inline_xml("<NetworkInterfaceAddress>auto</NetworkInterfaceAddress>"
                                        "<AllowMulticast>false</AllowMulticast>")),
            std::nullopt);
  EXPECT_EQ(dds::BindAddress(one("<NetworkInterface name=\"lo\"/>", "<Transport>udp6</Transport>")), std::nullopt);
  EXPECT_EQ(dds::BindAddress(one("<NetworkInterface name=\"lo\"/>", "<Transport>tcp</Transport>")), std::nullopt);
  EXPECT_EQ(dds::BindAddress(one("<NetworkInterface address=\"::1\"/>")), std::nullopt);
  // An absent interface that need not be present is Cyclone's to replace.
  EXPECT_EQ(dds::BindAddress(one("<NetworkInterface name=\"sgnosuch0\" presence_required=\"false\"/>")), std::nullopt);
  // One interface that this host cannot give an IPv4 address for: an error naming it.
  std::string error = ErrorOf(one("<NetworkInterface address=\"203.0.113.254\"/>"));
  EXPECT_NE(error.find("with address 203.0.113.254, which no interface of this host has"), std::string::npos) << error;
  error = ErrorOf(one("<NetworkInterface name=\"lo\" address=\"203.0.113.254\"/>"));
  EXPECT_NE(error.find("'lo', which has no IPv4 address 203.0.113.254"), std::string::npos) << error;
  // A later entry refines an earlier one; ${VAR:-default} is expanded as Cyclone does.
  EXPECT_EQ(dds::BindAddress(LoopbackXml() + "," + inline_xml("<AllowMulticast>true</AllowMulticast>")),
            std::nullopt);
  unsetenv("SPINGRASP_TEST_BIND_IF");
  const std::string with_variable = one("<NetworkInterface name=\"${SPINGRASP_TEST_BIND_IF:-lo}\"/>");
  EXPECT_EQ(dds::BindAddress(with_variable), lo);
  setenv("SPINGRASP_TEST_BIND_IF", "sgnosuch1", 1);
  EXPECT_NE(ErrorOf(with_variable).find("'sgnosuch1'"), std::string::npos);
  unsetenv("SPINGRASP_TEST_BIND_IF");
}

// `configured`: with CYCLONEDDS_URI as this process has it; else with it unset.
pid_t Start(const std::vector<std::string>& argv, const std::string& log, bool configured) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (!configured) unsetenv("CYCLONEDDS_URI");
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    if (chdir(SourcePath("").c_str()) != 0) _exit(126);
    std::vector<std::string> copy = argv;
    copy[0] = BinPath(argv[0]);
    std::vector<char*> args;
    for (std::string& a : copy) args.push_back(a.data());
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  return pid;
}

void ExpectOnlyLoopbackSockets(bool configured) {
  const std::string dir =
      "/tmp/spingrasp-loopback-" + std::to_string(getpid()) + (configured ? "-configured" : "-unconfigured");
  mkdir(dir.c_str(), 0755);
  services::testing::MakeSmallTable(dir + "/daemon.db", false);
  const int domain = testing::UseLoopbackTestDomain(SourcePath("deploy/cyclonedds-loopback.xml"));
  const std::string d = std::to_string(domain);
  const std::map<std::string, std::vector<std::string>> commands = {
      {"coordinator", {"spingrasp-coordinator", "--db", dir + "/table.db", "--grid", "grids/tiny", "--starts", "1",
                       "--max-iterations", "1", "--domain", d}},
      {"worker", {"spingrasp-worker", "--domain", d, "--worker-id", "loopback-test"}},
      {"daemon", {"spingrasp-daemon", "--db", dir + "/daemon.db", "--domain", d}},
  };
  std::map<std::string, pid_t> pids;
  for (const auto& [name, argv] : commands) pids[name] = Start(argv, dir + "/" + name + ".log", configured);
  // A participant holds its discovery and data sockets (two per participant index) and a transmit
  // socket: wait until each process holds at least three.
  std::map<std::string, std::vector<std::string>> sockets;
  for (int i = 0; i < 300; ++i) {
    bool all = true;
    for (const auto& [name, pid] : pids) {
      sockets[name] = deploy_test::UdpSocketsOf(pid);
      all = all && sockets[name].size() >= 3;
    }
    if (all) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (const auto& [name, pid] : pids) {
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
  for (const auto& [name, list] : sockets) {
    EXPECT_GE(list.size(), 3u) << name << ": " << services::testing::Slurp(dir + "/" + name + ".log");
    for (const std::string& local : list) {
      EXPECT_EQ(local.substr(0, 9), deploy_test::KernelHex("127.0.0.1") + ":") << name << " holds a UDP socket bound to " << local;
    }
  }
}

TEST(LoopbackSockets, CoordinatorWorkerAndDaemonHoldOnlyLoopbackSockets) { ExpectOnlyLoopbackSockets(true); }

TEST(LoopbackSockets, WithNoConfigurationNamedTheyHoldOnlyLoopbackSockets) { ExpectOnlyLoopbackSockets(false); }

}  // namespace
}  // namespace spingrasp
