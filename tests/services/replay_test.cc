// `spingrasp view` end to end, as a user runs it: the real executables make a trajectory file of the
// known feasible start (`spingrasp solve`, tests/support/known_feasible_start.h) and its replay page;
// Debian's chromium, headless with software WebGL, loads the page at the grasp and at the pre-grasp
// (replay_checks.h). The page's tool frame comes from its own forward kinematics in three.js, so
// it meets the grasp frame at the grasp within the scenario's tolerance only if the page's kinematic
// chain, its quaternion conventions and its composition of frames are right; and it must be the file's
// tool frame (the planner's forward kinematics). Bad input ends in exit code 2 with a message that
// names the problem, and no page.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "tests/services/replay_checks.h"
#include "tests/support/known_feasible_start.h"

namespace spingrasp::services::testing {
namespace {

namespace known = spingrasp::testing;

std::string Number(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

std::string Join(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += "\n  " + l;
  return s;
}

struct Shared {
  std::string dir, trajectory, page;
  ScenarioFacts facts;
  CsvFile csv;
};
Shared* shared = nullptr;

class ReplayTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    shared = new Shared;
    std::string pattern = (std::filesystem::temp_directory_path() / "spingrasp-replay-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    shared->dir = pattern;
    shared->trajectory = shared->dir + "/trajectory.csv";
    shared->page = shared->dir + "/replay.html";
    shared->facts = ReadReferenceFacts(SourcePath("scenarios/reference"));
    const CommandResult solved =
        RunCommand({"spingrasp", "solve", "--phi", Number(known::kKnownFeasiblePhiDeg[0]),
                    Number(known::kKnownFeasiblePhiDeg[1]), Number(known::kKnownFeasiblePhiDeg[2]), "--spin",
                    Number(known::kKnownFeasibleSpinDegS), "--start", std::to_string(known::kKnownFeasibleStart),
                    "--out", shared->trajectory});
    ASSERT_EQ(solved.code, 0) << solved.err;
    const CommandResult viewed = RunCommand({"spingrasp", "view", shared->trajectory, "--out", shared->page});
    ASSERT_EQ(viewed.code, 0) << viewed.err;
    shared->csv = ReadCsv(shared->trajectory);
  }
  static void TearDownTestSuite() {
    if (shared && ::testing::UnitTest::GetInstance()->Failed()) std::cout << "[ kept     ] " << shared->dir << "\n";
    if (shared && !::testing::UnitTest::GetInstance()->Failed()) std::filesystem::remove_all(shared->dir);
    delete shared;
    shared = nullptr;
  }
  void SetUp() override {
    if (shared == nullptr || shared->csv.rows.empty()) GTEST_FAIL() << "no trajectory or page (see the suite's set-up)";
  }
  double RowTime(std::size_t row) const { return std::stod(shared->csv.rows[row].at(0)); }
};

TEST_F(ReplayTest, ThePageIsOneFileThatNeedsNoNetwork) {
  const std::string html = Slurp(shared->page);
  ASSERT_FALSE(html.empty());
  // Everything inline: no element or style that a browser would load from elsewhere (three.js names
  // XML namespaces by their http:// URIs and has loaders this page never calls).
  for (const char* outside : {"<script src", " src=", "<link", "<img", "<iframe", "url(", "@import"}) {
    EXPECT_EQ(html.find(outside), std::string::npos) << "the page refers outside itself: " << outside;
  }
  EXPECT_NE(html.find("REVISION"), std::string::npos) << "three.js is not inlined";
}

// At the grasp instant the page's tool frame and grasp frame coincide within the scenario's tolerance.
TEST_F(ReplayTest, AtTheGraspThePagesToolFrameMeetsTheGraspFrame) {
  const std::size_t row = GraspRow(shared->csv);
  EXPECT_NEAR(RowTime(row), shared->facts.approach_s + shared->facts.tracking_s, 1e-9) << "the grasp row's time";
  const PageLoad load = LoadReplayPage(shared->page, RowTime(row), shared->dir);
  ASSERT_TRUE(load.problem.empty()) << load.problem;
  const nlohmann::json& s = load.state;
  EXPECT_TRUE(PageAgreesWithRow(s, shared->csv, row).empty()) << Join(PageAgreesWithRow(s, shared->csv, row));
  EXPECT_EQ(s.at("phase_name"), "tracking");
  EXPECT_DOUBLE_EQ(s.at("t_grasp").get<double>(), RowTime(row));
  EXPECT_DOUBLE_EQ(s.at("tolerance").at("position").get<double>(), shared->facts.pose_position);
  const Vec tool = VecOf(s.at("tool").at("p")), grasp = VecOf(s.at("grasp").at("p"));
  EXPECT_LE((tool - grasp).Norm(), shared->facts.pose_position) << "the gripper misses the grasp frame on the page";
  // The closing axis along the ring's tangent, either way round.
  const Vec x_tool = VecOf(s.at("tool").at("x")), x_grasp = VecOf(s.at("grasp").at("x"));
  EXPECT_LE(std::min(AngleDeg(x_tool, x_grasp), AngleDeg(x_tool, x_grasp * -1.0)), shared->facts.pose_orientation_deg);
  // The base's rotation so far is the largest so far, and the angle of the row's base quaternion
  // from the first row's.
  const int qw = shared->csv.Column("base_qw");
  double dot = 0;
  for (int k = 0; k < 4; ++k) {
    dot += std::stod(shared->csv.rows[0].at(static_cast<std::size_t>(qw + k))) *
           std::stod(shared->csv.rows[row].at(static_cast<std::size_t>(qw + k)));
  }
  const double turn_deg = 2.0 * std::acos(std::min(1.0, std::abs(dot))) * 180.0 / M_PI;
  EXPECT_NEAR(s.at("base_turn_deg").get<double>(), turn_deg, 1e-5);
  EXPECT_GE(s.at("max_base_turn_deg").get<double>(), s.at("base_turn_deg").get<double>());
}

// At the pre-grasp (the approach's end) the tool stands d_pre before the grasp frame along its approach
// axis: a second pose of the page's chain, away from the first.
TEST_F(ReplayTest, AtThePreGraspThePagesToolStandsOffAlongItsApproachAxis) {
  std::size_t row = 0;
  while (row + 1 < shared->csv.rows.size() && shared->csv.rows[row + 1].at(1) == "1") ++row;
  EXPECT_NEAR(RowTime(row), shared->facts.approach_s, 1e-9);
  const PageLoad load = LoadReplayPage(shared->page, RowTime(row), shared->dir);
  ASSERT_TRUE(load.problem.empty()) << load.problem;
  const nlohmann::json& s = load.state;
  EXPECT_TRUE(PageAgreesWithRow(s, shared->csv, row).empty()) << Join(PageAgreesWithRow(s, shared->csv, row));
  EXPECT_EQ(s.at("phase_name"), "approach");
  const Vec tool = VecOf(s.at("tool").at("p")), z_tool = VecOf(s.at("tool").at("z")), grasp = VecOf(s.at("grasp").at("p"));
  EXPECT_LE((tool + z_tool * shared->facts.d_pre - grasp).Norm(), shared->facts.pose_position);
}

struct BadInput {
  std::string what;
  std::string content;   // the file given to `spingrasp view`
  std::string message;   // a part of the error it must print
};

// The trajectory file with line `line` (counted from 1, comments included) edited by `edit`.
std::string Edited(const std::string& text, int line, const std::function<std::string(std::string)>& edit) {
  std::istringstream in(text);
  std::ostringstream out;
  int n = 0;
  for (std::string l; std::getline(in, l);) {
    ++n;
    const std::string kept = n == line ? edit(l) : l;
    if (!kept.empty()) out << kept << "\n";
  }
  return out.str();
}

std::string ReplacedField(const std::string& line, int field, const std::string& value) {
  std::vector<std::string> fields = SplitCsvLine(line);
  fields.at(static_cast<std::size_t>(field)) = value;
  std::string out;
  for (std::size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + fields[i];
  return out;
}

TEST_F(ReplayTest, BadInputIsRefusedWithAMessageNamingItAndNoPage) {
  const std::string good = Slurp(shared->trajectory);
  const CsvFile& csv = shared->csv;
  const int header_line = static_cast<int>(csv.comments.size()) + 1, row_line = header_line + 101;
  const std::string at_row = shared->dir + "/bad.csv:" + std::to_string(row_line) + ": ";
  const std::vector<BadInput> cases = {
      {"empty file", "", "no header"},
      {"a joint angle that is not a number",
       Edited(good, row_line, [&](const std::string& l) { return ReplacedField(l, csv.Column("theta3"), "abc"); }),
       at_row + "column theta3 is 'abc', not a finite number"},
      {"a missing column",
       Edited(good, header_line, [&](const std::string& l) { return ReplacedField(l, csv.Column("least_pair"), "pair"); }),
       "no column 'least_pair'"},
      {"a row cut short", Edited(good, row_line, [](const std::string& l) { return l.substr(0, l.rfind(',')); }),
       at_row},
      {"a joint angle that does not give the row's tool frame",
       Edited(good, row_line, [&](const std::string& l) { return ReplacedField(l, csv.Column("theta2"), "0.3"); }),
       at_row + "the tool frame"},
      {"time going back",
       Edited(good, row_line, [&](const std::string& l) { return ReplacedField(l, csv.Column("t"), "0"); }),
       at_row + "time 0 does not increase"},
      {"an unknown pair",
       Edited(good, row_line, [&](const std::string& l) { return ReplacedField(l, csv.Column("least_pair"), "a-b"); }),
       at_row + "column least_pair: 'a-b' is not two collision bodies"},
      {"a file of another scenario",
       Edited(good, 2, [](const std::string&) { return "# scenario: reference (0123)"; }),
       "written for scenario 'reference (0123)'"},
      {"no rows", good.substr(0, good.find('\n', good.find("\nt,") + 1) + 1), "no samples"},
  };
  for (const BadInput& c : cases) {
    const std::string in = shared->dir + "/bad.csv", out = shared->dir + "/bad.html";
    std::ofstream(in) << c.content;
    const CommandResult r = RunCommand({"spingrasp", "view", in, "--out", out});
    EXPECT_EQ(r.code, 2) << c.what << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.what << ": expected '" << c.message << "' in: " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.what << ": a page was written";
  }
  // three.js missing where the page needs it: the path named.
  const std::string missing = shared->dir + "/no-such/three.min.js";
  setenv("SPINGRASP_THREE_JS", missing.c_str(), 1);
  const CommandResult r = RunCommand({"spingrasp", "view", shared->trajectory, "--out", shared->dir + "/bad.html"});
  unsetenv("SPINGRASP_THREE_JS");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("three.js not found at '" + missing + "'"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(shared->dir + "/bad.html"));
}

}  // namespace
}  // namespace spingrasp::services::testing
