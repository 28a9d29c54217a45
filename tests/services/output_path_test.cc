// Output files (services/common/output_file.h) on the real executables: every command that writes a
// file refuses an unwritable path (missing folder, a folder, a folder that is a file) with exit 2
// naming the option and the path BEFORE it computes, and no temporary file is left on any failure.
#include <gtest/gtest.h>

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include "runtime/cli_main.h"
#include "services/common/output_file.h"
#include "tests/services/command_support.h"

namespace spingrasp::services {
namespace {

using runtime::kExitBadInput;
using testing::CommandResult;
using testing::RunCommand;

std::string TempDir() {
  static const std::string dir = [] {
    const std::string d = "/tmp/spingrasp-output-path-" + std::to_string(getpid());
    mkdir(d.c_str(), 0755);
    return d;
  }();
  return dir;
}

std::vector<std::string> Entries(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = opendir(dir.c_str())) {
    while (const dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n != "." && n != "..") names.push_back(n);
    }
    closedir(d);
  }
  return names;
}

bool Exists(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0;
}

// A manoeuvre's parameters (all-zero joint splines: infeasible, but simulated in well under a second).
std::string ParamsFile() {
  const std::string path = TempDir() + "/params.json";
  std::ofstream(path) << R"({"phi_deg": [30, 0, 45], "spin_deg_s": 4, "p1": [0,0,0,0,0,0,0,0,0,0,0,0,0,0], "p3": []})";
  return path;
}

struct Case {
  std::vector<std::string> argv;
  std::string option, path;
  std::string work_marker;  // a line the command prints only once it has computed
};

TEST(OutputPath, EveryWritingCommandChecksItsPathBeforeTheWork) {
  const std::string dir = TempDir();
  const std::string folder = dir + "/a-folder";
  mkdir(folder.c_str(), 0755);
  const std::string file = dir + "/a-file";
  std::ofstream(file) << "x";
  const std::string missing = dir + "/no/such/folder/out";
  const std::string params = ParamsFile();
  const std::vector<Case> cases = {
      {{"spingrasp", "search", "--phi", "30", "0", "45", "--spin", "4", "--starts", "1", "--out", missing + ".json"},
       "--out", missing + ".json", "summary:"},
      {{"spingrasp", "solve", "--phi", "30", "0", "45", "--spin", "4", "--start", "0", "--out", file + "/t.csv"},
       "--out", file + "/t.csv", "approach"},
      {{"spingrasp", "simulate", "--params", params, "--out", folder}, "--out", folder, "validation:"},
      {{"spingrasp", "simulate", "--params", params, "--out", folder + "/"}, "--out", folder + "/", "validation:"},
      {{"spingrasp-plan", "--table", "t", "--phi", "30", "0", "45", "--timeout", "1", "--csv", missing + ".csv"},
       "--csv", missing + ".csv", "no reply"},
      {{"spingrasp-plan", "--table", "t", "--phi", "30", "0", "45", "--timeout", "1", "--svg", folder}, "--svg", folder,
       "no reply"},
      {{"spingrasp-plan", "--table", "t", "--phi", "30", "0", "45", "--timeout", "1", "--view", folder}, "--view", folder,
       "no reply"},
      {{"spingrasp", "view", dir + "/none.csv", "--out", missing + ".html"}, "--out", missing + ".html", "none.csv"},
      {{"spingrasp-evaluate", "--db", dir + "/none.db", "--table", "t", "--csv", folder}, "--csv", folder, "table '"},
      {{"spingrasp-evaluate", "--db", dir + "/none.db", "--table", "t", "--plots", file}, "--plots", file, "table '"},
      {{"spingrasp-plot", "profile", dir + "/none.csv", "--out", missing + ".svg"}, "--out", missing + ".svg", "none.csv"},
      {{"spingrasp-plot", "evaluation", dir + "/none.csv", "--dir", file + "/sub"}, "--dir", file + "/sub", "none.csv"},
  };
  for (const Case& c : cases) {
    const CommandResult r = RunCommand(c.argv);
    EXPECT_EQ(r.code, kExitBadInput) << c.argv[0] << " " << c.option << " " << c.path << ": " << r.err;
    EXPECT_NE(r.err.find(c.option + " '" + c.path + "'"), std::string::npos) << r.err;
    EXPECT_EQ((r.out + r.err).find(c.work_marker), std::string::npos) << "worked before checking: " << r.out << r.err;
  }
  // Nothing left behind: no temporary, no probe, nothing made inside the file or the folder.
  EXPECT_EQ(Entries(folder), std::vector<std::string>{});
  std::vector<std::string> top = Entries(dir);
  std::sort(top.begin(), top.end());
  EXPECT_EQ(top, (std::vector<std::string>{"a-file", "a-folder", "params.json"}));
}

// A folder of pictures is made before the input is read; bad input removes what was made.
TEST(OutputPath, BadInputLeavesNoPictureFolderBehind) {
  const std::string dir = TempDir() + "/plots-bad";
  mkdir(dir.c_str(), 0755);
  std::ofstream(dir + "/trials.csv") << "not,a,trial,file\n1,2\n";
  const CommandResult r =
      RunCommand({"spingrasp-plot", "evaluation", dir + "/trials.csv", "--dir", dir + "/made/pictures"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(Entries(dir), std::vector<std::string>{"trials.csv"});
}

TEST(OutputPath, AWritablePathIsWrittenWholeWithNoTemporaryLeft) {
  const std::string dir = TempDir() + "/ok";
  mkdir(dir.c_str(), 0755);
  const CommandResult r = RunCommand({"spingrasp", "simulate", "--params", ParamsFile(), "--out", dir + "/t.csv"});
  EXPECT_EQ(r.code, 1) << r.err;  // simulated, validated, not feasible
  EXPECT_NE(r.err.find("wrote "), std::string::npos) << r.err;
  EXPECT_EQ(Entries(dir), std::vector<std::string>{"t.csv"});
}

// The write itself failing after the check (the path turned into a folder meanwhile): the temporary
// is removed and the error names the path.
TEST(OutputPath, AFailedWriteRemovesItsTemporary) {
  const std::string dir = TempDir() + "/late";
  mkdir(dir.c_str(), 0755);
  const std::string path = dir + "/out.json";
  EXPECT_NO_THROW(CheckOutputFile(path, "--out"));
  mkdir(path.c_str(), 0755);
  try {
    WriteFileAtomically(path, std::string(100000, 'x'));
    FAIL() << "wrote over a folder";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'" + path + "'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Entries(dir), std::vector<std::string>{"out.json"});
  EXPECT_EQ(Entries(path), std::vector<std::string>{});
  EXPECT_TRUE(Exists(path));
}

TEST(OutputPath, CheckOutputFolderMakesAMissingFolder) {
  const std::string dir = TempDir() + "/made/two/levels";
  EXPECT_NO_THROW(CheckOutputFolder(dir, "--plots"));
  EXPECT_TRUE(Exists(dir));
  EXPECT_EQ(Entries(dir), std::vector<std::string>{});
  EXPECT_THROW(CheckOutputFolder("/proc/spingrasp-no", "--plots"), std::invalid_argument);
}

}  // namespace
}  // namespace spingrasp::services
