// Look-up entries as a file: a table's entries (one feasible start per grid point, chosen by a
// LookupRule) with the hash of the scenario they were computed for and the solver settings of the
// table, as JSON text that can be committed, reviewed and imported into another database. Importing
// makes a complete table of its own (one grid point per entry, one start each), which the daemon then
// serves like any other; a file for another scenario is refused, naming both hashes.
//
// Format (version 1), one JSON object:
//   {"format": "spingrasp-lookup-entries", "version": 1,
//    "scenario": {"hash": <hex SHA-256 of the bundle>, "name": ...},
//    "source": {"table": ..., "grid": ..., "grid_spec": {...}, "starts_per_task": N, "search_passes": 1|2,
//               "seed": S, "solver_options": {...}, "build_version": ..., "rule": "best-margin"|"first-found"},
//    "entries": [{"key": [phi1_deg, phi2_deg, phi3_deg, spin_deg_s], "source_task_id": i,
//                 "source_start_index": j, "feasible_starts": k, "start": {<the start's row>},
//                 "provenance": {...} (optional)}, ...],
//    "failed_requests": [{"key": [...], "mode", "status", "message", "client_id", "request_id",
//                         "created_at"}, ...] (optional)}
// where a start's row has the columns of table starts (start_index, seed, approach_status,
// stabilisation_status, feasible, gamma_energy, gamma_margin, p1, p3, iterations_approach,
// iterations_stabilisation, time_s, worst_violation, found_order, mating_point [x, z] or null).
// Numbers are written with 17 significant digits, so a round trip is exact.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "storage/database.h"
#include "storage/types.h"

namespace spingrasp::storage {

inline constexpr char kEntryFileFormat[] = "spingrasp-lookup-entries";
inline constexpr int kEntryFileVersion = 1;

struct FileEntry {
  GridPoint key;                 // task_id: the entry's task in the source table
  int feasible_starts = 0;       // of that grid point in the source table
  StartRow start;                // the chosen start, start_index as in the source table
  // Where an entry that is not a table's came from (an object; null for a table's own entries): the
  // daemon's learned entries say {"kind": "online", "client_id", "request_id", "mode", "from_entry":
  // {"task_id", "key"}, "key_distance", "created_at"}.
  nlohmann::json provenance;
};

// A request the daemon could not plan, at its key at the paper-mode grasp time: a grid point for the
// next search (spingrasp-table failures writes them as a grid file).
struct FailedRequest {
  GridPoint key;                 // task_id unused (0)
  std::string mode, status, message, client_id, request_id;
  double created_at = 0.0;       // Unix seconds
};

struct EntryFile {
  std::string scenario_hash, scenario_name;
  TableSpec source;              // the exported table's definition (name, grid, starts, seed, solver options)
  LookupRule rule = LookupRule::kBestMargin;
  std::vector<FileEntry> entries;  // by source task id
  std::vector<FailedRequest> failed;  // "failed_requests" (optional in the file; only the daemon writes it)
};

// The one spelling of the rules (command lines, the file's source.rule): "best-margin", "first-found";
// LookupRuleFromName throws std::invalid_argument for anything else.
std::string_view LookupRuleName(LookupRule rule);
LookupRule LookupRuleFromName(std::string_view name);

// The entries of table `table_name` (done grid points with a feasible start) by `rule`. Throws
// std::invalid_argument when the table does not exist.
EntryFile ExportEntries(Database& db, const std::string& table_name, LookupRule rule);

nlohmann::json EncodeEntryFile(const EntryFile& file);
// Throws std::invalid_argument naming `origin` and the field ("entries[3].start.p1[2]") on anything
// malformed: a wrong format or version, a missing or mistyped field, a non-finite number.
EntryFile DecodeEntryFile(const nlohmann::json& json, const std::string& origin);

// Writes the file as JSON text (via a temporary file and a rename: a reader never sees half a file)
// and reads one back; read errors name the path.
void WriteEntryFile(const EntryFile& file, const std::string& path);
EntryFile ReadEntryFile(const std::string& path);

// Creates table `table_name` in `db` holding the file's entries: grid point i is entry i (task id i,
// the entry's key), with one start (start_index 0, everything else as in the file), committed by
// worker "import". The table's spec: starts_per_task 1, search_passes 1, the source's seed and
// solver options, grid_name "entries:<source table>" and the source's definition in grid_spec. The
// scenario must already be stored under the file's hash (Database::PutScenario); otherwise, or when
// a table of that name exists, std::invalid_argument naming both, with nothing written.
TableInfo ImportEntries(Database& db, const EntryFile& file, const std::string& table_name);

}  // namespace spingrasp::storage
