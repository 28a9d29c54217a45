// The schema of a SpinGrasp database, as migrations from v1 (see schema.h for the migration rules).
//
// Decisions:
// - STRICT tables: a value of the wrong type is an error, not silently stored as text.
// - Times are REAL unix seconds; p1 / p3 are JSON arrays in TEXT, checked by json_valid, so SQL reads
//   them with json_extract(p1, '$[0]') and json_array_length(p1).
// - seed columns hold the 64-bit seeds as the int64 with the same bits.
// - A start row exists only for a done task (CommitResult writes both in one transaction); the
//   primary key (table_id, task_id, start_index) is what makes a second row impossible.
// - `lookup` picks, per done grid point, the feasible start with the lowest gamma_margin (paper eq.
//   14: an excursion penalty, lower is better), ties to the lowest start_index. `lookup_first_found`
//   picks the feasible start with the lowest start_index: "first found" is what a sequential search
//   over the starts would have found first, which is deterministic; found_order (the workers'
//   completion order) is kept for information only.
// - v2 adds the mating point of a start (the Servicer's approach start when the table's search freed
//   it): two nullable columns, NULL for every row written before (those tables kept the Servicer at
//   the Observation Point) and for starts of tables that do not free it. ADD COLUMN, not a rebuilt
//   table, so that the migration of a large table is instant. The views are redefined with the two
//   columns appended (a SELECT * reader keeps its column positions).
// - v3 adds tables.search_passes: 1, or 2 for a table whose search falls back to a second pass (the
//   mating point free) at grid points where none of the first pass's starts is feasible. Such a
//   point holds start_index 0..N-1 (first pass) and N..2N-1 (second pass: draw i stored at N + i),
//   N = starts_per_task, so the primary key and the views need no change: the look-up picks over both
//   passes. DEFAULT 1 is what every table written before was. ADD COLUMN: instant.
// - v4 CHECKs starts.approach_status and stabilisation_status against the solve status names
//   (kSolveStatusNames, and 'not_planned' for a stabilisation), so that the file itself refuses a
//   status no reader knows. SQLite adds a CHECK only by rebuilding the table: the migration copies
//   every start row once (seconds for a full table), and refuses, naming the row, the field and the
//   value, a file holding any other status.
#include "storage/schema.h"

#include <string>

namespace spingrasp::storage::internal {
namespace {

constexpr char kSchemaV1[] = R"sql(
CREATE TABLE scenarios (
  scenario_hash TEXT PRIMARY KEY NOT NULL CHECK (length(scenario_hash) > 0),
  name TEXT NOT NULL,
  content TEXT NOT NULL,
  created_at REAL NOT NULL
) STRICT;

CREATE TABLE tables (
  table_id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE CHECK (length(name) > 0),
  scenario_hash TEXT NOT NULL REFERENCES scenarios (scenario_hash),
  grid_name TEXT NOT NULL,
  grid_spec TEXT NOT NULL CHECK (json_valid(grid_spec)),
  starts_per_task INTEGER NOT NULL CHECK (starts_per_task > 0),
  seed INTEGER NOT NULL,
  solver_options TEXT NOT NULL CHECK (json_valid(solver_options)),
  status TEXT NOT NULL DEFAULT 'building' CHECK (status IN ('building', 'complete', 'failed')),
  build_version TEXT NOT NULL,
  created_at REAL NOT NULL,
  updated_at REAL NOT NULL
) STRICT;

CREATE TABLE tasks (
  table_id INTEGER NOT NULL REFERENCES tables (table_id),
  task_id INTEGER NOT NULL CHECK (task_id >= 0),
  phi1_deg REAL NOT NULL,
  phi2_deg REAL NOT NULL,
  phi3_deg REAL NOT NULL,
  spin_deg_s REAL NOT NULL,
  state TEXT NOT NULL DEFAULT 'pending' CHECK (state IN ('pending', 'leased', 'done', 'failed')),
  attempts INTEGER NOT NULL DEFAULT 0 CHECK (attempts >= 0),
  worker TEXT,
  lease_deadline REAL,
  started_at REAL,
  finished_at REAL,
  elapsed_s REAL CHECK (elapsed_s IS NULL OR elapsed_s >= 0),
  error TEXT,
  duplicates INTEGER NOT NULL DEFAULT 0 CHECK (duplicates >= 0),
  result_attempt INTEGER CHECK (result_attempt IS NULL OR result_attempt BETWEEN 1 AND attempts),
  PRIMARY KEY (table_id, task_id),
  CHECK ((state = 'leased') = (lease_deadline IS NOT NULL)),
  CHECK (state <> 'leased' OR worker IS NOT NULL),
  CHECK ((state = 'done') = (result_attempt IS NOT NULL))
) STRICT, WITHOUT ROWID;

-- The dispatcher's "next pending task" and the sweeps' "leased tasks of this table".
CREATE INDEX tasks_by_state ON tasks (table_id, state, task_id);
-- ReleaseWorkerTasks.
CREATE INDEX tasks_leased_by_worker ON tasks (worker) WHERE state = 'leased';
-- One task per look-up key.
CREATE UNIQUE INDEX tasks_by_key ON tasks (table_id, phi1_deg, phi2_deg, phi3_deg, spin_deg_s);

CREATE TABLE starts (
  table_id INTEGER NOT NULL,
  task_id INTEGER NOT NULL,
  start_index INTEGER NOT NULL CHECK (start_index >= 0),
  seed INTEGER NOT NULL,
  approach_status TEXT NOT NULL,
  stabilisation_status TEXT NOT NULL,
  feasible INTEGER NOT NULL CHECK (feasible IN (0, 1)),
  gamma_energy REAL,
  gamma_margin REAL,
  p1 TEXT NOT NULL CHECK (json_valid(p1) AND json_type(p1) = 'array'),
  p3 TEXT CHECK (p3 IS NULL OR (json_valid(p3) AND json_type(p3) = 'array')),
  iterations_approach INTEGER NOT NULL CHECK (iterations_approach >= 0),
  iterations_stabilisation INTEGER NOT NULL CHECK (iterations_stabilisation >= 0),
  time_s REAL NOT NULL CHECK (time_s >= 0),
  worst_violation REAL,
  found_order INTEGER NOT NULL CHECK (found_order >= 0),
  PRIMARY KEY (table_id, task_id, start_index),
  FOREIGN KEY (table_id, task_id) REFERENCES tasks (table_id, task_id),
  CHECK (feasible = 0 OR (gamma_margin IS NOT NULL AND gamma_energy IS NOT NULL))
) STRICT, WITHOUT ROWID;

CREATE INDEX starts_feasible ON starts (table_id, task_id, gamma_margin, start_index)
  WHERE feasible = 1;

CREATE VIEW lookup AS
SELECT table_id, task_id, phi1_deg, phi2_deg, phi3_deg, spin_deg_s, start_index, seed,
       gamma_margin, gamma_energy, worst_violation, p1, p3, feasible_starts
FROM (
  SELECT t.table_id, t.task_id, t.phi1_deg, t.phi2_deg, t.phi3_deg, t.spin_deg_s,
         s.start_index, s.seed, s.gamma_margin, s.gamma_energy, s.worst_violation, s.p1, s.p3,
         count(*) OVER (PARTITION BY t.table_id, t.task_id) AS feasible_starts,
         row_number() OVER (PARTITION BY t.table_id, t.task_id
                            ORDER BY s.gamma_margin, s.start_index) AS pick
  FROM tasks AS t
  JOIN starts AS s ON s.table_id = t.table_id AND s.task_id = t.task_id
  WHERE t.state = 'done' AND s.feasible = 1
)
WHERE pick = 1;

CREATE VIEW lookup_first_found AS
SELECT table_id, task_id, phi1_deg, phi2_deg, phi3_deg, spin_deg_s, start_index, seed,
       gamma_margin, gamma_energy, worst_violation, p1, p3, feasible_starts
FROM (
  SELECT t.table_id, t.task_id, t.phi1_deg, t.phi2_deg, t.phi3_deg, t.spin_deg_s,
         s.start_index, s.seed, s.gamma_margin, s.gamma_energy, s.worst_violation, s.p1, s.p3,
         count(*) OVER (PARTITION BY t.table_id, t.task_id) AS feasible_starts,
         row_number() OVER (PARTITION BY t.table_id, t.task_id ORDER BY s.start_index) AS pick
  FROM tasks AS t
  JOIN starts AS s ON s.table_id = t.table_id AND s.task_id = t.task_id
  WHERE t.state = 'done' AND s.feasible = 1
)
WHERE pick = 1;
)sql";

// The look-up views as v2 defines them (over the starts columns of v2): v4 recreates them unchanged
// around its rebuilt starts table.
constexpr char kLookupViewsV2[] = R"sql(CREATE VIEW lookup AS
SELECT table_id, task_id, phi1_deg, phi2_deg, phi3_deg, spin_deg_s, start_index, seed,
       gamma_margin, gamma_energy, worst_violation, p1, p3, feasible_starts,
       mating_point_x, mating_point_z
FROM (
  SELECT t.table_id, t.task_id, t.phi1_deg, t.phi2_deg, t.phi3_deg, t.spin_deg_s,
         s.start_index, s.seed, s.gamma_margin, s.gamma_energy, s.worst_violation, s.p1, s.p3,
         s.mating_point_x, s.mating_point_z,
         count(*) OVER (PARTITION BY t.table_id, t.task_id) AS feasible_starts,
         row_number() OVER (PARTITION BY t.table_id, t.task_id
                            ORDER BY s.gamma_margin, s.start_index) AS pick
  FROM tasks AS t
  JOIN starts AS s ON s.table_id = t.table_id AND s.task_id = t.task_id
  WHERE t.state = 'done' AND s.feasible = 1
)
WHERE pick = 1;

CREATE VIEW lookup_first_found AS
SELECT table_id, task_id, phi1_deg, phi2_deg, phi3_deg, spin_deg_s, start_index, seed,
       gamma_margin, gamma_energy, worst_violation, p1, p3, feasible_starts,
       mating_point_x, mating_point_z
FROM (
  SELECT t.table_id, t.task_id, t.phi1_deg, t.phi2_deg, t.phi3_deg, t.spin_deg_s,
         s.start_index, s.seed, s.gamma_margin, s.gamma_energy, s.worst_violation, s.p1, s.p3,
         s.mating_point_x, s.mating_point_z,
         count(*) OVER (PARTITION BY t.table_id, t.task_id) AS feasible_starts,
         row_number() OVER (PARTITION BY t.table_id, t.task_id ORDER BY s.start_index) AS pick
  FROM tasks AS t
  JOIN starts AS s ON s.table_id = t.table_id AND s.task_id = t.task_id
  WHERE t.state = 'done' AND s.feasible = 1
)
WHERE pick = 1;
)sql";

constexpr char kSchemaV2Columns[] = R"sql(
ALTER TABLE starts ADD COLUMN mating_point_x REAL;
ALTER TABLE starts ADD COLUMN mating_point_z REAL
  CHECK ((mating_point_x IS NULL) = (mating_point_z IS NULL));

DROP VIEW lookup;
DROP VIEW lookup_first_found;

)sql";

constexpr char kSchemaV3[] = R"sql(
ALTER TABLE tables ADD COLUMN search_passes INTEGER NOT NULL DEFAULT 1 CHECK (search_passes IN (1, 2));
)sql";

// v4's values of the two status columns (kSolveStatusNames, and 'not_planned' for a stabilisation).
// Frozen with v4: a status added later needs a migration of its own.
constexpr char kSolveStatusesV4[] =
    "'solved', 'acceptable', 'infeasible', 'iteration_limit', 'time_limit', 'evaluation_error', 'solver_error'";
constexpr char kStabilisationStatusesV4[] = ", 'not_planned'";

// SQLite's ALTER TABLE cannot add a CHECK to an existing column, so the table is rebuilt: its views
// dropped around it, every column, constraint and the index as v1 and v2 made them, and the rows
// copied in their order (SELECT *: v1's columns, then v2's). The new table is spelled out whole, not
// pieced from v1's text, so that v1's released SQL stays one literal that no later edit reaches.
std::string SchemaV4() {
  const std::string approach = kSolveStatusesV4, stabilisation = approach + kStabilisationStatusesV4;
  return R"sql(
DROP VIEW lookup;
DROP VIEW lookup_first_found;

CREATE TABLE starts_v4 (
  table_id INTEGER NOT NULL,
  task_id INTEGER NOT NULL,
  start_index INTEGER NOT NULL CHECK (start_index >= 0),
  seed INTEGER NOT NULL,
  approach_status TEXT NOT NULL CHECK (approach_status IN ()sql" +
         approach + R"sql()),
  stabilisation_status TEXT NOT NULL CHECK (stabilisation_status IN ()sql" +
         stabilisation + R"sql()),
  feasible INTEGER NOT NULL CHECK (feasible IN (0, 1)),
  gamma_energy REAL,
  gamma_margin REAL,
  p1 TEXT NOT NULL CHECK (json_valid(p1) AND json_type(p1) = 'array'),
  p3 TEXT CHECK (p3 IS NULL OR (json_valid(p3) AND json_type(p3) = 'array')),
  iterations_approach INTEGER NOT NULL CHECK (iterations_approach >= 0),
  iterations_stabilisation INTEGER NOT NULL CHECK (iterations_stabilisation >= 0),
  time_s REAL NOT NULL CHECK (time_s >= 0),
  worst_violation REAL,
  found_order INTEGER NOT NULL CHECK (found_order >= 0),
  mating_point_x REAL,
  mating_point_z REAL CHECK ((mating_point_x IS NULL) = (mating_point_z IS NULL)),
  PRIMARY KEY (table_id, task_id, start_index),
  FOREIGN KEY (table_id, task_id) REFERENCES tasks (table_id, task_id),
  CHECK (feasible = 0 OR (gamma_margin IS NOT NULL AND gamma_energy IS NOT NULL))
) STRICT, WITHOUT ROWID;

INSERT INTO starts_v4 SELECT * FROM starts;
DROP TABLE starts;
ALTER TABLE starts_v4 RENAME TO starts;

CREATE INDEX starts_feasible ON starts (table_id, task_id, gamma_margin, start_index)
  WHERE feasible = 1;

)sql" + std::string(kLookupViewsV2);
}

// The first row v4's CHECKs would refuse, as "<field> of <row> is <value>": the failed migration names
// the field and the value (SQLite's own message names only the constraint).
std::string RefuseV4() {
  const std::string approach = kSolveStatusesV4, stabilisation = approach + kStabilisationStatusesV4;
  return "SELECT 'starts.approach_status of table ' || table_id || ' task ' || task_id || ' start ' || start_index "
         "|| ' is ' || quote(approach_status) FROM starts WHERE approach_status NOT IN (" + approach + ") "
         "UNION ALL "
         "SELECT 'starts.stabilisation_status of table ' || table_id || ' task ' || task_id || ' start ' || "
         "start_index || ' is ' || quote(stabilisation_status) FROM starts "
         "WHERE stabilisation_status NOT IN (" + stabilisation + ") LIMIT 1";
}

}  // namespace

const std::vector<Migration>& Migrations() {
  // The migrations assembled from shared parts, built once and kept for the process.
  static const std::string schema_v2 = std::string(kSchemaV2Columns) + kLookupViewsV2;
  static const std::string schema_v4 = SchemaV4(), refuse_v4 = RefuseV4();
  static const std::vector<Migration> migrations = {
      {1, "scenarios, tables, tasks, starts, lookup views", kSchemaV1},
      {2, "starts.mating_point_x, mating_point_z; lookup views with them", schema_v2.c_str()},
      {3, "tables.search_passes (a second pass where the first finds nothing)", kSchemaV3},
      {4, "starts.approach_status, stabilisation_status CHECKed against the solve statuses", schema_v4.c_str(),
       refuse_v4.c_str()},
  };
  return migrations;
}

}  // namespace spingrasp::storage::internal
