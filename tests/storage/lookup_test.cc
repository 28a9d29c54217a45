// The look-up views: best feasible start by gamma_margin (lowest, ties to the lowest start index),
// first found (lowest feasible start index), against hand-made rows and against an independent
// computation on seeded random results; p1 / p3 readable with json_extract.
#include <algorithm>
#include <map>
#include <random>

#include <gtest/gtest.h>

#include "storage/database.h"
#include "test_support.h"

namespace spingrasp::storage {
namespace {

StartRow Row(int index, bool feasible, std::optional<double> margin) {
  StartRow row;
  row.start_index = index;
  row.seed = 1000 + static_cast<std::uint64_t>(index);
  row.approach_status = "solved";
  row.stabilisation_status = feasible ? "acceptable" : "infeasible";
  row.feasible = feasible;
  row.gamma_margin = margin;
  row.gamma_energy = margin ? std::optional<double>(100.0 + index) : std::nullopt;
  row.p1 = {0.5 + index, -1.25 * index, 3.0};
  row.p3 = std::vector<double>{10.0 + index};
  row.time_s = 1.0;
  row.found_order = 4 - index;  // Finished in reverse order: must not affect "first found".
  return row;
}

// Commits rows as the result of task_id (leasing it first).
void Commit(Database& db, std::int64_t table_id, std::int64_t task_id,
            const std::vector<StartRow>& rows) {
  const auto lease = db.LeaseNextPending(table_id, "w", 1e9, 1.0);
  ASSERT_TRUE(lease);
  ASSERT_EQ(lease->point.task_id, task_id);
  ASSERT_EQ(db.CommitResult(table_id, task_id, "w", lease->attempt, rows, testing::kTimings),
            CommitOutcome::kCommitted);
}

TEST(LookupTest, PicksTheKnownRows) {
  Database db(":memory:");
  const std::int64_t table_id = testing::MakeTable(db, 4, 5);
  Commit(db, table_id, 0,
         {Row(0, true, 0.5), Row(1, false, 0.0), Row(2, true, 0.2), Row(3, true, 0.2),
          Row(4, true, 0.9)});
  Commit(db, table_id, 1,
         {Row(0, false, 0.1), Row(1, false, std::nullopt), Row(2, false, 0.3),
          Row(3, false, std::nullopt), Row(4, false, 0.0)});
  Commit(db, table_id, 2,
         {Row(0, false, 0.1), Row(1, false, 0.0), Row(2, false, 0.3), Row(3, true, 5.0),
          Row(4, false, 0.0)});
  // Task 3 is never computed.

  const auto best = db.LookupEntries(table_id, LookupRule::kBestMargin);
  ASSERT_EQ(best.size(), 2u);
  EXPECT_EQ(best[0].key.task_id, 0);
  EXPECT_EQ(best[0].start_index, 2);  // 0.2 beats 0.5 and 0.9; the infeasible 0.0 does not count.
  EXPECT_EQ(best[0].gamma_margin, 0.2);
  EXPECT_EQ(best[0].gamma_energy, 102.0);
  EXPECT_EQ(best[0].seed, 1002u);
  EXPECT_EQ(best[0].p1, Row(2, true, 0.2).p1);
  EXPECT_EQ(best[0].p3, Row(2, true, 0.2).p3);
  EXPECT_EQ(best[0].feasible_starts, 4);
  EXPECT_EQ(best[0].key.phi1_deg, testing::SamplePoints(1)[0].phi1_deg);
  EXPECT_EQ(best[1].key.task_id, 2);
  EXPECT_EQ(best[1].start_index, 3);
  EXPECT_EQ(best[1].feasible_starts, 1);

  const auto first = db.LookupEntries(table_id, LookupRule::kFirstFound);
  ASSERT_EQ(first.size(), 2u);
  EXPECT_EQ(first[0].key.task_id, 0);
  EXPECT_EQ(first[0].start_index, 0);
  EXPECT_EQ(first[0].gamma_margin, 0.5);
  EXPECT_EQ(first[1].start_index, 3);

  EXPECT_EQ(db.Progress(table_id).feasible_points, 2);
}

TEST(LookupTest, MatchesAnIndependentComputationOnRandomResults) {
  constexpr int kTasks = 12;
  constexpr int kStarts = 10;
  Database db(":memory:");
  const std::int64_t table_id = testing::MakeTable(db, kTasks, kStarts);
  std::mt19937_64 rng(77);
  std::map<std::int64_t, std::vector<StartRow>> results;
  for (int task = 0; task < kTasks - 2; ++task) {  // The last two stay pending.
    std::vector<StartRow> rows = testing::SampleStarts(kStarts, rng);
    for (StartRow& row : rows) {
      row.feasible = rng() % 4 == 0;
      row.gamma_margin = 0.5 * static_cast<double>(rng() % 3);  // Few values: many ties.
    }
    std::shuffle(rows.begin(), rows.end(), rng);  // The order of a result carries no meaning.
    Commit(db, table_id, task, rows);
    results[task] = rows;
  }
  for (LookupRule rule : {LookupRule::kBestMargin, LookupRule::kFirstFound}) {
    std::map<std::int64_t, std::pair<int, int>> expected;  // task -> (start index, feasible count)
    for (const auto& [task, rows] : results) {
      const StartRow* chosen = nullptr;
      int feasible = 0;
      for (const StartRow& row : rows) {
        if (!row.feasible) continue;
        ++feasible;
        const bool better =
            chosen == nullptr ||
            (rule == LookupRule::kBestMargin
                 ? std::make_pair(*row.gamma_margin, row.start_index) <
                       std::make_pair(*chosen->gamma_margin, chosen->start_index)
                 : row.start_index < chosen->start_index);
        if (better) chosen = &row;
      }
      if (chosen != nullptr) expected[task] = {chosen->start_index, feasible};
    }
    const auto entries = db.LookupEntries(table_id, rule);
    ASSERT_EQ(entries.size(), expected.size());
    for (const LookupEntry& entry : entries) {
      ASSERT_EQ(expected.count(entry.key.task_id), 1u);
      EXPECT_EQ(entry.start_index, expected[entry.key.task_id].first) << entry.key.task_id;
      EXPECT_EQ(entry.feasible_starts, expected[entry.key.task_id].second);
      const auto& rows = results[entry.key.task_id];
      const auto row = std::find_if(rows.begin(), rows.end(), [&](const StartRow& r) {
        return r.start_index == entry.start_index;
      });
      EXPECT_EQ(entry.p1, row->p1);
      EXPECT_EQ(entry.gamma_margin, *row->gamma_margin);
    }
    EXPECT_EQ(db.Progress(table_id).feasible_points, static_cast<std::int64_t>(expected.size()));
  }
}

TEST(LookupTest, SqlReadsP1AndP3WithJsonExtract) {
  testing::TempDir dir;
  const std::string path = dir.File("json.db");
  std::int64_t table_id = 0;
  std::mt19937_64 rng(8);
  const std::vector<StartRow> rows = testing::SampleStarts(3, rng, /*feasible_every=*/2);
  {
    Database db(path);
    table_id = testing::MakeTable(db, 1, 3);
    Commit(db, table_id, 0, rows);
  }
  testing::RawDb raw(path);
  const std::string where = " WHERE table_id = " + std::to_string(table_id) + " AND task_id = 0";
  EXPECT_DOUBLE_EQ(raw.Real("SELECT json_extract(p1, '$[0]') FROM starts" + where +
                            " AND start_index = 1"),
                   rows[1].p1[0]);
  EXPECT_EQ(raw.Int("SELECT json_array_length(p1) FROM starts" + where + " AND start_index = 1"),
            static_cast<std::int64_t>(rows[1].p1.size()));
  EXPECT_DOUBLE_EQ(raw.Real("SELECT json_extract(p3, '$[1]') FROM starts" + where +
                            " AND start_index = 2"),
                   (*rows[2].p3)[1]);
  // The README's query: p1 of the best entry of a table by name.
  const auto best = std::min_element(rows.begin(), rows.end(), [](const StartRow& a,
                                                                  const StartRow& b) {
    return !a.feasible ? false : !b.feasible || *a.gamma_margin < *b.gamma_margin;
  });
  EXPECT_DOUBLE_EQ(raw.Real("SELECT json_extract(l.p1, '$[13]') FROM lookup AS l JOIN tables AS t "
                            "USING (table_id) WHERE t.name = 'demo' AND l.task_id = 0"),
                   best->p1[13]);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM starts, json_each(starts.p1)" + where),
            static_cast<std::int64_t>(3 * rows[0].p1.size()));
}

TEST(LookupTest, UnknownTableIsRefused) {
  Database db(":memory:");
  EXPECT_TRUE(testing::ThrowsWith<std::invalid_argument>([&] { db.LookupEntries(5); },
                                                         {"LookupEntries", "table_id 5"}));
}

}  // namespace
}  // namespace spingrasp::storage
