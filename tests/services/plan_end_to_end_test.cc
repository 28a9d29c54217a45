// End-to-end tests of the online user paths on a real table: `spingrasp-plan --csv --view --svg --recheck`
// against a real spingrasp-daemon over Cyclone DDS on loopback (as daemon_test.cc), and
// `spingrasp-evaluate --plots --csv` in-process. The table holds one entry, a real RunStart of the
// known feasible start (tests/support/known_feasible_start.h), so a plan at its key must succeed. The
// outputs are read apart from their writers: the trajectory file by output_readers.h (its columns, the
// URDF's limits, continuous rates), the replay page in headless chromium (replay_checks.h), the SVGs
// by the XML parser of xml_check.h (picture_readers.h).
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tests/services/output_readers.h"
#include "tests/services/picture_readers.h"
#include "tests/services/replay_checks.h"
#include "tests/services/test_support.h"
#include "tests/support/known_feasible_start.h"

namespace spingrasp::services::testing {
namespace {

using std::chrono::seconds;
namespace known = spingrasp::testing;
constexpr char kTable[] = "user-paths";

std::string Join(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += "\n  " + l;
  return s;
}

std::string Number(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

struct Shared {
  std::string dir, db;
  int domain = 0;
  ScenarioFacts facts;
  std::unique_ptr<Process> daemon;
};
Shared* shared = nullptr;

class PlanEndToEndTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    shared = new Shared;
    shared->domain = static_cast<int>(TestDomain());
    shared->dir = TempDir("plan-e2e");
    shared->db = shared->dir + "/tables.db";
    shared->facts = ReadReferenceFacts(SourceDir() + "/scenarios/reference");
    const Scenario scenario = LoadScenario(SourceDir() + "/scenarios/reference/scenario.yaml");
    const TestPoint point{GraspTask::FromDegrees(known::kKnownFeasiblePhiDeg[0], known::kKnownFeasiblePhiDeg[1],
                                                 known::kKnownFeasiblePhiDeg[2], known::kKnownFeasibleSpinDegS),
                          {known::kKnownFeasibleStart}};
    const std::vector<TestEntry> entries = BuildTestTable(shared->db, kTable, scenario, {point}, false);
    ASSERT_EQ(entries.size(), 1u);
    ASSERT_TRUE(entries[0].real) << "the known feasible start no longer validates: see tests/support/known_feasible_start.h";
    shared->daemon = std::make_unique<Process>(
        std::vector<std::string>{Executable("spingrasp-daemon"), "--db", shared->db, "--domain",
                                 std::to_string(shared->domain)},
        shared->dir + "/daemon.out", shared->dir + "/daemon.err");
    ASSERT_TRUE(shared->daemon->WaitForStderr("ready", seconds(120))) << shared->daemon->Stderr();
  }
  static void TearDownTestSuite() {
    if (shared == nullptr) return;
    StopDaemonAndTidyUp(shared->daemon.get(), shared->dir, false);
    delete shared;
    shared = nullptr;
  }
  void SetUp() override {
    if (shared == nullptr || !shared->daemon) GTEST_FAIL() << "no daemon (see the suite's set-up)";
  }
};

// One plan at the entry's key (paper mode, the key at the grasp time), re-checked by the client, the
// manoeuvre written as a trajectory file and as its replay page, its joint-velocity profile as SVG.
TEST_F(PlanEndToEndTest, PlanWritesItsManoeuvreItsReplayAndItsProfile) {
  const std::string csv_path = shared->dir + "/plan.csv", svg_path = shared->dir + "/plan.svg";
  const std::string view_path = shared->dir + "/plan.html";
  Process plan({Executable("spingrasp-plan"), "--table", kTable, "--domain", std::to_string(shared->domain), "--db",
                shared->db, "--client-id", "user-paths", "--request-id", "plan-1", "--phi",
                Number(known::kKnownFeasiblePhiDeg[0]), Number(known::kKnownFeasiblePhiDeg[1]),
                Number(known::kKnownFeasiblePhiDeg[2]), "--spin", Number(known::kKnownFeasibleSpinDegS),
                "--key-at-grasp", "--budget", "30", "--deadline", "240", "--timeout", "300", "--recheck", "--csv",
                csv_path, "--svg", svg_path, "--view", view_path},
               shared->dir + "/plan.out", shared->dir + "/plan.err");
  const int code = plan.Wait(seconds(330));
  const std::string out = plan.Stdout();
  ASSERT_EQ(code, 0) << out << plan.Stderr() << "\ndaemon:\n" << shared->daemon->Stderr();
  EXPECT_NE(out.find("status: success"), std::string::npos) << out;
  EXPECT_NE(plan.Stderr().find("wrote "), std::string::npos) << plan.Stderr();
  // The sample count and the grasp time as the client printed them.
  const std::size_t at = out.find("trajectory: "), grasp_at = out.find("grasp time: ");
  ASSERT_NE(at, std::string::npos) << out;
  ASSERT_NE(grasp_at, std::string::npos) << out;
  const std::size_t printed_samples = std::stoul(out.substr(at + 12));
  const double grasp_time = std::stod(out.substr(grasp_at + 12));
  ASSERT_GT(printed_samples, 2u);

  // The whole manoeuvre as docs/trajectory-format.md says, with its three phases.
  const TrajectoryCheck check = CheckTrajectoryFile(csv_path, shared->facts, 100.0);
  EXPECT_TRUE(check.problems.empty()) << csv_path << ":" << Join(check.problems);
  for (int p = 0; p < 3; ++p) EXPECT_GT(check.phase_rows[p], 0) << "no row in phase " << p + 1;
  EXPECT_NEAR(check.duration, shared->facts.approach_s + shared->facts.tracking_s + shared->facts.stabilisation_s, 1e-9);
  // Its times from the start of the approach; where that is in the request's epoch, in a comment.
  const CsvFile csv = ReadCsv(csv_path);
  double offset = NAN;
  const std::string said = "plan user-paths/plan-1 (table user-paths): t = 0 is ";
  for (const std::string& c : csv.comments) {
    if (c.rfind(said, 0) == 0) offset = std::stod(c.substr(said.size()));
  }
  ASSERT_TRUE(std::isfinite(offset)) << "no '# " << said << "...' comment";
  EXPECT_NEAR(grasp_time - offset, shared->facts.approach_s + shared->facts.tracking_s, 1e-5);

  // The replay page at the grasp: the page's gripper meets the grasp frame.
  const std::size_t row = GraspRow(csv);
  const PageLoad load = LoadReplayPage(view_path, std::stod(csv.rows[row].at(0)), shared->dir);
  ASSERT_TRUE(load.problem.empty()) << load.problem;
  EXPECT_TRUE(PageAgreesWithRow(load.state, csv, row).empty()) << Join(PageAgreesWithRow(load.state, csv, row));
  EXPECT_LE((VecOf(load.state.at("tool").at("p")) - VecOf(load.state.at("grasp").at("p"))).Norm(),
            shared->facts.pose_position);

  const std::vector<std::string> problems =
      CheckJointProfileSvg(ReadFile(svg_path), printed_samples, {"approach", "tracking", "stabilisation"});
  EXPECT_TRUE(problems.empty()) << svg_path << ":" << Join(problems);
  std::cout << "[ plan     ] " << csv.rows.size() << " samples, grasp at " << grasp_time << " s after the epoch\n";
}

// The evaluation in-process, two trials at the entry's key: the trial CSV's rows and the three
// pictures agree on the trials and their successes; the first success's replay shows its grasp.
TEST_F(PlanEndToEndTest, EvaluatePlotsWhatItsTrialsFileHolds) {
  const std::string plots = shared->dir + "/plots", trials_path = shared->dir + "/trials.csv";
  const std::string phi1 = Number(known::kKnownFeasiblePhiDeg[0]), phi2 = Number(known::kKnownFeasiblePhiDeg[1]);
  const std::string phi3 = Number(known::kKnownFeasiblePhiDeg[2]), spin = Number(known::kKnownFeasibleSpinDegS);
  Process evaluate({Executable("spingrasp-evaluate"), "--db", shared->db, "--table", kTable, "--trials", "2", "--seed",
                    "3", "--mode", "paper", "--rule", "best-margin", "--budget", "30", "--phi1", phi1, phi1, "--phi2",
                    phi2, phi2, "--phi3", phi3, phi3, "--spin", spin, spin, "--csv", trials_path, "--plots", plots,
                    "--view", shared->dir + "/evaluate.html"},
                   shared->dir + "/evaluate.out", shared->dir + "/evaluate.err");
  const int code = evaluate.Wait(seconds(300));
  ASSERT_EQ(code, 0) << evaluate.Stdout() << evaluate.Stderr();
  const CsvFile trials = ReadCsv(trials_path);
  ASSERT_EQ(trials.rows.size(), 2u);
  int successes = 0;
  for (const std::vector<std::string>& row : trials.rows) {
    EXPECT_EQ(row.at(static_cast<std::size_t>(trials.Column("mode"))), "paper");
    const std::string success = row.at(static_cast<std::size_t>(trials.Column("success")));
    EXPECT_TRUE(success == "0" || success == "1") << success;
    successes += success == "1" ? 1 : 0;
  }
  const std::vector<double> key_distance = trials.Numbers("key_distance");
  for (double d : key_distance) EXPECT_NEAR(d, 0.0, 1e-6);
  // At the entry's own key the warm start is the validated entry itself.
  EXPECT_EQ(successes, 2) << evaluate.Stdout();
  for (const char* picture : {"planning_time_histogram.svg", "success_by_region.svg", "success_by_spin.svg"}) {
    EXPECT_NE(evaluate.Stderr().find(plots + "/" + picture), std::string::npos) << evaluate.Stderr();
  }
  const std::vector<std::string> problems = CheckEvaluationPictures(plots, 2, successes);
  EXPECT_TRUE(problems.empty()) << Join(problems);
  // The replay of the first success (in-process: the planner's own trajectory), at its grasp.
  EXPECT_NE(evaluate.Stderr().find("wrote the replay of paper trial 0 to " + shared->dir + "/evaluate.html"),
            std::string::npos) << evaluate.Stderr();
  const PageLoad page = LoadReplayPage(shared->dir + "/evaluate.html",
                                       shared->facts.approach_s + shared->facts.tracking_s, shared->dir);
  ASSERT_TRUE(page.problem.empty()) << page.problem;
  EXPECT_TRUE(PageShowed(page.state).empty()) << Join(PageShowed(page.state));
  EXPECT_LE((VecOf(page.state.at("tool").at("p")) - VecOf(page.state.at("grasp").at("p"))).Norm(),
            shared->facts.pose_position);
  std::cout << "[ evaluate ] " << successes << " of 2 trials succeeded\n";
}

}  // namespace
}  // namespace spingrasp::services::testing
