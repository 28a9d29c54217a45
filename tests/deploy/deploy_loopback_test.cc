// The loopback configuration binds only to loopback (issue 17 item 6): a real coordinator, worker and
// daemon on deploy/cyclonedds-loopback.xml hold UDP sockets, every one bound to 127.0.0.1 (read from
// /proc/<pid>/fd socket inodes and /proc/net/udp, what `ss -lunp` shows), none to 0.0.0.0; and the
// bind policy (proto/bind_address.h) on the shipped configurations and inline ones: loopback-only
// without multicast binds 127.0.0.1, anything else is left to Cyclone.
#include <gtest/gtest.h>

#include <dirent.h>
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
#include "tests/services/command_support.h"
#include "tests/services/small_table.h"
#include "tests/support/dds_test_domain.h"

namespace spingrasp {
namespace {

using services::testing::BinPath;
using services::testing::SourcePath;

std::string LoopbackXml() { return "file://" + SourcePath("deploy/cyclonedds-loopback.xml"); }

TEST(BindPolicy, TheShippedConfigurations) {
  EXPECT_EQ(dds::LoopbackBindAddress(LoopbackXml()), std::optional<std::string>("127.0.0.1"));
  EXPECT_EQ(dds::LoopbackBindAddress(LoopbackXml() + ",file://" + SourcePath("deploy/cyclonedds-secure.xml")),
            std::optional<std::string>("127.0.0.1"));
  EXPECT_EQ(dds::LoopbackBindAddress("file://" + SourcePath("deploy/cyclonedds-cluster.xml")), std::nullopt);
  EXPECT_EQ(dds::LoopbackBindAddress("file:///nonexistent.xml"), std::nullopt);
  EXPECT_EQ(dds::LoopbackBindAddress(""), std::nullopt);
}

TEST(BindPolicy, InlineConfigurations) {
  const auto inline_xml = [](const std::string& general) {
    return "<CycloneDDS><Domain id=\"any\"><General>" + general + "</General></Domain></CycloneDDS>";
  };
  const std::string off = "<AllowMulticast>false</AllowMulticast>";
  EXPECT_EQ(dds::LoopbackBindAddress(inline_xml("<Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>" + off)),
            std::optional<std::string>("127.0.0.1"));
  EXPECT_EQ(dds::LoopbackBindAddress(inline_xml("<NetworkInterfaceAddress>127.0.0.1</NetworkInterfaceAddress>" + off)),
            std::optional<std::string>("127.0.0.1"));
  // Multicast on, another interface, two interfaces, none: Cyclone's ANY.
  EXPECT_EQ(dds::LoopbackBindAddress(inline_xml("<Interfaces><NetworkInterface name=\"lo\"/></Interfaces>")), std::nullopt);
  EXPECT_EQ(dds::LoopbackBindAddress(
                inline_xml("<Interfaces><NetworkInterface name=\"lo\" multicast=\"true\"/></Interfaces>" + off)),
            std::nullopt);
  EXPECT_EQ(dds::LoopbackBindAddress(inline_xml("<Interfaces><NetworkInterface name=\"eth0\"/></Interfaces>" + off)),
            std::nullopt);
  EXPECT_EQ(dds::LoopbackBindAddress(inline_xml(
                "<Interfaces><NetworkInterface name=\"lo\"/><NetworkInterface address=\"10.0.0.2\"/></Interfaces>" + off)),
            std::nullopt);
  EXPECT_EQ(dds::LoopbackBindAddress(inline_xml(off)), std::nullopt);
  // A later entry refines an earlier one; ${VAR:-default} is expanded as Cyclone does.
  EXPECT_EQ(dds::LoopbackBindAddress(LoopbackXml() + "," + inline_xml("<AllowMulticast>true</AllowMulticast>")),
            std::nullopt);
  unsetenv("SPINGRASP_TEST_BIND_IF");
  const std::string with_variable =
      inline_xml("<Interfaces><NetworkInterface name=\"${SPINGRASP_TEST_BIND_IF:-lo}\"/></Interfaces>" + off);
  EXPECT_EQ(dds::LoopbackBindAddress(with_variable), std::optional<std::string>("127.0.0.1"));
  setenv("SPINGRASP_TEST_BIND_IF", "eth0", 1);
  EXPECT_EQ(dds::LoopbackBindAddress(with_variable), std::nullopt);
  unsetenv("SPINGRASP_TEST_BIND_IF");
}

// Inode -> "addr:port" (hex, as the kernel prints it) of every IPv4 and IPv6 UDP socket.
std::map<std::string, std::string> UdpSockets() {
  std::map<std::string, std::string> by_inode;
  for (const char* table : {"/proc/net/udp", "/proc/net/udp6"}) {
    std::ifstream f(table);
    std::string line;
    std::getline(f, line);  // header
    while (std::getline(f, line)) {
      std::istringstream in(line);
      std::vector<std::string> cols;
      for (std::string c; in >> c;) cols.push_back(c);
      if (cols.size() > 9) by_inode[cols[9]] = cols[1];
    }
  }
  return by_inode;
}

// The local addresses of the UDP sockets process `pid` holds.
std::vector<std::string> SocketsOf(pid_t pid) {
  const std::map<std::string, std::string> udp = UdpSockets();
  std::vector<std::string> out;
  const std::string dir = "/proc/" + std::to_string(pid) + "/fd";
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return out;
  while (const dirent* e = readdir(d)) {
    char target[256];
    const ssize_t n = readlink((dir + "/" + e->d_name).c_str(), target, sizeof target - 1);
    if (n <= 0) continue;
    target[n] = '\0';
    const std::string t = target;
    if (t.rfind("socket:[", 0) != 0) continue;
    const auto found = udp.find(t.substr(8, t.size() - 9));
    if (found != udp.end()) out.push_back(found->second);
  }
  closedir(d);
  return out;
}

pid_t Start(const std::vector<std::string>& argv, const std::string& log) {
  const pid_t pid = fork();
  if (pid == 0) {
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

TEST(LoopbackSockets, CoordinatorWorkerAndDaemonHoldOnlyLoopbackSockets) {
  const std::string dir = "/tmp/spingrasp-loopback-" + std::to_string(getpid());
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
  for (const auto& [name, argv] : commands) pids[name] = Start(argv, dir + "/" + name + ".log");
  // A participant holds its discovery and data sockets (two per participant index) and a transmit
  // socket: wait until each process holds at least three.
  std::map<std::string, std::vector<std::string>> sockets;
  for (int i = 0; i < 300; ++i) {
    bool all = true;
    for (const auto& [name, pid] : pids) {
      sockets[name] = SocketsOf(pid);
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
      // 0100007F = 127.0.0.1 in /proc's little-endian hex; 00000000 is 0.0.0.0.
      EXPECT_EQ(local.substr(0, 9), "0100007F:") << name << " holds a UDP socket bound to " << local;
    }
  }
}

}  // namespace
}  // namespace spingrasp
