// Tests of the RAII layer over real Cyclone DDS on loopback, within one process: matched-endpoint
// waits, waitsets and conditions, the shutdown signal hook, transient-local late joiners, instance
// state notifications, QoS argument checks and the error paths.
#include "proto/dds.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <thread>

#include "proto/messages.h"
#include "tests/proto/test_support.h"
#include "tests/support/dds_test_domain.h"

namespace spingrasp::dds {
namespace {

using testing::TakeAtLeast;
using testing::TestDomain;

constexpr auto kTimeout = std::chrono::seconds(10);
constexpr auto kShort = std::chrono::milliseconds(200);

using Announcement = spingrasp_msg_ScenarioAnnouncement;
using Status = spingrasp_msg_WorkerStatus;
using Reply = spingrasp_msg_PlanReply;

TEST(DdsLayer, WaitForReadersTimesOutAloneAndSucceedsOnceAReaderExists) {
  Participant writer_side(TestDomain());
  Topic<Status> topic(writer_side, "test_wait_for_readers");
  Writer<Status> writer(writer_side, topic);
  EXPECT_EQ(writer.MatchedReaders(), 0u);
  EXPECT_FALSE(WaitForReaders(writer, 1, kShort));

  Participant reader_side(TestDomain());
  Topic<Status> reader_topic(reader_side, "test_wait_for_readers");
  Reader<Status> reader(reader_side, reader_topic);
  EXPECT_TRUE(WaitForReaders(writer, 1, kTimeout));
  EXPECT_TRUE(WaitForWriters(reader, 1, kTimeout));
  EXPECT_FALSE(WaitForReaders(writer, 2, kShort));
}

TEST(DdsLayer, WaitForReaderWithUserDataWaitsForThatClientsReader) {
  Participant daemon(TestDomain());
  Topic<Reply> topic(daemon, "test_user_data");
  Writer<Reply> writer(daemon, topic);

  Participant client(TestDomain());
  Topic<Reply> client_topic(client, "test_user_data");
  Reader<Reply> reader(client, client_topic, MessageTraits<Reply>::DefaultQos().UserData("client-A"));

  EXPECT_TRUE(WaitForReaderWithUserData(writer, "client-A", kTimeout));
  EXPECT_FALSE(WaitForReaderWithUserData(writer, "client-B", kShort));
  EXPECT_FALSE(WaitForReaderWithUserData(writer, "client-", kShort));
}

TEST(DdsLayer, GuardConditionWakesWaitSet) {
  Participant participant(TestDomain());
  GuardCondition guard(participant);
  GuardCondition other(participant);
  WaitSet waitset(participant);
  waitset.Attach(guard, 7);
  waitset.Attach(other, 8);

  EXPECT_TRUE(waitset.Wait(kShort).empty());  // nothing triggered: times out
  std::thread trigger([&guard] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    guard.Trigger();
  });
  const std::vector<dds_attach_t> woken = waitset.Wait(kTimeout);
  trigger.join();
  ASSERT_EQ(woken.size(), 1u);
  EXPECT_EQ(woken[0], 7);
  EXPECT_TRUE(guard.TakeTriggered());
  EXPECT_FALSE(guard.Triggered());
  EXPECT_FALSE(other.Triggered());
}

TEST(DdsLayer, ReadConditionWakesWaitSetOnData) {
  Participant participant(TestDomain());
  Topic<Status> topic(participant, "test_read_condition");
  Writer<Status> writer(participant, topic);
  Reader<Status> reader(participant, topic);
  ReadCondition has_data(reader);
  WaitSet waitset(participant);
  waitset.Attach(has_data, 1);
  ASSERT_TRUE(WaitForReaders(writer, 1, kTimeout));

  EXPECT_TRUE(waitset.Wait(kShort).empty());
  auto status = testing::MakeWorkerStatus(1);
  writer.Write(*status);
  ASSERT_EQ(waitset.Wait(kTimeout), std::vector<dds_attach_t>{1});
  std::vector<Owned<Status>> taken = reader.Take();
  ASSERT_EQ(taken.size(), 1u);
  testing::ExpectEqual(*status, *taken[0]);
  EXPECT_TRUE(waitset.Wait(kShort).empty());  // taken: the condition no longer holds
}

TEST(DdsLayer, ShutdownSignalTurnsSigtermIntoGuardTrigger) {
  Participant participant(TestDomain());
  GuardCondition guard(participant);
  WaitSet waitset(participant);
  waitset.Attach(guard, 42);
  {
    ShutdownSignal shutdown(guard);
    EXPECT_THROW(ShutdownSignal second(guard), std::logic_error);
    EXPECT_EQ(shutdown.signal_number(), 0);
    ASSERT_EQ(raise(SIGTERM), 0);
    ASSERT_EQ(waitset.Wait(kTimeout), std::vector<dds_attach_t>{42});
    EXPECT_EQ(shutdown.signal_number(), SIGTERM);
    EXPECT_TRUE(guard.TakeTriggered());

    ASSERT_EQ(raise(SIGINT), 0);
    ASSERT_EQ(waitset.Wait(kTimeout), std::vector<dds_attach_t>{42});
    EXPECT_EQ(shutdown.signal_number(), SIGINT);
  }
  // Uninstalled: the previous (default) handlers are back, and a new instance may be installed.
  struct sigaction current;
  ASSERT_EQ(sigaction(SIGTERM, nullptr, &current), 0);
  EXPECT_EQ(current.sa_handler, SIG_DFL);
  EXPECT_NO_THROW(ShutdownSignal again(guard));
}

TEST(DdsLayer, TransientLocalLateJoinerGetsLatestAnnouncementPerHash) {
  Participant coordinator(TestDomain());
  Topic<Announcement> topic(coordinator, "test_late_joiner");
  Writer<Announcement> writer(coordinator, topic);
  auto first = testing::MakeScenarioAnnouncement(1);
  auto second = testing::MakeScenarioAnnouncement(2);
  auto first_updated = testing::MakeScenarioAnnouncement(3);
  SetString(first_updated->scenario_hash, GetString(first->scenario_hash), "scenario_hash");
  writer.Write(*first);
  writer.Write(*second);
  writer.Write(*first_updated);  // same key: replaces `first` in the durability service

  Participant worker(TestDomain());  // joins after every write
  Topic<Announcement> worker_topic(worker, "test_late_joiner");
  Reader<Announcement> reader(worker, worker_topic);
  std::vector<Owned<Announcement>> received = TakeAtLeast(reader, 2, kTimeout);
  ASSERT_EQ(received.size(), 2u);
  // Nothing else was kept: a live sample written now (same writer, reliable, in order) arrives after
  // any history still on its way, so it must come alone. (A fixed wait would pass vacuously when late.)
  auto sentinel = testing::MakeScenarioAnnouncement(4);
  writer.Write(*sentinel);
  const std::vector<Owned<Announcement>> after = TakeAtLeast(reader, 1, kTimeout);
  ASSERT_EQ(after.size(), 1u) << "only the latest sample per hash is kept";
  EXPECT_EQ(GetString(after[0]->scenario_hash), GetString(sentinel->scenario_hash));
  const bool second_first = GetString(received[0]->scenario_hash) == GetString(second->scenario_hash);
  testing::ExpectEqual(*second, *received[second_first ? 0 : 1]);
  testing::ExpectEqual(*first_updated, *received[second_first ? 1 : 0]);
}

// Instance state changes reach the reader as invalid samples carrying only the key: an explicit
// dispose as NOT_ALIVE_DISPOSED, a deleted writer (WorkerStatus's preset does not autodispose) as
// NOT_ALIVE_NO_WRITERS, as a killed one does once its lease expires (fork_test.cc).
TEST(DdsLayer, DisposeAndDeletedWriterArriveAsInvalidSamplesWithTheKey) {
  Participant coordinator(TestDomain());
  Topic<Status> topic(coordinator, "test_instance_states");
  Reader<Status> reader(coordinator, topic);
  auto status = testing::MakeWorkerStatus(5);
  auto other = testing::MakeWorkerStatus(6);
  auto take_invalid = [&reader](uint32_t instance_state) {
    std::vector<Received<Status>> taken;
    const auto start = std::chrono::steady_clock::now();
    while (taken.empty() && std::chrono::steady_clock::now() - start < kTimeout) {
      taken = reader.TakeWithInfo(64, DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE | instance_state);
    }
    return taken;
  };
  {
    Participant worker(TestDomain());
    Topic<Status> worker_topic(worker, "test_instance_states");
    Writer<Status> writer(worker, worker_topic);
    ASSERT_TRUE(WaitForReaders(writer, 1, kTimeout));
    writer.Write(*status);
    writer.Write(*other);
    ASSERT_EQ(TakeAtLeast(reader, 2, kTimeout).size(), 2u);
    writer.Dispose(*status);
    std::vector<Received<Status>> disposed = take_invalid(DDS_NOT_ALIVE_DISPOSED_INSTANCE_STATE);
    ASSERT_EQ(disposed.size(), 1u);
    EXPECT_FALSE(disposed[0].valid());
    EXPECT_EQ(disposed[0].info.instance_state, DDS_IST_NOT_ALIVE_DISPOSED);
    EXPECT_EQ(GetString(disposed[0].sample->worker_id), GetString(status->worker_id));
  }  // the worker's participant goes, and with it the writer of `other`

  std::vector<Received<Status>> gone = take_invalid(DDS_NOT_ALIVE_NO_WRITERS_INSTANCE_STATE);
  ASSERT_EQ(gone.size(), 1u);
  EXPECT_FALSE(gone[0].valid());
  EXPECT_EQ(gone[0].info.instance_state, DDS_IST_NOT_ALIVE_NO_WRITERS);
  EXPECT_EQ(GetString(gone[0].sample->worker_id), GetString(other->worker_id));
  EXPECT_TRUE(reader.Take().empty());  // invalid samples never show up as data
}

TEST(DdsLayer, ReadLeavesSamplesTakeRemovesThem) {
  Participant participant(TestDomain());
  Topic<Status> topic(participant, "test_read_take");
  Writer<Status> writer(participant, topic);
  Reader<Status> reader(participant, topic);
  ASSERT_TRUE(WaitForReaders(writer, 1, kTimeout));
  writer.Write(*testing::MakeWorkerStatus(1));
  std::vector<Received<Status>> read;
  const auto start = std::chrono::steady_clock::now();
  while (read.empty() && std::chrono::steady_clock::now() - start < kTimeout) read = reader.ReadWithInfo();
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0].info.sample_state, DDS_SST_NOT_READ);
  std::vector<Received<Status>> again = reader.ReadWithInfo();
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].info.sample_state, DDS_SST_READ);
  EXPECT_EQ(reader.Take().size(), 1u);
  EXPECT_TRUE(reader.ReadWithInfo().empty());
}

// This process's domain is reserved: its lock cannot be taken by another open file description (another
// test process would find it held and move on to the next domain), and a free one can.
TEST(TestDomainAllocation, TheDomainInUseIsLockedAgainstOtherProcesses) {
  const int domain = static_cast<int>(TestDomain());
  ASSERT_GE(domain, spingrasp::testing::kFirstTestDomain);
  ASSERT_LT(domain, spingrasp::testing::kFirstTestDomain + spingrasp::testing::kTestDomainCount);
  EXPECT_EQ(spingrasp::testing::AllocateTestDomain(), domain);  // once per process
  const int fd = open(spingrasp::testing::TestDomainLockPath(domain).c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  EXPECT_NE(flock(fd, LOCK_EX | LOCK_NB), 0) << "domain " << domain << " is not reserved";
  close(fd);
}

TEST(DdsLayer, InvalidDomainGivesDdsErrorNamingTheFunction) {
  TestDomain();  // the loopback configuration, whatever the domain
  try {
    Participant participant(100000);
    FAIL() << "a participant in domain 100000 was created";
  } catch (const DdsError& e) {
    EXPECT_EQ(e.function(), "dds_create_participant");
    EXPECT_LT(e.code(), 0);
    EXPECT_NE(std::string(e.what()).find("dds_create_participant"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("100000"), std::string::npos) << e.what();
  }
}

TEST(DdsLayer, ReaderOnDeletedParticipantGivesDdsErrorNamingTheFunction) {
  Participant participant(TestDomain());
  Topic<Status> topic(participant, "test_deleted");
  participant.Reset();  // deletes the topic with it
  Participant fresh(TestDomain());
  try {
    Reader<Status> reader(fresh, topic);
    FAIL() << "a reader was created on a deleted topic";
  } catch (const DdsError& e) {
    EXPECT_EQ(e.function(), "dds_create_reader");
    EXPECT_NE(std::string(e.what()).find("dds_create_reader"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Reader<Status>(participant, topic), DdsError);
  GuardCondition guard(fresh);
  guard.Reset();
  try {
    guard.Trigger();
    FAIL() << "a deleted guard condition was triggered";
  } catch (const DdsError& e) {
    EXPECT_EQ(e.function(), "dds_set_guardcondition");
  }
}

TEST(DdsLayer, OversizeSequenceIsRefusedBySetterAndByWrite) {
  Owned<spingrasp_msg_TaskResult> result = testing::MakeTaskResult(1, 1, 14);
  const std::vector<double> too_many(spingrasp_msg_MAX_PARAMS + 1, 1.0);
  try {
    SetSequence(result->starts._buffer[0].p1, too_many, "TaskResult.starts[0].p1");
    FAIL() << "SetSequence accepted " << too_many.size() << " elements";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("TaskResult.starts[0].p1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("64"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ResizeSequence(result->starts, spingrasp_msg_MAX_RESULT_STARTS + 1, "starts"), std::invalid_argument);
  EXPECT_THROW(SetString(result->worker_id, std::string(spingrasp_msg_MAX_ID_LENGTH + 1, 'w'), "worker_id"),
               std::invalid_argument);
  EXPECT_NO_THROW(SetString(result->worker_id, std::string(spingrasp_msg_MAX_ID_LENGTH, 'w'), "worker_id"));

  // A hand-built oversize sequence (bypassing the setter) is refused by the serializer.
  std::vector<double> buffer(spingrasp_msg_MAX_PARAMS + 1, 2.0);
  spingrasp_msg_TaskResult raw = *result;  // shallow copy; only its p1 is changed below
  spingrasp_msg_StartOutcome start = raw.starts._buffer[0];
  start.p1._buffer = buffer.data();
  start.p1._length = start.p1._maximum = static_cast<uint32_t>(buffer.size());
  start.p1._release = false;
  raw.starts._buffer = &start;
  Participant participant(TestDomain());
  Topic<spingrasp_msg_TaskResult> topic(participant, "test_oversize");
  Writer<spingrasp_msg_TaskResult> writer(participant, topic);
  try {
    writer.Write(raw);
    FAIL() << "dds_write accepted an oversize sequence";
  } catch (const DdsError& e) {
    EXPECT_EQ(e.function(), "dds_write");
    EXPECT_EQ(e.code(), DDS_RETCODE_BAD_PARAMETER);
  }
  EXPECT_THROW(SerializedSize(raw), DdsError);
}

TEST(DdsLayer, QosSettersRejectInvalidArguments) {
  EXPECT_THROW(Qos().KeepLast(0), std::invalid_argument);
  EXPECT_THROW(Qos().TransientLocal(0), std::invalid_argument);
  EXPECT_THROW(Qos().Deadline(std::chrono::seconds(-1)), std::invalid_argument);
  EXPECT_NO_THROW(Qos().Reliable(kInfinite).Deadline(kInfinite).AutomaticLiveliness(std::chrono::seconds(3)));
}

TEST(DdsLayer, OwnedSamplesMoveAndReset) {
  Owned<spingrasp_msg_TaskResult> a = testing::MakeTaskResult(1, 3, 4);
  Owned<spingrasp_msg_TaskResult> b = std::move(a);
  EXPECT_EQ(a->starts._length, 0u);
  EXPECT_EQ(a->starts._buffer, nullptr);
  EXPECT_EQ(b->starts._length, 3u);
  b = testing::MakeTaskResult(2, 5, 4);  // frees the previous contents
  EXPECT_EQ(b->starts._length, 5u);
  ResizeSequence(b->starts, 2, "starts");  // frees the five starts (and their p1, p3)
  EXPECT_EQ(b->starts._length, 2u);
  EXPECT_EQ(b->starts._buffer[0].p1._length, 0u);
  b.Reset();
  EXPECT_EQ(GetString(b->error), "");
  EXPECT_EQ(GetString(b->worker_id), "");
}

}  // namespace
}  // namespace spingrasp::dds
