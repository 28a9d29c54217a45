// The common checker of numeric options (runtime/option_check.h): its validators on the text
// typed, the guard that every numeric option of an executable carries one (every executable's --help
// runs it), and the hostile values on the real executables: each exits 2 before any work with a
// message naming the option and the value.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <string>
#include <vector>

#include "runtime/cli_main.h"
#include "tests/services/command_support.h"

namespace spingrasp::services {
namespace {

using namespace runtime;
using testing::CommandResult;
using testing::RunCommand;

// Parses `--x <text>` into an option of type T checked by `check`; "" when accepted, else CLI11's message.
template <typename T>
std::string ParseOne(const CLI::Validator& check, const std::string& text, T* value = nullptr) {
  T v{};
  CLI::App app{"test"};
  app.add_option("--x", v)->check(check);
  try {
    app.parse(std::vector<std::string>{text, "--x"});  // CLI11 takes the vector reversed
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  if (value) *value = v;
  return "";
}

TEST(OptionCheck, RealRefusesNonFiniteAndOutOfRangeNamingOptionAndValue) {
  const CLI::Validator check = Real(0.01, 86400.0);
  double v = 0;
  EXPECT_EQ(ParseOne(check, "0.01", &v), "");
  EXPECT_DOUBLE_EQ(v, 0.01);
  EXPECT_EQ(ParseOne(check, "86400", &v), "");
  EXPECT_EQ(ParseOne(check, "1.5e2", &v), "");
  EXPECT_DOUBLE_EQ(v, 150.0);
  for (const char* bad : {"nan", "NaN", "-nan", "inf", "-inf", "infinity", "1e308", "1e999", "-1", "0", "0x10",
                          "", " 5", "5 ", "1,5", "e5", "."}) {
    const std::string error = ParseOne<double>(check, bad);
    EXPECT_NE(error, "") << bad;
    EXPECT_NE(error.find("--x"), std::string::npos) << error;
    EXPECT_NE(error.find(std::string("'") + bad + "'"), std::string::npos) << error;
  }
  EXPECT_NE(ParseOne<double>(check, "nan").find("not a decimal number"), std::string::npos);
  EXPECT_NE(ParseOne<double>(check, "1e999").find("not a finite number"), std::string::npos);
  EXPECT_NE(ParseOne<double>(check, "1e308").find("outside [0.01, 86400]"), std::string::npos);
}

TEST(OptionCheck, RealChecksEveryValueOfAVector) {
  std::vector<double> v;
  CLI::App app{"test"};
  app.add_option("--phi", v)->expected(3)->check(Real(-360.0, 360.0));
  EXPECT_NO_THROW(app.parse(std::vector<std::string>{"45", "0", "30", "--phi"}));
  EXPECT_EQ(v, (std::vector<double>{30, 0, 45}));
  EXPECT_THROW(app.parse(std::vector<std::string>{"45", "0", "1e308", "--phi"}), CLI::ValidationError);
  EXPECT_THROW(app.parse(std::vector<std::string>{"nan", "0", "30", "--phi"}), CLI::ValidationError);
}

TEST(OptionCheck, IntegerTakesOnlyDecimalIntegersInRange) {
  const CLI::Validator check = Integer(0, 1000);
  int v = -1;
  EXPECT_EQ(ParseOne(check, "0", &v), "");
  EXPECT_EQ(v, 0);
  EXPECT_EQ(ParseOne(check, "1000", &v), "");
  EXPECT_EQ(v, 1000);
  for (const char* bad : {"-1", "1001", "1.5", "1e3", "0x10", "nan", "inf", "99999999999999999999", "", "+"}) {
    const std::string error = ParseOne<int>(check, bad);
    EXPECT_NE(error, "") << bad;
    EXPECT_NE(error.find("--x"), std::string::npos) << error;
  }
  EXPECT_NE(ParseOne<int>(check, "1.5").find("value '1.5' is not an integer in [0, 1000]"), std::string::npos);
  EXPECT_EQ(ParseOne<int>(Integer(-5, 5), "-5", &v), "");
  EXPECT_EQ(v, -5);
}

TEST(OptionCheck, UnsignedRefusesASignInsteadOfWrapping) {
  std::uint64_t v = 0;
  EXPECT_EQ(ParseOne(Unsigned(), "18446744073709551615", &v), "");
  EXPECT_EQ(v, 18446744073709551615ull);
  EXPECT_EQ(ParseOne(Unsigned(), "0", &v), "");
  EXPECT_EQ(v, 0u);
  for (const char* bad : {"-1", "+1", "18446744073709551616", "1e3", "1.0", "0x1", "nan", ""}) {
    const std::string error = ParseOne<std::uint64_t>(Unsigned(), bad);
    EXPECT_NE(error, "") << bad;
    EXPECT_NE(error.find(std::string("'") + bad + "'"), std::string::npos) << error;
  }
  EXPECT_NE(ParseOne<std::uint64_t>(Unsigned(), "-1").find("is not an unsigned integer"), std::string::npos);
  EXPECT_NE(ParseOne<std::size_t>(Unsigned(64), "65").find("outside [0, 64]"), std::string::npos);
}

TEST(OptionCheck, AnUncheckedNumericOptionIsAProgrammingError) {
  double d = 0;
  int i = 0;
  std::string s;
  CLI::App app{"test"};
  app.add_option("--text", s);  // text needs no number check
  app.add_option("--d", d)->check(Real(0, 1));
  EXPECT_NO_THROW(CheckEveryNumberIsChecked(app));
  CLI::App* sub = app.add_subcommand("sub", "a subcommand");
  sub->add_option("--count", i)->check(CLI::Range(0, 10));  // CLI11's own range is not the checker
  try {
    CheckEveryNumberIsChecked(app);
    FAIL() << "an unchecked --count passed";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("sub --count"), std::string::npos) << e.what();
  }
}

// Every executable and subcommand: --help goes through ParseCommandLine, whose guard throws (exit 3)
// for a numeric option without the checker.
TEST(OptionCheck, EveryExecutableChecksEveryNumericOption) {
  const std::vector<std::vector<std::string>> commands = {
      {"spingrasp", "--help"},           {"spingrasp", "simulate", "--help"},  {"spingrasp", "solve", "--help"},
      {"spingrasp", "search", "--help"}, {"spingrasp-daemon", "--help"},       {"spingrasp-plan", "--help"},
      {"spingrasp-evaluate", "--help"},  {"spingrasp-plot", "--help"},         {"spingrasp-plot", "profile", "--help"},
      {"spingrasp-plot", "evaluation", "--help"}, {"spingrasp-coordinator", "--help"}, {"spingrasp-worker", "--help"},
      {"spingrasp-status", "--help"}};
  for (const auto& c : commands) {
    const CommandResult r = RunCommand(c);
    EXPECT_EQ(r.code, 0) << c[0] << " " << c[1] << ": " << r.err;
  }
}

struct BadOption {
  std::vector<std::string> argv;
  std::string option, value;
};

// The hostile values (and the same kinds for the other executables): exit 2, stderr names the option
// and the value, and nothing was done (no solve line, no database).
TEST(OptionCheck, ExecutablesRefuseTheIssuesValuesBeforeAnyWork) {
  const std::string dir = "/tmp/spingrasp-option-check-" + std::to_string(getpid());
  ASSERT_EQ(mkdir(dir.c_str(), 0755), 0);
  const std::string db = dir + "/t.db";
  const std::vector<BadOption> cases = {
      {{"spingrasp-daemon", "--db", db, "--max-budget", "nan"}, "--max-budget", "nan"},
      {{"spingrasp-daemon", "--db", db, "--max-key-distance", "nan"}, "--max-key-distance", "nan"},
      {{"spingrasp-daemon", "--db", db, "--refresh", "inf"}, "--refresh", "inf"},
      {{"spingrasp-daemon", "--db", db, "--cache", "-1"}, "--cache", "-1"},
      {{"spingrasp-coordinator", "--db", db, "--progress-s", "nan"}, "--progress-s", "nan"},
      {{"spingrasp-coordinator", "--db", db, "--seed", "-1"}, "--seed", "-1"},
      {{"spingrasp-coordinator", "--db", db, "--lease-s", "1e308"}, "--lease-s", "1e308"},
      {{"spingrasp-coordinator", "--db", db, "--lease-s", "0.5"}, "--lease-s", "0.5"},
      {{"spingrasp-coordinator", "--db", db, "--attempt-timeout-s", "nan"}, "--attempt-timeout-s", "nan"},
      {{"spingrasp-coordinator", "--db", db, "--starts", "0x10"}, "--starts", "0x10"},
      {{"spingrasp-status", "--db", db, "--live-s", "nan"}, "--live-s", "nan"},
      {{"spingrasp", "solve", "--rate", "nan"}, "--rate", "nan"},
      {{"spingrasp", "solve", "--seed", "-1"}, "--seed", "-1"},
      {{"spingrasp", "solve", "--phi", "1e308", "0", "45"}, "--phi", "1e308"},
      {{"spingrasp", "solve", "--spin", "nan"}, "--spin", "nan"},
      {{"spingrasp", "search", "--starts", "1.5"}, "--starts", "1.5"},
      {{"spingrasp", "simulate", "--params", "p.json", "--rate", "-inf"}, "--rate", "-inf"},
      {{"spingrasp-worker", "--max-tasks", "-1"}, "--max-tasks", "-1"},
      {{"spingrasp-worker", "--heartbeat-s", "nan"}, "--heartbeat-s", "nan"},
      {{"spingrasp-plan", "--table", "t", "--phi", "30", "0", "45", "--budget", "nan"}, "--budget", "nan"},
      {{"spingrasp-plan", "--table", "t", "--phi", "30", "0", "45", "--window", "1e308"}, "--window", "1e308"},
      {{"spingrasp-evaluate", "--db", db, "--table", "t", "--seed", "-1"}, "--seed", "-1"},
      {{"spingrasp-evaluate", "--db", db, "--table", "t", "--phi1", "nan", "60"}, "--phi1", "nan"},
      {{"spingrasp-plot", "profile", "x.csv", "--out", "x.svg", "--tracking", "nan"}, "--tracking", "nan"},
  };
  for (const BadOption& c : cases) {
    const CommandResult r = RunCommand(c.argv, dir);
    EXPECT_EQ(r.code, kExitBadInput) << c.argv[0] << " " << c.option << " " << c.value << ": " << r.err;
    EXPECT_NE(r.err.find(c.option + ": value '" + c.value + "'"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("approach"), std::string::npos) << "a solve ran: " << r.err;
    struct stat st {};
    EXPECT_NE(stat(db.c_str(), &st), 0) << c.argv[0] << " created " << db;
  }
}

}  // namespace
}  // namespace spingrasp::services
