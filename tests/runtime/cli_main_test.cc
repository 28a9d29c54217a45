// The main() helpers of every executable (runtime/cli_main.h): which escaping
// exception gives which exit code and line on stderr, and the parse's codes for --help and bad
// command lines.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "runtime/cli_main.h"
#include "runtime/option_check.h"

namespace spingrasp::runtime {
namespace {

struct CustomBadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct Other : std::runtime_error {
  using std::runtime_error::runtime_error;
};

template <typename... BadInput, typename Body>
int CodeOf(Body body, std::string* err) {
  testing::internal::CaptureStderr();
  const int code = RunMain<BadInput...>("prog", body);
  *err = testing::internal::GetCapturedStderr();
  return code;
}

TEST(RunMain, ReturnsTheBodysCode) {
  std::string err;
  EXPECT_EQ(CodeOf([] { return 0; }, &err), 0);
  EXPECT_EQ(CodeOf([] { return 4; }, &err), 4);
  EXPECT_EQ(err, "");
}

TEST(RunMain, InvalidArgumentAndListedTypesAreBadInput) {
  std::string err;
  EXPECT_EQ(CodeOf([]() -> int { throw std::invalid_argument("no --table"); }, &err), kExitBadInput);
  EXPECT_EQ(err, "prog: no --table\n");
  EXPECT_EQ(CodeOf<CustomBadInput>([]() -> int { throw CustomBadInput("bad file"); }, &err), kExitBadInput);
  EXPECT_EQ(err, "prog: bad file\n");
  const int code = CodeOf<Other, CustomBadInput>([]() -> int { throw CustomBadInput("second of two"); }, &err);
  EXPECT_EQ(code, kExitBadInput);
  EXPECT_EQ(err, "prog: second of two\n");
}

TEST(RunMain, AnythingElseIsInternal) {
  std::string err;
  EXPECT_EQ(CodeOf([]() -> int { throw Other("boom"); }, &err), kExitInternal);
  EXPECT_EQ(err, "prog: internal error: boom\n");
  // Listed for another program only: internal here.
  EXPECT_EQ(CodeOf([]() -> int { throw CustomBadInput("not listed"); }, &err), kExitInternal);
  EXPECT_EQ(err, "prog: internal error: not listed\n");
}

// The service executables' wrapper: a transport error names the transport, and nothing that escapes
// the body, std::invalid_argument included, is bad input (their bodies answer bad input themselves).
TEST(RunServiceMain, EverythingEscapingIsInternal) {
  const auto code_of = [](auto body, std::string* err) {
    testing::internal::CaptureStderr();
    const int code = RunServiceMain<Other>("svc", "DDS", body);
    *err = testing::internal::GetCapturedStderr();
    return code;
  };
  std::string err;
  EXPECT_EQ(code_of([] { return kExitStuck; }, &err), kExitStuck);
  EXPECT_EQ(err, "");
  EXPECT_EQ(code_of([]() -> int { throw Other("no participant"); }, &err), kExitInternal);
  EXPECT_EQ(err, "svc: DDS error: no participant\n");
  EXPECT_EQ(code_of([]() -> int { throw std::invalid_argument("late"); }, &err), kExitInternal);
  EXPECT_EQ(err, "svc: internal error: late\n");
  EXPECT_EQ(code_of([]() -> int { throw CustomBadInput("else"); }, &err), kExitInternal);
  EXPECT_EQ(err, "svc: internal error: else\n");
}

std::optional<int> Parse(std::vector<std::string> args, int* value, bool common_checker = true) {
  CLI::App app{"test"};
  // The common numeric checker (option_check.h): ParseCommandLine refuses an option without it.
  if (common_checker)
    app.add_option("--value", *value)->check(Integer(0, 10));
  else
    app.add_option("--value", *value)->check(CLI::Range(0, 10));
  args.insert(args.begin(), "prog");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  // Released also when ParseCommandLine throws, or the rest of the run's output would be swallowed.
  struct Release {
    ~Release() {
      testing::internal::GetCapturedStdout();
      testing::internal::GetCapturedStderr();
    }
  } release;
  return ParseCommandLine(app, static_cast<int>(argv.size()), argv.data());
}

TEST(ParseCommandLine, GoesOnOrGivesTheDocumentedCodes) {
  int value = 0;
  EXPECT_EQ(Parse({"--value", "3"}, &value), std::nullopt);
  EXPECT_EQ(value, 3);
  EXPECT_EQ(Parse({"--help"}, &value), std::optional<int>(0));
  EXPECT_EQ(Parse({"--no-such-option"}, &value), std::optional<int>(kExitBadInput));
  EXPECT_EQ(Parse({"--value", "11"}, &value), std::optional<int>(kExitBadInput));
  EXPECT_EQ(Parse({"--value", "x"}, &value), std::optional<int>(kExitBadInput));
  EXPECT_THROW(Parse({"--value", "3"}, &value, false), std::logic_error);
}

}  // namespace
}  // namespace spingrasp::runtime
