// Shared by the deployment tests: paths of the executables they run besides the coordinator and the
// worker (compiled in from $<TARGET_FILE:...>), and small helpers for scripts and files.
#pragma once

#include <string>
#include <vector>

namespace spingrasp::deploy_test {

struct DeployPaths {
  static std::string Daemon();
  static std::string Plan();
  static std::string Status();
};

// Runs argv[0] with its arguments (stdout and stderr into `output`); returns the exit code, -1 when it
// could not run or was killed.
int RunScript(const std::vector<std::string>& argv, std::string* output = nullptr);
bool HaveOpenssl();
// st_mode permission bits of a file; -1 when it does not exist.
int FileMode(const std::string& path);

}  // namespace spingrasp::deploy_test
