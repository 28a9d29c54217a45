// A real Slurm cluster in network namespaces (see slurm_lab.h).
#include "tests/deploy/slurm_lab.h"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace spingrasp::deploy_test {
namespace {

namespace fs = std::filesystem;
using integration::Process;
using integration::Seconds;
using integration::WaitUntil;

constexpr const char* kPrograms[] = {"/usr/sbin/munged", "/usr/sbin/slurmctld", "/usr/sbin/slurmd", "/usr/sbin/slurmstepd",
                                     "/usr/bin/sbatch",  "/usr/bin/srun",       "/usr/bin/squeue",  "/usr/bin/scancel",
                                     "/usr/bin/sinfo",   "/usr/bin/scontrol",   "/usr/bin/sqlite3", "/usr/bin/nsenter"};

std::string ShortHostName() {
  char name[256] = {};
  gethostname(name, sizeof name - 1);
  std::string s = name;
  return s.substr(0, s.find('.'));
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

}  // namespace

std::optional<std::string> SlurmLab::Unavailable() {
  if (geteuid() != 0) return "a Slurm cluster needs root (euid " + std::to_string(geteuid()) + ")";
  for (const char* program : kPrograms) {
    if (access(program, X_OK) != 0) {
      return std::string(program) + " is not installed (deploy/install-deps.sh installs slurmctld, slurmd, slurm-client, munge, sqlite3)";
    }
  }
  if (const auto why = NetnsLab::Unavailable()) return "network namespaces unavailable: " + *why;
  return std::nullopt;
}

SlurmLab::SlurmLab(const std::string& folder, std::vector<std::string> nodes)
    : folder_(folder), conf_(folder + "/slurm.conf"), nodes_(std::move(nodes)) {
  fs::remove_all(folder_);
  for (const char* sub : {"munge", "state", "log"}) fs::create_directories(folder_ + "/" + sub);
  for (const std::string& n : nodes_) fs::create_directories(folder_ + "/spool/" + n);
  chmod((folder_ + "/munge").c_str(), 0755);
  const std::string key = folder_ + "/munge/munge.key", socket = folder_ + "/munge/munge.socket";
  std::string out;
  if (RunCommand({"/bin/dd", "if=/dev/urandom", "of=" + key, "bs=1", "count=1024", "status=none"}, &out) != 0) {
    throw std::runtime_error("dd of the munge key failed: " + out);
  }
  chmod(key.c_str(), 0400);

  lab_ = std::make_unique<NetnsLab>(nodes_);
  lab_->ArmHardDeadline(280);
  const std::string host = ShortHostName();
  std::ofstream conf(conf_);
  conf << "ClusterName=spingrasp-test\n"
       << "SlurmctldHost=" << host << "(" << lab_->Address(nodes_[0]) << ")\n"
       << "SlurmUser=root\nAuthType=auth/munge\nCredType=cred/munge\n"
       << "AuthInfo=socket=" << socket << "\n"
       << "StateSaveLocation=" << folder_ << "/state\n"
       << "SlurmdSpoolDir=" << folder_ << "/spool/%n\n"
       << "SlurmctldPidFile=" << folder_ << "/slurmctld.pid\n"
       << "SlurmdPidFile=" << folder_ << "/slurmd-%n.pid\n"
       << "SlurmctldLogFile=" << folder_ << "/log/slurmctld.log\n"
       << "SlurmdLogFile=" << folder_ << "/log/slurmd-%n.log\n"
       << "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nSelectType=select/cons_tres\n"
       << "JobAcctGatherType=jobacct_gather/none\nMpiDefault=none\nReturnToService=2\n";
  for (const std::string& n : nodes_) {
    conf << "NodeName=" << n << " NodeAddr=" << lab_->Address(n) << " CPUs=" << std::max(1L, sysconf(_SC_NPROCESSORS_ONLN))
         << " State=UNKNOWN\n";
  }
  conf << "PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n";
  conf.close();

  munged_ = std::make_unique<Process>(
      std::vector<std::string>{"/usr/sbin/munged", "-F", "--force", "--socket=" + socket, "--key-file=" + key,
                               "--pid-file=" + folder_ + "/munge/munged.pid", "--seed-file=" + folder_ + "/munge/seed"},
      folder_ + "/log/munged.out");
  NetnsLab::RegisterPid(munged_->pid());
  if (!WaitUntil([&] { return fs::exists(socket); }, Seconds(30))) {
    throw std::runtime_error("munged made no socket:\n" + Logs());
  }
  slurmctld_ = std::make_unique<Process>(On(nodes_[0], folder_, {"/usr/sbin/slurmctld", "-D", "-i"}),
                                         folder_ + "/log/slurmctld.out");
  NetnsLab::RegisterPid(slurmctld_->pid());
  for (const std::string& n : nodes_) {
    slurmd_.push_back(std::make_unique<Process>(On(n, folder_, {"/usr/sbin/slurmd", "-D", "-N", n}),
                                                folder_ + "/log/slurmd-" + n + ".out"));
    NetnsLab::RegisterPid(slurmd_.back()->pid());
  }
  const bool idle = WaitUntil(
      [&] {
        std::string states;
        if (Client({"/usr/bin/sinfo", "-h", "-N", "-o", "%N %T"}, &states) != 0) return false;
        size_t count = 0;
        for (const std::string& line : Lines(states)) count += line.find(" idle") != std::string::npos ? 1 : 0;
        return count == nodes_.size();
      },
      Seconds(90));
  if (!idle) {
    std::string states;
    Client({"/usr/bin/sinfo", "-N"}, &states);
    throw std::runtime_error("the Slurm nodes did not come up idle:\n" + states + Logs());
  }
}

SlurmLab::~SlurmLab() {
  // Jobs first, so that their steps end as Slurm ends them; then whatever is left goes with the lab.
  std::string jobs;
  Client({"/usr/bin/squeue", "-h", "-o", "%i"}, &jobs);
  for (const std::string& job : Lines(jobs)) Client({"/usr/bin/scancel", job});
  WaitUntil(
      [&] {
        std::string left;
        Client({"/usr/bin/squeue", "-h", "-o", "%i"}, &left);
        return Lines(left).empty();
      },
      Seconds(60));
  slurmd_.clear();
  slurmctld_.reset();
  lab_.reset();
  munged_.reset();
}

std::vector<std::string> SlurmLab::On(const std::string& node, const std::string& folder,
                                      std::vector<std::string> argv) const {
  std::vector<std::string> full = {"/usr/bin/nsenter", "--net=/run/netns/" + lab_->Namespace(node), "/usr/bin/env",
                                   "-C", folder, "SLURM_CONF=" + conf_};
  full.insert(full.end(), argv.begin(), argv.end());
  return full;
}

int SlurmLab::Client(std::vector<std::string> argv, std::string* output) const {
  return RunCommand(On(nodes_[0], folder_, std::move(argv)), output);
}

std::string SlurmLab::JobState(const std::string& job) const {
  std::string out;
  if (Client({"/usr/bin/squeue", "-h", "-t", "all", "-j", job, "-o", "%T"}, &out) != 0) return "";
  const auto lines = Lines(out);
  return lines.empty() ? "" : lines.front();
}

bool SlurmLab::JobEnded(const std::string& job) const {
  // Only a final state: an empty answer (squeue not reaching slurmctld for a moment) is not an end.
  const std::string state = JobState(job);
  for (const char* final_state : {"COMPLETED", "CANCELLED", "FAILED", "TIMEOUT", "NODE_FAIL", "PREEMPTED",
                                  "OUT_OF_MEMORY", "BOOT_FAIL", "DEADLINE"}) {
    if (state == final_state) return true;
  }
  return false;
}

std::string SlurmLab::Logs() const {
  std::string text;
  for (const auto& entry : fs::directory_iterator(folder_ + "/log")) {
    std::ifstream in(entry.path());
    std::ostringstream s;
    s << in.rdbuf();
    std::string body = s.str();
    if (body.size() > 4000) body = "..." + body.substr(body.size() - 4000);
    text += "--- " + entry.path().string() + "\n" + body + "\n";
  }
  return text;
}

}  // namespace spingrasp::deploy_test
