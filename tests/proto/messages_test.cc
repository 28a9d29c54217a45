// Round trip of every protocol message through Cyclone DDS (writer and reader in two participants
// of one process: the sample is serialized and deserialized), with every field compared; plus the
// serialized size of a paper-sized TaskResult for the benchmark notes.
#include <dds/ddsi/ddsi_serdata.h>

#include <cstdio>

#include "proto/messages.h"
#include "proto/validate.h"
#include "tests/proto/test_support.h"

namespace spingrasp::dds {
namespace {

using testing::ExpectEqual;
using testing::TakeAtLeast;
using testing::TestDomain;

constexpr auto kTimeout = std::chrono::seconds(10);

// Writes `sent` from one participant and returns what a reader in another participant took.
template <typename T>
Owned<T> RoundTrip(const Owned<T>& sent) {
  Participant writer_side(TestDomain());
  Participant reader_side(TestDomain());
  Topic<T> writer_topic(writer_side);
  Topic<T> reader_topic(reader_side);
  Writer<T> writer(writer_side, writer_topic);
  Reader<T> reader(reader_side, reader_topic);
  EXPECT_TRUE(WaitForReaders(writer, 1, kTimeout));
  writer.Write(*sent);
  std::vector<Owned<T>> received = TakeAtLeast(reader, 1, kTimeout);
  if (received.size() != 1) {
    ADD_FAILURE() << "received " << received.size() << " samples, expected 1";
    return Owned<T>();
  }
  return std::move(received[0]);
}

TEST(MessageRoundTrip, ScenarioAnnouncement) {
  auto sent = testing::MakeScenarioAnnouncement(1);
  ExpectEqual(*sent, *RoundTrip(sent));
}

TEST(MessageRoundTrip, WorkerStatus) {
  auto sent = testing::MakeWorkerStatus(2);
  ExpectEqual(*sent, *RoundTrip(sent));
}

TEST(MessageRoundTrip, WorkRequest) {
  auto sent = testing::MakeWorkRequest(3);
  ExpectEqual(*sent, *RoundTrip(sent));
}

TEST(MessageRoundTrip, TaskAssignment) {
  auto sent = testing::MakeTaskAssignment(4);
  ExpectEqual(*sent, *RoundTrip(sent));
}

TEST(MessageRoundTrip, TaskResultPaperSize) {
  auto sent = testing::MakeTaskResult(5, 100, 14);
  ExpectEqual(*sent, *RoundTrip(sent));
}

TEST(MessageRoundTrip, TaskResultAtFullBounds) {
  auto sent = testing::MakeTaskResult(6, spingrasp_msg_MAX_RESULT_STARTS, spingrasp_msg_MAX_PARAMS);
  ExpectEqual(*sent, *RoundTrip(sent));
}

TEST(MessageRoundTrip, TaskResultWithErrorAndNoStarts) {
  auto sent = testing::MakeTaskResult(7, 0, 0);
  SetString(sent->error, "solver crashed: MUMPS returned -9", "error");
  ExpectEqual(*sent, *RoundTrip(sent));
}

TEST(MessageRoundTrip, ResultAck) {
  auto sent = testing::MakeResultAck(8);
  ExpectEqual(*sent, *RoundTrip(sent));
}

TEST(MessageRoundTrip, CoordinatorStatus) {
  auto sent = testing::MakeCoordinatorStatus(9);
  ExpectEqual(*sent, *RoundTrip(sent));
}

TEST(MessageRoundTrip, PlanRequest) {
  auto sent = testing::MakePlanRequest(10);
  ExpectEqual(*sent, *RoundTrip(sent));
}

TEST(MessageRoundTrip, PlanReplyAtFullBounds) {
  auto sent = testing::MakePlanReply(11, spingrasp_msg_MAX_TRAJECTORY_SAMPLES, spingrasp_msg_MAX_PARAMS);
  ExpectEqual(*sent, *RoundTrip(sent));
}

TEST(MessageRoundTrip, ReceivedSamplesValidate) {
  // The validators accept what the factories build, after the wire as before it.
  EXPECT_EQ(ValidateScenarioAnnouncement(*RoundTrip(testing::MakeScenarioAnnouncement(21))), "");
  EXPECT_EQ(ValidateTaskResult(*RoundTrip(testing::MakeTaskResult(22, 100, 14)), {100, 14, 14}), "");
  EXPECT_EQ(ValidatePlanReply(*RoundTrip(testing::MakePlanReply(23, 50, 14)), {14, 14}), "");
}

// The size function (the writer's serializer run directly) against the size of the serialized sample
// the reader actually received (dds_takecdr), for a TaskResult as the paper's setup makes it: 100
// starts, 14 + 14 spline parameters each.
TEST(MessageSize, TaskResultWith100StartsOf14Plus14Params) {
  auto result = testing::MakeTaskResult(31, 100, 14);
  const size_t computed = SerializedSize(*result);

  Participant participant(TestDomain());
  Topic<spingrasp_msg_TaskResult> topic(participant);
  Writer<spingrasp_msg_TaskResult> writer(participant, topic);
  Reader<spingrasp_msg_TaskResult> reader(participant, topic);
  ASSERT_TRUE(WaitForReaders(writer, 1, kTimeout));
  writer.Write(*result);

  size_t received_size = 0;
  const auto start = std::chrono::steady_clock::now();
  while (received_size == 0 && std::chrono::steady_clock::now() - start < kTimeout) {
    ddsi_serdata* serdata = nullptr;
    dds_sample_info_t info;
    const int32_t n = Check(dds_takecdr(reader.handle(), &serdata, 1, &info, DDS_ANY_STATE), "dds_takecdr");
    if (n == 1) {
      if (info.valid_data) received_size = ddsi_serdata_size(serdata);
      ddsi_serdata_unref(serdata);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  EXPECT_EQ(computed, received_size);
  std::printf("[ size     ] TaskResult, 100 starts x (14 + 14) params: %zu bytes CDR (%.1f bytes per start)\n",
              computed, static_cast<double>(computed) / 100.0);
  auto reply = testing::MakePlanReply(32, spingrasp_msg_MAX_TRAJECTORY_SAMPLES, 14);
  std::printf("[ size     ] PlanReply, 4096 joint samples, 14 + 14 params: %zu bytes CDR\n", SerializedSize(*reply));
  RecordProperty("task_result_100x14_bytes", static_cast<int>(computed));
}

}  // namespace
}  // namespace spingrasp::dds
