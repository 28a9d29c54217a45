// Entry files (storage/entry_file.h): a table's look-up entries exported, written, read back and
// imported into another database give the same entries row for row; a malformed file is refused
// naming the field; an import for a scenario the database does not hold, or under a taken name, is
// refused with nothing written.
#include <fstream>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "storage/database.h"
#include "storage/entry_file.h"
#include "test_support.h"

namespace spingrasp::storage {
namespace {

using testing::SameStarts;
using testing::TempDir;
using testing::ThrowsWith;

// A table of 6 points whose results are seeded random rows (every second start feasible), all done
// but the last point, which stays pending (not exported).
std::int64_t BuildTable(Database& db, std::mt19937_64& rng) {
  const std::int64_t table_id = testing::MakeTable(db, 6, 4, "source");
  for (int i = 0; i < 5; ++i) {
    const auto lease = db.LeaseNextPending(table_id, "w", 1e9, 1.0);
    EXPECT_TRUE(lease);
    std::vector<StartRow> rows = testing::SampleStarts(4, rng, 2);
    if (i == 2) {
      for (StartRow& r : rows) {  // a point without a feasible start: no entry
        r.feasible = false;
        r.gamma_margin.reset();
        r.gamma_energy.reset();
        r.stabilisation_status = "not_planned";
        r.p3.reset();
      }
    }
    if (i == 3) rows[0].mating_point = MatingPoint{0.25, -0.125};
    EXPECT_EQ(db.CommitResult(table_id, lease->point.task_id, "w", lease->attempt, rows, testing::kTimings),
              CommitOutcome::kCommitted);
  }
  return table_id;
}

TEST(EntryFile, ExportWriteReadImportExportGivesTheSameEntries) {
  TempDir dir;
  std::mt19937_64 rng(41);
  Database source(dir.File("source.db"));
  const std::int64_t source_id = BuildTable(source, rng);
  for (const LookupRule rule : {LookupRule::kBestMargin, LookupRule::kFirstFound}) {
    const EntryFile exported = ExportEntries(source, "source", rule);
    const std::vector<LookupEntry> expected = source.LookupEntries(source_id, rule);
    ASSERT_EQ(exported.entries.size(), expected.size());
    ASSERT_EQ(exported.entries.size(), 4u) << "points 0, 1, 3, 4 have a feasible start";
    for (size_t i = 0; i < expected.size(); ++i) {
      EXPECT_EQ(exported.entries[i].key.task_id, expected[i].key.task_id);
      EXPECT_EQ(exported.entries[i].start.start_index, expected[i].start_index);
      EXPECT_EQ(exported.entries[i].start.p1, expected[i].p1);
      EXPECT_EQ(exported.entries[i].feasible_starts, expected[i].feasible_starts);
    }
    const std::string path = dir.File(std::string("entries-") + std::string(LookupRuleName(rule)) + ".json");
    WriteEntryFile(exported, path);
    const EntryFile read = ReadEntryFile(path);
    EXPECT_EQ(EncodeEntryFile(read), EncodeEntryFile(exported)) << "the file reads back exactly";

    // Into another database, which holds the scenario: a complete table, one start per point.
    Database target(dir.File(std::string("target-") + std::string(LookupRuleName(rule)) + ".db"));
    const std::optional<Scenario> scenario = source.GetScenario(exported.scenario_hash);
    ASSERT_TRUE(scenario);
    target.PutScenario(scenario->hash, scenario->name, scenario->content);
    const TableInfo imported = ImportEntries(target, read, "shipped");
    EXPECT_EQ(imported.status, TableStatus::kComplete);
    EXPECT_EQ(imported.spec.starts_per_task, 1);
    EXPECT_EQ(imported.spec.solver_options, exported.source.solver_options);
    EXPECT_EQ(imported.spec.seed, exported.source.seed);
    EXPECT_EQ(target.Progress(imported.table_id).done, 4);
    // Both rules pick the one start of each imported point: the exported entries, row for row.
    for (const LookupRule served : {LookupRule::kBestMargin, LookupRule::kFirstFound}) {
      const std::vector<LookupEntry> got = target.LookupEntries(imported.table_id, served);
      ASSERT_EQ(got.size(), expected.size());
      for (size_t i = 0; i < got.size(); ++i) {
        EXPECT_EQ(got[i].key.phi1_deg, expected[i].key.phi1_deg);
        EXPECT_EQ(got[i].key.phi2_deg, expected[i].key.phi2_deg);
        EXPECT_EQ(got[i].key.phi3_deg, expected[i].key.phi3_deg);
        EXPECT_EQ(got[i].key.spin_deg_s, expected[i].key.spin_deg_s);
        EXPECT_EQ(got[i].p1, expected[i].p1);
        EXPECT_EQ(got[i].p3, expected[i].p3);
        EXPECT_EQ(got[i].gamma_margin, expected[i].gamma_margin);
        EXPECT_EQ(got[i].gamma_energy, expected[i].gamma_energy);
        EXPECT_EQ(got[i].seed, expected[i].seed);
        EXPECT_EQ(got[i].mating_point.has_value(), expected[i].mating_point.has_value());
        if (got[i].mating_point && expected[i].mating_point) EXPECT_EQ(*got[i].mating_point, *expected[i].mating_point);
      }
    }
    // Exported again: the same starts (start_index aside, 0 in the imported table).
    const EntryFile again = ExportEntries(target, "shipped", rule);
    ASSERT_EQ(again.entries.size(), exported.entries.size());
    for (size_t i = 0; i < again.entries.size(); ++i) {
      StartRow a = again.entries[i].start, b = exported.entries[i].start;
      a.start_index = b.start_index = 0;
      EXPECT_TRUE(SameStarts({b}, {a})) << "entry " << i;
    }
  }
}

TEST(EntryFile, AnImportForAnotherScenarioOrATakenNameWritesNothing) {
  TempDir dir;
  std::mt19937_64 rng(43);
  Database source(dir.File("source.db"));
  BuildTable(source, rng);
  const EntryFile exported = ExportEntries(source, "source", LookupRule::kBestMargin);
  Database empty(dir.File("empty.db"));
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>([&] { ImportEntries(empty, exported, "shipped"); },
                                                {exported.scenario_hash, "does not hold"}));
  EXPECT_TRUE(empty.ListTables().empty());
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>([&] { ImportEntries(source, exported, "source"); },
                                                {"'source' already exists"}));
  EXPECT_EQ(source.ListTables().size(), 1u);
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>([&] { ExportEntries(source, "nope", LookupRule::kBestMargin); },
                                                {"no table 'nope'"}));
}

TEST(EntryFile, MalformedFilesAreRefusedNamingTheField) {
  TempDir dir;
  std::mt19937_64 rng(47);
  Database source(dir.File("source.db"));
  BuildTable(source, rng);
  const nlohmann::json good = EncodeEntryFile(ExportEntries(source, "source", LookupRule::kBestMargin));
  ASSERT_NO_THROW(DecodeEntryFile(good, "f.json"));
  struct Case {
    std::function<void(nlohmann::json&)> edit;
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](nlohmann::json& j) { j["format"] = "other"; }, "format"},
      {[](nlohmann::json& j) { j["version"] = 2; }, "version"},
      {[](nlohmann::json& j) { j["scenario"]["hash"] = ""; }, "scenario.hash"},
      {[](nlohmann::json& j) { j["scenario"]["hash"] = "ab c"; }, "scenario.hash"},
      {[](nlohmann::json& j) { j["source"].erase("seed"); }, "source.seed"},
      {[](nlohmann::json& j) { j["source"]["rule"] = "best"; }, "source.rule"},
      {[](nlohmann::json& j) { j["entries"][1]["key"] = {1, 2, 3}; }, "entries[1].key"},
      {[](nlohmann::json& j) { j["entries"][0]["start"]["p1"][2] = "x"; }, "entries[0].start.p1[2]"},
      {[](nlohmann::json& j) { j["entries"][0]["start"]["feasible"] = false; }, "entries[0].start.feasible"},
      {[](nlohmann::json& j) { j["entries"][2]["start"].erase("seed"); }, "entries[2].start.seed"},
      {[](nlohmann::json& j) { j["entries"][0]["source_start_index"] = 99; }, "entries[0].source_start_index"},
  };
  for (const Case& c : cases) {
    nlohmann::json bad = good;
    c.edit(bad);
    EXPECT_TRUE(ThrowsWith<std::invalid_argument>([&] { DecodeEntryFile(bad, "f.json"); }, {"f.json", c.field}))
        << c.field;
  }
  const std::string not_json = dir.File("broken.json");
  std::ofstream(not_json) << "{\"format\": ";
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>([&] { ReadEntryFile(not_json); }, {not_json, "not JSON"}));
  EXPECT_TRUE(ThrowsWith<std::invalid_argument>([&] { ReadEntryFile(dir.File("missing.json")); }, {"cannot open"}));
}

}  // namespace
}  // namespace spingrasp::storage
