// Log injection: a record is one line in either format whatever its text holds
// (runtime/log.cc escapes control characters in text lines; JSON escapes them anyway); and
// the real daemon, sent a request whose id carries a newline and a forged log line, refuses it at
// the protocol's validation and writes no forged line. Stored text (a table's name, a worker's id, a
// failure's reason) is printed by spingrasp-status with its control characters escaped, and the
// command lines refuse names and ids that hold any, before anything is written.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "protocol/plan_codec.h"
#include "runtime/log.h"
#include "services/common/plan_client.h"
#include "services/common/plan_service.h"
#include "tests/services/command_support.h"
#include "tests/services/small_table.h"
#include "tests/services/test_support.h"
#include "tests/support/dds_test_domain.h"

namespace spingrasp::services {
namespace {

using namespace spingrasp::protocol;


constexpr char kForged[] = "2026-01-01T00:00:00.000Z daemon: request c/x: success reply written";

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(LogEscape, ATextLineStaysOneLine) {
  const std::string line = logging::TextLine("T", "daemon", std::string("request c/r1\n") + kForged + "\r\t\x1b[2J\x7f end");
  EXPECT_EQ(line, std::string("T daemon: request c/r1\\n") + kForged + "\\r\\t\\x1b[2J\\x7f end");
  EXPECT_EQ(logging::TextLine("T", "comp\nonent", "x"), "T comp\\nonent: x");
  EXPECT_EQ(logging::TextLine("T", "worker", "caf\xc3\xa9 \\ ok"), "T worker: caf\xc3\xa9 \\ ok");  // UTF-8 kept
}

TEST(LogEscape, RecordWritesOneLineInBothFormats) {
  for (const logging::Format format : {logging::Format::kText, logging::Format::kJson}) {
    logging::SetFormat(format);
    ::testing::internal::CaptureStderr();
    logging::Record(logging::Level::kWarning, "daemon", "request_rejected", std::string("id r\n") + kForged,
                    {{"request", std::string("r\n") + kForged}});
    const std::string out = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(Lines(out).size(), 1u) << out;
    EXPECT_EQ(out.back(), '\n');
  }
  logging::SetFormat(logging::Format::kText);
}

TEST(LogEscape, TheDaemonRefusesAnIdWithANewlineAndForgesNoLine) {
  const std::string dir = "/tmp/spingrasp-log-escape-" + std::to_string(getpid());
  mkdir(dir.c_str(), 0755);
  const std::string db = dir + "/t.db", log = dir + "/daemon.log";
  testing::MakeSmallTable(db, false);
  const int domain = spingrasp::testing::UseLoopbackTestDomain(testing::SourcePath("deploy/cyclonedds-loopback.xml"));
  testing::Process daemon({testing::BinPath("spingrasp-daemon"), "--db", db, "--domain", std::to_string(domain)},
                          dir + "/daemon.out", log);
  ASSERT_TRUE(daemon.WaitForStderr("; ready", std::chrono::seconds(60))) << daemon.Stderr();
  {
    PlanClient client(static_cast<dds_domainid_t>(domain), "c");
    dds::Owned<spingrasp_msg_PlanRequest> request;
    const std::string request_id = std::string("x\n") + kForged;
    InitPlanRequest(&request.get(), "c", request_id.substr(0, spingrasp_msg_MAX_ID_LENGTH), "t",
                    spingrasp_msg_MODE_PAPER, 100.0, 5.0, 10.0);
    SetCardanState(&request.get(), 30, 0, 45, 4);
    const auto reply = client.Plan(request.get(), std::chrono::seconds(60), std::chrono::seconds(1));
    ASSERT_TRUE(reply);
    EXPECT_EQ(reply->get().status, spingrasp_msg_PLAN_BAD_REQUEST);
    EXPECT_NE(std::string(dds::GetString(reply->get().message)).find("PlanRequest.request_id: control character 0x0a"),
              std::string::npos)
        << dds::GetString(reply->get().message);
  }
  daemon.Stop(SIGTERM, std::chrono::seconds(30));
  const std::string text = daemon.Stdout() + daemon.Stderr();
  EXPECT_NE(text.find("bad-request: PlanRequest.request_id: control character 0x0a"), std::string::npos) << text;
  for (const std::string& line : Lines(text)) {
    if (line.find(kForged) != std::string::npos) {
      EXPECT_LT(line.find("\\n"), line.find(kForged)) << line;
    }
    EXPECT_NE(line.rfind("2026-01-01T00:00:00.000Z", 0), 0u) << "a forged line: " << line;
  }
}

TEST(OutputEscape, SpingraspStatusEscapesStoredText) {
  const std::string dir = "/tmp/spingrasp-output-escape-" + std::to_string(getpid());
  mkdir(dir.c_str(), 0755);
  const std::string db = dir + "/t.db";
  const std::string worker = "w\x1b[2J", reason = std::string("boom\n") + kForged;
  {
    testing::MakeSmallTable(db, false);
    storage::Database d(db);
    storage::TableSpec spec = d.ListTables().front().spec;
    spec.name = "u";
    const std::int64_t table = d.CreateTable(spec, {{0, 60, 0, 45, 4}});
    const auto lease = d.LeaseNextPending(table, worker, 2e9, 1e9);
    ASSERT_TRUE(lease);
    d.FailAttempt(table, 0, worker, lease->attempt, reason, 1);
  }
  // A name no SpinGrasp tool writes, as a tampered file holds it.
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "UPDATE tables SET name = 'tab' || char(10) || 'FORGED2' WHERE name = 't'", nullptr,
                         nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
  const testing::CommandResult r = testing::RunCommand({"spingrasp-status", "--db", db});
  EXPECT_EQ(r.code, 1) << r.out << r.err;  // shown, a task failed
  EXPECT_EQ(r.out.find('\x1b'), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("table 'tab\\nFORGED2'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("last by 'w\\x1b[2J'"), std::string::npos) << r.out;
  for (const std::string& line : Lines(r.out)) {
    EXPECT_NE(line.rfind("FORGED2", 0), 0u) << "a forged line: " << line;
    EXPECT_NE(line.rfind("2026-01-01T00:00:00.000Z", 0), 0u) << "a forged line: " << line;
  }
}

// Names and ids with a control character: exit 2 naming the option (or the grid's field), and no
// database created.
TEST(InputEscape, NamesAndIdsWithControlCharactersAreRefused) {
  const std::string dir = "/tmp/spingrasp-input-escape-" + std::to_string(getpid());
  mkdir(dir.c_str(), 0755);
  const std::string db = dir + "/never.db";
  std::ofstream(dir + "/grid") << "format: spingrasp-grid 1\nname: \"tiny\\nFORGED\"\ncartesian:\n  points: [[30, 0]]\n"
                                  "phi3_deg: [0]\nspin_deg_s: [4]\n";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"spingrasp-coordinator", "--db", db, "--grid", "grids/tiny", "--table", "tab\nFORGED2", "--exit-when-done"},
       "--table"},
      {{"spingrasp-coordinator", "--db", db, "--grid", dir + "/grid", "--exit-when-done"}, "name"},
      {{"spingrasp-worker", "--worker-id", "w\x1b[2J", "--max-tasks", "1"}, "--worker-id"},
      {{"spingrasp-status", "--db", db, "--table", "a\tb"}, "--table"},
      {{"spingrasp-plan", "--table", "a\nb", "--phi", "30", "0", "45", "--timeout", "1"}, "--table"},
      {{"spingrasp-plan", "--table", "t", "--client-id", "c\r", "--phi", "30", "0", "45", "--timeout", "1"},
       "--client-id"},
  };
  for (const auto& [argv, named] : cases) {
    const testing::CommandResult r = testing::RunCommand(argv);
    EXPECT_EQ(r.code, 2) << argv[0] << " " << named << ": " << r.out << r.err;
    EXPECT_NE(r.err.find(named), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("control character"), std::string::npos) << r.err;
  }
  struct stat st {};
  EXPECT_NE(stat(db.c_str(), &st), 0) << "a database was created";
}

}  // namespace
}  // namespace spingrasp::services
