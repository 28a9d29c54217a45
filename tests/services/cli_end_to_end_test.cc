// End-to-end tests of the local jobs (README "Local jobs: spingrasp"), as a user runs them: the real
// `spingrasp` executable in its own processes, from the source tree (its default scenario path), on
// the reference scenario's known feasible start (tests/support/known_feasible_start.h). The outputs are
// read here, apart from the code that writes them: the trajectory files against
// docs/trajectory-format.md (tests/services/output_readers.h) and the search JSON by its field names.
//
// `solve` of the known start writes a feasible manoeuvre's file; `search` over starts 0..2 in two
// processes finds that start with the same parameters bit for bit (the README's determinism: the same
// seed gives the same JSON apart from time_s); `simulate` of the search's parameters, composed as a
// user composes them, writes the same samples as `solve`; bad parameters fail with exit 2 naming them.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "tests/services/command_support.h"
#include "tests/services/output_readers.h"
#include "tests/support/known_feasible_start.h"

namespace spingrasp::services::testing {
namespace {

namespace known = spingrasp::testing;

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

std::vector<std::string> TaskArgs() {
  return {"--phi", Number(known::kKnownFeasiblePhiDeg[0]), Number(known::kKnownFeasiblePhiDeg[1]),
          Number(known::kKnownFeasiblePhiDeg[2]), "--spin", Number(known::kKnownFeasibleSpinDegS)};
}

// The data rows of a file (no comment lines), for comparing two files' samples.
std::vector<std::string> DataLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] != '#') lines.push_back(line);
  }
  return lines;
}

class CliEndToEndTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (std::filesystem::temp_directory_path() / "spingrasp-cli-e2e-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    facts_ = ReadReferenceFacts(SourcePath("scenarios/reference"));
    ASSERT_EQ(facts_.lower.size(), 7u);
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(dir_);
    else std::cout << "[ kept     ] " << dir_ << "\n";
  }
  std::string File(const std::string& name) const { return dir_ + "/" + name; }
  // A feasible manoeuvre's file with the stabilisation planned: the three phases, their documented
  // durations, and every format check.
  void ExpectFeasibleTrajectory(const std::string& path) {
    const TrajectoryCheck check = CheckTrajectoryFile(path, facts_, 100.0);
    EXPECT_TRUE(check.problems.empty()) << path << ":" << Join(check.problems);
    for (int p = 0; p < 3; ++p) EXPECT_GT(check.phase_rows[p], 0) << "no row in phase " << p + 1;
    EXPECT_NEAR(check.duration, facts_.approach_s + facts_.tracking_s + facts_.stabilisation_s, 1e-9);
    // 100 Hz over the whole manoeuvre (a phase's end may add its own sample).
    EXPECT_GE(check.rows, static_cast<std::size_t>(check.duration * 100.0));
    EXPECT_LE(check.rows, static_cast<std::size_t>(check.duration * 100.0) + 4);
  }

  std::string dir_;
  ScenarioFacts facts_;
};

TEST_F(CliEndToEndTest, SolveSearchAndSimulateAgreeAndWriteTheDocumentedFile) {
  // solve: the known feasible start, its trajectory file and its outcome as JSON on stdout.
  std::vector<std::string> solve = {"spingrasp", "solve"};
  for (const std::string& a : TaskArgs()) solve.push_back(a);
  for (const std::string& a : {std::string("--start"), std::to_string(known::kKnownFeasibleStart), std::string("--out"),
                               File("solve.csv")}) {
    solve.push_back(a);
  }
  const CommandResult solved = RunCommand(solve);
  ASSERT_EQ(solved.code, 0) << solved.out << solved.err;
  EXPECT_NE(solved.err.find("FEASIBLE"), std::string::npos) << solved.err;
  EXPECT_NE(solved.err.find("wrote "), std::string::npos) << solved.err;
  const nlohmann::json outcome = nlohmann::json::parse(solved.out);
  EXPECT_EQ(outcome.at("start_index").get<int>(), known::kKnownFeasibleStart);
  EXPECT_TRUE(outcome.at("feasible").get<bool>());
  ASSERT_FALSE(outcome.at("p3").empty()) << "the stabilisation of the known start is not planned";
  ExpectFeasibleTrajectory(File("solve.csv"));

  // search: starts 0..2 in two processes; every start reported, start 2 the same as solve's.
  std::vector<std::string> search = {"spingrasp", "search"};
  for (const std::string& a : TaskArgs()) search.push_back(a);
  for (const char* a : {"--starts", "3", "--jobs", "2", "--out"}) search.push_back(a);
  search.push_back(File("search.json"));
  const CommandResult searched = RunCommand(search);
  ASSERT_EQ(searched.code, 0) << searched.out << searched.err;
  EXPECT_NE(searched.err.find("summary: "), std::string::npos) << searched.err;
  EXPECT_NE(searched.err.find("[3/3]"), std::string::npos) << searched.err;
  std::ifstream json_file(File("search.json"));
  const nlohmann::json result = nlohmann::json::parse(json_file);
  const nlohmann::json& point = result.at("grid_point");
  EXPECT_DOUBLE_EQ(point.at("phi1_deg").get<double>(), known::kKnownFeasiblePhiDeg[0]);
  EXPECT_NEAR(point.at("phi2_deg").get<double>(), known::kKnownFeasiblePhiDeg[1], 1e-12);
  EXPECT_DOUBLE_EQ(point.at("phi3_deg").get<double>(), known::kKnownFeasiblePhiDeg[2]);
  EXPECT_DOUBLE_EQ(point.at("spin_deg_s").get<double>(), known::kKnownFeasibleSpinDegS);
  const nlohmann::json& starts = result.at("starts");
  ASSERT_EQ(starts.size(), 3u);
  std::set<int> indices;
  int feasible = 0;
  const nlohmann::json* known_start = nullptr;
  for (const nlohmann::json& s : starts) {
    indices.insert(s.at("start_index").get<int>());
    feasible += s.at("feasible").get<bool>() ? 1 : 0;
    if (s.at("start_index").get<int>() == known::kKnownFeasibleStart) known_start = &s;
    for (const char* field : {"approach_status", "stabilisation_status", "gamma_energy", "gamma_margin", "p1",
                              "iterations_approach", "time_s", "worst_violation", "validation"}) {
      EXPECT_TRUE(s.contains(field)) << "start " << s.at("start_index") << " lacks " << field;
    }
  }
  EXPECT_EQ(indices, (std::set<int>{0, 1, 2}));
  EXPECT_EQ(result.at("feasible_count").get<int>(), feasible);
  ASSERT_NE(known_start, nullptr);
  EXPECT_TRUE(known_start->at("feasible").get<bool>());
  // Bit for bit: nlohmann writes the shortest text that reads back as the same double.
  EXPECT_EQ(known_start->at("p1"), outcome.at("p1"));
  EXPECT_EQ(known_start->at("p3"), outcome.at("p3"));
  EXPECT_EQ(known_start->at("seed"), outcome.at("seed"));
  // The look-up's pick: a feasible start of least Gamma_margin.
  const int best = result.at("best_by_margin").get<int>();
  for (const nlohmann::json& s : starts) {
    if (s.at("start_index").get<int>() == best) {
      EXPECT_TRUE(s.at("feasible").get<bool>());
    }
  }
  for (const nlohmann::json& s : starts) {
    if (!s.at("feasible").get<bool>()) continue;
    for (const nlohmann::json& b : starts) {
      if (b.at("start_index").get<int>() == best) {
        EXPECT_LE(b.at("gamma_margin").get<double>(), s.at("gamma_margin").get<double>());
      }
    }
  }

  // simulate: the known start's parameters as the user composes them from the search JSON.
  const nlohmann::json params = {{"phi_deg", {point.at("phi1_deg"), point.at("phi2_deg"), point.at("phi3_deg")}},
                                 {"spin_deg_s", point.at("spin_deg_s")},
                                 {"p1", known_start->at("p1")},
                                 {"p3", known_start->at("p3")}};
  std::ofstream(File("params.json")) << params.dump(1);
  const CommandResult simulated =
      RunCommand({"spingrasp", "simulate", "--params", File("params.json"), "--out", File("simulate.csv")});
  ASSERT_EQ(simulated.code, 0) << simulated.out << simulated.err;
  EXPECT_NE(simulated.out.find("validation: "), std::string::npos) << simulated.out;
  EXPECT_EQ(simulated.out.find("  violation: "), std::string::npos) << simulated.out;
  ExpectFeasibleTrajectory(File("simulate.csv"));
  const std::vector<std::string> from_solve = DataLines(File("solve.csv")), from_simulate = DataLines(File("simulate.csv"));
  EXPECT_EQ(from_solve.size(), from_simulate.size());
  EXPECT_TRUE(from_solve == from_simulate) << "simulate of the search's parameters and solve of the same start "
                                              "wrote different samples";

  // A lower rate: the same manoeuvre, fewer rows, the same format.
  const CommandResult slow = RunCommand(
      {"spingrasp", "simulate", "--params", File("params.json"), "--rate", "20", "--out", File("simulate-20.csv")});
  ASSERT_EQ(slow.code, 0) << slow.out << slow.err;
  const TrajectoryCheck check = CheckTrajectoryFile(File("simulate-20.csv"), facts_, 20.0);
  EXPECT_TRUE(check.problems.empty()) << Join(check.problems);
  EXPECT_LE(check.rows, from_solve.size() / 4);
}

// Parameters a user gets wrong: exit 2, a message naming the file and what is wrong, no file written.
TEST_F(CliEndToEndTest, SimulateRefusesBadParametersNamingThem) {
  const std::string out = File("never.csv");
  std::ofstream(File("no-p1.json")) << R"({"phi_deg": [30, 0, 45], "spin_deg_s": 4, "p3": []})";
  CommandResult r = RunCommand({"spingrasp", "simulate", "--params", File("no-p1.json"), "--out", out});
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("no-p1.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("p1"), std::string::npos) << r.err;
  std::ofstream(File("short-p1.json")) << R"({"phi_deg": [30, 0, 45], "spin_deg_s": 4, "p1": [0.5], "p3": []})";
  r = RunCommand({"spingrasp", "simulate", "--params", File("short-p1.json"), "--out", out});
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("p1"), std::string::npos) << r.err;
  const std::size_t expected_at = r.err.find("expected ");
  ASSERT_NE(expected_at, std::string::npos) << r.err;
  const int p1_size = std::stoi(r.err.substr(expected_at + 9));  // as the simulation says it wants
  std::ofstream(File("not-json.json")) << "{phi_deg: 30";
  r = RunCommand({"spingrasp", "simulate", "--params", File("not-json.json"), "--out", out});
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("not valid JSON"), std::string::npos) << r.err;
  std::ofstream(File("misspelt.json")) << R"({"phi_deg": [30, 0, 45], "spin_deg_s": 4, "p1": [0], "mating_pt": [1, 2]})";
  r = RunCommand({"spingrasp", "simulate", "--params", File("misspelt.json"), "--out", out});
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("unknown key 'mating_pt'"), std::string::npos) << r.err;
  // Of the right size but far beyond any motion: the simulation overflows, nothing is written.
  nlohmann::json huge = {{"phi_deg", {30, 0, 45}}, {"spin_deg_s", 4}, {"p3", nlohmann::json::array()}};
  huge["p1"] = std::vector<double>(static_cast<std::size_t>(p1_size), 1e308);
  std::ofstream(File("huge-p1.json")) << huge.dump();
  r = RunCommand({"spingrasp", "simulate", "--params", File("huge-p1.json"), "--out", out});
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("non-finite"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// Phases each inside its bound but long together, at a high --rate: refused before anything is
// simulated (exit 2 naming the phases and the rate, no file), where it once took gigabytes; the
// same scenario at the validator's 100 Hz passes the check (and then needs its parameters).
TEST_F(CliEndToEndTest, PhasesAndRateAreBoundedTogether) {
  std::string yaml = Slurp(SourcePath("scenarios/reference/scenario.yaml"));
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"  approach: 10.0\n", "  approach: 1000.0\n"},
           {"  tracking: 2.5\n", "  tracking: 100.0\n"},
           {"  tracking_extension: 2.0\n", "  tracking_extension: 100.0\n"}}) {
    const std::size_t at = yaml.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    yaml.replace(at, from.size(), to);
  }
  std::ofstream(File("scenario.yaml")) << yaml;
  std::filesystem::copy_file(SourcePath("scenarios/reference/servicer.urdf"), File("servicer.urdf"));
  const std::string out = File("long.csv");
  CommandResult r = RunCommand({"spingrasp", "--scenario", File("scenario.yaml"), "simulate", "--params",
                                File("absent.json"), "--rate", "1000", "--out", out});
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  for (const char* named : {"phases.approach (1000 s)", "phases.tracking (100 s)", "1000 Hz", "--rate"}) {
    EXPECT_NE(r.err.find(named), std::string::npos) << named << ": " << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(out));
  r = RunCommand({"spingrasp", "--scenario", File("scenario.yaml"), "simulate", "--params", File("absent.json"),
                  "--out", out});
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("absent.json"), std::string::npos) << "not the parameters' error: " << r.err;
}

}  // namespace
}  // namespace spingrasp::services::testing
