// Paths and helpers of the deployment tests (see deploy_support.h).
#include "tests/deploy/deploy_support.h"

#include <sys/stat.h>
#include <unistd.h>

#include "tests/deploy/netns_lab.h"

namespace spingrasp::deploy_test {

std::string DeployPaths::Daemon() { return SPINGRASP_DAEMON_PATH; }
std::string DeployPaths::Plan() { return SPINGRASP_PLAN_PATH; }
std::string DeployPaths::Status() { return SPINGRASP_STATUS_PATH; }

int RunScript(const std::vector<std::string>& argv, std::string* output) { return RunCommand(argv, output); }

bool HaveOpenssl() {
  for (const char* p : {"/usr/bin/openssl", "/bin/openssl", "/usr/local/bin/openssl"}) {
    if (access(p, X_OK) == 0) return true;
  }
  return false;
}

int FileMode(const std::string& path) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) return -1;
  return static_cast<int>(st.st_mode & 07777);
}

}  // namespace spingrasp::deploy_test
