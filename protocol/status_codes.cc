// Solve statuses of the table protocol (status_codes.h).
#include "protocol/status_codes.h"

#include <iterator>
#include <stdexcept>
#include <utility>

#include "planner/search/search_json.h"

namespace spingrasp::protocol {
namespace {

// Every planner status with its wire value: the IDL lists them in the planner's order, but the pairs
// say so explicitly instead of relying on the two enums' integer values.
constexpr std::pair<SolveStatus, spingrasp_msg_SolveStatus> kWire[] = {
    {SolveStatus::kSolved, spingrasp_msg_SOLVE_SOLVED},
    {SolveStatus::kAcceptable, spingrasp_msg_SOLVE_ACCEPTABLE},
    {SolveStatus::kInfeasible, spingrasp_msg_SOLVE_INFEASIBLE},
    {SolveStatus::kIterationLimit, spingrasp_msg_SOLVE_ITERATION_LIMIT},
    {SolveStatus::kTimeLimit, spingrasp_msg_SOLVE_TIME_LIMIT},
    {SolveStatus::kEvaluationError, spingrasp_msg_SOLVE_EVALUATION_ERROR},
    {SolveStatus::kSolverError, spingrasp_msg_SOLVE_SOLVER_ERROR},
};
static_assert(std::size(kWire) == std::size(kAllSolveStatuses), "a SolveStatus without a wire value");
static_assert(std::size(kWire) == spingrasp_msg_SOLVE_NOT_PLANNED, "a wire value without a SolveStatus");

}  // namespace

spingrasp_msg_SolveStatus WireStatus(SolveStatus status) {
  for (const auto& [planner, wire] : kWire) {
    if (planner == status) return wire;
  }
  throw std::invalid_argument("WireStatus: SolveStatus " + std::to_string(static_cast<int>(status)) +
                              " has no wire value");
}

spingrasp_msg_SolveStatus WireStatus(const std::optional<SolveStatus>& status) {
  return status ? WireStatus(*status) : spingrasp_msg_SOLVE_NOT_PLANNED;
}

std::optional<SolveStatus> PlannerStatus(spingrasp_msg_SolveStatus status, const std::string& field) {
  if (status == spingrasp_msg_SOLVE_NOT_PLANNED) return std::nullopt;
  for (const auto& [planner, wire] : kWire) {
    if (wire == status) return planner;
  }
  throw std::invalid_argument(field + ": unknown solve status " + std::to_string(static_cast<int>(status)));
}

std::string StatusName(spingrasp_msg_SolveStatus status, const std::string& field) {
  return StatusName(PlannerStatus(status, field));
}

std::string StatusName(const std::optional<SolveStatus>& status) {
  return StabilisationStatusName(status);  // storage's names too (tests/protocol checks it)
}

bool ConvergedStatus(spingrasp_msg_SolveStatus status) {
  for (const auto& [planner, wire] : kWire) {
    if (wire == status) return Converged(planner);
  }
  return false;
}

}  // namespace spingrasp::protocol
