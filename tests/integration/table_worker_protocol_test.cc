// A real spingrasp-worker against this test playing the coordinator over DDS: the worker rejects a
// scenario announcement whose content does not hash to its key, asks for work only once it holds a
// scenario, refuses (with an error result, never rows) assignments from another build, for a
// scenario it does not hold, with unreadable solver options or with a deadline out of range, runs a
// valid one with the real planner, and re-sends that result until it is acknowledged.
#include <chrono>
#include <csignal>

#include "planner/model/scenario.h"
#include "proto/messages.h"
#include "proto/validate.h"
#include "protocol/build_version.h"
#include "protocol/solver_options.h"
#include "tests/integration/table_support.h"

namespace spingrasp::integration {
namespace {

class TableWorkerProtocolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const dds_domainid_t domain = TestEnv::Domain();
    participant = std::make_unique<dds::Participant>(domain);
    announcement_writer = std::make_unique<TopicWriter<spingrasp_msg_ScenarioAnnouncement>>(*participant);
    assignment_writer = std::make_unique<TopicWriter<spingrasp_msg_TaskAssignment>>(*participant);
    ack_writer = std::make_unique<TopicWriter<spingrasp_msg_ResultAck>>(*participant);
    request_reader = std::make_unique<TopicReader<spingrasp_msg_WorkRequest>>(*participant);
    result_reader = std::make_unique<TopicReader<spingrasp_msg_TaskResult>>(*participant);
    status_reader = std::make_unique<TopicReader<spingrasp_msg_WorkerStatus>>(*participant);
  }
  void TearDown() override {
    if (HasFailure()) DumpLogs({worker.get()});
  }

  void Announce(const std::string& hash, const std::string& content) {
    spingrasp_msg_ScenarioAnnouncement a{};
    dds::SetString(a.scenario_hash, hash, "scenario_hash");
    dds::SetString(a.name, "reference", "name");
    a.content = const_cast<char*>(content.c_str());
    dds::SetString(a.build_version, protocol::BuildVersion(), "build_version");
    announcement_writer->Write(a);
  }

  // An assignment of task `task_id` (1 start, a 3-iteration budget) to the worker under test.
  spingrasp_msg_TaskAssignment Assignment(std::int64_t task_id, const std::string& hash, const std::string& build,
                                          const std::string& solver_options) {
    spingrasp_msg_TaskAssignment m{};
    dds::SetString(m.worker_id, kWorker, "worker_id");
    m.table_id = 5;
    m.task_id = task_id;
    m.attempt = 1;
    m.phi1_deg = 60;
    m.phi2_deg = 45;
    m.phi3_deg = 90;
    m.spin_deg_s = -4;
    m.n_starts = 1;
    m.seed = 3;
    dds::SetString(m.scenario_hash, hash, "scenario_hash");
    solver_text = solver_options;
    m.solver_options = const_cast<char*>(solver_text.c_str());
    m.lease_deadline_unix_s = 4e9;
    dds::SetString(m.build_version, build, "build_version");
    return m;
  }

  // Waits for a TaskResult of `task_id` (without acknowledging it).
  std::optional<dds::Owned<spingrasp_msg_TaskResult>> NextResult(std::int64_t task_id, Seconds timeout) {
    std::optional<dds::Owned<spingrasp_msg_TaskResult>> out;
    WaitUntil(
        [&] {
          for (auto& r : result_reader->Take()) {
            if (r->task_id == task_id && !out) out = std::move(r);
          }
          return out.has_value();
        },
        timeout);
    return out;
  }

  void Ack(const spingrasp_msg_TaskResult& r, spingrasp_msg_AckOutcome outcome) {
    spingrasp_msg_ResultAck a{};
    a.table_id = r.table_id;
    a.task_id = r.task_id;
    a.attempt = r.attempt;
    dds::SetString(a.worker_id, kWorker, "worker_id");
    a.outcome = outcome;
    a.message = const_cast<char*>("from the test");
    ack_writer->Write(a);
  }

  static constexpr const char* kWorker = "protocol-w1";
  std::string solver_text;
  std::unique_ptr<Process> worker;
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<TopicWriter<spingrasp_msg_ScenarioAnnouncement>> announcement_writer;
  std::unique_ptr<TopicWriter<spingrasp_msg_TaskAssignment>> assignment_writer;
  std::unique_ptr<TopicWriter<spingrasp_msg_ResultAck>> ack_writer;
  std::unique_ptr<TopicReader<spingrasp_msg_WorkRequest>> request_reader;
  std::unique_ptr<TopicReader<spingrasp_msg_TaskResult>> result_reader;
  std::unique_ptr<TopicReader<spingrasp_msg_WorkerStatus>> status_reader;
};

double UnixNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

TEST_F(TableWorkerProtocolTest, RefusesWhatItCannotRunAndResendsResultsUntilAcknowledged) {
  const Scenario scenario = LoadScenario(TestEnv::Source("scenarios/reference/scenario.yaml"));
  const std::string hash = scenario.content_hash;
  SolverOptions budget = SolverOptions::TableGeneration();
  budget.max_iterations = 3;
  const std::string solver = protocol::SolverOptionsToJson(budget).dump();

  worker = StartWorker(kWorker);
  ASSERT_TRUE(dds::WaitForReaders(*announcement_writer, 1, std::chrono::seconds(60)));
  ASSERT_TRUE(dds::WaitForReaders(*assignment_writer, 1, std::chrono::seconds(60)));
  ASSERT_TRUE(dds::WaitForReaders(*ack_writer, 1, std::chrono::seconds(60)));
  // Matched both ways before anything is judged absent: a request written before the match is lost.
  ASSERT_TRUE(dds::WaitForWriters(*request_reader, 1, std::chrono::seconds(60)));
  ASSERT_TRUE(dds::WaitForWriters(*status_reader, 1, std::chrono::seconds(60)));

  // An announcement whose key is not the content's hash is not taken; the worker asks for nothing.
  const std::string forged(64, 'a');
  Announce(forged, scenario.content);
  ASSERT_TRUE(WaitUntil([&] { return !LinesWith(worker->Log(), "rejected scenario announcement " + forged).empty(); },
                        Seconds(30)));
  EXPECT_NE(worker->Log().find("the content's SHA-256 is " + hash), std::string::npos);
  // "Asks for nothing" is judged once the worker's loop has gone round past the rejection: its
  // heartbeat status and its work request come from the same loop (heartbeat, then request), so the
  // second status written after the rejection is written after any request that iteration made; the
  // third leaves a heartbeat period for a lost request datagram's retransmission.
  const double rejected_by = UnixNow();
  int statuses_after = 0;
  ASSERT_TRUE(WaitUntil(
      [&] {
        for (const auto& st : status_reader->Take()) {
          if (dds::GetString(st->worker_id) == kWorker && st->timestamp_unix_s > rejected_by) ++statuses_after;
        }
        return statuses_after >= 3;
      },
      Seconds(30)))
      << "the worker sent " << statuses_after << " statuses after the rejection";
  EXPECT_TRUE(request_reader->Take().empty()) << "a worker without a scenario asks for no work";

  // The real one is taken; the work requests then list its hash and this build.
  Announce(hash, scenario.content);
  std::vector<std::string> hashes;
  ASSERT_TRUE(WaitUntil(
      [&] {
        for (const auto& r : request_reader->Take()) {
          EXPECT_EQ(dds::ValidateWorkRequest(*r), "");
          EXPECT_EQ(dds::GetString(r->build_version), protocol::BuildVersion());
          hashes = dds::GetScenarioHashes(*r);
        }
        return !hashes.empty();
      },
      Seconds(30)));
  EXPECT_EQ(hashes, std::vector<std::string>{hash});

  // Refusals: an error result naming the reason, no starts.
  struct Refusal {
    std::int64_t task_id;
    std::string hash, build, solver_options;
    const char* reason;
  };
  const Refusal refusals[] = {
      {1, hash, "0.0.0-other", solver, "build version '0.0.0-other' differs"},
      {2, std::string(64, 'f'), protocol::BuildVersion(), solver, "is not held by this worker"},
      {3, hash, protocol::BuildVersion(), "{\"preset\": \"fast\"}", "unusable solver options"},
  };
  for (const Refusal& r : refusals) {
    SCOPED_TRACE(r.reason);
    assignment_writer->Write(Assignment(r.task_id, r.hash, r.build, r.solver_options));
    auto result = NextResult(r.task_id, Seconds(30));
    ASSERT_TRUE(result.has_value());
    EXPECT_NE(std::string(dds::GetString((*result)->error)).find(r.reason), std::string::npos)
        << dds::GetString((*result)->error);
    EXPECT_EQ((*result)->starts._length, 0u);
    EXPECT_EQ(dds::ValidateTaskResult(**result), "");
    Ack(**result, spingrasp_msg_ACK_COMMITTED);
    ASSERT_TRUE(WaitUntil(
        [&] { return !LinesWith(worker->Log(), "ack committed table=5 task=" + std::to_string(r.task_id)).empty(); },
        Seconds(30)));
  }

  // A deadline outside [1, 1e7] s is refused the same way, naming the assignment's field.
  {
    spingrasp_msg_TaskAssignment bad_deadline = Assignment(9, hash, protocol::BuildVersion(), solver);
    bad_deadline.attempt_timeout_s = -5.0;
    assignment_writer->Write(bad_deadline);
    auto result = NextResult(9, Seconds(30));
    ASSERT_TRUE(result.has_value());
    EXPECT_NE(std::string(dds::GetString((*result)->error)).find("TaskAssignment.attempt_timeout_s"), std::string::npos)
        << dds::GetString((*result)->error);
    EXPECT_EQ((*result)->starts._length, 0u);
    Ack(**result, spingrasp_msg_ACK_COMMITTED);
    ASSERT_TRUE(WaitUntil([&] { return !LinesWith(worker->Log(), "ack committed table=5 task=9").empty(); },
                          Seconds(30)));
  }

  // A valid assignment runs with the real planner; its result comes again until acknowledged.
  assignment_writer->Write(Assignment(4, hash, protocol::BuildVersion(), solver));
  auto first = NextResult(4, Seconds(120));
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(dds::GetString((*first)->error), "");
  dds::TaskResultExpectations expect;
  expect.n_starts = 1;
  EXPECT_EQ(dds::ValidateTaskResult(**first, expect), "");
  const spingrasp_msg_StartOutcome& s = (*first)->starts._buffer[0];
  const GraspTask task = GraspTask::FromDegrees(60, 45, 90, -4);
  EXPECT_EQ(s.seed, StartSeed(3, task, 0));
  EXPECT_LE(s.iterations_approach, 3);
  auto again = NextResult(4, Seconds(30));
  ASSERT_TRUE(again.has_value()) << "an unacknowledged result is sent again";
  EXPECT_EQ((*again)->starts._buffer[0].seed, s.seed);
  EXPECT_EQ(dds::ToVector((*again)->starts._buffer[0].p1), dds::ToVector(s.p1));
  Ack(**again, spingrasp_msg_ACK_COMMITTED);
  ASSERT_TRUE(WaitUntil([&] { return !LinesWith(worker->Log(), "ack committed table=5 task=4").empty(); }, Seconds(30)));
  EXPECT_FALSE(LinesWith(worker->Log(), "re-sent the result of table 5 task 4").empty());

  worker->Signal(SIGTERM);
  EXPECT_EQ(worker->WaitExit(Seconds(60)), std::optional<int>(0));
  // Three refusals, the deadline out of range and the run.
  EXPECT_FALSE(LinesWith(worker->Log(), "stopped after 5 acknowledged tasks").empty());
}

}  // namespace
}  // namespace spingrasp::integration
