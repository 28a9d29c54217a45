// Runs an executable of the build to its end and hands back its exit code, stdout and stderr: for the
// tests of what the executables do with their command line and their files before any work.
#pragma once

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace spingrasp::services::testing {

struct CommandResult {
  int code = -1;  // exit code; 128 + signal if it died of one
  std::string out, err;
};

inline std::string EnvOr(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v ? v : fallback;
}

inline std::string BinPath(const std::string& name) { return EnvOr("SPINGRASP_BINARY_DIR", ".") + "/bin/" + name; }
inline std::string SourcePath(const std::string& rel) { return EnvOr("SPINGRASP_SOURCE_DIR", ".") + "/" + rel; }

inline std::string Slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// Runs the program `exe` with argv[1..] (argv[0] is replaced by exe) in `cwd` (default: the source
/// tree); stdin is /dev/null.
inline CommandResult RunProgram(const std::string& exe, const std::vector<std::string>& argv, const std::string& cwd = "") {
  const std::string base = "/tmp/spingrasp-cmd-" + std::to_string(getpid());
  const std::string out_path = base + ".out", err_path = base + ".err";
  const std::string dir = cwd.empty() ? SourcePath("") : cwd;
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int in = open("/dev/null", O_RDONLY);
    const int out = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || out < 0 || err < 0 || chdir(dir.c_str()) != 0) _exit(127);
    dup2(in, 0);
    dup2(out, 1);
    dup2(err, 2);
    std::vector<char*> args;
    std::vector<std::string> copy = argv;
    copy[0] = exe;
    for (std::string& a : copy) args.push_back(a.data());
    args.push_back(nullptr);
    execv(exe.c_str(), args.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
  }
  CommandResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = Slurp(out_path);
  r.err = Slurp(err_path);
  unlink(out_path.c_str());
  unlink(err_path.c_str());
  return r;
}

/// Runs bin/<argv[0]> with argv[1..] in `cwd` (default: the source tree, so the executables find
/// their default scenario); stdin is /dev/null.
inline CommandResult RunCommand(const std::vector<std::string>& argv, const std::string& cwd = "") {
  return RunProgram(BinPath(argv.at(0)), argv, cwd);
}

}  // namespace spingrasp::services::testing
