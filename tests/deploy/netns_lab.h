// A small "cluster" of Linux network namespaces for the deployment tests: one hub namespace with a
// bridge, and one namespace per node joined to the hub by a veth pair (the node's end is named eth0
// and has 10.77.0.<i+1>/24), so each node has its own IP stack like a host on a switch.
//
// Names carry the test process's pid (sg<pid>-<node>), so parallel test processes never collide, and
// a lab left behind by a killed test (SIGKILL, no destructor) is removed by the next lab made on the
// machine (its pid no longer runs). The destructor removes everything; a SIGALRM/SIGTERM/SIGINT
// handler (ArmHardDeadline) kills registered processes and removes the namespaces before exiting, so
// a hung or interrupted test leaves nothing behind either. Both first kill every process still inside
// a namespace (`ip netns pids`), registered or not: what daemons started there.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace spingrasp::deploy_test {

class NetnsLab {
 public:
  // Why namespaces cannot be made here (not root, no `ip`, no netns support), or nullopt.
  static std::optional<std::string> Unavailable();

  // Throws std::runtime_error naming the failed command.
  explicit NetnsLab(std::vector<std::string> nodes);
  ~NetnsLab();
  NetnsLab(const NetnsLab&) = delete;
  NetnsLab& operator=(const NetnsLab&) = delete;

  const std::string& Namespace(const std::string& node) const;
  std::string Address(const std::string& node) const;  // 10.77.0.<i+1>
  // `argv` run inside the node's namespace (ip netns exec: the pid stays the program's own).
  std::vector<std::string> In(const std::string& node, std::vector<std::string> argv) const;
  // Link of the node to the hub up or down (its hub-side veth): down is a network partition.
  void SetLink(const std::string& node, bool up);

  // After `seconds`, or on SIGTERM/SIGINT: SIGKILL every registered pid, remove the namespaces,
  // _exit(1) with a message. Call once per lab.
  void ArmHardDeadline(unsigned seconds);
  static void RegisterPid(pid_t pid);

 private:
  int IndexOf(const std::string& node) const;
  std::vector<std::string> nodes_;
  std::vector<std::string> namespaces_;  // nodes_, then the hub
  std::string prefix_;
};

// Runs a command, returns its exit code (-1 when it could not run); output goes to `output`.
int RunCommand(const std::vector<std::string>& argv, std::string* output = nullptr);
std::string IpPath();  // /usr/sbin/ip, /sbin/ip or /bin/ip; empty when missing

}  // namespace spingrasp::deploy_test
