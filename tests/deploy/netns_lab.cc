// Network-namespace lab for the deployment tests (see netns_lab.h).
#include "tests/deploy/netns_lab.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <regex>
#include <stdexcept>

extern char** environ;

namespace spingrasp::deploy_test {
namespace {

// What the signal handler needs, prepared beforehand (only async-signal-safe calls in the handler).
constexpr int kMaxPids = 64, kMaxNamespaces = 16;
pid_t g_pids[kMaxPids];
volatile sig_atomic_t g_pid_count = 0;
char g_ip[64];
char g_namespaces[kMaxNamespaces][32];
volatile sig_atomic_t g_namespace_count = 0;
volatile pid_t g_running_command = 0;  // RunCommand's child while it waits for it

void RemoveEverything() {
  if (g_running_command > 0) kill(g_running_command, SIGKILL);
  for (int i = 0; i < g_pid_count; ++i) {
    kill(g_pids[i], SIGCONT);
    kill(g_pids[i], SIGKILL);
  }
  // Then whatever else runs inside the namespaces and was never registered: processes that daemons
  // started there detach from their parents (Slurm's step daemons and the jobs' processes).
  for (int i = 0; i < g_namespace_count; ++i) {
    const pid_t child = fork();
    if (child == 0) {
      char a0[] = "/bin/sh", a1[] = "-c", a2[] = "for p in $(\"$0\" netns pids \"$1\" 2>/dev/null); do kill -9 \"$p\"; done";
      char* argv[] = {a0, a1, a2, g_ip, g_namespaces[i], nullptr};
      execv(a0, argv);
      _exit(127);
    }
    if (child > 0) waitpid(child, nullptr, 0);
  }
  for (int i = 0; i < g_namespace_count; ++i) {
    const pid_t child = fork();
    if (child == 0) {
      char a0[] = "ip", a1[] = "netns", a2[] = "delete";
      char* argv[] = {a0, a1, a2, g_namespaces[i], nullptr};
      execv(g_ip, argv);
      _exit(127);
    }
    if (child > 0) waitpid(child, nullptr, 0);
  }
}

void OnDeadline(int signo) {
  static const char kAlarm[] = "\nnetns_lab: hard time limit reached: killing the test's processes, removing its namespaces\n";
  static const char kSignal[] = "\nnetns_lab: interrupted: killing the test's processes, removing its namespaces\n";
  if (signo == SIGALRM) {
    ssize_t ignored = write(STDERR_FILENO, kAlarm, sizeof kAlarm - 1);
    (void)ignored;
  } else {
    ssize_t ignored = write(STDERR_FILENO, kSignal, sizeof kSignal - 1);
    (void)ignored;
  }
  RemoveEverything();
  _exit(1);
}

bool ProcessRuns(pid_t pid) { return kill(pid, 0) == 0 || errno == EPERM; }

}  // namespace

std::string IpPath() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (access(p, X_OK) == 0) return p;
  }
  return "";
}

int RunCommand(const std::vector<std::string>& argv, std::string* output) {
  std::vector<std::string> args = argv;
  std::vector<char*> c_argv;
  for (std::string& a : args) c_argv.push_back(a.data());
  c_argv.push_back(nullptr);
  char path[] = "/tmp/netns-lab-XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) return -1;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fd, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fd, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, c_argv[0], &actions, nullptr, c_argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  int status = 0;
  if (rc == 0) {
    g_running_command = pid;
    waitpid(pid, &status, 0);
    g_running_command = 0;
  }
  if (output != nullptr) {
    output->clear();
    lseek(fd, 0, SEEK_SET);
    char buffer[4096];
    ssize_t n;
    while ((n = read(fd, buffer, sizeof buffer)) > 0) output->append(buffer, static_cast<size_t>(n));
  }
  close(fd);
  unlink(path);
  if (rc != 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::optional<std::string> NetnsLab::Unavailable() {
  if (geteuid() != 0) return "network namespaces need root (euid " + std::to_string(geteuid()) + ")";
  const std::string ip = IpPath();
  if (ip.empty()) return "the ip command (iproute2) is not installed";
  // A throw-away namespace proves that this kernel and container allow them.
  const std::string probe = "sgprobe" + std::to_string(getpid());
  std::string out;
  if (RunCommand({ip, "netns", "add", probe}, &out) != 0) return "ip netns add failed: " + out;
  RunCommand({ip, "netns", "delete", probe});
  if (RunCommand({ip, "link", "add", "sgp" + std::to_string(getpid() % 100000), "type", "veth", "peer", "name",
                  "sgq" + std::to_string(getpid() % 100000)},
                 &out) != 0) {
    return "veth pairs cannot be made: " + out;
  }
  RunCommand({ip, "link", "delete", "sgp" + std::to_string(getpid() % 100000)});
  return std::nullopt;
}

NetnsLab::NetnsLab(std::vector<std::string> nodes) : nodes_(std::move(nodes)) {
  const std::string ip = IpPath();
  if (ip.empty()) throw std::runtime_error("ip (iproute2) not found");
  if (nodes_.size() + 1 > static_cast<size_t>(kMaxNamespaces)) throw std::invalid_argument("too many nodes");
  // Labs of test processes that died without cleaning up.
  std::string list;
  RunCommand({ip, "netns", "list"}, &list);
  const std::regex stale("^sg([0-9]+)-[A-Za-z0-9]+");
  size_t start = 0;
  while (start < list.size()) {
    const size_t end = list.find('\n', start);
    const std::string line = list.substr(start, end == std::string::npos ? std::string::npos : end - start);
    start = end == std::string::npos ? list.size() : end + 1;
    std::smatch m;
    if (std::regex_search(line, m, stale) && !ProcessRuns(static_cast<pid_t>(std::stol(m[1].str())))) {
      RunCommand({ip, "netns", "delete", m[0].str()});
    }
  }

  prefix_ = "sg" + std::to_string(getpid()) + "-";
  for (const std::string& n : nodes_) namespaces_.push_back(prefix_ + n);
  namespaces_.push_back(prefix_ + "hub");
  std::snprintf(g_ip, sizeof g_ip, "%s", ip.c_str());
  g_namespace_count = 0;
  for (const std::string& ns : namespaces_) {
    if (ns.size() >= sizeof g_namespaces[0]) throw std::invalid_argument("namespace name too long: " + ns);
    std::snprintf(g_namespaces[g_namespace_count], sizeof g_namespaces[0], "%s", ns.c_str());
    g_namespace_count = g_namespace_count + 1;
  }

  auto run = [&](const std::vector<std::string>& argv) {
    std::string out;
    if (RunCommand(argv, &out) != 0) {
      std::string text;
      for (const auto& a : argv) text += a + " ";
      throw std::runtime_error("netns lab: '" + text + "' failed: " + out);
    }
  };
  try {
    for (const std::string& ns : namespaces_) {
      run({ip, "netns", "add", ns});
      run({ip, "-n", ns, "link", "set", "lo", "up"});
    }
    const std::string hub = namespaces_.back();
    run({ip, "-n", hub, "link", "add", "br0", "type", "bridge"});
    run({ip, "-n", hub, "link", "set", "br0", "up"});
    for (size_t i = 0; i < nodes_.size(); ++i) {
      const std::string hub_end = "v" + std::to_string(i);
      run({ip, "-n", hub, "link", "add", hub_end, "type", "veth", "peer", "name", "eth0", "netns", namespaces_[i]});
      run({ip, "-n", hub, "link", "set", hub_end, "master", "br0"});
      run({ip, "-n", hub, "link", "set", hub_end, "up"});
      run({ip, "-n", namespaces_[i], "addr", "add", Address(nodes_[i]) + "/24", "dev", "eth0"});
      run({ip, "-n", namespaces_[i], "link", "set", "eth0", "up"});
    }
  } catch (...) {
    for (const std::string& ns : namespaces_) RunCommand({ip, "netns", "delete", ns});
    throw;
  }
}

NetnsLab::~NetnsLab() {
  alarm(0);
  RemoveEverything();
  g_namespace_count = 0;
  g_pid_count = 0;
}

int NetnsLab::IndexOf(const std::string& node) const {
  for (size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i] == node) return static_cast<int>(i);
  }
  throw std::invalid_argument("netns lab: no node '" + node + "'");
}

const std::string& NetnsLab::Namespace(const std::string& node) const { return namespaces_[IndexOf(node)]; }

std::string NetnsLab::Address(const std::string& node) const { return "10.77.0." + std::to_string(IndexOf(node) + 1); }

std::vector<std::string> NetnsLab::In(const std::string& node, std::vector<std::string> argv) const {
  std::vector<std::string> full = {IpPath(), "netns", "exec", Namespace(node)};
  full.insert(full.end(), argv.begin(), argv.end());
  return full;
}

void NetnsLab::SetLink(const std::string& node, bool up) {
  const std::string hub_end = "v" + std::to_string(IndexOf(node));
  std::string out;
  if (RunCommand({IpPath(), "-n", namespaces_.back(), "link", "set", hub_end, up ? "up" : "down"}, &out) != 0) {
    throw std::runtime_error("netns lab: link " + hub_end + (up ? " up" : " down") + " failed: " + out);
  }
}

void NetnsLab::ArmHardDeadline(unsigned seconds) {
  struct sigaction sa {};
  sa.sa_handler = OnDeadline;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGALRM, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  alarm(seconds);
}

void NetnsLab::RegisterPid(pid_t pid) {
  if (g_pid_count < kMaxPids) {
    g_pids[g_pid_count] = pid;
    g_pid_count = g_pid_count + 1;
  }
}

}  // namespace spingrasp::deploy_test
