// Database use by the real executables: the daemon serves a table from a database
// in a folder it cannot write (mode 0555, the daemon run as `nobody` when the test is root, from copies
// of its executable and DDS configuration that nobody can reach wherever the checkout is) and skips, counts
// and logs a stored row that does not decode instead of refusing to start; and one exit code, 2, for
// an unusable database file (missing, another file, a corrupt one, a folder, a scenario row altered
// outside SpinGrasp) in every tool that opens one.
#include <gtest/gtest.h>

#include <signal.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "planner/model/scenario.h"
#include "runtime/cli_main.h"
#include "services/common/plan_service.h"
#include "storage/database.h"
#include "tests/services/command_support.h"
#include "tests/services/small_table.h"
#include "tests/services/test_support.h"
#include "tests/support/dds_test_domain.h"
#include "tests/support/unprivileged_user.h"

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

TEST(DatabaseUse, TheDaemonServesFromAFolderItCannotWriteAndSkipsABadRow) {
  const std::string folder = TempDir() + "/ro";
  ASSERT_EQ(mkdir(folder.c_str(), 0755), 0);
  const std::string db = folder + "/tables.db";
  testing::MakeSmallTable(db, true);
  ASSERT_EQ(chmod(db.c_str(), 0644), 0);
  ASSERT_EQ(chmod(folder.c_str(), 0555), 0);
  const std::string reachable = TempDir() + "/bin";
  const int domain = spingrasp::testing::UseLoopbackTestDomain(
      spingrasp::testing::CopyForAnyUser(testing::SourcePath("deploy/cyclonedds-loopback.xml"), reachable));
  const std::string daemon_path = spingrasp::testing::CopyForAnyUser(testing::BinPath("spingrasp-daemon"), reachable);
  const std::optional<spingrasp::testing::UserIds> reader = spingrasp::testing::UnprivilegedUser();
  ASSERT_TRUE(reader) << "no user nobody to run the daemon as";
  std::string text;
  int code = -1;
  bool ready = false;
  {
    testing::Process daemon({daemon_path, "--db", db, "--domain", std::to_string(domain)},
                            TempDir() + "/daemon.out", TempDir() + "/daemon.log", reader);
    ready = daemon.WaitForStderr("; ready", std::chrono::seconds(60));  // it starts in well under a second
    code = daemon.Stop(SIGTERM, std::chrono::seconds(60));
    text = daemon.Stdout() + daemon.Stderr();
  }
  chmod(folder.c_str(), 0755);
  ASSERT_TRUE(ready) << text;
  EXPECT_EQ(code, 0) << text;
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
  const std::string folder = dir + "/folder.db";
  ASSERT_EQ(mkdir(folder.c_str(), 0755), 0);
  const std::string foreign_bytes = Slurp(foreign), corrupt_bytes = Slurp(corrupt);
  for (const std::string& file : {foreign, corrupt, missing, folder}) {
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
  EXPECT_EQ(std::filesystem::directory_iterator(folder), std::filesystem::directory_iterator());
}

// A scenario row altered outside SpinGrasp (content that no longer hashes to its key, or does not
// parse): 2 in every tool that loads a table's scenario, the file unchanged.
TEST(DatabaseUse, ATamperedScenarioRowIsBadInputInEveryToolThatLoadsIt) {
  const std::vector<std::pair<std::string, std::string>> tamperings = {
      {"rehashed", "UPDATE scenarios SET content = content || ' '"},
      {"unparsable", "UPDATE scenarios SET content = 'not a bundle'"},
  };
  for (const auto& [name, sql] : tamperings) {
    const std::string file = TempDir() + "/" + name + ".db";
    testing::MakeSmallTable(file, false);
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(file.c_str(), &raw), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(raw, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(raw);
    const std::string bytes = Slurp(file);
    const std::vector<std::vector<std::string>> commands = {
        {"spingrasp-daemon", "--db", file},
        {"spingrasp-evaluate", "--db", file, "--table", "t", "--trials", "1"},
        {"spingrasp-plan", "--db", file, "--table", "t", "--phi", "30", "0", "45", "--key-at-grasp", "--timeout", "1"},
    };
    for (const auto& c : commands) {
      const CommandResult r = RunCommand(c);
      EXPECT_EQ(r.code, kExitBadInput) << c[0] << " on " << name << ": " << r.err;
      EXPECT_NE(r.err.find("unusable database"), std::string::npos) << c[0] << ": " << r.err;
      EXPECT_NE(r.err.find("scenario"), std::string::npos) << c[0] << ": " << r.err;
    }
    EXPECT_EQ(Slurp(file), bytes) << name;
  }
}

}  // namespace
}  // namespace spingrasp::services
