// The fuzz corpora (fuzz/corpus/<target>/) replayed through their fuzz target's entry point, built
// with the normal compiler and without sanitizers: every seed input of every decoder runs on each
// suite run, with the targets' own checks (a documented exception is fine; anything else, or a broken
// round-trip property, prints FINDING and aborts, which fails the test). Each target's
// LLVMFuzzerTestOneInput is renamed at compile time (tests/fuzz/CMakeLists.txt) so that all of them
// link into this one binary.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#define SPINGRASP_FUZZ_TARGET(name) extern "C" int FuzzOne_##name(const uint8_t* data, size_t size);
SPINGRASP_FUZZ_TARGETS
#undef SPINGRASP_FUZZ_TARGET

namespace {

struct Target {
  const char* name;
  int (*entry)(const uint8_t*, size_t);
};

const std::vector<Target>& Targets() {
#define SPINGRASP_FUZZ_TARGET(name) Target{#name, &FuzzOne_##name},
  static const std::vector<Target> targets = {SPINGRASP_FUZZ_TARGETS};
#undef SPINGRASP_FUZZ_TARGET
  return targets;
}

std::vector<std::string> CorpusFiles(const std::string& target) {
  const std::string dir = std::string(SPINGRASP_SOURCE_DIR) + "/fuzz/corpus/" + target;
  std::vector<std::string> files;
  if (!std::filesystem::is_directory(dir)) return files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

class CorpusReplay : public ::testing::TestWithParam<Target> {};

TEST_P(CorpusReplay, EverySeedInputRunsWithoutAFinding) {
  const Target& t = GetParam();
  // "<name>_fuzz" -> corpus "<name>".
  std::string corpus = t.name;
  corpus = corpus.substr(0, corpus.size() - std::string("_fuzz").size());
  const std::vector<std::string> files = CorpusFiles(corpus);
  ASSERT_FALSE(files.empty()) << "no corpus for " << t.name << " in fuzz/corpus/" << corpus;
  for (const std::string& f : files) {
    SCOPED_TRACE(f);
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(t.entry(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()), 0);
    // Its prefixes too (cut inputs are the commonest malformed input), a few per file.
    for (size_t cut : {size_t{0}, bytes.size() / 3, bytes.size() / 2, bytes.size() - (bytes.empty() ? 0 : 1)})
      EXPECT_EQ(t.entry(reinterpret_cast<const uint8_t*>(bytes.data()), cut), 0) << "prefix of " << cut << " bytes";
  }
}

INSTANTIATE_TEST_SUITE_P(Targets, CorpusReplay, ::testing::ValuesIn(Targets()),
                         [](const ::testing::TestParamInfo<Target>& info) { return std::string(info.param.name); });

}  // namespace
