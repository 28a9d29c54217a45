// libFuzzer target: the DDS message validators (proto/validate.h), which check every sample received
// from the network. The first byte picks the message type; the rest builds its C struct field by
// field (fuzz/message_builder.h). The validators return a status and throw nothing: any exception,
// crash or sanitizer report is a finding.
#include <cstddef>
#include <cstdint>
#include <optional>

#include <fuzzer/FuzzedDataProvider.h>

#include "fuzz/fuzz_util.h"
#include "fuzz/message_builder.h"
#include "proto/validate.h"

namespace {

using spingrasp::fuzz::Fill;
using spingrasp::fuzz::MessageBuilder;

std::optional<uint32_t> MaybeSize(FuzzedDataProvider& in) {
  if (!in.ConsumeBool()) return std::nullopt;
  return in.ConsumeBool() ? in.ConsumeIntegralInRange<uint32_t>(0, 130) : in.ConsumeIntegral<uint32_t>();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace spingrasp::dds;
  FuzzedDataProvider in(data, size);
  MessageBuilder b(in);
  try {
    switch (in.ConsumeIntegralInRange<int>(0, 8)) {
      case 0: {
        spingrasp_msg_ScenarioAnnouncement m{};
        b.Bounded(m.scenario_hash);
        b.Bounded(m.name);
        m.content = b.Unbounded();
        b.Bounded(m.build_version);
        (void)ValidateScenarioAnnouncement(m);
        break;
      }
      case 1: {
        spingrasp_msg_WorkerStatus m{};
        b.Bounded(m.worker_id);
        b.Bounded(m.host);
        m.pid = b.Integer<int32_t>();
        b.Bounded(m.build_version);
        m.state = b.EnumValue<spingrasp_msg_WorkerState, spingrasp_msg_WORKER_STOPPING>();
        m.table_id = b.Integer<int64_t>();
        m.task_id = b.Integer<int64_t>();
        m.attempt = b.Integer<int32_t>();
        m.timestamp_unix_s = b.Double();
        m.tasks_done = b.Integer<uint64_t>();
        (void)ValidateWorkerStatus(m);
        break;
      }
      case 2: {
        spingrasp_msg_WorkRequest m{};
        b.Bounded(m.worker_id);
        b.Bounded(m.build_version);
        b.Sequence(m.scenario_hashes, spingrasp_msg_MAX_SCENARIO_HASHES,
                   [&](spingrasp_msg_ScenarioHash& h) { b.Bounded(h); });
        m.timestamp_unix_s = b.Double();
        (void)ValidateWorkRequest(m);
        break;
      }
      case 3: {
        spingrasp_msg_TaskAssignment m{};
        b.Bounded(m.worker_id);
        m.table_id = b.Integer<int64_t>();
        m.task_id = b.Integer<int64_t>();
        m.attempt = b.Integer<int32_t>();
        m.phi1_deg = b.Double();
        m.phi2_deg = b.Double();
        m.phi3_deg = b.Double();
        m.spin_deg_s = b.Double();
        m.n_starts = b.Integer<int32_t>();
        m.seed = b.Integer<uint64_t>();
        b.Bounded(m.scenario_hash);
        m.solver_options = b.Unbounded();
        m.lease_deadline_unix_s = b.Double();
        b.Bounded(m.build_version);
        (void)ValidateTaskAssignment(m);
        break;
      }
      case 4: {
        spingrasp_msg_TaskResult m{};
        Fill(b, m);
        TaskResultExpectations expect;
        expect.n_starts = MaybeSize(in);
        expect.p1_size = MaybeSize(in);
        expect.p3_size = MaybeSize(in);
        (void)ValidateTaskResult(m, expect);
        (void)ValidateTaskResult(m);
        break;
      }
      case 5: {
        spingrasp_msg_ResultAck m{};
        m.table_id = b.Integer<int64_t>();
        m.task_id = b.Integer<int64_t>();
        m.attempt = b.Integer<int32_t>();
        b.Bounded(m.worker_id);
        m.outcome = b.EnumValue<spingrasp_msg_AckOutcome, spingrasp_msg_ACK_REJECTED>();
        m.message = b.Unbounded();
        (void)ValidateResultAck(m);
        break;
      }
      case 6: {
        spingrasp_msg_CoordinatorStatus m{};
        b.Bounded(m.table_name);
        m.table_id = b.Integer<int64_t>();
        m.done = b.Integer<int64_t>();
        m.total = b.Integer<int64_t>();
        m.failed = b.Integer<int64_t>();
        m.leased = b.Integer<int64_t>();
        m.rate_per_hour = b.Double();
        m.eta_s = b.Double();
        m.feasible_points = b.Integer<int64_t>();
        m.duplicates = b.Integer<int64_t>();
        m.workers = b.Integer<int32_t>();
        m.timestamp_unix_s = b.Double();
        b.Bounded(m.build_version);
        (void)ValidateCoordinatorStatus(m);
        break;
      }
      case 7: {
        spingrasp_msg_PlanRequest m{};
        Fill(b, m);
        (void)ValidatePlanRequest(m);
        break;
      }
      default: {
        spingrasp_msg_PlanReply m{};
        Fill(b, m);
        PlanReplyExpectations expect;
        expect.p1_size = MaybeSize(in);
        expect.p3_size = MaybeSize(in);
        (void)ValidatePlanReply(m, expect);
        (void)ValidatePlanReply(m);
        break;
      }
    }
  }
  SPINGRASP_FUZZ_UNEXPECTED("Validate*")
  return 0;
}
