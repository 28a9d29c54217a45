// The systemd units never restart a process that exited 2 (bad input: an option, an input file, a
// database that cannot be used): running it again gives 2 again, for ever (docs/exit-codes.md).
// Reads every unit in deploy/systemd as systemd would read its [Service] keys.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

namespace {

std::map<std::string, std::string> ServiceKeys(const std::filesystem::path& unit) {
  std::map<std::string, std::string> keys;
  std::ifstream in(unit);
  std::string section;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line[0] == ';') continue;
    if (line[0] == '[') {
      section = line;
      continue;
    }
    const auto eq = line.find('=');
    if (section == "[Service]" && eq != std::string::npos) keys[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return keys;
}

TEST(DeployUnits, NoUnitRestartsAfterBadInput) {
  const char* root = std::getenv("SPINGRASP_SOURCE_DIR");
  ASSERT_NE(root, nullptr);
  int restarting = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(root) / "deploy/systemd")) {
    if (entry.path().extension() != ".service") continue;
    const auto keys = ServiceKeys(entry.path());
    const auto restart = keys.find("Restart");
    if (restart == keys.end() || restart->second == "no") continue;
    ++restarting;
    const auto prevent = keys.find("RestartPreventExitStatus");
    ASSERT_NE(prevent, keys.end()) << entry.path() << " restarts (" << restart->second << ") on exit 2";
    std::istringstream codes(prevent->second);
    bool has_two = false;
    for (std::string code; codes >> code;) has_two = has_two || code == "2";
    EXPECT_TRUE(has_two) << entry.path() << ": RestartPreventExitStatus=" << prevent->second;
  }
  EXPECT_EQ(restarting, 3) << "the coordinator, worker and daemon units";
}

}  // namespace
