// Where a relative data path is found (runtime/data_files.h): the working directory first, then
// SPINGRASP_DATA_DIR, then beside the executable's bin/, then (this test runs from the build tree)
// the source tree; absolute and missing paths come back unchanged.
#include "runtime/data_files.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace spingrasp::runtime {
namespace {

namespace fs = std::filesystem;

class DataFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/spingrasp-data-files-XXXXXX";
    ASSERT_NE(mkdtemp(pattern), nullptr);
    dir = pattern;
    old_cwd = fs::current_path();
    fs::create_directories(dir + "/cwd");
    fs::current_path(dir + "/cwd");
    unsetenv(kDataDirVariable);
  }
  void TearDown() override {
    fs::current_path(old_cwd);
    unsetenv(kDataDirVariable);
    fs::remove_all(dir);
  }
  static void Touch(const std::string& path) {
    fs::create_directories(fs::path(path).parent_path());
    std::ofstream(path) << "x\n";
  }
  static std::string SourceDir() {
    const char* source = std::getenv("SPINGRASP_SOURCE_DIR");
    return source != nullptr ? source : "";
  }

  std::string dir;
  fs::path old_cwd;
};

TEST_F(DataFilesTest, AbsoluteEmptyAndMissingPathsComeBackUnchanged) {
  EXPECT_EQ(FindDataFile(""), "");
  EXPECT_EQ(FindDataFile("/no/such/scenarios/reference/scenario.yaml"), "/no/such/scenarios/reference/scenario.yaml");
  EXPECT_EQ(FindDataFile("grids/no-such-grid"), "grids/no-such-grid");
}

TEST_F(DataFilesTest, TheWorkingDirectoryComesFirst) {
  Touch(dir + "/cwd/grids/tiny");
  Touch(dir + "/data/grids/tiny");
  setenv(kDataDirVariable, (dir + "/data").c_str(), 1);
  EXPECT_EQ(FindDataFile("grids/tiny"), "grids/tiny");
}

TEST_F(DataFilesTest, TheVariablesFolderComesBeforeTheSourceTree) {
  Touch(dir + "/data/scenarios/reference/scenario.yaml");
  setenv(kDataDirVariable, (dir + "/data").c_str(), 1);
  EXPECT_EQ(FindDataFile("scenarios/reference/scenario.yaml"), dir + "/data/scenarios/reference/scenario.yaml");
  ASSERT_FALSE(DataDirectories().empty());
  EXPECT_EQ(DataDirectories().front(), dir + "/data");
}

TEST_F(DataFilesTest, ABuildTreeExecutableFallsBackOnItsSourceTree) {
  if (SourceDir().empty()) GTEST_SKIP() << "SPINGRASP_SOURCE_DIR is not set (ctest sets it)";
  const std::string found = FindDataFile("grids/tiny");
  EXPECT_TRUE(fs::equivalent(found, SourceDir() + "/grids/tiny")) << found;
  // The installed layout's folder is searched before it: <bin>/../share/spingrasp.
  const auto folders = DataDirectories();
  ASSERT_EQ(folders.size(), 2u);
  EXPECT_EQ(fs::path(folders[0]).filename(), "spingrasp");
  EXPECT_EQ(fs::path(folders[0]).parent_path().filename(), "share");
  EXPECT_TRUE(fs::equivalent(folders[1], SourceDir()));
}

}  // namespace
}  // namespace spingrasp::runtime
