// The coordinator/worker agreement: solver options survive JSON, unknown fields are refused, and
// status codes map one to one onto the planner's names.
#include "coordinator/task_codec.h"

#include <gtest/gtest.h>

#include <cmath>

namespace spingrasp::coordinator {
namespace {

TEST(TaskCodecTest, SolverOptionsRoundTripThroughJson) {
  SolverOptions o = SolverOptions::TableGeneration();
  o.max_iterations = 17;
  o.tolerance = 3e-7;
  o.mu_strategy = "monotone";
  const SolverOptions back = SolverOptionsFromJson(nlohmann::json::parse(SolverOptionsToJson(o).dump()));
  EXPECT_EQ(back.max_iterations, 17);
  EXPECT_EQ(back.tolerance, 3e-7);
  EXPECT_EQ(back.mu_strategy, "monotone");
  EXPECT_EQ(back.constraint_tolerance, o.constraint_tolerance);
  EXPECT_EQ(back.acceptable_tolerance, o.acceptable_tolerance);
  EXPECT_EQ(back.acceptable_iterations, o.acceptable_iterations);
  EXPECT_EQ(back.max_cpu_time_s, o.max_cpu_time_s);
  EXPECT_EQ(back.lbfgs_memory, o.lbfgs_memory);
}

TEST(TaskCodecTest, SolverOptionsFromJsonRefusesUnknownMissingAndInvalidFields) {
  nlohmann::json j = SolverOptionsToJson(SolverOptions::TableGeneration());
  nlohmann::json unknown = j;
  unknown["warp"] = 9;
  EXPECT_THROW(SolverOptionsFromJson(unknown), std::invalid_argument);
  nlohmann::json missing = j;
  missing.erase("max_iterations");
  EXPECT_THROW(SolverOptionsFromJson(missing), std::invalid_argument);
  nlohmann::json wrong_type = j;
  wrong_type["max_iterations"] = "many";
  EXPECT_THROW(SolverOptionsFromJson(wrong_type), std::invalid_argument);
  nlohmann::json preset = j;
  preset["preset"] = "online";
  EXPECT_THROW(SolverOptionsFromJson(preset), std::invalid_argument);
  try {
    nlohmann::json bad = j;
    bad["max_iterations"] = 1.5;
    SolverOptionsFromJson(bad);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("solver_options.max_iterations"), std::string::npos) << e.what();
  }
}

TEST(TaskCodecTest, StatusCodesMapOneToOneOntoNames) {
  for (SolveStatus s : {SolveStatus::kSolved, SolveStatus::kAcceptable, SolveStatus::kInfeasible,
                        SolveStatus::kIterationLimit, SolveStatus::kTimeLimit, SolveStatus::kEvaluationError,
                        SolveStatus::kSolverError}) {
    EXPECT_EQ(ApproachStatusName(StatusCode(s)), std::optional<std::string>(ToString(s)));
    EXPECT_EQ(StabilisationStatusCode(ToString(s)), StatusCode(s));
  }
  EXPECT_EQ(StabilisationStatusCode("not_planned"), kNotPlannedCode);
  EXPECT_EQ(StabilisationStatusName(kNotPlannedCode), std::optional<std::string>("not_planned"));
  EXPECT_EQ(ApproachStatusName(kNotPlannedCode), std::nullopt);
  EXPECT_EQ(ApproachStatusName(99), std::nullopt);
  EXPECT_THROW(StabilisationStatusCode("converged-ish"), std::invalid_argument);
}

TEST(TaskCodecTest, FillStartOutcomeCarriesEveryFieldAndMarksAnUnavailableViolation) {
  StartOutcome s;
  s.start_index = 4;
  s.seed = 0xfedcba9876543210ULL;
  s.approach_status = SolveStatus::kInfeasible;
  s.gamma_energy = 1.5;
  s.gamma_margin = 0.25;
  s.p1 = Eigen::VectorXd::LinSpaced(14, -1.0, 1.0);
  s.iterations_approach = 12;
  s.time_s = 0.75;
  s.worst_violation = INFINITY;
  dds::Owned<spingrasp_msg_TaskResult> result;
  spingrasp_msg_StartOutcome* out = dds::ResizeSequence(result->starts, 1, "starts");
  FillStartOutcome(s, out);
  EXPECT_EQ(out->start_index, 4);
  EXPECT_EQ(out->seed, s.seed);
  EXPECT_EQ(out->approach_status, StatusCode(SolveStatus::kInfeasible));
  EXPECT_EQ(out->stabilisation_status, kNotPlannedCode);
  EXPECT_FALSE(out->feasible);
  EXPECT_EQ(out->gamma_energy, 1.5);
  EXPECT_EQ(out->gamma_margin, 0.25);
  ASSERT_EQ(out->p1._length, 14u);
  for (int i = 0; i < 14; ++i) EXPECT_EQ(out->p1._buffer[i], s.p1(i));
  EXPECT_EQ(out->p3._length, 0u);
  EXPECT_EQ(out->iterations_approach, 12);
  EXPECT_EQ(out->time_s, 0.75);
  EXPECT_EQ(out->worst_violation, kViolationUnavailable);
}

}  // namespace
}  // namespace spingrasp::coordinator
