// The strict YAML reader: each error names the value's path, its line and the problem; unknown,
// repeated and missing keys are errors; values are read only as the type asked for.
#include "runtime/strict_yaml.h"

#include <gtest/gtest.h>

namespace spingrasp::runtime {
namespace {

// The error `read` throws on `text`'s root map with keys `allowed`.
template <typename Read>
YamlFieldError ErrorOf(const std::string& text, const std::vector<std::string>& allowed, Read read) {
  try {
    read(YamlMap(YAML::Load(text), "", allowed));
  } catch (const YamlFieldError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for: " << text;
  return YamlFieldError("", 0, "", "");
}

TEST(StrictYamlTest, ValuesOfTheRightTypeAreRead) {
  const YamlMap root(YAML::Load("a: 2.5\nb: [1, 2, 3]\nc: {d: true, e: 7}\nf: text\n"), "", {"a", "b", "c", "f"});
  EXPECT_EQ(root.Required("a").Positive(10.0), 2.5);
  const std::vector<YamlValue> b = root.Required("b").Items(3, "three");
  EXPECT_EQ(b[2].Integer(0, 5), 3);
  EXPECT_EQ(b[1].path(), "b[1]");
  const YamlMap c = root.Required("c").Map({"d", "e"});
  EXPECT_TRUE(c.Required("d").Boolean());
  EXPECT_EQ(c.Required("e").Integer(), 7);
  EXPECT_EQ(root.Required("f").String(), "text");
  EXPECT_FALSE(c.Optional("x").has_value());
}

TEST(StrictYamlTest, AnUnknownKeyIsNamedWithItsPathAndLine) {
  const YamlFieldError e = ErrorOf("a: 1\nc:\n  d: 1\n  dd: 2\n", {"a", "c"},
                                   [](const YamlMap& m) { m.Required("c").Map({"d"}); });
  EXPECT_EQ(e.field(), "c.dd");
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(e.problem(), "unknown key (allowed: d)");
  EXPECT_STREQ(e.what(), "c.dd: unknown key (allowed: d) (line 4)");
}

TEST(StrictYamlTest, ARepeatedKeyIsAnError) {
  const YamlFieldError e = ErrorOf("a: 1\na: 2\n", {"a"}, [](const YamlMap&) {});
  EXPECT_EQ(e.field(), "a");
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.problem(), "key given twice");
}

TEST(StrictYamlTest, AMissingKeyGivesTheLineOfItsMap) {
  const YamlFieldError e = ErrorOf("a: 1\nc:\n  d: 1\n", {"a", "c"},
                                   [](const YamlMap& m) { m.Required("c").Map({"d", "e"}).Required("e"); });
  EXPECT_EQ(e.field(), "c.e");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.problem(), "missing");
  EXPECT_EQ(e.problem_at_line(), "missing (from the map at line 3)");
}

TEST(StrictYamlTest, WrongTypesAndValuesAreNamed) {
  EXPECT_EQ(ErrorOf("a: heavy\n", {"a"}, [](const YamlMap& m) { m.Required("a").Number(); }).problem(),
            "expected a number, got 'heavy'");
  EXPECT_EQ(ErrorOf("a: [1]\n", {"a"}, [](const YamlMap& m) { m.Required("a").Number(); }).problem(),
            "expected a number, got a list");
  EXPECT_EQ(ErrorOf("a: .nan\n", {"a"}, [](const YamlMap& m) { m.Required("a").Number(); }).problem(),
            "must be finite, got .nan");
  EXPECT_EQ(ErrorOf("a: -3\n", {"a"}, [](const YamlMap& m) { m.Required("a").Positive(10.0); }).problem(),
            "must be positive, got -3");
  EXPECT_EQ(ErrorOf("a: 11\n", {"a"}, [](const YamlMap& m) { m.Required("a").NonNegative(10.0); }).problem(),
            "must be at most 10, got 11");
  EXPECT_EQ(ErrorOf("a: -91\n", {"a"}, [](const YamlMap& m) { m.Required("a").Bounded(90.0); }).problem(),
            "must be in [-90, 90], got -91");
  EXPECT_EQ(ErrorOf("a: 2.5\n", {"a"}, [](const YamlMap& m) { m.Required("a").Integer(); }).problem(),
            "expected an integer, got '2.5'");
  EXPECT_EQ(ErrorOf("a: [1, 2]\n", {"a"}, [](const YamlMap& m) { m.Required("a").Items(3, "x y z"); }).problem(),
            "expected 3 values (x y z), got 2");
  EXPECT_EQ(ErrorOf("a: yes please\n", {"a"}, [](const YamlMap& m) { m.Required("a").Boolean(); }).problem(),
            "expected true or false, got 'yes please'");
  EXPECT_EQ(ErrorOf("a:\n", {"a"}, [](const YamlMap& m) { m.Required("a").String(); }).problem(),
            "expected a non-empty string, got nothing (null)");
}

TEST(StrictYamlTest, TheRootThatIsNotAMapIsTheDocument) {
  try {
    YamlMap(YAML::Load("- 1\n- 2\n"), "", {"a", "b"});
    FAIL() << "no error";
  } catch (const YamlFieldError& e) {
    EXPECT_EQ(e.field(), "(document)");
    EXPECT_EQ(e.problem(), "expected a map with keys a, b");
  }
}

}  // namespace
}  // namespace spingrasp::runtime
