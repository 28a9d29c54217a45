// Writing and strictly reading the version-1 scenario bundle (format in scenario_bundle.h).
#include "planner/model/scenario_bundle.h"

#include <cctype>
#include <stdexcept>

#include "planner/model/scenario.h"

namespace spingrasp {
namespace {

bool ValidName(const std::string& name) {
  if (name.empty()) return false;
  for (unsigned char c : name)
    if (std::isspace(c) || std::iscntrl(c)) return false;
  return true;
}

[[noreturn]] void Fail(const std::string& origin, const std::string& problem) {
  throw ScenarioError(origin, "bundle", problem);
}

}  // namespace

std::string MakeScenarioBundle(const std::vector<BundleFile>& files) {
  if (files.empty()) throw std::invalid_argument("MakeScenarioBundle: no files");
  std::string out = std::string(kScenarioBundleMagic) + "\n";
  for (const BundleFile& f : files) {
    if (!ValidName(f.name))
      throw std::invalid_argument("MakeScenarioBundle: file name '" + f.name +
                                  "' is empty or contains whitespace");
    out += "file " + f.name + " " + std::to_string(f.text.size()) + "\n";
    out += f.text;
    out += "\n";
  }
  out += "end\n";
  return out;
}

std::vector<BundleFile> SplitScenarioBundle(const std::string& bundle, const std::string& origin) {
  auto fail = [&](const std::string& problem) { Fail(origin, problem); };
  std::size_t pos = 0;
  // Reads one '\n'-terminated line starting at pos.
  auto read_line = [&](std::string& line) {
    const std::size_t end = bundle.find('\n', pos);
    if (end == std::string::npos) fail("truncated at byte " + std::to_string(pos) + " (missing line end)");
    line = bundle.substr(pos, end - pos);
    pos = end + 1;
  };
  std::string line;
  read_line(line);
  if (line != kScenarioBundleMagic)
    fail("first line is '" + line.substr(0, 60) + "', expected '" + kScenarioBundleMagic + "'");
  std::vector<BundleFile> files;
  for (;;) {
    read_line(line);
    if (line == "end") break;
    // "file <name> <size>"
    const std::size_t s1 = line.find(' '), s2 = line.rfind(' ');
    if (line.compare(0, 5, "file ") != 0 || s1 != 4 || s2 <= s1)
      fail("expected 'file <name> <size>' or 'end', got '" + line.substr(0, 60) + "'");
    BundleFile f;
    f.name = line.substr(s1 + 1, s2 - s1 - 1);
    const std::string size_text = line.substr(s2 + 1);
    if (!ValidName(f.name)) fail("bad file name in '" + line + "'");
    if (size_text.empty() || size_text.size() > 12 ||
        size_text.find_first_not_of("0123456789") != std::string::npos ||
        (size_text.size() > 1 && size_text[0] == '0'))
      fail("bad size '" + size_text + "' for file '" + f.name + "'");
    const std::size_t size = std::stoull(size_text);
    if (bundle.size() - pos < size + 1 || bundle[pos + size] != '\n')
      fail("file '" + f.name + "' is truncated (declared " + size_text + " bytes)");
    f.text = bundle.substr(pos, size);
    pos += size + 1;
    for (const BundleFile& g : files)
      if (g.name == f.name) fail("file '" + f.name + "' appears twice");
    files.push_back(std::move(f));
  }
  if (files.empty()) fail("contains no files");
  if (pos != bundle.size()) fail(std::to_string(bundle.size() - pos) + " bytes after 'end'");
  return files;
}

}  // namespace spingrasp
