// The spellings and checks of storage's value types (types.h).
#include "storage/types.h"

#include <algorithm>
#include <iterator>

namespace spingrasp::storage {

std::string_view ToString(TableStatus status) {
  switch (status) {
    case TableStatus::kBuilding: return "building";
    case TableStatus::kComplete: return "complete";
    case TableStatus::kFailed: return "failed";
  }
  assert(false);
  return "";
}

std::string_view ToString(TaskState state) {
  switch (state) {
    case TaskState::kPending: return "pending";
    case TaskState::kLeased: return "leased";
    case TaskState::kDone: return "done";
    case TaskState::kFailed: return "failed";
  }
  assert(false);
  return "";
}

bool IsApproachStatus(std::string_view name) {
  return std::find(std::begin(kSolveStatusNames), std::end(kSolveStatusNames), name) != std::end(kSolveStatusNames);
}

bool IsStabilisationStatus(std::string_view name) { return name == kNotPlannedStatus || IsApproachStatus(name); }

std::string_view ToString(CommitOutcome outcome) {
  switch (outcome) {
    case CommitOutcome::kCommitted: return "committed";
    case CommitOutcome::kDuplicate: return "duplicate";
    case CommitOutcome::kUnknownTask: return "unknown task";
    case CommitOutcome::kUnknownAttempt: return "unknown attempt";
  }
  assert(false);
  return "";
}

}  // namespace spingrasp::storage
