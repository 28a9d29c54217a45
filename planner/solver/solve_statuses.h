// Every SolveStatus, for the decoders of status names and wire codes (the search JSON, the table
// protocol), so that a status added to the enum reaches each of them through this one list.
#pragma once

#include "planner/solver/solver.h"

namespace spingrasp {

/// Every SolveStatus, in declaration order.
inline constexpr SolveStatus kAllSolveStatuses[] = {
    SolveStatus::kSolved,    SolveStatus::kAcceptable,      SolveStatus::kInfeasible, SolveStatus::kIterationLimit,
    SolveStatus::kTimeLimit, SolveStatus::kEvaluationError, SolveStatus::kSolverError};

}  // namespace spingrasp
