// The conversions between storage's rows and the protocol's message types. They live here, on the
// coordinator, the one side that holds both: storage knows nothing of the planner or DDS, and the
// protocol (and with it the worker) nothing of storage.
#pragma once

#include <vector>

#include "protocol/assignment_codec.h"
#include "protocol/result_codec.h"
#include "storage/types.h"

namespace spingrasp::coordinator {

// The task of `lease` of the table `spec`: its worker, ids, grid point and lease deadline, the
// table's starts, seed and scenario, `options` (the table's, typed: TableOptionsToJson(options) is
// spec.solver_options) and this attempt's deadline [s].
protocol::TaskSpec AssignmentOf(const storage::Lease& lease, const storage::TableSpec& spec,
                                const protocol::TableOptions& options, double attempt_timeout_s);
// The lease an assignment was made from (the inverse of AssignmentOf on the lease's fields).
storage::Lease LeaseOf(const protocol::TaskSpec& task);

// A received start as storage's row: statuses by the names the schema CHECKs (protocol::StatusName),
// the mating point as (x, z). Storage validates the row when it is committed.
storage::StartRow RowOf(const protocol::StartRecord& record);
std::vector<storage::StartRow> RowsOf(const std::vector<protocol::StartRecord>& records);
// A stored row as the start it was received as (the inverse of RowOf). Throws std::invalid_argument
// naming the field for a status name that is not the planner's (or "not_planned" as an approach's).
protocol::StartRecord RecordOf(const storage::StartRow& row);

}  // namespace spingrasp::coordinator
