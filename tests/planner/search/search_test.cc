// Global search: a few-start search of a reachable grid point finds a manoeuvre that the dense
// validator passes (re-checked here from its parameters, by the validator and by the independent
// route of planner/validation/independent_check.h), feasibility is the validator's verdict and
// not a solver status, a start is reproducible bit for bit, and an unreachable grasp point ends as a
// non-converged status, never as a success.
#include <gtest/gtest.h>

#include "planner/model/scenario.h"
#include "planner/search/global_search.h"
#include "planner/search/search_json.h"
#include "planner/validation/independent_check.h"
#include "tests/support/known_feasible_start.h"

namespace spingrasp {
namespace {

const Scenario& Reference() {
  static const Scenario s = LoadScenario(std::string(std::getenv("SPINGRASP_SOURCE_DIR")) + "/scenarios/reference/scenario.yaml");
  return s;
}

nlohmann::json WithoutTimes(const StartOutcome& s) {
  nlohmann::json j = ToJson(s);
  j.erase("time_s");  // wall time: the only field that is not deterministic
  return j;
}

TEST(GlobalSearchTest, FewStartSearchOfAReachablePointFindsAValidatedManoeuvre) {
  SearchOptions options;
  options.first_start = testing::kKnownFeasibleStart;  // and the two after it
  options.starts = 3;
  const GraspTask task = GraspTask::FromDegrees(30, 0, 45, 4);
  const SearchResult r = RunSearch(Reference(), task, options);
  ASSERT_EQ(r.starts.size(), 3u);
  EXPECT_GE(r.feasible_count, 1) << r.SummaryLine();
  ASSERT_GE(r.best_by_margin, 0);
  // Independent re-check of every start called feasible: re-simulate from its parameters.
  for (const StartOutcome& s : r.starts) {
    if (!s.feasible) continue;
    ManeuverParameters params;
    params.task = task;
    params.p1 = s.p1;
    params.p3 = s.p3;
    const ValidationReport report = ValidateTrajectory(Reference(), SimulateManeuver(Reference(), params));
    EXPECT_TRUE(report.feasible) << report.BriefReport();
    EXPECT_TRUE(report.stabilisation_checked && report.stabilisation_ok) << report.BriefReport();
    EXPECT_LE(report.grasp_position_error, Reference().tolerances.pose_position);
    EXPECT_DOUBLE_EQ(report.gamma_margin, s.gamma_margin);
    const IndependentReport independent = IndependentCheck(Reference(), params);
    EXPECT_TRUE(independent.feasible && independent.stabilisation_checked) << independent.BriefReport();
  }
  // Selections: first found is the lowest feasible index; best by margin has the least margin.
  for (const StartOutcome& s : r.starts)
    if (s.feasible) {
      EXPECT_LE(r.starts[r.first_found].start_index, s.start_index);
      EXPECT_LE(r.starts[r.best_by_margin].gamma_margin, s.gamma_margin);
    }
}

TEST(GlobalSearchTest, SameSeedGivesBitIdenticalOutcome) {
  SearchOptions options;
  const GraspTask task = GraspTask::FromDegrees(30, 0, 45, 4);
  const StartOutcome a = RunStart(Reference(), task, testing::kKnownFeasibleStart, options);
  const StartOutcome b = RunStart(Reference(), task, testing::kKnownFeasibleStart, options);
  EXPECT_TRUE(a.feasible) << a.solver_report << " / " << a.validation;
  EXPECT_EQ(WithoutTimes(a).dump(), WithoutTimes(b).dump());
  // And the seed really matters: another table seed gives another start.
  options.seed = 2;
  EXPECT_NE(StartSeed(1, task, 1), StartSeed(2, task, 1));
}

// Feasible means exactly "the dense validator passes the whole manoeuvre, stabilisation included",
// whatever the solvers' own statuses: on a converged start, RunStart's verdict is the validator's.
TEST(GlobalSearchTest, FeasibleIsWhatTheValidatorSaysNotTheSolversStatus) {
  const GraspTask task = GraspTask::FromDegrees(30, 0, 45, 4);
  const StartOutcome s = RunStart(Reference(), task, testing::kKnownFeasibleStart, SearchOptions());
  ASSERT_TRUE(Converged(s.approach_status)) << s.solver_report;
  ASSERT_TRUE(s.stabilisation_status.has_value()) << s.validation;
  ManeuverParameters params;
  params.task = task;
  params.p1 = s.p1;
  params.p3 = s.p3;
  const ValidationReport report = ValidateTrajectory(Reference(), SimulateManeuver(Reference(), params));
  EXPECT_TRUE(report.stabilisation_checked);
  EXPECT_EQ(s.feasible, report.feasible && report.stabilisation_checked)
      << "stabilisation " << ToString(*s.stabilisation_status) << "; " << report.BriefReport();

  // A stabilisation stopped at its iteration limit: made here (RunStart's one solver budget cannot
  // stop the stabilisation alone), from the start's grasp state, with the budget cut to fewer
  // iterations than its converged solve took, largest first, until one stops at the limit on a p3 the
  // validator passes. The case must occur (a feasible, not optimal p3 is what the limit leaves near
  // convergence), and both routes must call it feasible although the solver did not converge.
  ASSERT_GT(s.iterations_stabilisation, 2) << s.solver_report;
  const ManeuverTrajectory approach = SimulateManeuver(Reference(), [&] {
    ManeuverParameters p = params;
    p.p3.resize(0);
    return p;
  }());
  const StabilisationStart start =
      MakeStabilisationStart(Reference(), MakeTargetMotion(Reference(), task), approach.theta_grasp,
                             approach.theta_dot_grasp, approach.base_grasp, approach.theta_2plus);
  bool found = false;
  for (int limit = s.iterations_stabilisation - 1; limit >= 1 && !found; --limit) {
    SolverOptions solver = SearchOptions().solver;
    solver.max_iterations = limit;
    const StabilisationSolveResult stopped = SolveStabilisation(Reference(), start, SearchOptions().stabilisation, solver);
    if (stopped.solve.status != SolveStatus::kIterationLimit) continue;
    ManeuverParameters p = params;
    p.p3 = stopped.p3;
    const ValidationReport r = ValidateTrajectory(Reference(), SimulateManeuver(Reference(), p));
    if (!r.feasible) continue;
    found = true;
    EXPECT_TRUE(r.stabilisation_checked && r.stabilisation_ok) << r.BriefReport();
    const IndependentReport independent = IndependentCheck(Reference(), p);
    EXPECT_TRUE(independent.feasible && independent.stabilisation_ok) << "limit " << limit << ": " << independent.BriefReport();
  }
  EXPECT_TRUE(found) << "no iteration limit below " << s.iterations_stabilisation
                     << " left a feasible p3: the case this test is about did not occur";
}

// A stage 2 stopped at its iteration limit after it had evaluated a feasible point has that point
// validated (SearchOptions::use_best_feasible), and only then. Made from the known feasible start by
// cutting the budget below its stage 2's iterations (stage 1 still converging), largest first, until a
// stage 2 stops at the limit with a feasible point the validator passes: the case must occur, and
// both the validator and the independent route must pass the returned parameters.
TEST(GlobalSearchTest, AStageTwoStoppedAtItsLimitIsValidatedAtItsBestFeasiblePoint) {
  const GraspTask task = GraspTask::FromDegrees(30, 0, 45, 4);
  const StartOutcome converged = RunStart(Reference(), task, testing::kKnownFeasibleStart, SearchOptions());
  ASSERT_TRUE(converged.feasible && Converged(converged.approach_status)) << converged.solver_report;
  const int stage2 = converged.iterations_approach - converged.iterations_stage1;
  bool found = false;
  for (int limit = stage2 - 1; limit > converged.iterations_stage1 && !found; --limit) {
    SearchOptions options;
    options.solver.max_iterations = limit;
    const StartOutcome s = RunStart(Reference(), task, testing::kKnownFeasibleStart, options);
    if (s.approach_status != SolveStatus::kIterationLimit || !s.from_best_feasible || !s.feasible) continue;
    found = true;
    EXPECT_NE(s.solver_report.find("best feasible point"), std::string::npos) << s.solver_report;
    ManeuverParameters params;
    params.task = task;
    params.p1 = s.p1;
    params.p3 = s.p3;
    const ValidationReport report = ValidateTrajectory(Reference(), SimulateManeuver(Reference(), params));
    EXPECT_TRUE(report.feasible && report.stabilisation_checked) << report.BriefReport();
    const IndependentReport independent = IndependentCheck(Reference(), params);
    EXPECT_TRUE(independent.feasible && independent.stabilisation_checked) << independent.BriefReport();
    // Without it the same solve is not validated at all.
    options.use_best_feasible = false;
    const StartOutcome without = RunStart(Reference(), task, testing::kKnownFeasibleStart, options);
    EXPECT_EQ(without.approach_status, SolveStatus::kIterationLimit);
    EXPECT_FALSE(without.feasible);
    EXPECT_FALSE(without.from_best_feasible);
    EXPECT_TRUE(without.validation.empty()) << without.validation;
  }
  EXPECT_TRUE(found) << "no iteration limit below stage 2's " << stage2
                     << " left a feasible point: the case this test is about did not occur";
}

// stage2_max_iterations limits stage 2 alone: stage 1 runs as before.
TEST(GlobalSearchTest, StageTwoIterationLimitLeavesStageOneAlone) {
  const GraspTask task = GraspTask::FromDegrees(30, 0, 45, 4);
  const StartOutcome plain = RunStart(Reference(), task, testing::kKnownFeasibleStart, SearchOptions());
  ASSERT_GT(plain.iterations_approach - plain.iterations_stage1, 3) << plain.solver_report;
  SearchOptions options;
  options.stage2_max_iterations = 3;
  const StartOutcome capped = RunStart(Reference(), task, testing::kKnownFeasibleStart, options);
  EXPECT_EQ(capped.iterations_stage1, plain.iterations_stage1);
  EXPECT_EQ(capped.iterations_approach - capped.iterations_stage1, 3) << capped.solver_report;
  EXPECT_EQ(capped.approach_status, SolveStatus::kIterationLimit);
  options.stage2_max_iterations = -1;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("stage2_max_iterations"), std::string::npos) << why;
}

// A stage 1 stopped at its iteration limit hands its point to stage 2 only within the hand-off violation.
TEST(GlobalSearchTest, StageOneAtItsLimitHandsOverOnlyWhenFeasibleEnough) {
  SearchOptions options;
  options.use_best_feasible = false;  // the hand-off of a feasible point it evaluated: the test above
  options.solver.max_iterations = 2;  // both stages stop at their limit
  const GraspTask task = GraspTask::FromDegrees(30, 0, 45, 4);
  options.stage1_handoff_violation = 0.0;
  const StartOutcome kept = RunStart(Reference(), task, testing::kKnownFeasibleStart, options);
  EXPECT_EQ(kept.approach_status, SolveStatus::kIterationLimit);
  EXPECT_EQ(kept.iterations_approach, kept.iterations_stage1) << kept.solver_report;
  EXPECT_EQ(kept.solver_report.find("stage 2"), std::string::npos) << kept.solver_report;
  options.stage1_handoff_violation = 1e9;
  const StartOutcome handed = RunStart(Reference(), task, testing::kKnownFeasibleStart, options);
  EXPECT_GT(handed.iterations_approach, handed.iterations_stage1) << handed.solver_report;
  EXPECT_NE(handed.solver_report.find("stage 2"), std::string::npos) << handed.solver_report;
  options.stage1_handoff_violation = -1.0;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("stage1_handoff_violation"), std::string::npos) << why;
}

TEST(GlobalSearchTest, UnreachableGraspPointIsReportedNotFeasible) {
  Scenario far = Reference();
  far.target.p_O_com = Vector3d(6.0, 0.0, 0.0);  // 4 m beyond the arm's reach
  SearchOptions options;
  options.solver.max_iterations = 60;
  const StartOutcome s = RunStart(far, GraspTask::FromDegrees(30, 0, 45, 4), 0, options);
  EXPECT_FALSE(s.feasible);
  EXPECT_FALSE(Converged(s.approach_status)) << ToString(s.approach_status) << ": " << s.solver_report;
  EXPECT_GT(s.worst_violation, 1.0);  // the pre-grasp position is metres off
}

// The mating point reaches what the arm cannot reach from the Observation Point: with the Target
// 0.5 m farther the known feasible start fails from the origin; with the mating point free in a box
// around x = 0.5 m the relative geometry is the original one (zero momentum: the motion translates
// rigidly), and the search finds a manoeuvre the validator passes, the Servicer manoeuvre included.
// The reference with the Target 0.5 m farther and the mating point's box around x = 0.5 m.
Scenario FartherTarget() {
  Scenario far = Reference();
  far.target.p_O_com += Vector3d(0.5, 0.0, 0.0);
  far.servicer_maneuver.lower = Vector2d(0.45, -0.05);
  far.servicer_maneuver.upper = Vector2d(0.55, 0.05);
  // A short, brisk phase 0: held at theta_in for the reference's 200 s, the arm is in the spinning
  // panels' way at almost every key (docs/history/2026-12-17-*), which is not what these tests are about.
  far.servicer_maneuver.duration = 10.0;
  far.servicer_maneuver.max_speed = 0.2;
  return far;
}

TEST(GlobalSearchTest, AMatingPointReachesAGraspPointTheOriginCannot) {
  const Scenario far = FartherTarget();
  const GraspTask task = GraspTask::FromDegrees(30, 0, 45, 4);
  SearchOptions options;
  const StartOutcome fixed = RunStart(far, task, testing::kKnownFeasibleStart, options);
  EXPECT_FALSE(fixed.feasible) << fixed.validation;
  EXPECT_FALSE(fixed.mating_point.has_value());
  options.approach.free_mating_point = true;
  const StartOutcome moved = RunStart(far, task, testing::kKnownFeasibleStart, options);
  ASSERT_TRUE(moved.mating_point.has_value());
  EXPECT_TRUE(moved.feasible) << moved.solver_report << " / " << moved.validation;
  // Inside the box (the cost on |MP - OP|^2 pulls it to the box's near edge).
  EXPECT_GE((*moved.mating_point)(0), 0.45 - 1e-9);
  EXPECT_LE((*moved.mating_point)(0), 0.55 + 1e-9);
  ManeuverParameters params;
  params.task = task;
  params.p1 = moved.p1;
  params.p3 = moved.p3;
  params.mating_point = moved.mating_point;
  const ValidationReport report = ValidateTrajectory(far, SimulateManeuver(far, params));
  EXPECT_EQ(report.feasible, moved.feasible) << report.BriefReport();
  EXPECT_TRUE(report.servicer_maneuver_planned);
  EXPECT_TRUE(report.servicer_maneuver_ok) << report.BriefReport();
  EXPECT_GT(report.servicer_maneuver_delta_v, 0.0);
}

// The fallback (MatingPointMode::kFallback) on a first pass that must fail: the geometry of the test
// above, where the known feasible start cannot reach from the Observation Point and reaches with the
// mating point free. The second pass runs the same draw with the mating point free, stored one pass
// further (start_index draw + starts) with the draw's seed, and is exactly the kFree search's start;
// the search's best entry is that second-pass start. Where the first pass finds a start (the
// reference scenario), there is no second pass.
TEST(GlobalSearchTest, FallbackRunsTheMatingPointPassOnlyWhenTheObservationPointFindsNothing) {
  const Scenario far = FartherTarget();
  const GraspTask task = GraspTask::FromDegrees(30, 0, 45, 4);
  SearchOptions options;
  options.first_start = testing::kKnownFeasibleStart;
  options.starts = 1;
  SetMatingPointMode(MatingPointMode::kFallback, &options);
  ASSERT_EQ(MatingPointModeOf(options), MatingPointMode::kFallback);
  EXPECT_EQ(MaxStartsRun(options), 2);
  int second_passes = 0;
  SearchHooks hooks;
  hooks.on_second_pass = [&](const std::vector<StartOutcome>& first) {
    ++second_passes;
    ASSERT_EQ(first.size(), 1u);
    EXPECT_FALSE(first[0].feasible);
  };
  const SearchResult r = RunSearch(far, task, options, hooks);
  EXPECT_EQ(second_passes, 1);
  EXPECT_TRUE(r.second_pass);
  ASSERT_EQ(r.starts.size(), 2u);
  EXPECT_EQ(r.starts[0].start_index, testing::kKnownFeasibleStart);
  EXPECT_FALSE(r.starts[0].mating_point.has_value());
  EXPECT_FALSE(r.starts[0].feasible) << r.starts[0].validation;
  const StartOutcome& second = r.starts[1];
  EXPECT_EQ(second.start_index, testing::kKnownFeasibleStart + 1);
  EXPECT_EQ(second.seed, StartSeed(options.seed, task, testing::kKnownFeasibleStart));
  ASSERT_TRUE(second.mating_point.has_value());
  EXPECT_TRUE(second.feasible) << second.solver_report << " / " << second.validation;
  EXPECT_EQ(r.best_by_margin, 1);
  EXPECT_EQ(r.first_found, 1);
  SearchOptions free_options;
  free_options.approach.free_mating_point = true;
  nlohmann::json free_start = WithoutTimes(RunStart(far, task, testing::kKnownFeasibleStart, free_options));
  free_start["start_index"] = second.start_index;
  EXPECT_EQ(WithoutTimes(second).dump(), free_start.dump());
  EXPECT_EQ(ToJson(r).at("second_pass"), true);

  // Found from the Observation Point: one pass.
  second_passes = 0;
  const SearchResult found = RunSearch(Reference(), task, options, hooks);
  EXPECT_EQ(second_passes, 0);
  EXPECT_FALSE(found.second_pass);
  ASSERT_EQ(found.starts.size(), 1u);
  EXPECT_TRUE(found.starts[0].feasible) << found.starts[0].validation;
  EXPECT_FALSE(found.starts[0].mating_point.has_value());

  // Stopped before the first start: nothing run, no second pass.
  hooks.stop = [] { return true; };
  const SearchResult stopped = RunSearch(far, task, options, hooks);
  EXPECT_TRUE(stopped.stopped);
  EXPECT_TRUE(stopped.starts.empty());
  EXPECT_FALSE(stopped.second_pass);
}

TEST(GlobalSearchTest, MatingPointModesHaveOneSpellingAndTheFallbackFixesItsFirstPass) {
  for (MatingPointMode m : {MatingPointMode::kOff, MatingPointMode::kFree, MatingPointMode::kFallback}) {
    EXPECT_EQ(MatingPointModeFromString(ToString(m)), m);
    SearchOptions options;
    SetMatingPointMode(m, &options);
    EXPECT_EQ(MatingPointModeOf(options), m);
    EXPECT_TRUE(options.IsValid(nullptr));
    EXPECT_EQ(MaxStartsRun(options), m == MatingPointMode::kFallback ? 2 * options.starts : options.starts);
  }
  EXPECT_FALSE(MatingPointModeFromString("on").has_value());
  EXPECT_FALSE(MatingPointModeFromString("").has_value());
  SearchOptions both;
  both.approach.free_mating_point = true;
  both.mating_point_fallback = true;
  std::string why;
  EXPECT_FALSE(both.IsValid(&why));
  EXPECT_NE(why.find("mating_point_fallback"), std::string::npos) << why;
  SearchOptions options;
  options.starts = 5;
  options.start_index_offset = 2;
  SetMatingPointMode(MatingPointMode::kFallback, &options);
  const SearchOptions second = SecondPassOptions(options);
  EXPECT_TRUE(second.approach.free_mating_point);
  EXPECT_FALSE(second.mating_point_fallback);
  EXPECT_EQ(second.start_index_offset, 7);
  EXPECT_EQ(second.first_start, options.first_start);
}

TEST(GlobalSearchTest, JsonRoundTripAndBadFields) {
  SearchOptions options;
  options.solver.max_iterations = 3;
  const StartOutcome s = RunStart(Reference(), GraspTask::FromDegrees(60, 0, 90, -4), 4, options);
  const StartOutcome back = StartOutcomeFromJson(ToJson(s));
  EXPECT_EQ(ToJson(back).dump(), ToJson(s).dump());
  nlohmann::json bad = ToJson(s);
  bad.erase("p1");
  EXPECT_THROW(StartOutcomeFromJson(bad), std::invalid_argument);
  // Integers must be integers in range, not cast (a float of 8.9e48 was undefined behaviour, found by
  // fuzzing); a value that fits still reads.
  for (const nlohmann::json& v : {nlohmann::json(8.9e48), nlohmann::json(2.5), nlohmann::json(std::int64_t{1} << 40),
                                  nlohmann::json(-(std::int64_t{1} << 40)), nlohmann::json(std::uint64_t{1} << 63)}) {
    nlohmann::json wrong = ToJson(s);
    wrong["start_index"] = v;
    try {
      StartOutcomeFromJson(wrong);
      ADD_FAILURE() << "start_index " << v.dump() << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'start_index'"), std::string::npos) << e.what();
    }
  }
  nlohmann::json negative_seed = ToJson(s);
  negative_seed["seed"] = -1;
  EXPECT_THROW(StartOutcomeFromJson(negative_seed), std::invalid_argument);
  nlohmann::json fits = ToJson(s);
  fits["start_index"] = 7;
  EXPECT_EQ(StartOutcomeFromJson(fits).start_index, 7);
  nlohmann::json params = {{"phi_deg", {30, 0}}, {"spin_deg_s", 4}, {"p1", {1.0}}};
  try {
    ManeuverParametersFromJson(params, "params.json");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("params.json: phi_deg must have 3 values"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace spingrasp
