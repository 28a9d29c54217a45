// The structured log records (runtime/log.h): a JSON line is one valid JSON object that an
// independent parser (nlohmann::json) reads back to the same time, component, level, event, text
// and fields, whatever characters the text holds; non-finite numbers become null; unknown format
// names are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "runtime/log.h"

namespace spingrasp::logging {
namespace {

TEST(ServiceLogTest, JsonLineRoundTripsThroughAnIndependentParser) {
  const std::string text = "worker 'w\"1' said: \\ tab\t newline\n bell\x07 unicode \xc3\xa9 end";
  const Fields fields = {{"task_id", 42LL},
                         {"worker", std::string("w\"1")},
                         {"lease_s", 2.5},
                         {"exact", 0.1},
                         {"ok", true},
                         {"eta_s", std::numeric_limits<double>::infinity()},
                         {"nan", std::nan("")}};
  const std::string line = JsonLine("2026-01-02T03:04:05.006Z", Level::kWarning, "coordinator", "task_assigned", text, fields);
  EXPECT_EQ(line.find('\n'), std::string::npos) << "a record must stay on one line";
  const nlohmann::json j = nlohmann::json::parse(line);
  EXPECT_EQ(j["time"], "2026-01-02T03:04:05.006Z");
  EXPECT_EQ(j["component"], "coordinator");
  EXPECT_EQ(j["level"], "warning");
  EXPECT_EQ(j["event"], "task_assigned");
  EXPECT_EQ(j["msg"], text);
  EXPECT_EQ(j["task_id"], 42);
  EXPECT_EQ(j["worker"], "w\"1");
  EXPECT_EQ(j["lease_s"], 2.5);
  EXPECT_EQ(j["exact"].get<double>(), 0.1) << "doubles are printed with enough digits to round-trip";
  EXPECT_EQ(j["ok"], true);
  EXPECT_TRUE(j["eta_s"].is_null());
  EXPECT_TRUE(j["nan"].is_null());
  EXPECT_EQ(j.size(), 5u + fields.size());
}

TEST(ServiceLogTest, FormatNamesAndLevels) {
  EXPECT_EQ(ParseFormat("text"), Format::kText);
  EXPECT_EQ(ParseFormat("json"), Format::kJson);
  EXPECT_THROW(ParseFormat("xml"), std::invalid_argument);
  EXPECT_THROW(ParseFormat(""), std::invalid_argument);
  EXPECT_EQ(ToString(Level::kDebug), "debug");
  EXPECT_EQ(ToString(Level::kInfo), "info");
  EXPECT_EQ(ToString(Level::kError), "error");
  SetFormat(Format::kJson);
  EXPECT_EQ(CurrentFormat(), Format::kJson);
  SetFormat(Format::kText);
  EXPECT_EQ(CurrentFormat(), Format::kText);
}

}  // namespace
}  // namespace spingrasp::logging
