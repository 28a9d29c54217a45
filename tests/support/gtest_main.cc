// The suite's GoogleTest main: as gtest_main, but a run in which a test skipped itself (GTEST_SKIP:
// no network namespaces, no openssl, ...) and none failed exits with kSkipReturnCode, which
// spingrasp_test registers as ctest's SKIP_RETURN_CODE, so that ctest lists the binary as skipped
// instead of passed. Failures keep their exit code (a skip regex on the output would have hidden a
// failure next to a skip). Each skipped case and its reason also go to the file SPINGRASP_SKIP_LOG
// names, when set (one line each: binary, case, reason, tab-separated), so that the suite's runner
// (deploy/setup.sh test) can say which were skipped and why, and fail on a skip it was not told to expect.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

namespace {
constexpr int kSkipReturnCode = 77;

std::string OneLine(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\t' || c == '\r') c = ' ';
  }
  return text;
}

void LogSkips(const ::testing::UnitTest& unit, const std::string& binary) {
  const char* path = std::getenv("SPINGRASP_SKIP_LOG");
  if (path == nullptr || *path == '\0') return;
  std::ofstream log(path, std::ios::app);
  for (int s = 0; s < unit.total_test_suite_count(); ++s) {
    const ::testing::TestSuite& suite = *unit.GetTestSuite(s);
    for (int t = 0; t < suite.total_test_count(); ++t) {
      const ::testing::TestInfo& info = *suite.GetTestInfo(t);
      if (!info.result()->Skipped()) continue;
      std::string reason;
      for (int p = 0; p < info.result()->total_part_count(); ++p) {
        const ::testing::TestPartResult& part = info.result()->GetTestPartResult(p);
        if (part.skipped()) reason += part.message();
      }
      log << binary << '\t' << suite.name() << '.' << info.name() << '\t' << OneLine(reason) << '\n';
    }
  }
}
}  // namespace

int main(int argc, char** argv) {
  const std::string binary = [&] {
    const std::string path = argc > 0 ? argv[0] : "";
    return path.substr(path.find_last_of('/') + 1);
  }();
  ::testing::InitGoogleTest(&argc, argv);
  const int rc = RUN_ALL_TESTS();
  const ::testing::UnitTest& unit = *::testing::UnitTest::GetInstance();
  if (unit.skipped_test_count() > 0) LogSkips(unit, binary);
  if (rc == 0 && unit.failed_test_count() == 0 && unit.skipped_test_count() > 0) return kSkipReturnCode;
  return rc;
}
