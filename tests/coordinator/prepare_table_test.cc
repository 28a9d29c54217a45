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
// default name, and a resume with the other setting is a conflict.
TEST(TaskCodecTest, TheTablesMatingPointSwitchIsStoredAndResumeChecksIt) {
  CoordinatorOptions o;
  o.scenario_path = Source("scenarios/reference/scenario.yaml");
  o.grid_path = Source("grids/tiny");
  o.starts = 2;
  o.max_iterations = 5;
  const TableSetup fixed = PrepareTable(o);
  o.free_mating_point = true;
  const TableSetup freed = PrepareTable(o);
  EXPECT_EQ(fixed.spec.name, "tiny-s2-seed1-it5");
  EXPECT_EQ(freed.spec.name, "tiny-s2-seed1-it5-mp");
  EXPECT_FALSE(TableOptionsFromJson(fixed.spec.solver_options).free_mating_point);
  EXPECT_TRUE(TableOptionsFromJson(freed.spec.solver_options).free_mating_point);
  EXPECT_EQ(freed.p1_size, fixed.p1_size);  // p1 holds the spline only; the mating point travels apart

  storage::Database db(":memory:");
  db.PutScenario(freed.spec.scenario_hash, freed.scenario.name, freed.scenario.content);
  db.CreateTable(freed.spec, freed.grid.Points());
  const storage::TableInfo resumed = db.ResumeTable(freed.spec);
  EXPECT_TRUE(MakeSearchOptions(2, 1, resumed.spec.solver_options).approach.free_mating_point);
  storage::TableSpec other = fixed.spec;
  other.name = freed.spec.name;
  try {
    db.ResumeTable(other);
    FAIL() << "resumed a freed table without --mating-point";
  } catch (const storage::ConflictError& e) {
    EXPECT_NE(std::string(e.what()).find("solver_options"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace spingrasp::coordinator
