// Two processes over loopback. First, a forked child (playing a worker) writes a paper-sized TaskResult and
// a full-size PlanReply (fragmented on the wire) and re-sends the result until the parent
// (playing the coordinator) acknowledges it; the parent compares every field and acknowledges only
// once the child's ack reader is matched. Second, a child killed with SIGKILL: its instance goes
// NOT_ALIVE_NO_WRITERS when its participant lease expires. Its own executable: each fork happens
// while this process has no DDS entity (Cyclone's threads do not survive fork).
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <csignal>
#include <thread>

#include "proto/messages.h"
#include "proto/validate.h"
#include "tests/proto/test_support.h"

namespace spingrasp::dds {
namespace {

using testing::TestDomain;

constexpr uint64_t kSeed = 77;
constexpr uint32_t kStarts = 100;
constexpr uint32_t kParams = 14;
constexpr auto kTimeout = std::chrono::seconds(30);

enum ChildExit { kAcknowledged = 0, kNoMatch = 2, kNoAck = 3, kWrongAck = 4, kException = 5 };

int RunChild(dds_domainid_t domain) {
  try {
    Participant participant(domain);
    Topic<spingrasp_msg_TaskResult> result_topic(participant);
    Topic<spingrasp_msg_PlanReply> reply_topic(participant);
    Topic<spingrasp_msg_ResultAck> ack_topic(participant);
    Writer<spingrasp_msg_TaskResult> result_writer(participant, result_topic);
    Writer<spingrasp_msg_PlanReply> reply_writer(participant, reply_topic);
    Reader<spingrasp_msg_ResultAck> ack_reader(participant, ack_topic);
    ReadCondition ack_arrived(ack_reader);
    WaitSet waitset(participant);
    waitset.Attach(ack_arrived, 1);

    if (!WaitForReaders(result_writer, 1, kTimeout) || !WaitForReaders(reply_writer, 1, kTimeout)) return kNoMatch;
    const auto result = testing::MakeTaskResult(kSeed, kStarts, kParams);
    const auto reply = testing::MakePlanReply(kSeed, spingrasp_msg_MAX_TRAJECTORY_SAMPLES, kParams);
    reply_writer.Write(*reply);
    result_writer.Write(*result);

    const auto start = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - start < kTimeout) {
      if (waitset.Wait(std::chrono::seconds(1)).empty()) {
        result_writer.Write(*result);  // at-least-once: re-send until acknowledged
        continue;
      }
      for (const auto& ack : ack_reader.Take()) {
        const bool matches = ack->table_id == result->table_id && ack->task_id == result->task_id &&
                             ack->attempt == result->attempt && ack->outcome == spingrasp_msg_ACK_COMMITTED;
        return matches ? kAcknowledged : kWrongAck;
      }
    }
    return kNoAck;
  } catch (...) {
    return kException;
  }
}

// Waits for the child to exit (killing it after `timeout`) and returns its wait status.
int ReapChild(pid_t child, std::chrono::seconds timeout) {
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  while (waitpid(child, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() - start > timeout) {
      kill(child, SIGKILL);
      waitpid(child, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return status;
}

// Kills and reaps the child if the parent leaves the test early (a failed ASSERT).
struct ChildGuard {
  pid_t pid;
  ~ChildGuard() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
};

TEST(ForkedPeer, ChildWritesResultAndReplyParentReadsAndAcknowledges) {
  const dds_domainid_t domain = TestDomain();  // sets CYCLONEDDS_URI, inherited by the child
  const pid_t child = fork();
  ASSERT_NE(child, -1);
  if (child == 0) _exit(RunChild(domain));

  ChildGuard guard{child};
  int child_status = 0;
  {
    Participant participant(domain);
    Topic<spingrasp_msg_TaskResult> result_topic(participant);
    Topic<spingrasp_msg_PlanReply> reply_topic(participant);
    Topic<spingrasp_msg_ResultAck> ack_topic(participant);
    Reader<spingrasp_msg_TaskResult> result_reader(participant, result_topic);
    Reader<spingrasp_msg_PlanReply> reply_reader(participant, reply_topic);
    Writer<spingrasp_msg_ResultAck> ack_writer(participant, ack_topic);

    const auto expected_result = testing::MakeTaskResult(kSeed, kStarts, kParams);
    const auto expected_reply = testing::MakePlanReply(kSeed, spingrasp_msg_MAX_TRAJECTORY_SAMPLES, kParams);
    std::vector<Owned<spingrasp_msg_TaskResult>> results = testing::TakeAtLeast(result_reader, 1, kTimeout);
    std::vector<Owned<spingrasp_msg_PlanReply>> replies = testing::TakeAtLeast(reply_reader, 1, kTimeout);
    ASSERT_GE(results.size(), 1u);
    ASSERT_EQ(replies.size(), 1u);
    EXPECT_EQ(ValidateTaskResult(*results[0], {kStarts, kParams, kParams}), "");
    testing::ExpectEqual(*expected_result, *results[0]);
    testing::ExpectEqual(*expected_reply, *replies[0]);

    // The child's ack reader exists before it writes, but its match may reach us later than its
    // data did: an ack written before that is lost.
    ASSERT_TRUE(WaitForReaders(ack_writer, 1, kTimeout));
    Owned<spingrasp_msg_ResultAck> ack;
    ack->table_id = results[0]->table_id;
    ack->task_id = results[0]->task_id;
    ack->attempt = results[0]->attempt;
    SetString(ack->worker_id, GetString(results[0]->worker_id), "worker_id");
    ack->outcome = spingrasp_msg_ACK_COMMITTED;
    SetString(ack->message, "", "message");
    ack_writer.Write(*ack);
    child_status = ReapChild(child, kTimeout);  // keep the participant until the child is done
    guard.pid = -1;
  }
  ASSERT_TRUE(WIFEXITED(child_status)) << "child killed or crashed, status " << child_status;
  EXPECT_EQ(WEXITSTATUS(child_status), kAcknowledged);
}

// A worker that dies says no goodbye: the coordinator learns it from the instance state once the
// worker's participant lease (5 s in deploy/cyclonedds-loopback.xml) expires.
TEST(ForkedPeer, KilledWritersInstanceBecomesNoWriters) {
  const dds_domainid_t domain = TestDomain();
  const auto status = testing::MakeWorkerStatus(kSeed);
  const pid_t child = fork();
  ASSERT_NE(child, -1);
  if (child == 0) {
    try {
      Participant participant(domain);
      Topic<spingrasp_msg_WorkerStatus> topic(participant);
      Writer<spingrasp_msg_WorkerStatus> writer(participant, topic);
      if (!WaitForReaders(writer, 1, kTimeout)) _exit(kNoMatch);
      writer.Write(*status);
      std::this_thread::sleep_for(kTimeout);  // until killed
      _exit(kNoAck);
    } catch (...) {
      _exit(kException);
    }
  }
  ChildGuard guard{child};

  Participant participant(domain);
  Topic<spingrasp_msg_WorkerStatus> topic(participant);
  Reader<spingrasp_msg_WorkerStatus> reader(participant, topic);
  std::vector<Owned<spingrasp_msg_WorkerStatus>> heartbeats = testing::TakeAtLeast(reader, 1, kTimeout);
  ASSERT_EQ(heartbeats.size(), 1u);
  testing::ExpectEqual(*status, *heartbeats[0]);

  ASSERT_EQ(kill(child, SIGKILL), 0);
  int child_status = 0;
  waitpid(child, &child_status, 0);
  guard.pid = -1;
  ASSERT_TRUE(WIFSIGNALED(child_status));

  std::vector<Received<spingrasp_msg_WorkerStatus>> lost;
  const auto start = std::chrono::steady_clock::now();
  while (lost.empty() && std::chrono::steady_clock::now() - start < kTimeout) {
    lost = reader.TakeWithInfo(64, DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_NOT_ALIVE_NO_WRITERS_INSTANCE_STATE);
    if (lost.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_FALSE(lost[0].valid());
  EXPECT_EQ(lost[0].info.instance_state, DDS_IST_NOT_ALIVE_NO_WRITERS);
  EXPECT_EQ(GetString(lost[0].sample->worker_id), GetString(status->worker_id));
  std::printf("[ lease    ] killed writer noticed after %.1f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

}  // namespace
}  // namespace spingrasp::dds
