// The results (results.h): the SQL and the operations, each one transaction.
#include "storage/results.h"

#include <string>
#include <utility>

#include "runtime/clock.h"
#include "storage/queries.h"
#include "storage/validation.h"

namespace spingrasp::storage::internal {
namespace {

using runtime::UnixNow;

constexpr char kSqlTouchTable[] = "UPDATE tables SET updated_at = ?2 WHERE table_id = ?1";
constexpr char kSqlCommitProbe[] =
    "SELECT t.state, t.attempts, tb.starts_per_task, "
    "EXISTS (SELECT 1 FROM starts AS s WHERE s.table_id = t.table_id AND s.task_id = t.task_id), "
    "tb.search_passes "
    "FROM tasks AS t JOIN tables AS tb ON tb.table_id = t.table_id "
    "WHERE t.table_id = ?1 AND t.task_id = ?2";
constexpr char kSqlCountDuplicate[] =
    "UPDATE tasks SET duplicates = duplicates + 1 WHERE table_id = ?1 AND task_id = ?2";
constexpr char kSqlInsertStart[] =
    "INSERT INTO starts (table_id, task_id, start_index, seed, approach_status, "
    "stabilisation_status, feasible, gamma_energy, gamma_margin, p1, p3, iterations_approach, "
    "iterations_stabilisation, time_s, worst_violation, found_order, mating_point_x, mating_point_z) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18)";
constexpr char kSqlMarkDone[] =
    "UPDATE tasks SET state = 'done', worker = ?3, result_attempt = ?4, lease_deadline = NULL, "
    "finished_at = ?5, elapsed_s = ?6, error = NULL WHERE table_id = ?1 AND task_id = ?2";
// The start reads in two forms: the mating point columns, or NULL in their place
// for a file of a version before internal::kMatingPointVersion (read-only connections do not migrate).
#define SPINGRASP_SELECT_STARTS(mating_point)                                                      \
  "SELECT start_index, seed, approach_status, stabilisation_status, feasible, gamma_energy, "      \
  "gamma_margin, p1, p3, iterations_approach, iterations_stabilisation, time_s, worst_violation, " \
  "found_order, " mating_point " FROM starts WHERE table_id = ?1 AND task_id = ?2 ORDER BY start_index"
constexpr char kSqlSelectStarts[] = SPINGRASP_SELECT_STARTS("mating_point_x, mating_point_z");
constexpr char kSqlSelectStartsV1[] = SPINGRASP_SELECT_STARTS("NULL, NULL");
#undef SPINGRASP_SELECT_STARTS

}  // namespace

CommitOutcome Results::CommitResult(std::int64_t table_id, std::int64_t task_id, const std::string& worker, int attempt,
                                    const std::vector<StartRow>& rows, const CommitTimings& timings) {
  constexpr char kOp[] = "CommitResult";
  const std::string context =
      std::string(kOp) + " (table_id " + std::to_string(table_id) + ", task_id " + std::to_string(task_id) + ")";
  RequireNonEmpty(context, "worker", worker);
  RequireFinite(context, "timings.finished_at", timings.finished_at);
  RequireNonNegative(context, "timings.elapsed_s", timings.elapsed_s);
  const std::vector<EncodedStart> encoded = ValidateStarts(context, rows);

  Connection& c = connection_;
  Transaction transaction(c, Transaction::Kind::kWrite, kOp);
  int starts_per_task = 0, search_passes = 1;
  {
    Statement probe(c, kSqlCommitProbe);
    probe.BindInt(1, table_id).BindInt(2, task_id);
    if (!probe.Step()) return CommitOutcome::kUnknownTask;
    if (attempt < 1 || attempt > probe.Int(1)) return CommitOutcome::kUnknownAttempt;
    const bool done = probe.Text(0) == ToString(TaskState::kDone);
    const bool has_rows = probe.Int(3) != 0;
    if (done || has_rows) {
      probe.Run();
      Statement(c, kSqlCountDuplicate).BindInt(1, table_id).BindInt(2, task_id).Run();
      transaction.Commit();
      return CommitOutcome::kDuplicate;
    }
    starts_per_task = static_cast<int>(probe.Int(2));
    search_passes = static_cast<int>(probe.Int(4));
  }
  ValidateResultShape(context, rows, starts_per_task, search_passes);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const StartRow& row = rows[i];
    Statement insert(c, kSqlInsertStart);
    insert.BindInt(1, table_id)
        .BindInt(2, task_id)
        .BindInt(3, row.start_index)
        .BindInt(4, SeedToSql(row.seed))
        .BindText(5, row.approach_status)
        .BindText(6, row.stabilisation_status)
        .BindInt(7, row.feasible ? 1 : 0)
        .BindOptionalReal(8, row.gamma_energy)
        .BindOptionalReal(9, row.gamma_margin)
        .BindText(10, encoded[i].p1)
        .BindOptionalText(11, encoded[i].p3)
        .BindInt(12, row.iterations_approach)
        .BindInt(13, row.iterations_stabilisation)
        .BindReal(14, row.time_s)
        .BindOptionalReal(15, row.worst_violation)
        .BindInt(16, row.found_order)
        .BindOptionalReal(17, row.mating_point ? std::optional<double>(row.mating_point->x) : std::nullopt)
        .BindOptionalReal(18, row.mating_point ? std::optional<double>(row.mating_point->z) : std::nullopt)
        .Run();
    c.CrashPoint("CommitResult/after-start");
  }
  Statement(c, kSqlMarkDone)
      .BindInt(1, table_id)
      .BindInt(2, task_id)
      .BindText(3, worker)
      .BindInt(4, attempt)
      .BindReal(5, timings.finished_at)
      .BindReal(6, timings.elapsed_s)
      .Run();
  Statement(c, kSqlTouchTable).BindInt(1, table_id).BindReal(2, UnixNow()).Run();
  transaction.Commit();
  return CommitOutcome::kCommitted;
}

std::vector<StartRow> Results::StartsOf(std::int64_t table_id, std::int64_t task_id) {
  Connection& c = connection_;
  Transaction transaction(c, Transaction::Kind::kRead, "StartsOf");
  std::vector<StartRow> rows;
  {
    Statement row(c, HasMatingPointColumns(c) ? kSqlSelectStarts : kSqlSelectStartsV1);
    row.BindInt(1, table_id).BindInt(2, task_id);
    while (row.Step()) {
      StartRow start;
      start.start_index = static_cast<int>(row.Int(0));
      start.seed = SeedFromSql(row.Int(1));
      start.approach_status = row.Text(2);
      start.stabilisation_status = row.Text(3);
      // Schema v4 refuses other values; a read-only connection may read an older file that has one.
      RequireStoredStatus(c, StatusField::kApproach, start.approach_status, task_id, start.start_index);
      RequireStoredStatus(c, StatusField::kStabilisation, start.stabilisation_status, task_id, start.start_index);
      start.feasible = row.Int(4) != 0;
      start.gamma_energy = row.OptionalReal(5);
      start.gamma_margin = row.OptionalReal(6);
      start.p1 = ParseVector(c, "p1", row.Text(7));
      if (!row.IsNull(8)) start.p3 = ParseVector(c, "p3", row.Text(8));
      start.iterations_approach = static_cast<int>(row.Int(9));
      start.iterations_stabilisation = static_cast<int>(row.Int(10));
      start.time_s = row.Real(11);
      start.worst_violation = row.OptionalReal(12);
      start.found_order = static_cast<int>(row.Int(13));
      start.mating_point = ReadMatingPoint(c, row, 14);
      rows.push_back(std::move(start));
    }
  }
  transaction.Commit();
  return rows;
}

}  // namespace spingrasp::storage::internal
