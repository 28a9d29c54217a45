// The suite's GoogleTest main: as gtest_main, but a run in which a test skipped itself (GTEST_SKIP:
// no network namespaces, no openssl, ...) and none failed exits with kSkipReturnCode, which
// spingrasp_test registers as ctest's SKIP_RETURN_CODE, so that ctest lists the binary as skipped
// instead of passed. Failures keep their exit code (a skip regex on the output would have hidden a
// failure next to a skip).
#include <gtest/gtest.h>

namespace {
constexpr int kSkipReturnCode = 77;
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const int rc = RUN_ALL_TESTS();
  const ::testing::UnitTest& unit = *::testing::UnitTest::GetInstance();
  if (rc == 0 && unit.failed_test_count() == 0 && unit.skipped_test_count() > 0) return kSkipReturnCode;
  return rc;
}
