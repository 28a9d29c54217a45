// The installed tree: `cmake --install <build> --prefix P` into a temporary prefix, then the installed
// executables run from a folder that holds nothing of the repository. `spingrasp solve` finds the
// scenario by its own location (P/share/spingrasp) and, once that folder is moved away, fails naming
// the scenario (so it was the installed copy that was read, not the source tree), and finds it again
// through SPINGRASP_DATA_DIR. Then the installed deploy/run-local.sh builds a tiny table with the
// installed coordinator and workers (no --bin: it finds P/bin itself) and a relative --grid, read by
// SQL: complete, every task done once with its starts.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/services/test_support.h"

namespace spingrasp::services::testing {
namespace {

namespace fs = std::filesystem;
using std::chrono::seconds;

long long QueryInt(const std::string& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    throw std::runtime_error("cannot open " + db_path);
  }
  sqlite3_stmt* statement = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &statement, nullptr) != SQLITE_OK) {
    const std::string message = sqlite3_errmsg(db);
    sqlite3_close(db);
    throw std::runtime_error(message + " in: " + sql);
  }
  long long value = -1;
  if (sqlite3_step(statement) == SQLITE_ROW) value = sqlite3_column_int64(statement, 0);
  sqlite3_finalize(statement);
  sqlite3_close(db);
  return value;
}

// argv run from `folder` without SPINGRASP_DATA_DIR (unless `data_dir` names one); returns the exit code.
int RunIn(const std::string& folder, const std::vector<std::string>& argv, const std::string& log,
          std::string* stderr_text, const std::string& data_dir = {}) {
  std::vector<std::string> full = {"/usr/bin/env", "-u", "SPINGRASP_DATA_DIR", "-u", "SPINGRASP_BIN_DIR", "-C", folder};
  if (!data_dir.empty()) full.push_back("SPINGRASP_DATA_DIR=" + data_dir);
  full.insert(full.end(), argv.begin(), argv.end());
  Process p(full, log + ".out", log + ".err");
  const int code = p.Wait(seconds(600));
  if (stderr_text != nullptr) *stderr_text = p.Stdout() + p.Stderr();
  return code;
}

TEST(DeployInstallTest, TheInstalledTreeRunsFromAnyFolder) {
  const std::string dir = TempDir("install");
  const std::string prefix = dir + "/prefix", elsewhere = dir + "/elsewhere";
  fs::create_directories(elsewhere);
  std::string output;
  ASSERT_EQ(RunIn(dir, {SPINGRASP_CMAKE_COMMAND, "--install", BinaryDir(), "--prefix", prefix}, dir + "/install", &output), 0)
      << output;
  for (const char* exe : {"spingrasp", "spingrasp-coordinator", "spingrasp-worker", "spingrasp-status", "spingrasp-table",
                          "spingrasp-daemon", "spingrasp-plan", "spingrasp-evaluate"}) {
    EXPECT_TRUE(fs::is_regular_file(prefix + "/bin/" + exe)) << exe;
  }
  const std::string share = prefix + "/share/spingrasp";
  for (const char* file : {"scenarios/reference/scenario.yaml", "grids/tiny", "grids/paper-demo",
                           "deploy/cyclonedds-loopback.xml", "deploy/cyclonedds-cluster.xml", "deploy/cyclonedds-secure.xml",
                           "deploy/spingrasp.slurm", "deploy/run-local.sh", "deploy/systemd/spingrasp-worker@.service"}) {
    EXPECT_TRUE(fs::is_regular_file(share + "/" + file)) << file;
  }
  // The installed Slurm script names its prefix (sbatch runs a copy of it, away from the tree).
  EXPECT_NE(ReadFile(share + "/deploy/spingrasp.slurm").find("installed_prefix=\"" + prefix + "\""), std::string::npos);

  // The default scenario from the installed data: 0 (feasible) or 1 (not), never 2 (bad input).
  const std::vector<std::string> solve = {prefix + "/bin/spingrasp", "solve", "--phi", "30", "0", "45", "--spin", "4",
                                          "--start", "2", "--out", "trajectory.csv"};
  const int solved = RunIn(elsewhere, solve, dir + "/solve", &output);
  EXPECT_TRUE(solved == 0 || solved == 1) << "exit " << solved << ": " << output;
  EXPECT_TRUE(fs::is_regular_file(elsewhere + "/trajectory.csv"));

  // Without its share folder the installed executable has no scenario, whatever the source tree holds.
  const std::string moved = dir + "/moved-share";
  fs::rename(share, moved);
  EXPECT_EQ(RunIn(elsewhere, solve, dir + "/solve-moved", &output), 2) << output;
  EXPECT_NE(output.find("scenarios/reference/scenario.yaml"), std::string::npos) << output;
  const int by_variable = RunIn(elsewhere, solve, dir + "/solve-variable", &output, moved);
  EXPECT_TRUE(by_variable == 0 || by_variable == 1) << "exit " << by_variable << ": " << output;
  fs::rename(moved, share);

  // A tiny table by the installed scripts and executables, from the other folder.
  const std::string db = elsewhere + "/out/table.db";
  const int code = RunIn(elsewhere,
                         {"/bin/bash", share + "/deploy/run-local.sh", "--workers", "2", "--grid", "grids/tiny", "--starts",
                          "1", "--max-iterations", "3", "--db", "out/table.db", "--domain",
                          std::to_string(TestDomain())},
                         dir + "/run-local", &output);
  ASSERT_EQ(code, 0) << output;
  EXPECT_NE(output.find(prefix + "/bin"), std::string::npos) << "run-local.sh did not use the installed executables: " << output;
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tables WHERE status = 'complete' AND grid_name = 'tiny'"), 1);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done'"), 4);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state <> 'done'"), 0);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts"), 4);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM (SELECT 1 FROM starts GROUP BY task_id, start_index HAVING count(*) > 1)"), 0);
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace spingrasp::services::testing
