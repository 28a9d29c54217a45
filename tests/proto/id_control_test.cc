// Ids with control characters are refused by the protocol's validation: a newline
// in a worker id or a request id could forge a log line, or land in tasks.worker. Every id field of
// the messages peers send is checked; printable text, UTF-8 included, passes.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "proto/validate.h"

namespace spingrasp::dds {
namespace {

template <size_t N>
void Set(char (&field)[N], const std::string& text) {
  ASSERT_LT(text.size(), N);
  std::memset(field, 0, N);
  std::memcpy(field, text.data(), text.size());
}

spingrasp_msg_WorkRequest WorkRequest(const std::string& worker_id) {
  spingrasp_msg_WorkRequest m{};
  Set(m.worker_id, worker_id);
  Set(m.build_version, "1.0+wire3");
  m.timestamp_unix_s = 1e9;
  return m;
}

spingrasp_msg_WorkerStatus WorkerStatus(const std::string& worker_id, const std::string& host) {
  spingrasp_msg_WorkerStatus m{};
  Set(m.worker_id, worker_id);
  Set(m.host, host);
  m.pid = 42;
  Set(m.build_version, "1.0+wire3");
  m.timestamp_unix_s = 1e9;
  return m;
}

spingrasp_msg_PlanRequest PlanRequest(const std::string& client_id, const std::string& request_id) {
  spingrasp_msg_PlanRequest m{};
  Set(m.client_id, client_id);
  Set(m.request_id, request_id);
  m.protocol_version = spingrasp_msg_PLAN_PROTOCOL_VERSION;
  Set(m.table_name, "t");
  m.kind = spingrasp_msg_TARGET_CARDAN;
  m.orientation_wxyz[0] = 1;
  m.prediction_window_s = 100;
  m.mode = spingrasp_msg_MODE_PAPER;
  m.time_budget_s = 10;
  m.deadline_unix_s = 2e9;
  m.epoch_unix_s = 1e9;
  return m;
}

TEST(IdControlCharacters, PrintableIdsPass) {
  EXPECT_EQ(ValidateWorkRequest(WorkRequest("node17-3")), "");
  EXPECT_EQ(ValidateWorkerStatus(WorkerStatus("w \xc3\xa9t\xc3\xa9", "node17")), "");  // UTF-8 and a space
  EXPECT_EQ(ValidatePlanRequest(PlanRequest("plan-1", "r1")), "");
}

TEST(IdControlCharacters, ANewlineInAWorkerIdIsRefusedNamingTheField) {
  EXPECT_EQ(ValidateWorkRequest(WorkRequest("w1\n2026-01-01T00:00:00.000Z coordinator: forged")),
            "WorkRequest.worker_id: control character 0x0a at offset 2");
  EXPECT_EQ(ValidateWorkerStatus(WorkerStatus("w1\r", "h")), "WorkerStatus.worker_id: control character 0x0d at offset 2");
  EXPECT_EQ(ValidateWorkerStatus(WorkerStatus("w1", "h\x1b[31m")), "WorkerStatus.host: control character 0x1b at offset 1");
}

TEST(IdControlCharacters, EveryControlCharacterInARequestIdIsRefused) {
  for (int ch = 1; ch < 0x20; ++ch) {
    const std::string id = std::string("r") + static_cast<char>(ch) + "x";
    EXPECT_NE(ValidatePlanRequest(PlanRequest("c", id)).find("PlanRequest.request_id: control character"),
              std::string::npos)
        << ch;
  }
  EXPECT_NE(ValidatePlanRequest(PlanRequest("c\x7f", "r")).find("PlanRequest.client_id: control character 0x7f"),
            std::string::npos);
}

}  // namespace
}  // namespace spingrasp::dds
