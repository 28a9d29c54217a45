// The README's main job in small, as deploy/setup.sh run does it: deploy/run-local.sh builds a table
// of the tiny grid with a coordinator and two workers over Cyclone DDS on loopback into a SQLite file,
// then deploy/evaluate-local.sh starts the daemon on it and runs the evaluation against it over DDS
// (every plan re-checked by the client) on the region that grid covers. Here with 3 starts per point
// (the known feasible start among them) and 2 trials. The outputs are read apart from their writers:
// the database through the sqlite3 C API, the trial CSV by output_readers.h, the pictures by the XML
// parser of xml_check.h (picture_readers.h).
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "tests/services/output_readers.h"
#include "tests/services/picture_readers.h"
#include "tests/services/replay_checks.h"
#include "tests/services/test_support.h"

namespace spingrasp::services::testing {
namespace {

using std::chrono::seconds;

std::string Join(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += "\n  " + l;
  return s;
}

// Rows of a query on a read-only connection, every column as text ("NULL" for null).
std::vector<std::vector<std::string>> Query(const std::string& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string message = sqlite3_errmsg(db);
    sqlite3_close(db);
    throw std::runtime_error("cannot open " + db_path + ": " + message);
  }
  sqlite3_stmt* statement = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &statement, nullptr) != SQLITE_OK) {
    const std::string message = sqlite3_errmsg(db);
    sqlite3_close(db);
    throw std::runtime_error(message + " in: " + sql);
  }
  std::vector<std::vector<std::string>> rows;
  while (sqlite3_step(statement) == SQLITE_ROW) {
    std::vector<std::string> row;
    for (int c = 0; c < sqlite3_column_count(statement); ++c) {
      const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(statement, c));
      row.push_back(text != nullptr ? text : "NULL");
    }
    rows.push_back(row);
  }
  sqlite3_finalize(statement);
  sqlite3_close(db);
  return rows;
}

TEST(DeployMainJobTest, RunLocalBuildsATableAndEvaluateLocalEvaluatesItOverDds) {
  const std::string domain = std::to_string(TestDomain());
  const std::string dir = TempDir("main-job"), out = dir + "/out", db = out + "/spingrasp.db";
  const std::string bin = BinaryDir() + "/bin", repo = SourceDir();
  const std::string table = "tiny-s3-seed1";

  Process run({"/bin/bash", repo + "/deploy/run-local.sh", "--workers", "2", "--grid", repo + "/grids/tiny", "--starts",
               "3", "--max-iterations", "0", "--db", db, "--domain", domain, "--bin", bin},
              dir + "/run-local.out", dir + "/run-local.err");
  const int run_code = run.Wait(seconds(480));
  ASSERT_EQ(run_code, 0) << run.Stdout() << run.Stderr();
  EXPECT_NE(run.Stderr().find("run-local.sh: table '" + table + "' in " + db), std::string::npos) << run.Stderr();
  EXPECT_NE(run.Stderr().find("coordinator exited with code 0"), std::string::npos) << run.Stderr();
  EXPECT_NE(run.Stdout().find("spingrasp-status --db " + db), std::string::npos) << run.Stdout();
  for (const char* log : {"/logs/worker-1.log", "/logs/worker-2.log"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(out + log)) << out + log;
  }

  // The table as the file holds it: complete, the grid's four points done with three starts each.
  const auto tables = Query(db, "SELECT name, status, grid_name, starts_per_task, seed FROM tables");
  ASSERT_EQ(tables.size(), 1u);
  EXPECT_EQ(tables[0], (std::vector<std::string>{table, "complete", "tiny", "3", "1"}));
  const auto tasks = Query(db, "SELECT phi1_deg, phi2_deg, phi3_deg, spin_deg_s, state, "
                               "(SELECT count(*) FROM starts s WHERE s.task_id = t.task_id), "
                               "(SELECT group_concat(start_index) FROM (SELECT start_index FROM starts s "
                               "WHERE s.task_id = t.task_id ORDER BY start_index)) FROM tasks t ORDER BY task_id");
  std::set<std::tuple<double, double, double, double>> keys;
  for (const auto& t : tasks) {
    keys.insert({std::stod(t[0]), std::stod(t[1]), std::stod(t[2]), std::stod(t[3])});
    EXPECT_EQ(t[4], "done");
    EXPECT_EQ(t[5], "3");
    EXPECT_EQ(t[6], "0,1,2");
  }
  EXPECT_EQ(keys, (std::set<std::tuple<double, double, double, double>>{
                      {30, 0, 0, -4}, {30, 0, 0, 4}, {30, 0, 45, -4}, {30, 0, 45, 4}}));
  // The known feasible start (30, 0, 45) deg, +4 deg/s, start 2 is among the starts: an entry there.
  const auto entries = Query(db, "SELECT phi3_deg, spin_deg_s FROM lookup");
  ASSERT_FALSE(entries.empty()) << "the table has no entry";
  bool known_entry = false;
  for (const auto& e : entries) known_entry = known_entry || (std::stod(e[0]) == 45 && std::stod(e[1]) == 4);
  EXPECT_TRUE(known_entry) << "no entry at (30, 0, 45) deg, +4 deg/s";

  // The evaluation as the main job runs it: the latest table, the region the tiny grid covers.
  Process evaluate({"/bin/bash", repo + "/deploy/evaluate-local.sh", "--db", db, "--trials", "2", "--mode", "paper",
                    "--budget", "30", "--domain", domain, "--bin", bin, "--", "--phi1", "30", "30", "--phi2", "0", "0",
                    "--phi3", "0", "45", "--spin", "-4", "4"},
                   dir + "/evaluate-local.out", dir + "/evaluate-local.err");
  const int evaluate_code = evaluate.Wait(seconds(480));
  ASSERT_EQ(evaluate_code, 0) << evaluate.Stdout() << evaluate.Stderr();
  EXPECT_NE(evaluate.Stdout().find("evaluating table '" + table + "' of " + db + ": 2 trials"), std::string::npos)
      << evaluate.Stdout();
  const std::string results = out + "/evaluation-" + table;
  EXPECT_NE(ReadFile(results + "/daemon.log").find("table '" + table + "'"), std::string::npos)
      << ReadFile(results + "/daemon.log");
  const CsvFile trials = ReadCsv(results + "/trials.csv");
  ASSERT_EQ(trials.rows.size(), 2u);
  int successes = 0;
  for (const auto& row : trials.rows) {
    const auto field = [&](const char* name) { return row.at(static_cast<std::size_t>(trials.Column(name))); };
    EXPECT_EQ(field("mode"), "paper");
    if (field("success") != "1") continue;
    ++successes;
    // A success over DDS is a plan the client re-checked and found feasible.
    EXPECT_EQ(field("rechecked"), "1") << "trial " << field("trial");
    EXPECT_EQ(field("recheck_ok"), "1") << "trial " << field("trial");
  }
  const std::vector<std::string> problems = CheckEvaluationPictures(results, 2, successes);
  EXPECT_TRUE(problems.empty()) << Join(problems);
  std::cout << "[ main job ] " << entries.size() << " entries of 4 points, " << successes << " of 2 trials succeeded\n";

  // One trial at the known entry's key: a success over DDS, re-checked by the client.
  const std::string at_entry = out + "/at-entry";
  Process again({"/bin/bash", repo + "/deploy/evaluate-local.sh", "--db", db, "--table", table, "--trials", "1", "--mode",
                 "paper", "--budget", "30", "--domain", domain, "--bin", bin, "--out", at_entry, "--", "--phi1", "30",
                 "30", "--phi2", "0", "0", "--phi3", "45", "45", "--spin", "4", "4"},
                dir + "/at-entry.out", dir + "/at-entry.err");
  ASSERT_EQ(again.Wait(seconds(480)), 0) << again.Stdout() << again.Stderr();
  const CsvFile one = ReadCsv(at_entry + "/trials.csv");
  ASSERT_EQ(one.rows.size(), 1u);
  const auto field = [&](const char* name) { return one.rows[0].at(static_cast<std::size_t>(one.Column(name))); };
  EXPECT_EQ(field("success"), "1") << field("status") << ": " << field("message");
  EXPECT_EQ(field("rechecked"), "1");
  EXPECT_EQ(field("recheck_ok"), "1");
  EXPECT_NEAR(std::stod(field("key_distance")), 0.0, 1e-6);
  const std::vector<std::string> at_entry_problems = CheckEvaluationPictures(at_entry, 1, 1);
  EXPECT_TRUE(at_entry_problems.empty()) << Join(at_entry_problems);
  // Its replay, announced for the newcomer: the page shows, and at the grasp its gripper is on the grasp frame.
  EXPECT_NE(again.Stdout().find("open " + at_entry + "/replay.html"), std::string::npos) << again.Stdout();
  const ScenarioFacts facts = ReadReferenceFacts(repo + "/scenarios/reference");
  const PageLoad page = LoadReplayPage(at_entry + "/replay.html", facts.approach_s + facts.tracking_s, dir);
  ASSERT_TRUE(page.problem.empty()) << page.problem;
  EXPECT_TRUE(PageShowed(page.state).empty()) << Join(PageShowed(page.state));
  EXPECT_EQ(page.state.at("phase_name"), "tracking");
  EXPECT_LE((VecOf(page.state.at("tool").at("p")) - VecOf(page.state.at("grasp").at("p"))).Norm(), facts.pose_position);
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace spingrasp::services::testing
