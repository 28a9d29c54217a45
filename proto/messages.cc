// Helpers for the generated protocol types (see messages.h).
#include "proto/messages.h"

namespace spingrasp::dds {

void SetScenarioHashes(spingrasp_msg_WorkRequest& request, const std::vector<std::string>& hashes) {
  spingrasp_msg_ScenarioHash* out = ResizeSequence(request.scenario_hashes, hashes.size(), "WorkRequest.scenario_hashes");
  for (size_t i = 0; i < hashes.size(); ++i) {
    SetString(out[i], hashes[i], "WorkRequest.scenario_hashes[" + std::to_string(i) + "]");
  }
}

std::vector<std::string> GetScenarioHashes(const spingrasp_msg_WorkRequest& request) {
  std::vector<std::string> hashes;
  for (uint32_t i = 0; i < request.scenario_hashes._length; ++i) {
    hashes.emplace_back(GetString(request.scenario_hashes._buffer[i]));
  }
  return hashes;
}

std::string ReplyPartition(std::string_view client_id) {
  static const char kHex[] = "0123456789abcdef";
  std::string partition = "spingrasp.reply.";
  for (const char ch : client_id) {
    const auto byte = static_cast<unsigned char>(ch);
    partition += kHex[byte >> 4];
    partition += kHex[byte & 0xf];
  }
  return partition;
}

namespace {
std::string Unknown(int value) { return "unknown(" + std::to_string(value) + ")"; }
}  // namespace

std::string ToString(spingrasp_msg_WorkerState state) {
  switch (state) {
    case spingrasp_msg_WORKER_IDLE: return "idle";
    case spingrasp_msg_WORKER_BUSY: return "busy";
    case spingrasp_msg_WORKER_STOPPING: return "stopping";
  }
  return Unknown(state);
}

std::string ToString(spingrasp_msg_AckOutcome outcome) {
  switch (outcome) {
    case spingrasp_msg_ACK_COMMITTED: return "committed";
    case spingrasp_msg_ACK_DUPLICATE: return "duplicate";
    case spingrasp_msg_ACK_REJECTED: return "rejected";
  }
  return Unknown(outcome);
}

std::string ToString(spingrasp_msg_PlanStatus status) {
  switch (status) {
    case spingrasp_msg_PLAN_STATUS_UNKNOWN: return "unknown";
    case spingrasp_msg_PLAN_SUCCESS: return "success";
    case spingrasp_msg_PLAN_INFEASIBLE: return "infeasible";
    case spingrasp_msg_PLAN_NO_ENTRY: return "no-entry";
    case spingrasp_msg_PLAN_BAD_REQUEST: return "bad-request";
    case spingrasp_msg_PLAN_DEADLINE: return "deadline";
    case spingrasp_msg_PLAN_INTERNAL_ERROR: return "internal-error";
  }
  return Unknown(status);
}

std::string ToString(spingrasp_msg_TargetStateKind kind) {
  switch (kind) {
    case spingrasp_msg_TARGET_QUATERNION: return "quaternion";
    case spingrasp_msg_TARGET_CARDAN: return "cardan";
    case spingrasp_msg_TARGET_KEY_AT_GRASP: return "key-at-grasp";
  }
  return Unknown(kind);
}

std::string ToString(spingrasp_msg_PlanMode mode) {
  switch (mode) {
    case spingrasp_msg_MODE_PAPER: return "paper";
    case spingrasp_msg_MODE_EXTENDED: return "extended";
  }
  return Unknown(mode);
}

std::string ToString(spingrasp_msg_PlanPhase phase) {
  switch (phase) {
    case spingrasp_msg_PHASE_UNKNOWN: return "unknown";
    case spingrasp_msg_PHASE_APPROACH: return "approach";
    case spingrasp_msg_PHASE_TRACKING: return "tracking";
    case spingrasp_msg_PHASE_STABILISATION: return "stabilisation";
  }
  return Unknown(phase);
}

}  // namespace spingrasp::dds
