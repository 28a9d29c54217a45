// libFuzzer target: the coordinator's decoder of the TaskResult (protocol/result_codec.h), messages
// built field by field as in dds_validate_fuzz. The first byte picks the path:
// - a TaskResult through what the coordinator does with it: dds::ValidateTaskResult (with the
//   table's starts, p1 size and whether a second pass is allowed drawn from the input), then
//   StartRecordsOf for a table of each mating-point mode (std::invalid_argument documented: the
//   coordinator records the attempt as malformed) and the rows the coordinator stores of them
//   (coordinator::RowsOf);
// - the status decoders on their own, on one wire value (PlannerStatus, StatusName, ConvergedStatus;
//   std::invalid_argument documented).
// Properties: a decoded result has one row per start, in order, a feasible row carries its costs, and its
// statuses are names the database accepts; a wire value's name is one the database accepts (for an
// approach exactly when it has a planner status), and the planner status maps back to the value.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include <fuzzer/FuzzedDataProvider.h>

#include "fuzz/fuzz_util.h"
#include "fuzz/message_builder.h"
#include "proto/validate.h"
#include "coordinator/task_rows.h"
#include "protocol/result_codec.h"
#include "protocol/status_codes.h"
#include "storage/types.h"

namespace {

void DecodeRows(const spingrasp_msg_TaskResult& m, spingrasp::MatingPointMode mode, int starts_per_pass) {
  using namespace spingrasp;
  try {
    const std::vector<storage::StartRow> rows = coordinator::RowsOf(protocol::StartRecordsOf(m, mode, starts_per_pass));
    if (rows.size() != m.starts._length) {
      fuzz::PropertyFailed("StartRecordsOf: one row per start",
                           std::to_string(rows.size()) + " rows of " + std::to_string(m.starts._length));
    }
    for (size_t i = 0; i < rows.size(); ++i) {
      if (rows[i].found_order != static_cast<int>(i) || rows[i].start_index != m.starts._buffer[i].start_index) {
        fuzz::PropertyFailed("StartRecordsOf: rows in message order", "row " + std::to_string(i));
      }
      // Feasible is the validator's verdict, whatever the approach's status (a solve stopped at its limit
      // can have been validated at its best feasible point), and a validated row has its costs.
      if (rows[i].feasible && (!rows[i].gamma_energy || !rows[i].gamma_margin)) {
        fuzz::PropertyFailed("StartRecordsOf: a feasible row carries its costs", rows[i].approach_status);
      }
      if (!storage::IsApproachStatus(rows[i].approach_status) ||
          !storage::IsStabilisationStatus(rows[i].stabilisation_status)) {
        fuzz::PropertyFailed("StartRecordsOf: statuses the database accepts",
                             rows[i].approach_status + " / " + rows[i].stabilisation_status);
      }
    }
  } catch (const std::invalid_argument&) {
  }
  SPINGRASP_FUZZ_UNEXPECTED("StartRecordsOf")
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace spingrasp;
  FuzzedDataProvider in(data, size);
  switch (in.ConsumeIntegralInRange<int>(0, 1)) {
    case 0: {
      fuzz::MessageBuilder b(in);
      spingrasp_msg_TaskResult m{};
      fuzz::Fill(b, m);
      dds::TaskResultExpectations expect;
      expect.n_starts = in.ConsumeIntegralInRange<uint32_t>(1, spingrasp_msg_MAX_STARTS);
      expect.p1_size = in.ConsumeIntegralInRange<uint32_t>(0, spingrasp_msg_MAX_PARAMS);
      expect.second_pass_allowed = in.ConsumeBool();
      try {
        // As the coordinator: only a result that passed the validator is decoded.
        if (!dds::ValidateTaskResult(m, expect).empty()) return 0;
      }
      SPINGRASP_FUZZ_UNEXPECTED("ValidateTaskResult")
      for (MatingPointMode mode : {MatingPointMode::kOff, MatingPointMode::kFree, MatingPointMode::kFallback}) {
        DecodeRows(m, mode, static_cast<int>(*expect.n_starts));
      }
      break;
    }
    default: {
      fuzz::MessageBuilder b(in);
      const auto wire = b.EnumValue<spingrasp_msg_SolveStatus, spingrasp_msg_SOLVE_NOT_PLANNED>();
      try {
        const std::optional<SolveStatus> planner = protocol::PlannerStatus(wire, "status");
        const std::string name = protocol::StatusName(wire, "status");
        if (!storage::IsStabilisationStatus(name) || storage::IsApproachStatus(name) != planner.has_value()) {
          fuzz::PropertyFailed("StatusName: a name the database accepts", name);
        }
        if (protocol::WireStatus(planner) != wire) fuzz::PropertyFailed("WireStatus(PlannerStatus(v)) == v", name);
        if (protocol::ConvergedStatus(wire) != (planner && Converged(*planner))) {
          fuzz::PropertyFailed("ConvergedStatus: the planner's Converged", name);
        }
      } catch (const std::invalid_argument&) {
      }
      SPINGRASP_FUZZ_UNEXPECTED("PlannerStatus")
      break;
    }
  }
  return 0;
}
