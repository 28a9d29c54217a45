// A real Slurm cluster for the deployment tests, made in a temporary folder as root: munged on its own
// socket with a key made by dd, slurmctld and one slurmd per node, each node in a network namespace of
// a NetnsLab (its own address on eth0 of a shared bridge: the Slurm node's NodeAddr), slurmctld on the
// first node, under the machine's short host name (which slurmctld requires of its host). The
// configuration keeps to what a container allows: ProctrackType=proctrack/linuxproc,
// TaskPlugin=task/none, SelectType=select/cons_tres, no accounting. The daemons run in the
// foreground as this process's children; they enter the namespaces by nsenter --net, which keeps
// /sys as it is (ip netns exec mounts a sysfs without the cgroup folder slurmd needs).
//
// The destructor cancels every job, waits for them to leave, and removes the daemons, every process
// left in the namespaces (the step daemons and the jobs' processes) and the namespaces; the
// NetnsLab's hard deadline does the same when the test hangs or is interrupted.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tests/deploy/netns_lab.h"
#include "tests/integration/table_support.h"

namespace spingrasp::deploy_test {

class SlurmLab {
 public:
  // Why a cluster cannot be made here (not root, no namespaces, a Slurm or munge program missing), or
  // nullopt.
  static std::optional<std::string> Unavailable();

  // Throws std::runtime_error with the daemons' logs when the nodes do not come up idle.
  SlurmLab(const std::string& folder, std::vector<std::string> nodes);
  ~SlurmLab();
  SlurmLab(const SlurmLab&) = delete;
  SlurmLab& operator=(const SlurmLab&) = delete;

  const std::string& Conf() const { return conf_; }
  // `argv` run in `node`'s namespace from `folder`, with SLURM_CONF set (an argv for Process).
  std::vector<std::string> On(const std::string& node, const std::string& folder, std::vector<std::string> argv) const;
  // Runs a Slurm client command on the first node; its exit code, output in `output`.
  int Client(std::vector<std::string> argv, std::string* output = nullptr) const;
  // The job's state as squeue prints it (RUNNING, COMPLETING, CANCELLED, ...); empty once purged.
  std::string JobState(const std::string& job) const;
  // Whether the job is in a final state (COMPLETED, CANCELLED, FAILED, ...).
  bool JobEnded(const std::string& job) const;
  // The daemons' logs, for a failure message.
  std::string Logs() const;

 private:
  std::string folder_, conf_;
  std::vector<std::string> nodes_;
  std::unique_ptr<NetnsLab> lab_;
  std::unique_ptr<integration::Process> munged_, slurmctld_;
  std::vector<std::unique_ptr<integration::Process>> slurmd_;
};

}  // namespace spingrasp::deploy_test
