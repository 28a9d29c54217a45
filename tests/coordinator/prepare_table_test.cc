// The coordinator's table set-up (PrepareTable): the table's search settings, as protocol/ encodes
// them, are part of the table's definition.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "coordinator/service.h"
#include "protocol/solver_options.h"
#include "storage/database.h"

namespace spingrasp::coordinator {
namespace {

using protocol::MakeSearchOptions;
using protocol::TableOptionsFromJson;

std::string Source(const std::string& relative) {
  const char* root = std::getenv("SPINGRASP_SOURCE_DIR");
  return std::string(root != nullptr ? root : ".") + "/" + relative;
}

// --mating-point is part of the table's definition: stored with it (so a resume keeps it), in the
// default name, and a resume with another setting is a conflict.
TEST(TaskCodecTest, TheTablesMatingPointModeIsStoredAndResumeChecksIt) {
  CoordinatorOptions o;
  o.scenario_path = Source("scenarios/reference/scenario.yaml");
  o.grid_path = Source("grids/tiny");
  o.starts = 2;
  o.max_iterations = 5;
  const TableSetup fixed = PrepareTable(o);
  o.mating_point = MatingPointMode::kFree;
  const TableSetup freed = PrepareTable(o);
  o.mating_point = MatingPointMode::kFallback;
  const TableSetup fallback = PrepareTable(o);
  EXPECT_EQ(fixed.spec.name, "tiny-s2-seed1-it5");
  EXPECT_EQ(freed.spec.name, "tiny-s2-seed1-it5-mp");
  EXPECT_EQ(fallback.spec.name, "tiny-s2-seed1-it5-mpf");
  EXPECT_EQ(TableOptionsFromJson(fixed.spec.solver_options).mating_point, MatingPointMode::kOff);
  EXPECT_EQ(TableOptionsFromJson(freed.spec.solver_options).mating_point, MatingPointMode::kFree);
  EXPECT_EQ(TableOptionsFromJson(fallback.spec.solver_options).mating_point, MatingPointMode::kFallback);
  EXPECT_EQ(fixed.spec.search_passes, 1);
  EXPECT_EQ(freed.spec.search_passes, 1);
  EXPECT_EQ(fallback.spec.search_passes, 2);
  EXPECT_EQ(freed.p1_size, fixed.p1_size);  // p1 holds the spline only; the mating point travels apart
  EXPECT_EQ(fallback.p1_size, fixed.p1_size);
  // The default deadline allows for both passes.
  EXPECT_EQ(freed.attempt_timeout_s, fixed.attempt_timeout_s);
  EXPECT_EQ(fallback.attempt_timeout_s, protocol::DefaultAttemptTimeoutS(4, SearchOptions().solver));

  storage::Database db(":memory:");
  db.PutScenario(freed.spec.scenario_hash, freed.scenario.name, freed.scenario.content);
  db.CreateTable(freed.spec, freed.grid.Points());
  const storage::TableInfo resumed = db.ResumeTable(freed.spec);
  EXPECT_TRUE(MakeSearchOptions(2, 1, TableOptionsFromJson(resumed.spec.solver_options)).approach.free_mating_point);
  for (const TableSetup* other_setup : {&fixed, &fallback}) {
    storage::TableSpec other = other_setup->spec;
    other.name = freed.spec.name;
    try {
      db.ResumeTable(other);
      ADD_FAILURE() << "resumed a freed table with " << other.solver_options.dump();
    } catch (const storage::ConflictError& e) {
      EXPECT_NE(std::string(e.what()).find("solver_options"), std::string::npos) << e.what();
    }
  }
}

// A table created by a build before the fallback, the stall rule and the linear solver option, its
// solver_options text as that build stored it (the solver's fields, and "free_mating_point": true for
// a freed one), resumes with the same arguments plus --stage1-stall off and --linear-solver mumps
// (--mating-point alone or free; no option for off).
TEST(TaskCodecTest, TablesOfTheBuildBeforeTheFallbackResumeWithTheSameArguments) {
  CoordinatorOptions o;
  o.scenario_path = Source("scenarios/reference/scenario.yaml");
  o.grid_path = Source("grids/tiny");
  o.starts = 2;
  o.stage1_stall = StallRule();  // --stage1-stall off
  o.linear_solver = SolverOptions::LinearSolver::kMumps;  // --linear-solver mumps
  SolverOptions before_solver = SolverOptions::TableGeneration();
  before_solver.linear_solver = SolverOptions::LinearSolver::kMumps;
  storage::Database db(":memory:");
  for (const bool free : {false, true}) {
    o.mating_point = free ? MatingPointMode::kFree : MatingPointMode::kOff;
    TableSetup setup = PrepareTable(o);
    storage::TableSpec before = setup.spec;
    std::string text = protocol::SolverOptionsToJson(before_solver).dump();
    if (free) text = text.substr(0, text.size() - 1) + R"(,"free_mating_point":true})";
    before.solver_options = nlohmann::json::parse(text);
    db.PutScenario(before.scenario_hash, setup.scenario.name, setup.scenario.content);
    db.CreateTable(before, setup.grid.Points());
    const storage::TableInfo resumed = db.ResumeTable(setup.spec);
    EXPECT_EQ(resumed.spec.solver_options, nlohmann::json::parse(text));
    EXPECT_EQ(TableOptionsFromJson(resumed.spec.solver_options).mating_point, o.mating_point);
  }
}

// Stores `stored`'s table under `resume`'s name and expects resuming it with `resume` to be refused
// on its solver_options (the conflict names the field).
void ExpectSolverOptionsConflict(storage::Database* db, const TableSetup& stored, const storage::TableSpec& resume,
                                 const std::string& failure) {
  storage::TableSpec before = stored.spec;
  before.name = resume.name;
  db->PutScenario(before.scenario_hash, stored.scenario.name, stored.scenario.content);
  db->CreateTable(before, stored.grid.Points());
  try {
    db->ResumeTable(resume);
    ADD_FAILURE() << failure;
  } catch (const storage::ConflictError& e) {
    EXPECT_NE(std::string(e.what()).find("solver_options"), std::string::npos) << e.what();
  }
}

// --stage1-stall is part of the table's definition: the default rule is stored (and travels to the
// workers), off and other rules get their own default names, and a table built before the rule
// (stored without it) does not resume under the default: the conflict names solver_options.
TEST(TaskCodecTest, TheStageOneStallRuleIsStoredNamedAndResumeChecksIt) {
  CoordinatorOptions o;
  o.scenario_path = Source("scenarios/reference/scenario.yaml");
  o.grid_path = Source("grids/tiny");
  o.starts = 2;
  const TableSetup standard = PrepareTable(o);
  EXPECT_EQ(standard.spec.name, "tiny-s2-seed1");
  const SearchOptions search = MakeSearchOptions(2, 1, TableOptionsFromJson(standard.spec.solver_options));
  EXPECT_EQ(search.stage1_stall.iterations, TableStage1StallRule().iterations);
  EXPECT_EQ(search.stage1_stall.reduction, TableStage1StallRule().reduction);
  EXPECT_EQ(search.stage1_stall.infeasibility, TableStage1StallRule().infeasibility);
  o.stage1_stall = StallRule();
  const TableSetup off = PrepareTable(o);
  EXPECT_EQ(off.spec.name, "tiny-s2-seed1-nostall");
  EXPECT_FALSE(MakeSearchOptions(2, 1, TableOptionsFromJson(off.spec.solver_options)).stage1_stall.enabled());
  o.stage1_stall = StallRuleFromText("20,0.5,0.1");
  EXPECT_EQ(PrepareTable(o).spec.name, "tiny-s2-seed1-stall20");
  o.stage1_stall.reduction = 2.0;
  EXPECT_THROW(PrepareTable(o), std::invalid_argument);

  storage::Database db(":memory:");
  ExpectSolverOptionsConflict(&db, off, standard.spec, "a table without the stall rule resumed under the default rule");
}

// --linear-solver is part of the table's definition: KktLdl (the default) is stored and travels to
// the workers, MUMPS gets its own default name, and a MUMPS table (stored without the field, as every
// table before it) does not resume under the default but does with --linear-solver mumps.
TEST(TaskCodecTest, TheLinearSolverIsStoredNamedAndResumeChecksIt) {
  CoordinatorOptions o;
  o.scenario_path = Source("scenarios/reference/scenario.yaml");
  o.grid_path = Source("grids/tiny");
  o.starts = 2;
  ASSERT_EQ(o.linear_solver, SolverOptions::LinearSolver::kKktLdl);
  const TableSetup standard = PrepareTable(o);
  EXPECT_EQ(standard.spec.name, "tiny-s2-seed1");
  EXPECT_EQ(standard.spec.solver_options.at("linear_solver"), "kkt-ldl");
  EXPECT_EQ(MakeSearchOptions(2, 1, TableOptionsFromJson(standard.spec.solver_options)).solver.linear_solver,
            SolverOptions::LinearSolver::kKktLdl);
  o.linear_solver = SolverOptions::LinearSolver::kMumps;
  const TableSetup mumps = PrepareTable(o);
  EXPECT_EQ(mumps.spec.name, "tiny-s2-seed1-mumps");
  EXPECT_FALSE(mumps.spec.solver_options.contains("linear_solver"));

  storage::Database db(":memory:");
  ExpectSolverOptionsConflict(&db, mumps, standard.spec, "a MUMPS table resumed under the default linear solver");
  storage::TableSpec again = mumps.spec;
  again.name = standard.spec.name;  // --linear-solver mumps --table <its name>
  EXPECT_EQ(db.ResumeTable(again).spec.solver_options, mumps.spec.solver_options);
}

}  // namespace
}  // namespace spingrasp::coordinator
