// libFuzzer target: the planning daemon's decoders of outside input (protocol/plan_codec.h),
// messages built field by field as in dds_validate_fuzz. The first byte picks the path:
// - a PlanRequest through what the daemon does with it: CheckPlanRequest with the reference
//   scenario's grasp time as the least window, then ToOnlineRequest (std::invalid_argument
//   documented: the daemon turns it into a rejection);
// - a PlanReply through what a client does with it: ValidatePlanReplyWithoutStabilisation (a status),
//   then JointTrajectoryCsv of an accepted reply;
// - a look-up rule name: ParseLookupRule (std::invalid_argument documented).
// RecheckReply (a whole re-simulation per input) is left out: too slow to fuzz.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <fuzzer/FuzzedDataProvider.h>

#include "fuzz/fuzz_util.h"
#include "fuzz/message_builder.h"
#include "planner/model/scenario.h"
#include "protocol/plan_codec.h"
#include "services/common/plan_service.h"  // ParseLookupRule

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace spingrasp;
  static const Scenario scenario =
      LoadScenario(std::string(SPINGRASP_SOURCE_DIR) + "/scenarios/reference/scenario.yaml");
  FuzzedDataProvider in(data, size);
  fuzz::MessageBuilder b(in);
  switch (in.ConsumeIntegralInRange<int>(0, 2)) {
    case 0: {
      spingrasp_msg_PlanRequest r{};
      fuzz::Fill(b, r);
      try {
        const std::string error = protocol::CheckPlanRequest(r, protocol::RequestLimits(), scenario.phases.GraspTime());
        if (error.empty()) {
          try {
            (void)protocol::ToOnlineRequest(r, scenario.target);
          } catch (const std::invalid_argument&) {
          }
        }
      }
      SPINGRASP_FUZZ_UNEXPECTED("CheckPlanRequest/ToOnlineRequest")
      break;
    }
    case 1: {
      spingrasp_msg_PlanReply reply{};
      fuzz::Fill(b, reply);
      try {
        if (protocol::ValidatePlanReplyWithoutStabilisation(reply).empty()) {
          (void)protocol::JointTrajectoryCsv(reply);
        }
      }
      SPINGRASP_FUZZ_UNEXPECTED("ValidatePlanReplyWithoutStabilisation/JointTrajectoryCsv")
      break;
    }
    default: {
      const std::string text = in.ConsumeRemainingBytesAsString();
      try {
        (void)services::ParseLookupRule(text);
      } catch (const std::invalid_argument&) {
      }
      SPINGRASP_FUZZ_UNEXPECTED("ParseLookupRule")
    }
  }
  return 0;
}
