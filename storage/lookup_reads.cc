// The look-up reads (lookup_reads.h): the SQL and the operations, each one transaction.
#include "storage/lookup_reads.h"

#include <sqlite3.h>

#include <string>
#include <utility>

#include "storage/queries.h"
#include "storage/validation.h"

namespace spingrasp::storage::internal {
namespace {

// The look-up reads in two forms: the mating point columns, or NULL in their place for a file of a
// version before kMatingPointVersion (read-only connections do not migrate).
#define SPINGRASP_LOOKUP_SELECT(view, mating_point)                                             \
  "SELECT task_id, phi1_deg, phi2_deg, phi3_deg, spin_deg_s, start_index, seed, gamma_margin, " \
  "gamma_energy, worst_violation, p1, p3, feasible_starts, " mating_point " FROM " view         \
  " WHERE table_id = ?1 ORDER BY task_id"
constexpr char kSqlLookupBest[] = SPINGRASP_LOOKUP_SELECT("lookup", "mating_point_x, mating_point_z");
constexpr char kSqlLookupFirst[] = SPINGRASP_LOOKUP_SELECT("lookup_first_found", "mating_point_x, mating_point_z");
constexpr char kSqlLookupBestV1[] = SPINGRASP_LOOKUP_SELECT("lookup", "NULL, NULL");
constexpr char kSqlLookupFirstV1[] = SPINGRASP_LOOKUP_SELECT("lookup_first_found", "NULL, NULL");
#undef SPINGRASP_LOOKUP_SELECT

}  // namespace

std::vector<LookupEntry> LookupReads::LookupEntries(std::int64_t table_id, LookupRule rule,
                                                    std::vector<std::string>* skipped) {
  Connection& c = connection_;
  Transaction transaction(c, Transaction::Kind::kRead, "LookupEntries");
  RequireTable(c, table_id);
  std::vector<LookupEntry> entries;
  {
    const bool best = rule == LookupRule::kBestMargin;
    Statement row(c, HasMatingPointColumns(c) ? (best ? kSqlLookupBest : kSqlLookupFirst)
                                              : (best ? kSqlLookupBestV1 : kSqlLookupFirstV1));
    row.BindInt(1, table_id);
    // A row that does not decode (a column of the wrong type, p1 that is not a list of numbers) is
    // skipped and reported, not fatal: one bad row must not keep a daemon from serving the others.
    static const char* const kColumns[] = {
        "task_id",     "phi1_deg", "phi2_deg",        "phi3_deg",       "spin_deg_s",
        "start_index", "seed",     "gamma_margin",    "gamma_energy",   "worst_violation",
        "p1",          "p3",       "feasible_starts", "mating_point_x", "mating_point_z"};
    while (row.Step()) {
      const std::string name = "task " + std::to_string(row.Int(0)) + " start " + std::to_string(row.Int(5));
      std::string problem;
      for (int k : {0, 5, 6, 12}) {
        if (sqlite3_column_type(row.statement(), k) != SQLITE_INTEGER)
          problem = std::string(kColumns[k]) + " is not an integer";
      }
      for (int k : {1, 2, 3, 4, 7, 8, 9, 13, 14}) {
        const int type = sqlite3_column_type(row.statement(), k);
        const bool nullable = k == 9 || k >= 13;
        if (!(type == SQLITE_INTEGER || type == SQLITE_FLOAT || (nullable && type == SQLITE_NULL)))
          problem = std::string(kColumns[k]) + " is not a number";
      }
      LookupEntry entry;
      if (problem.empty()) {
        try {
          entry.key = GridPoint{row.Int(0), row.Real(1), row.Real(2), row.Real(3), row.Real(4)};
          entry.start_index = static_cast<int>(row.Int(5));
          entry.seed = SeedFromSql(row.Int(6));
          entry.gamma_margin = row.Real(7);
          entry.gamma_energy = row.Real(8);
          entry.worst_violation = row.OptionalReal(9);
          entry.p1 = ParseVector(c, "p1", row.Text(10));
          if (!row.IsNull(11)) entry.p3 = ParseVector(c, "p3", row.Text(11));
          entry.feasible_starts = static_cast<int>(row.Int(12));
          entry.mating_point = ReadMatingPoint(c, row, 13);
        } catch (const StorageError& e) {
          problem = e.what();
        }
      }
      if (!problem.empty()) {
        if (skipped) skipped->push_back(name + ": " + problem);
        continue;
      }
      entries.push_back(std::move(entry));
    }
  }
  transaction.Commit();
  return entries;
}

}  // namespace spingrasp::storage::internal
