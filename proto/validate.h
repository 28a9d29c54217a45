// Checks of protocol messages beyond what Cyclone's deserializer already enforces on received
// samples (IDL bounds of strings and sequences, enum ranges): every double finite, ids present,
// counts in range, sequence lengths consistent. They also catch hand-built samples that break the
// bounds before dds_write does (which only says BAD_PARAMETER). A malformed message from a peer is an
// expected outcome, so each Validate* returns a status: "" when the message is acceptable, otherwise
// the first problem found, naming the field, e.g. "TaskResult.starts[3].p1[7]: not finite (nan)".
// Domain checks (angle ranges, known table, matching scenario hash) belong to the receiver.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "proto/messages.h"

namespace spingrasp::dds {

std::string ValidateScenarioAnnouncement(const spingrasp_msg_ScenarioAnnouncement& message);
std::string ValidateWorkerStatus(const spingrasp_msg_WorkerStatus& message);
std::string ValidateWorkRequest(const spingrasp_msg_WorkRequest& message);
// n_starts in [1, MAX_STARTS], attempt >= 1, ids present, grid point and lease deadline finite.
std::string ValidateTaskAssignment(const spingrasp_msg_TaskAssignment& message);

// What the receiver knows of a result, e.g. from its own TaskAssignment and problem setup.
struct TaskResultExpectations {
  std::optional<uint32_t> n_starts;  // when set and `error` is empty: starts has exactly this many,
                                     // and every start_index is below it; with second_pass_allowed,
                                     // n_starts or 2 x n_starts (the fallback's second pass), every
                                     // start_index below their count
  std::optional<uint32_t> p1_size;   // when set: every start's p1 has this length; when not, all
                                     // starts agree with the first
  std::optional<uint32_t> p3_size;
  bool second_pass_allowed = false;  // (last, so that {n, p1, p3} initialisers keep their meaning)
};
// Also: statuses in range (approach_status never SOLVE_NOT_PLANNED), start indices distinct and >= 0,
// times and iteration counts >= 0, every double finite (an infeasible start still reports the finite
// costs of its last iterate; mating_point_x/z only when has_mating_point is set, else they are not
// read).
std::string ValidateTaskResult(const spingrasp_msg_TaskResult& message, const TaskResultExpectations& expect = {});

std::string ValidateResultAck(const spingrasp_msg_ResultAck& message);
std::string ValidateCoordinatorStatus(const spingrasp_msg_CoordinatorStatus& message);

// Ids present, protocol_version PLAN_PROTOCOL_VERSION (else the error names both versions), table
// name present, enums in range, every double finite (whatever `kind` says),
// orientation a unit quaternion (|q| within 1e-3 of 1) for TARGET_QUATERNION, prediction window,
// time budget and deadline > 0.
std::string ValidatePlanRequest(const spingrasp_msg_PlanRequest& message);

struct PlanReplyExpectations {
  std::optional<uint32_t> p1_size;  // checked on PLAN_SUCCESS replies
  std::optional<uint32_t> p3_size;
};
// Ids present, protocol_version PLAN_PROTOCOL_VERSION (else the error names both versions), status
// in range and not PLAN_STATUS_UNKNOWN (a zeroed sample), every double finite, a message for every
// status but PLAN_SUCCESS; phase spans in order covering the trajectory; a success carries p1, p3, a
// trajectory whose sample times strictly increase, and its phases.
std::string ValidatePlanReply(const spingrasp_msg_PlanReply& message, const PlanReplyExpectations& expect = {});

}  // namespace spingrasp::dds
