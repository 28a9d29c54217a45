// Database use by the real executables (issue 17 item 4): the daemon serves a table from a database
// in a folder it cannot write (run as `nobody`, the folder root's with mode 0555) and skips, counts
// and logs a stored row that does not decode instead of refusing to start; and one exit code, 2, for
// an unusable database file (missing, another file, a corrupt one) in every tool that opens one.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <pwd.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "planner/model/scenario.h"
#include "runtime/cli_main.h"
#include "services/common/plan_service.h"
#include "storage/database.h"
#include "tests/services/command_support.h"
#include "tests/services/small_table.h"
#include "tests/support/dds_test_domain.h"

namespace spingrasp::services {
namespace {

using runtime::kExitBadInput;
using testing::CommandResult;
using testing::RunCommand;
using testing::Slurp;

std::string TempDir() {
  static const std::string dir = [] {
    const std::string d = "/tmp/spingrasp-database-use-" + std::to_string(getpid());
    mkdir(d.c_str(), 0755);
    return d;
  }();
  return dir;
}

bool WaitForText(const std::string& path, const std::string& text, pid_t pid) {
  for (int i = 0; i < 600; ++i) {  // 60 s: the daemon starts in well under a second
    if (Slurp(path).find(text) != std::string::npos) return true;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

TEST(DatabaseUse, TheDaemonServesFromAFolderItCannotWriteAndSkipsABadRow) {
  const std::string folder = TempDir() + "/ro";
  ASSERT_EQ(mkdir(folder.c_str(), 0755), 0);
  const std::string db = folder + "/tables.db";
  testing::MakeSmallTable(db, true);
  ASSERT_EQ(chmod(db.c_str(), 0644), 0);
  ASSERT_EQ(chmod(folder.c_str(), 0555), 0);
  const std::string log = TempDir() + "/daemon.log";
  const int domain = spingrasp::testing::UseLoopbackTestDomain(testing::SourcePath("deploy/cyclonedds-loopback.xml"));
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int err = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(err, 2);
    dup2(err, 1);
    if (geteuid() == 0) {
      const passwd* nobody = getpwnam("nobody");
      if (nobody == nullptr || setgid(nobody->pw_gid) != 0 || setuid(nobody->pw_uid) != 0) _exit(90);
    }
    const std::string exe = testing::BinPath("spingrasp-daemon"), d = std::to_string(domain);
    execl(exe.c_str(), exe.c_str(), "--db", db.c_str(), "--domain", d.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const bool ready = WaitForText(log, "; ready", pid);
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  chmod(folder.c_str(), 0755);
  const std::string text = Slurp(log);
  ASSERT_TRUE(ready) << text;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status << "\n" << text;
  EXPECT_NE(text.find("opened immutable"), std::string::npos) << text;
  EXPECT_NE(text.find("table 't' (building): 1 feasible entries (best-margin), 1 skipped"), std::string::npos) << text;
  EXPECT_NE(text.find("skipped entry task 1 start 0: "), std::string::npos) << text;
  EXPECT_EQ(text.find("readonly database"), std::string::npos) << text;
  struct stat st {};
  EXPECT_NE(stat((db + "-wal").c_str(), &st), 0);
}

// Every tool that opens a database: 2 for a file it cannot use, the file left unchanged.
TEST(DatabaseUse, AnUnusableDatabaseFileIsBadInputInEveryTool) {
  const std::string dir = TempDir();
  const std::string foreign = dir + "/foreign.db", corrupt = dir + "/corrupt.db", missing = dir + "/missing.db";
  std::mt19937 rng(17);
  {
    std::ofstream f(foreign, std::ios::binary);
    for (int i = 0; i < 8192; ++i) f.put(static_cast<char>(rng()));
  }
  {
    // A SpinGrasp database whose pages after the header are overwritten: the header reads, the rest not.
    storage::Database db(corrupt);
    std::mt19937_64 r(5);
    db.PutScenario("h", "n", std::string(20000, 'x'));
  }
  {
    std::fstream f(corrupt, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(4096);
    for (int i = 0; i < 16384; ++i) f.put(static_cast<char>(rng()));
  }
  const std::string foreign_bytes = Slurp(foreign), corrupt_bytes = Slurp(corrupt);
  for (const std::string& file : {foreign, corrupt, missing}) {
    const std::vector<std::vector<std::string>> commands = {
        {"spingrasp-daemon", "--db", file},
        {"spingrasp-status", "--db", file},
        {"spingrasp-evaluate", "--db", file, "--table", "t", "--trials", "1"},
        {"spingrasp-plan", "--db", file, "--table", "t", "--phi", "30", "0", "45", "--key-at-grasp", "--timeout", "1"},
        {"spingrasp-coordinator", "--db", file, "--grid", "grids/tiny", "--starts", "1", "--exit-when-done"},
    };
    for (const auto& c : commands) {
      if (file == missing && c[0] == "spingrasp-coordinator") continue;  // creates it: not an error
      const CommandResult r = RunCommand(c);
      EXPECT_EQ(r.code, kExitBadInput) << c[0] << " on " << file << ": " << r.err;
      EXPECT_NE(r.err.find(file), std::string::npos) << c[0] << ": " << r.err;
    }
  }
  EXPECT_EQ(Slurp(foreign), foreign_bytes);
  EXPECT_EQ(Slurp(corrupt), corrupt_bytes);
  struct stat st {};
  EXPECT_NE(stat(missing.c_str(), &st), 0);
}

}  // namespace
}  // namespace spingrasp::services
