// The coordinator/worker agreement (protocol/): solver options and the table's mating-point mode
// survive JSON (absent = off and true = free, as tables built before the fallback stored them; the
// fallback "fallback"), unknown fields are refused, status
// codes map one to one onto the planner's names, an assignment decodes as the coordinator encoded
// it (its deadline a field of its own, bad ones refused by name), and a start outcome comes out of
// the coordinator's decoding as the worker encoded it, with or
// without a mating point, as the table's mode (and in a fallback table, the start's pass) says.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iterator>
#include <set>
#include <utility>

#include "planner/search/search_json.h"
#include "proto/validate.h"
#include "protocol/assignment_codec.h"
#include "protocol/build_version.h"
#include "protocol/result_codec.h"
#include "protocol/solver_options.h"
#include "protocol/status_codes.h"
#include "storage/types.h"

namespace spingrasp::protocol {
namespace {

// A task of a table run with `options`, as a coordinator would send it.
TaskSpec AnyTask(const TableOptions& options = TableOptions(), double attempt_timeout_s = 42.0) {
  TaskSpec task;
  task.worker_id = "host-1234";
  task.table_id = 7;
  task.task_id = 12;
  task.attempt = 2;
  task.phi1_deg = 30.0;
  task.phi2_deg = -15.0;
  task.phi3_deg = 45.0;
  task.spin_deg_s = -4.0;
  task.n_starts = 3;
  task.seed = 9;
  task.scenario_hash = std::string(64, 'a');
  task.lease_deadline_unix_s = 1.5e9;
  task.options = options;
  task.attempt_timeout_s = attempt_timeout_s;
  return task;
}

// What a worker decodes from the assignment of a table whose stored options are `json`.
TaskBudget Sent(const nlohmann::json& json, double attempt_timeout_s) {
  return DecodeBudget(*EncodeAssignment(AnyTask(TableOptionsFromJson(json), attempt_timeout_s)));
}

TEST(TableCodecTest, SolverOptionsRoundTripThroughJson) {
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

TEST(TableCodecTest, SolverOptionsFromJsonRefusesUnknownMissingAndInvalidFields) {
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

TEST(TableCodecTest, TableOptionsRoundTripWithEveryMatingPointMode) {
  TableOptions on;
  on.solver.max_iterations = 23;
  on.mating_point = MatingPointMode::kFree;
  const nlohmann::json on_json = nlohmann::json::parse(TableOptionsToJson(on).dump());
  EXPECT_EQ(on_json.at("free_mating_point"), true);
  const TableOptions on_back = TableOptionsFromJson(on_json);
  EXPECT_EQ(on_back.mating_point, MatingPointMode::kFree);
  EXPECT_EQ(on_back.solver.max_iterations, 23);

  // Off: the JSON is the solver's alone, byte for byte what a table built before the field stored,
  // so such a table resumes with the same arguments (ResumeTable compares the JSON).
  TableOptions off = on;
  off.mating_point = MatingPointMode::kOff;
  const nlohmann::json off_json = TableOptionsToJson(off);
  EXPECT_FALSE(off_json.contains("free_mating_point"));
  EXPECT_EQ(off_json.dump(), SolverOptionsToJson(off.solver).dump());
  const TableOptions off_back = TableOptionsFromJson(off_json);
  EXPECT_EQ(off_back.mating_point, MatingPointMode::kOff);
  EXPECT_EQ(off_back.solver.max_iterations, 23);

  TableOptions fallback = on;
  fallback.mating_point = MatingPointMode::kFallback;
  const nlohmann::json fallback_json = nlohmann::json::parse(TableOptionsToJson(fallback).dump());
  EXPECT_EQ(fallback_json.at("free_mating_point"), "fallback");
  EXPECT_EQ(TableOptionsFromJson(fallback_json).mating_point, MatingPointMode::kFallback);
  EXPECT_EQ(TableOptionsFromJson(fallback_json).solver.max_iterations, 23);

  nlohmann::json explicit_false = off_json;
  explicit_false["free_mating_point"] = false;
  EXPECT_EQ(TableOptionsFromJson(explicit_false).mating_point, MatingPointMode::kOff);

  for (const nlohmann::json& bad : {nlohmann::json(1), nlohmann::json("free"), nlohmann::json("Fallback"),
                                    nlohmann::json(nullptr), nlohmann::json::array()}) {
    nlohmann::json wrong = off_json;
    wrong["free_mating_point"] = bad;
    try {
      TableOptionsFromJson(wrong);
      ADD_FAILURE() << "free_mating_point " << bad.dump() << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("solver_options.free_mating_point: must be true, false or \"fallback\""),
                std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find(bad.dump()), std::string::npos) << e.what();
    }
  }
  nlohmann::json unknown = on_json;
  unknown["free_mating_points"] = true;
  EXPECT_THROW(TableOptionsFromJson(unknown), std::invalid_argument);
  // The solver-only decoder keeps refusing what it does not know.
  EXPECT_THROW(SolverOptionsFromJson(on_json), std::invalid_argument);
}

// Tables stored by builds before the fallback (their solver_options text as those builds wrote it:
// the field absent, or true) read as off and free and are written back byte-identical, which is what
// ResumeTable compares: they resume with the same arguments, and search as before.
TEST(TableCodecTest, TablesStoredBeforeTheFallbackReadAndResumeIdentically) {
  const std::string solver = SolverOptionsToJson(SolverOptions::TableGeneration()).dump();
  const std::string before_off = solver;
  const std::string before_free = solver.substr(0, solver.size() - 1) + R"(,"free_mating_point":true})";
  const nlohmann::json off_json = nlohmann::json::parse(before_off);
  const nlohmann::json free_json = nlohmann::json::parse(before_free);
  EXPECT_EQ(TableOptionsFromJson(off_json).mating_point, MatingPointMode::kOff);
  EXPECT_EQ(TableOptionsFromJson(free_json).mating_point, MatingPointMode::kFree);
  EXPECT_EQ(TableOptionsToJson(TableOptionsFromJson(off_json)).dump(), off_json.dump());
  EXPECT_EQ(TableOptionsToJson(TableOptionsFromJson(free_json)).dump(), free_json.dump());
  EXPECT_EQ(TableOptionsToJson(TableOptionsFromJson(off_json)), off_json);
  EXPECT_EQ(TableOptionsToJson(TableOptionsFromJson(free_json)), free_json);
  const SearchOptions off_search = MakeSearchOptions(4, 1, TableOptionsFromJson(off_json));
  EXPECT_EQ(MatingPointModeOf(off_search), MatingPointMode::kOff);
  EXPECT_FALSE(off_search.approach.free_mating_point);
  const SearchOptions free_search = MakeSearchOptions(4, 1, TableOptionsFromJson(free_json));
  EXPECT_EQ(MatingPointModeOf(free_search), MatingPointMode::kFree);
  EXPECT_TRUE(free_search.approach.free_mating_point);
  EXPECT_FALSE(free_search.mating_point_fallback);
}

TEST(TableCodecTest, TheMatingPointModeTravelsInTheAssignmentToTheSearchOptions) {
  TableOptions table;
  for (MatingPointMode mode : {MatingPointMode::kOff, MatingPointMode::kFree, MatingPointMode::kFallback}) {
    SCOPED_TRACE(ToString(mode));
    table.mating_point = mode;
    const TaskBudget parsed = Sent(TableOptionsToJson(table), 42.0);
    ASSERT_EQ(parsed.attempt_timeout_s, 42.0);
    const SearchOptions search = MakeSearchOptions(3, 9, parsed.options);
    EXPECT_EQ(MatingPointModeOf(search), mode);
    EXPECT_EQ(search.approach.free_mating_point, mode == MatingPointMode::kFree);
    EXPECT_EQ(search.mating_point_fallback, mode == MatingPointMode::kFallback);
    EXPECT_EQ(MaxStartsRun(search), mode == MatingPointMode::kFallback ? 6 : 3);
    EXPECT_EQ(search.starts, 3);
    EXPECT_EQ(search.seed, 9u);
    EXPECT_EQ(search.solver.max_iterations, table.solver.max_iterations);
  }
  // A table built before the field: its stored options (the solver's only) search as the paper does.
  EXPECT_FALSE(MakeSearchOptions(3, 9, TableOptionsFromJson(SolverOptionsToJson(SolverOptions::TableGeneration()))).approach.free_mating_point);
}

// The stage-1 stall rule: written only when on, so that a table without it (every table built
// before it) keeps its JSON byte for byte; on, it travels in the assignment to the search options;
// bad values are refused naming the field.
TEST(TableCodecTest, TheStageOneStallRuleTravelsOnlyWhenOnAndBadRulesAreRefusedByName) {
  TableOptions off;
  EXPECT_FALSE(TableOptionsToJson(off).contains("stage1_stall"));
  EXPECT_EQ(TableOptionsToJson(off).dump(), SolverOptionsToJson(off.solver).dump());
  EXPECT_FALSE(MakeSearchOptions(3, 9, TableOptionsFromJson(TableOptionsToJson(off))).stage1_stall.enabled());

  TableOptions on;
  on.stage1_stall.iterations = 30;
  on.stage1_stall.reduction = 0.75;
  on.stage1_stall.infeasibility = 0.2;
  const nlohmann::json on_json = nlohmann::json::parse(TableOptionsToJson(on).dump());
  ASSERT_TRUE(on_json.contains("stage1_stall"));
  const TaskBudget parsed = Sent(on_json, 42.0);
  const SearchOptions search = MakeSearchOptions(3, 9, parsed.options);
  EXPECT_EQ(search.stage1_stall.iterations, 30);
  EXPECT_EQ(search.stage1_stall.reduction, 0.75);
  EXPECT_EQ(search.stage1_stall.infeasibility, 0.2);
  EXPECT_FALSE(search.solver.stall.enabled()) << "stage 2 and the stabilisation keep the solver's own rule (off)";
  EXPECT_EQ(TableOptionsToJson(TableOptionsFromJson(on_json)), on_json);

  const std::pair<nlohmann::json, std::string> bad[] = {
      {nlohmann::json(30), "solver_options.stage1_stall: must be an object"},
      {{{"iterations", 0}, {"reduction", 0.9}, {"infeasibility", 0.1}}, "solver_options.stage1_stall.iterations"},
      {{{"iterations", 2.5}, {"reduction", 0.9}, {"infeasibility", 0.1}}, "solver_options.stage1_stall.iterations"},
      {{{"iterations", 30}, {"infeasibility", 0.1}}, "solver_options.stage1_stall.reduction: missing"},
      {{{"iterations", 30}, {"reduction", "0.9"}, {"infeasibility", 0.1}}, "solver_options.stage1_stall.reduction"},
      {{{"iterations", 30}, {"reduction", 1.5}, {"infeasibility", 0.1}}, "stall.reduction must be in (0, 1]"},
      {{{"iterations", 30}, {"reduction", 0.9}, {"infeasibility", -1}}, "stall.infeasibility"},
      {{{"iterations", 30}, {"reduction", 0.9}, {"infeasibility", 0.1}, {"window", 3}},
       "solver_options.stage1_stall.window: unknown field"},
  };
  for (const auto& [value, message] : bad) {
    nlohmann::json wrong = on_json;
    wrong["stage1_stall"] = value;
    try {
      TableOptionsFromJson(wrong);
      ADD_FAILURE() << "stage1_stall " << value.dump() << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

// The linear solver: written only when it is not MUMPS, so that a MUMPS table (every table built
// before the field) keeps its JSON byte for byte and an absent field reads as MUMPS whatever the code's
// default; KktLdl travels in the assignment to the search options; other values are refused by name.
TEST(TableCodecTest, TheLinearSolverTravelsOnlyWhenNotMumpsAndAbsentMeansMumps) {
  TableOptions mumps;
  mumps.solver.linear_solver = SolverOptions::LinearSolver::kMumps;
  const nlohmann::json mumps_json = TableOptionsToJson(mumps);
  EXPECT_FALSE(mumps_json.contains("linear_solver"));
  EXPECT_EQ(MakeSearchOptions(3, 9, TableOptionsFromJson(mumps_json)).solver.linear_solver, SolverOptions::LinearSolver::kMumps);

  TableOptions kkt;
  kkt.solver.linear_solver = SolverOptions::LinearSolver::kKktLdl;
  const nlohmann::json kkt_json = nlohmann::json::parse(TableOptionsToJson(kkt).dump());
  ASSERT_TRUE(kkt_json.contains("linear_solver"));
  EXPECT_EQ(kkt_json.at("linear_solver"), "kkt-ldl");
  const TaskBudget parsed = Sent(kkt_json, 42.0);
  EXPECT_EQ(MakeSearchOptions(3, 9, parsed.options).solver.linear_solver, SolverOptions::LinearSolver::kKktLdl);
  EXPECT_EQ(TableOptionsToJson(TableOptionsFromJson(kkt_json)), kkt_json);
  nlohmann::json without = kkt_json;
  without.erase("linear_solver");
  EXPECT_EQ(without, mumps_json) << "the field is the only difference";

  for (const nlohmann::json& value : {nlohmann::json("mumps"), nlohmann::json("ma27"), nlohmann::json(1)}) {
    nlohmann::json wrong = kkt_json;
    wrong["linear_solver"] = value;
    try {
      TableOptionsFromJson(wrong);
      ADD_FAILURE() << "linear_solver " << value.dump() << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("solver_options.linear_solver"), std::string::npos) << e.what();
    }
  }
}

// The coordinator's encoding of a task (EncodeAssignment) decodes on the worker (TaskOf,
// DecodeBudget) to the same task, the table's options and the attempt's deadline.
TEST(TableCodecTest, AnAssignmentDecodesAsTheCoordinatorEncodedIt) {
  TableOptions table;
  table.mating_point = MatingPointMode::kFree;
  table.solver.max_iterations = 23;
  TaskSpec sent = AnyTask(table, 321.0);
  sent.n_starts = 5;
  sent.seed = 99;
  const dds::Owned<spingrasp_msg_TaskAssignment> m = EncodeAssignment(sent);
  EXPECT_EQ(dds::ValidateTaskAssignment(*m), "");
  EXPECT_EQ(dds::GetString(m->worker_id), "host-1234");
  EXPECT_EQ(dds::GetString(m->build_version), BuildVersion());
  EXPECT_EQ(m->lease_deadline_unix_s, 1.5e9);
  EXPECT_EQ(m->attempt_timeout_s, 321.0);
  // The options text is the table's stored JSON: no deadline rides inside it.
  EXPECT_EQ(nlohmann::json::parse(dds::GetString(m->solver_options)), TableOptionsToJson(table));
  const TaskSpec task = TaskOf(*m);
  EXPECT_EQ(task.worker_id, "host-1234");
  EXPECT_EQ(task.table_id, 7);
  EXPECT_EQ(task.task_id, 12);
  EXPECT_EQ(task.attempt, 2);
  EXPECT_EQ(task.phi1_deg, 30.0);
  EXPECT_EQ(task.phi2_deg, -15.0);
  EXPECT_EQ(task.phi3_deg, 45.0);
  EXPECT_EQ(task.spin_deg_s, -4.0);
  EXPECT_EQ(task.n_starts, 5);
  EXPECT_EQ(task.seed, 99u);
  EXPECT_EQ(task.scenario_hash, sent.scenario_hash);
  EXPECT_EQ(task.lease_deadline_unix_s, 1.5e9);
  EXPECT_EQ(task.attempt_timeout_s, 0.0) << "TaskOf leaves the budget to DecodeBudget";
  const TaskBudget budget = DecodeBudget(*m);
  EXPECT_EQ(budget.attempt_timeout_s, 321.0);
  EXPECT_EQ(TableOptionsToJson(budget.options), TableOptionsToJson(table));
  EXPECT_TRUE(MakeSearchOptions(task.n_starts, task.seed, budget.options).approach.free_mating_point);
  // With the fallback, a task may run its starts twice: the default deadline allows for that.
  TableOptions fallback = table;
  fallback.mating_point = MatingPointMode::kFallback;
  TaskSpec fallback_task = sent;
  fallback_task.options = fallback;
  dds::Owned<spingrasp_msg_TaskAssignment> fallback_bare = EncodeAssignment(fallback_task);
  fallback_bare->attempt_timeout_s = 0.0;
  EXPECT_EQ(DecodeBudget(*fallback_bare).attempt_timeout_s, DefaultAttemptTimeoutS(10, table.solver));
  EXPECT_EQ(DefaultAttemptTimeoutS(5, fallback), DefaultAttemptTimeoutS(10, table.solver));
  // A coordinator that sends no deadline (0): the worker takes the one the coordinator's default would be.
  dds::Owned<spingrasp_msg_TaskAssignment> bare = EncodeAssignment(sent);
  bare->attempt_timeout_s = 0.0;
  EXPECT_EQ(DecodeBudget(*bare).attempt_timeout_s, DefaultAttemptTimeoutS(5, table.solver));
  // Options the worker cannot run are refused with the field named.
  dds::SetString(bare->solver_options, R"({"preset": "table_generation"})", "solver_options");
  try {
    DecodeBudget(*bare);
    FAIL() << "incomplete solver options were accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("solver_options."), std::string::npos) << e.what();
  }
  // A deadline inside the options (as builds before the field sent it) is an unknown option.
  nlohmann::json with_deadline = TableOptionsToJson(table);
  with_deadline["attempt_timeout_s"] = 60.0;
  dds::SetString(bare->solver_options, with_deadline.dump(), "solver_options");
  EXPECT_THROW(DecodeBudget(*bare), std::invalid_argument);
  for (const char* text : {"not json", "[1]"}) {
    dds::SetString(bare->solver_options, text, "solver_options");
    try {
      DecodeBudget(*bare);
      ADD_FAILURE() << "accepted solver_options " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("solver_options"), std::string::npos) << e.what();
    }
  }
}

// The attempt's deadline is a field of the assignment: every value in [1, 1e7] s travels as it is,
// and an out-of-range one is refused by both ends, naming the field and the value, at the coordinator
// before anything is sent and at the worker (a message from another sender).
TEST(TableCodecTest, TheAttemptTimeoutIsAFieldOfItsOwnAndBadValuesAreRefusedByName) {
  for (const double seconds : {kMinAttemptTimeoutS, 1.5, 600.0, kMaxAttemptTimeoutS}) {
    const dds::Owned<spingrasp_msg_TaskAssignment> m = EncodeAssignment(AnyTask(TableOptions(), seconds));
    EXPECT_EQ(m->attempt_timeout_s, seconds);
    EXPECT_EQ(DecodeBudget(*m).attempt_timeout_s, seconds);
  }
  const dds::Owned<spingrasp_msg_TaskAssignment> good = EncodeAssignment(AnyTask());
  // 0 is refused by the coordinator, which always sets a deadline; a worker reads it as "none set".
  for (const double bad : {0.0, 0.5, -1.0, 2e7, std::nan(""), HUGE_VAL, -HUGE_VAL}) {
    SCOPED_TRACE(bad);
    try {
      EncodeAssignment(AnyTask(TableOptions(), bad));
      ADD_FAILURE() << "encoded a deadline of " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("TaskAssignment.attempt_timeout_s must be a number of seconds in [1, 1e7]"),
                std::string::npos)
          << e.what();
    }
    if (bad == 0.0) continue;
    dds::Owned<spingrasp_msg_TaskAssignment> m = EncodeAssignment(AnyTask());
    m->attempt_timeout_s = bad;
    try {
      DecodeBudget(*m);
      ADD_FAILURE() << "decoded a deadline of " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("TaskAssignment.attempt_timeout_s"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(DecodeBudget(*good).attempt_timeout_s, 42.0) << "a refused message changes nothing";
}

// A task as a worker holds it once decoded, with ids a TaskResult may carry.
TaskSpec SomeTask(int n_starts, MatingPointMode mode = MatingPointMode::kOff) {
  TaskSpec task;
  task.options.mating_point = mode;
  task.table_id = 1;
  task.task_id = 3;
  task.attempt = 1;
  task.n_starts = n_starts;
  task.scenario_hash = std::string(64, 'b');
  return task;
}

// An outcome as RunStart makes it for a converged, validated start (p3 set).
StartOutcome ConvergedOutcome(int index) {
  StartOutcome s;
  s.start_index = index;
  s.seed = 0x0123456789abcdefULL + static_cast<std::uint64_t>(index);
  s.approach_status = SolveStatus::kSolved;
  s.stabilisation_status = SolveStatus::kAcceptable;
  s.feasible = index % 2 == 0;
  s.gamma_energy = 2.5 + index;
  s.gamma_margin = 0.125 * index;
  s.p1 = Eigen::VectorXd::LinSpaced(14, -1.0 - index, 1.0);
  s.p3 = Eigen::VectorXd::LinSpaced(14, 0.5, 2.0 + index);
  s.iterations_approach = 40 + index;
  s.iterations_stabilisation = 9 + index;
  s.time_s = 1.25 + index;
  s.worst_violation = 1e-9 * (index + 1);
  return s;
}

// Worker encoding (EncodeResult) to coordinator decoding (StartRecordsOf): every stored field equals
// the outcome's, the mating point included when the table frees it.
TEST(TableCodecTest, StartOutcomesDecodeAsTheWorkerEncodedThem) {
  for (const bool free : {true, false}) {
    SCOPED_TRACE(free ? "mating point freed" : "mating point fixed");
    std::vector<StartOutcome> outcomes = {ConvergedOutcome(0), ConvergedOutcome(1), ConvergedOutcome(2),
                                          ConvergedOutcome(3)};
    // Not converged but feasible (validated at the best feasible point its solve evaluated): its costs
    // and its feasibility are stored.
    outcomes[3].approach_status = SolveStatus::kIterationLimit;
    outcomes[3].from_best_feasible = true;
    outcomes[3].feasible = true;
    outcomes[2].approach_status = SolveStatus::kIterationLimit;  // not converged: no costs, not feasible
    outcomes[2].feasible = false;
    outcomes[2].stabilisation_status.reset();
    outcomes[2].p3.resize(0);
    outcomes[2].worst_violation = INFINITY;
    if (free) {
      outcomes[0].mating_point = Vector2d(0.25, -0.375);
      outcomes[1].mating_point = Vector2d(-0.5, 0.1 + 0.2);
      outcomes[2].mating_point = Vector2d(0.0, 0.0);
      outcomes[3].mating_point = Vector2d(0.125, 0.0);
    }
    const MatingPointMode mode = free ? MatingPointMode::kFree : MatingPointMode::kOff;
    const TaskSpec task = SomeTask(static_cast<int>(outcomes.size()), mode);
    std::string error;
    const dds::Owned<spingrasp_msg_TaskResult> result = EncodeResult(task, "w", outcomes, 2.5, &error);
    ASSERT_EQ(error, "");
    EXPECT_EQ(dds::GetString(result->error), "");
    EXPECT_EQ(result->starts._buffer[0].has_mating_point, free);
    const std::vector<StartRecord> rows = StartRecordsOf(result.get(), mode, task.n_starts);
    ASSERT_EQ(rows.size(), outcomes.size());
    for (size_t i = 0; i < rows.size(); ++i) {
      SCOPED_TRACE("start " + std::to_string(i));
      const StartOutcome& s = outcomes[i];
      const StartRecord& r = rows[i];
      const bool validated = i != 2;  // converged, or feasible at its approach's best feasible point
      EXPECT_EQ(r.start_index, s.start_index);
      EXPECT_EQ(r.seed, s.seed);
      EXPECT_EQ(r.approach_status, s.approach_status);
      EXPECT_EQ(r.stabilisation_status, s.stabilisation_status);
      EXPECT_EQ(r.feasible, s.feasible);
      EXPECT_EQ(r.gamma_energy, validated ? std::optional<double>(s.gamma_energy) : std::nullopt);
      EXPECT_EQ(r.gamma_margin, validated ? std::optional<double>(s.gamma_margin) : std::nullopt);
      EXPECT_EQ(r.p1, std::vector<double>(s.p1.data(), s.p1.data() + s.p1.size()));
      if (s.p3.size() > 0) {
        ASSERT_TRUE(r.p3);
        EXPECT_EQ(*r.p3, std::vector<double>(s.p3.data(), s.p3.data() + s.p3.size()));
      } else {
        EXPECT_FALSE(r.p3);
      }
      EXPECT_EQ(r.iterations_approach, s.iterations_approach);
      EXPECT_EQ(r.iterations_stabilisation, s.iterations_stabilisation);
      EXPECT_EQ(r.time_s, s.time_s);
      EXPECT_EQ(r.worst_violation, std::isfinite(s.worst_violation) ? std::optional<double>(s.worst_violation)
                                                                     : std::nullopt);
      ASSERT_EQ(r.mating_point.has_value(), s.mating_point.has_value());
      if (s.mating_point) {
        EXPECT_EQ((*r.mating_point)(0), (*s.mating_point)(0));
        EXPECT_EQ((*r.mating_point)(1), (*s.mating_point)(1));
      }
    }
    // An approach status the wire type allows but an approach cannot have is refused, naming the field.
    {
      dds::Owned<spingrasp_msg_TaskResult> unplanned = EncodeResult(task, "w", outcomes, 2.5, &error);
      unplanned->starts._buffer[1].approach_status = spingrasp_msg_SOLVE_NOT_PLANNED;
      try {
        StartRecordsOf(unplanned.get(), mode, task.n_starts);
        ADD_FAILURE() << "an unplanned approach was accepted";
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("TaskResult.starts[1].approach_status: SOLVE_NOT_PLANNED"),
                  std::string::npos)
            << e.what();
      }
    }
    // A result that disagrees with the table about the mating point is refused, naming the field.
    try {
      StartRecordsOf(result.get(), free ? MatingPointMode::kOff : MatingPointMode::kFree, task.n_starts);
      FAIL() << "a mismatched mating point was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("TaskResult.starts[0].has_mating_point"), std::string::npos) << e.what();
    }
  }
}

// A fallback table's result: the first pass alone (no mating points), or both passes, the second's
// starts (start_index >= n) each with its mating point. A start whose mating point disagrees with its
// pass is refused naming the field and the pass; the wire check takes 2 x n starts only when told the
// second pass is allowed, and no length between.
TEST(TableCodecTest, AFallbackResultCarriesTheMatingPointExactlyInItsSecondPass) {
  constexpr int n = 2;
  const TaskSpec task = SomeTask(n, MatingPointMode::kFallback);
  std::vector<StartOutcome> first = {ConvergedOutcome(0), ConvergedOutcome(1)};
  std::string error;
  const dds::Owned<spingrasp_msg_TaskResult> found = EncodeResult(task, "w", first, 1.0, &error);
  ASSERT_EQ(error, "");
  const std::vector<StartRecord> found_rows = StartRecordsOf(found.get(), MatingPointMode::kFallback, n);
  ASSERT_EQ(found_rows.size(), 2u);
  EXPECT_FALSE(found_rows[0].mating_point || found_rows[1].mating_point);

  for (StartOutcome& s : first) s.feasible = false;
  std::vector<StartOutcome> both = first;
  for (int draw = 0; draw < n; ++draw) {
    StartOutcome s = ConvergedOutcome(draw);
    s.start_index = n + draw;
    s.mating_point = Vector2d(0.125 * draw, -0.25);
    both.push_back(s);
  }
  const dds::Owned<spingrasp_msg_TaskResult> fell_back = EncodeResult(task, "w", both, 1.0, &error);
  ASSERT_EQ(error, "");
  ASSERT_EQ(fell_back->starts._length, 4u);
  dds::TaskResultExpectations expect{n, std::nullopt, std::nullopt};
  EXPECT_NE(dds::ValidateTaskResult(*fell_back, expect).find("TaskResult.starts: length 4 != 2"), std::string::npos);
  expect.second_pass_allowed = true;
  EXPECT_EQ(dds::ValidateTaskResult(*fell_back, expect), "");
  const std::vector<StartRecord> rows = StartRecordsOf(fell_back.get(), MatingPointMode::kFallback, n);
  ASSERT_EQ(rows.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    SCOPED_TRACE("start " + std::to_string(i));
    EXPECT_EQ(rows[i].start_index, i);
    ASSERT_EQ(rows[i].mating_point.has_value(), i >= n);
    if (i >= n) {
      EXPECT_EQ(*rows[i].mating_point, Vector2d(0.125 * (i - n), -0.25));
    }
  }
  // Neither an off nor a free table takes it.
  EXPECT_THROW(StartRecordsOf(fell_back.get(), MatingPointMode::kOff, n), std::invalid_argument);
  EXPECT_THROW(StartRecordsOf(fell_back.get(), MatingPointMode::kFree, n), std::invalid_argument);

  const auto expect_refused = [&](const std::vector<StartOutcome>& starts, const std::string& fragment) {
    std::string e;
    const dds::Owned<spingrasp_msg_TaskResult> m = EncodeResult(task, "w", starts, 1.0, &e);
    ASSERT_EQ(e, "");
    try {
      StartRecordsOf(m.get(), MatingPointMode::kFallback, n);
      ADD_FAILURE() << "accepted: " << fragment;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos) << error.what();
    }
  };
  std::vector<StartOutcome> second_without = both;
  second_without[3].mating_point.reset();
  expect_refused(second_without, "TaskResult.starts[3].has_mating_point: not set, but the fallback table's second pass "
                                 "(start_index 3 >= 2) frees the mating point");
  std::vector<StartOutcome> first_with = both;
  first_with[1].mating_point = Vector2d(0.0, 0.0);
  expect_refused(first_with, "TaskResult.starts[1].has_mating_point: set, but the fallback table's first pass "
                             "(start_index 1 < 2) does not free the mating point");

  // A length that is neither one pass nor two.
  std::vector<StartOutcome> three = both;
  three.pop_back();
  const dds::Owned<spingrasp_msg_TaskResult> odd = EncodeResult(task, "w", three, 1.0, &error);
  EXPECT_NE(error.find("the worker produced an invalid result"), std::string::npos) << error;
  EXPECT_NE(error.find("twice it with the second pass"), std::string::npos) << error;
  EXPECT_EQ(odd->starts._length, 0u);
}

// The planner's statuses, the wire's and the database's map one to one: every SolveStatus has a wire
// value that maps back to it and whose name is the planner's and one the database accepts; the one
// wire value left, SOLVE_NOT_PLANNED, is the unplanned stabilisation, named as the planner's JSON names
// it and accepted by the database for the stabilisation only; no two wire values share a name.
TEST(TableCodecTest, StatusesMapOneToOneBetweenPlannerWireAndDatabase) {
  std::set<int> wire_values;
  std::set<std::string> names;
  for (SolveStatus s : kAllSolveStatuses) {
    SCOPED_TRACE(ToString(s));
    const spingrasp_msg_SolveStatus wire = WireStatus(s);
    EXPECT_TRUE(wire_values.insert(wire).second);
    EXPECT_EQ(PlannerStatus(wire, "f"), std::optional<SolveStatus>(s));
    EXPECT_EQ(ConvergedStatus(wire), Converged(s));
    const std::string name = StatusName(wire, "f");
    EXPECT_EQ(name, ToString(s));
    EXPECT_EQ(StatusName(std::optional<SolveStatus>(s)), name);
    EXPECT_TRUE(names.insert(name).second);
    EXPECT_TRUE(storage::IsApproachStatus(name));
    EXPECT_TRUE(storage::IsStabilisationStatus(name));
  }
  EXPECT_EQ(WireStatus(std::optional<SolveStatus>()), spingrasp_msg_SOLVE_NOT_PLANNED);
  EXPECT_TRUE(wire_values.insert(spingrasp_msg_SOLVE_NOT_PLANNED).second);
  EXPECT_EQ(PlannerStatus(spingrasp_msg_SOLVE_NOT_PLANNED, "f"), std::nullopt);
  EXPECT_FALSE(ConvergedStatus(spingrasp_msg_SOLVE_NOT_PLANNED));
  const std::string not_planned = StatusName(spingrasp_msg_SOLVE_NOT_PLANNED, "f");
  EXPECT_EQ(not_planned, StabilisationStatusName(std::nullopt));
  EXPECT_EQ(StatusName(std::optional<SolveStatus>()), not_planned);
  EXPECT_FALSE(storage::IsApproachStatus(not_planned));
  EXPECT_TRUE(storage::IsStabilisationStatus(not_planned));
  EXPECT_TRUE(names.insert(not_planned).second);
  // The wire enum holds exactly these values (0 .. SOLVE_NOT_PLANNED), and storage's names are these.
  EXPECT_EQ(wire_values.size(), static_cast<size_t>(spingrasp_msg_SOLVE_NOT_PLANNED) + 1);
  EXPECT_EQ(*wire_values.rbegin(), static_cast<int>(spingrasp_msg_SOLVE_NOT_PLANNED));
  EXPECT_EQ(std::size(storage::kSolveStatusNames) + 1, names.size());
}

TEST(TableCodecTest, FillStartOutcomeCarriesEveryFieldAndMarksAnUnavailableViolation) {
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
  EXPECT_EQ(out->approach_status, spingrasp_msg_SOLVE_INFEASIBLE);
  EXPECT_EQ(out->stabilisation_status, spingrasp_msg_SOLVE_NOT_PLANNED);
  EXPECT_FALSE(out->feasible);
  EXPECT_EQ(out->gamma_energy, 1.5);
  EXPECT_EQ(out->gamma_margin, 0.25);
  ASSERT_EQ(out->p1._length, 14u);
  for (int i = 0; i < 14; ++i) EXPECT_EQ(out->p1._buffer[i], s.p1(i));
  EXPECT_EQ(out->p3._length, 0u);
  EXPECT_EQ(out->iterations_approach, 12);
  EXPECT_EQ(out->time_s, 0.75);
  EXPECT_EQ(out->worst_violation, kViolationUnavailable);
  EXPECT_FALSE(out->has_mating_point);
  EXPECT_EQ(out->mating_point_x, 0.0);
  EXPECT_EQ(out->mating_point_z, 0.0);

  s.mating_point = Vector2d(0.375, -0.0625);
  FillStartOutcome(s, out);
  EXPECT_TRUE(out->has_mating_point);
  EXPECT_EQ(out->mating_point_x, 0.375);
  EXPECT_EQ(out->mating_point_z, -0.0625);
}

// A run the worker cannot send as rows (here: fewer starts than the task has) goes out as an error
// result without rows, never half right; a run that failed keeps its own error.
TEST(TableCodecTest, AnInvalidRunIsSentAsAnErrorWithoutRows) {
  const TaskSpec task = SomeTask(3);
  std::string error;
  const dds::Owned<spingrasp_msg_TaskResult> short_run = EncodeResult(task, "w", {ConvergedOutcome(0)}, 1.0, &error);
  EXPECT_NE(error.find("the worker produced an invalid result"), std::string::npos) << error;
  EXPECT_EQ(dds::GetString(short_run->error), error);
  EXPECT_EQ(short_run->starts._length, 0u);
  error = "solver threw";
  const dds::Owned<spingrasp_msg_TaskResult> failed = EncodeResult(task, "w", {}, 1.0, &error);
  EXPECT_EQ(error, "solver threw");
  EXPECT_EQ(dds::GetString(failed->error), "solver threw");
  EXPECT_EQ(dds::ValidateTaskResult(*failed), "");
}

}  // namespace
}  // namespace spingrasp::protocol
