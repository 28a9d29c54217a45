// runtime/choice_option.h: a choice of words whose option may be given alone (a former flag), e.g.
// --mating-point [off|free|fallback]: alone it means its bare value, absent the variable's own
// default, any other word an error naming the option.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "runtime/choice_option.h"

namespace spingrasp::runtime {
namespace {

// The value after parsing `args`, or the parse error's text.
std::string Parse(std::vector<std::string> args) {
  CLI::App app;
  std::string value = "off";
  bool other = false;
  AddChoiceOption(app, "--mode", value, {"off", "free", "fallback"}, "free", "what it means");
  app.add_flag("--other", other, "another option");
  args.insert(args.begin(), "prog");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    return std::string("error: ") + e.what();
  }
  return value;
}

TEST(ChoiceOptionTest, AloneMeansTheBareValueAbsentTheDefault) {
  EXPECT_EQ(Parse({}), "off");
  EXPECT_EQ(Parse({"--mode"}), "free");
  EXPECT_EQ(Parse({"--mode", "--other"}), "free");
  EXPECT_EQ(Parse({"--mode", "fallback"}), "fallback");
  EXPECT_EQ(Parse({"--mode=off"}), "off");
  EXPECT_EQ(Parse({"--mode", "free", "--other"}), "free");
}

TEST(ChoiceOptionTest, AnotherWordIsAnErrorNamingTheOption) {
  const std::string e = Parse({"--mode", "on"});
  EXPECT_NE(e.find("error: --mode"), std::string::npos) << e;
  EXPECT_NE(e.find("on not in {off,free,fallback}"), std::string::npos) << e;
}

TEST(ChoiceOptionTest, HelpListsTheWordsAndTheBareMeaning) {
  CLI::App app;
  std::string value = "off";
  AddChoiceOption(app, "--mode", value, {"off", "free", "fallback"}, "free", "what it means");
  const std::string help = app.help();
  EXPECT_NE(help.find("off|free|fallback (alone: free)"), std::string::npos) << help;
  EXPECT_EQ(help.find("=free"), std::string::npos) << "help calls the bare value the default: " << help;
}

}  // namespace
}  // namespace spingrasp::runtime
