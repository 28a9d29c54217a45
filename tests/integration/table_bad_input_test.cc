// Bad input everywhere (docs/reliability.md item 11): malformed grid and scenario files stop the coordinator with
// exit code 2 and a message naming the file and the field, before the database is created or
// touched; malformed TaskResults and work requests injected on DDS through the proto layer are
// rejected with a clear log line (and a ResultAck saying so), with nothing written.
#include <csignal>
#include <fstream>

#include "planner/model/scenario.h"
#include "proto/messages.h"
#include "protocol/build_version.h"
#include "protocol/status_codes.h"
#include "tests/integration/table_support.h"

namespace spingrasp::integration {
namespace {

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

class TableBadInputTest : public ::testing::Test {
 protected:
  void TearDown() override {
    if (HasFailure()) DumpLogs({coordinator.get()});
  }
  // Runs the coordinator to its exit; returns the exit code (nullopt if it did not exit).
  std::optional<int> RunCoordinator(const CoordinatorArgs& args, const std::string& log_name) {
    coordinator = StartCoordinator(args, log_name);
    return coordinator->WaitExit(Seconds(60));
  }
  std::unique_ptr<Process> coordinator;
};

struct BadGrid {
  const char* name;
  const char* text;
  const char* expected;  // in the error message, after the file name
};

const BadGrid kBadGrids[] = {
    {"not_yaml", "format: spingrasp-grid 1\ncartesian: {points: [[30, 0]\n", "not valid YAML"},
    {"empty", "", "empty file"},
    {"wrong_format", "format: spingrasp-grid 2\ncartesian: {points: [[30, 0]]}\nphi3_deg: [0]\nspin_deg_s: [4]\n",
     ":1: format: expected 'spingrasp-grid 1'"},
    {"missing_phi3", "format: spingrasp-grid 1\ncartesian: {points: [[30, 0]]}\nspin_deg_s: [4]\n", "phi3_deg: missing"},
    {"unknown_key", "format: spingrasp-grid 1\ncartesian: {points: [[30, 0]]}\nphi3: [0]\nphi3_deg: [0]\nspin_deg_s: [4]\n",
     ":3: phi3: unknown key"},
    {"nan", "format: spingrasp-grid 1\ncartesian: {points: [[30, 0]]}\nphi3_deg: [0, .nan]\nspin_deg_s: [4]\n",
     ":3: phi3_deg[1]: must be finite"},
    {"spin_range", "format: spingrasp-grid 1\ncartesian: {points: [[30, 0]]}\nphi3_deg: [0]\nspin_deg_s: [400]\n",
     ":4: spin_deg_s[0]: must be in [-90, 90], got 400"},
    {"point_size", "format: spingrasp-grid 1\ncartesian:\n  points: [[30, 0, 5]]\nphi3_deg: [0]\nspin_deg_s: [4]\n",
     ":3: cartesian.points[0]: expected [phi1_deg, phi2_deg]"},
    {"bad_step", "format: spingrasp-grid 1\ncartesian: {points: [[30, 0]]}\nphi3_deg: {from: 0, to: 315, step: 0}\nspin_deg_s: [4]\n",
     "phi3_deg.step: must be positive"},
    {"twice", "format: spingrasp-grid 1\ncartesian: {points: [[30, 0], [30, 0]]}\nphi3_deg: [0]\nspin_deg_s: [4]\n",
     "appears twice"},
    {"full_turn", "format: spingrasp-grid 1\ncartesian: {points: [[30, 0]]}\nphi3_deg: [0, 360]\nspin_deg_s: [4]\n",
     "grid point (30, 0, 360, 4) is the orientation of (30, 0, 0, 4)"},
    {"text_number", "format: spingrasp-grid 1\ncartesian: {points: [[30, zero]]}\nphi3_deg: [0]\nspin_deg_s: [4]\n",
     "cartesian.points[0][1]: expected a number, got 'zero'"},
};

TEST_F(TableBadInputTest, MalformedGridFilesExitTwoNamingFileAndFieldAndCreateNoDatabase) {
  for (const BadGrid& bad : kBadGrids) {
    SCOPED_TRACE(bad.name);
    CoordinatorArgs args;
    args.grid = TestEnv::Dir() + "/grid_" + bad.name;
    WriteText(args.grid, bad.text);
    args.db = TestEnv::Dir() + "/bad_grid_" + bad.name + "/table.db";
    EXPECT_EQ(RunCoordinator(args, std::string("bad_grid_") + bad.name), std::optional<int>(2));
    const std::string log = coordinator->Log();
    EXPECT_NE(log.find(args.grid), std::string::npos) << "the message names the file: " << log;
    EXPECT_NE(log.find(bad.expected), std::string::npos) << "expected '" << bad.expected << "' in: " << log;
    EXPECT_FALSE(FileExists(args.db));
    EXPECT_FALSE(FileExists(TestEnv::Dir() + "/bad_grid_" + bad.name)) << "not even its folder";
  }
  CoordinatorArgs missing;
  missing.grid = TestEnv::Dir() + "/no_such_grid";
  missing.db = TestEnv::Dir() + "/missing_grid.db";
  EXPECT_EQ(RunCoordinator(missing, "missing_grid"), std::optional<int>(2));
  EXPECT_NE(coordinator->Log().find(missing.grid + ": (file): cannot be read"), std::string::npos);
  EXPECT_FALSE(FileExists(missing.db));
}

TEST_F(TableBadInputTest, MalformedScenarioFilesExitTwoNamingFileAndCreateNoDatabase) {
  // A scenario whose YAML is broken, and one with a value out of range beside a valid URDF.
  const std::string reference = ReadFile(TestEnv::Source("scenarios/reference/scenario.yaml"));
  ASSERT_NE(reference.find("mass: 535.0"), std::string::npos);
  const std::string dir = TestEnv::Dir();
  WriteText(dir + "/servicer.urdf", ReadFile(TestEnv::Source("scenarios/reference/servicer.urdf")));
  std::string negative_mass = reference;
  negative_mass.replace(negative_mass.find("mass: 535.0"), 11, "mass: -3.0");
  WriteText(dir + "/negative_mass.yaml", negative_mass);
  WriteText(dir + "/broken.yaml", reference.substr(0, reference.size() / 2) + "\n  : [\n");
  const std::pair<std::string, std::string> cases[] = {
      {dir + "/negative_mass.yaml", "target.mass"}, {dir + "/broken.yaml", ""}, {dir + "/absent.yaml", ""}};
  for (const auto& [scenario, field] : cases) {
    SCOPED_TRACE(scenario);
    CoordinatorArgs args;
    args.scenario = scenario;
    args.db = dir + "/bad_scenario.db";
    EXPECT_EQ(RunCoordinator(args, "bad_scenario"), std::optional<int>(2));
    const std::string log = coordinator->Log();
    EXPECT_NE(log.find(scenario), std::string::npos) << log;
    if (!field.empty()) {
      EXPECT_NE(log.find(field), std::string::npos) << log;
    }
    EXPECT_FALSE(FileExists(args.db));
  }
}

TEST_F(TableBadInputTest, BadInputLeavesAnExistingDatabaseUnchanged) {
  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/existing.db";
  args.exit_when_done = false;
  coordinator = StartCoordinator(args, "existing_create");
  ASSERT_TRUE(WaitUntil([&] { return !LinesWith(coordinator->Log(), "announced scenario").empty(); }, Seconds(60)));
  coordinator->Signal(SIGTERM);
  ASSERT_EQ(coordinator->WaitExit(Seconds(30)), std::optional<int>(4)) << "stopped before completion";
  ASSERT_FALSE(FileExists(args.db + "-wal")) << "a clean stop checkpoints and removes the WAL";
  const std::string before = ReadFile(args.db);
  ASSERT_FALSE(before.empty());

  CoordinatorArgs bad_grid = args;
  bad_grid.grid = TestEnv::Dir() + "/grid_nan_existing";
  WriteText(bad_grid.grid, kBadGrids[5].text);
  EXPECT_EQ(RunCoordinator(bad_grid, "existing_bad_grid"), std::optional<int>(2));
  CoordinatorArgs bad_scenario = args;
  bad_scenario.scenario = TestEnv::Dir() + "/absent.yaml";
  EXPECT_EQ(RunCoordinator(bad_scenario, "existing_bad_scenario"), std::optional<int>(2));
  EXPECT_EQ(ReadFile(args.db), before) << "the database file changed";
  EXPECT_FALSE(FileExists(args.db + "-wal"));

  // Resuming the table with another spec is refused, naming the differing field.
  CoordinatorArgs other_starts = args;
  other_starts.starts = args.starts + 1;
  EXPECT_EQ(RunCoordinator(other_starts, "existing_conflict"), std::optional<int>(2));
  EXPECT_NE(coordinator->Log().find("starts_per_task"), std::string::npos) << coordinator->Log();
  EXPECT_EQ(QueryInt(args.db, "SELECT count(*) FROM tables"), 1);
  EXPECT_EQ(QueryInt(args.db, "SELECT count(*) FROM tasks WHERE state = 'pending' AND attempts = 0"), 4);
}

// The test plays a misbehaving worker against a real coordinator.
class TableBadMessagesTest : public TableBadInputTest {
 protected:
  void SetUp() override {
    domain = TestEnv::Domain();
    participant = std::make_unique<dds::Participant>(domain);
    result_writer = std::make_unique<TopicWriter<spingrasp_msg_TaskResult>>(*participant);
    request_writer = std::make_unique<TopicWriter<spingrasp_msg_WorkRequest>>(*participant);
    ack_reader = std::make_unique<TopicReader<spingrasp_msg_ResultAck>>(*participant);
    assignment_reader = std::make_unique<TopicReader<spingrasp_msg_TaskAssignment>>(*participant);
  }

  // A TaskResult of `n_starts` well-formed starts with `n_params` parameters each.
  dds::Owned<spingrasp_msg_TaskResult> Result(const std::string& worker, std::int64_t task_id, int attempt,
                                              uint32_t n_starts, uint32_t n_params) {
    dds::Owned<spingrasp_msg_TaskResult> r;
    r->table_id = 1;
    r->task_id = task_id;
    r->attempt = attempt;
    dds::SetString(r->worker_id, worker, "worker_id");
    dds::SetString(r->scenario_hash, scenario_hash, "scenario_hash");
    dds::SetString(r->build_version, protocol::BuildVersion(), "build_version");
    r->elapsed_s = 1.0;
    spingrasp_msg_StartOutcome* s = dds::ResizeSequence(r->starts, n_starts, "starts");
    for (uint32_t i = 0; i < n_starts; ++i) {
      s[i].start_index = static_cast<int32_t>(i);
      s[i].seed = 1000 + i;
      s[i].approach_status = protocol::WireStatus(SolveStatus::kIterationLimit);
      s[i].stabilisation_status = spingrasp_msg_SOLVE_NOT_PLANNED;
      dds::SetSequence(s[i].p1, std::vector<double>(n_params, 0.25), "p1");
      s[i].iterations_approach = 5;
      s[i].time_s = 0.5;
      s[i].worst_violation = 0.1;
    }
    return r;
  }

  // Sends `result` until the coordinator acknowledges it; returns the acknowledgement.
  std::optional<std::pair<spingrasp_msg_AckOutcome, std::string>> SendUntilAcked(const spingrasp_msg_TaskResult& result) {
    std::optional<std::pair<spingrasp_msg_AckOutcome, std::string>> ack;
    WaitUntil(
        [&] {
          for (const auto& a : ack_reader->Take()) {
            if (a->task_id == result.task_id && a->attempt == result.attempt &&
                dds::GetString(a->worker_id) == dds::GetString(result.worker_id)) {
              ack.emplace(a->outcome, std::string(dds::GetString(a->message)));
            }
          }
          if (!ack) result_writer->Write(result);
          return ack.has_value();
        },
        Seconds(30));
    return ack;
  }

  dds_domainid_t domain{};
  std::string scenario_hash;
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<TopicWriter<spingrasp_msg_TaskResult>> result_writer;
  std::unique_ptr<TopicWriter<spingrasp_msg_WorkRequest>> request_writer;
  std::unique_ptr<TopicReader<spingrasp_msg_ResultAck>> ack_reader;
  std::unique_ptr<TopicReader<spingrasp_msg_TaskAssignment>> assignment_reader;
};

TEST_F(TableBadMessagesTest, MalformedResultsAndRequestsAreRejectedWithNothingWritten) {
  CoordinatorArgs args;
  args.db = TestEnv::Dir() + "/bad_messages.db";
  args.exit_when_done = false;
  scenario_hash = LoadScenario(args.scenario).content_hash;
  coordinator = StartCoordinator(args, "bad_messages_coordinator");
  ASSERT_TRUE(dds::WaitForReaders(*result_writer, 1, std::chrono::seconds(60)));
  ASSERT_TRUE(dds::WaitForWriters(*ack_reader, 1, std::chrono::seconds(60)));
  const int n = args.starts;
  constexpr uint32_t kParams = 14;

  struct Case {
    const char* name;
    dds::Owned<spingrasp_msg_TaskResult> result;
    const char* expected;  // in the coordinator's log line and the ack
  };
  std::vector<Case> cases;
  cases.push_back({"nan", Result("intruder", 0, 1, n, kParams), "TaskResult.starts[1].p1[3]: not finite"});
  cases.back().result->starts._buffer[1].p1._buffer[3] = std::nan("");
  cases.push_back({"inf_margin", Result("intruder", 1, 1, n, kParams), "TaskResult.starts[0].gamma_margin: not finite"});
  cases.back().result->starts._buffer[0].gamma_margin = INFINITY;
  cases.push_back({"too_few_starts", Result("intruder", 2, 1, n - 1, kParams), "TaskResult.starts"});
  cases.push_back({"p1_size", Result("intruder", 3, 1, n, kParams - 1), "TaskResult.starts[0].p1"});
  // Out of the enum's range a status cannot travel (Cyclone refuses it on both ends); in range, an
  // approach that was never planned is refused by the protocol.
  cases.push_back(
      {"status", Result("intruder", 0, 1, n, kParams), "TaskResult.starts[0].approach_status: SOLVE_NOT_PLANNED"});
  cases.back().result->starts._buffer[0].approach_status = spingrasp_msg_SOLVE_NOT_PLANNED;
  cases.push_back({"wrong_table", Result("intruder", 0, 1, n, kParams), "table 9 is not served here"});
  cases.back().result->table_id = 9;

  for (Case& c : cases) {
    SCOPED_TRACE(c.name);
    const auto ack = SendUntilAcked(*c.result);
    ASSERT_TRUE(ack.has_value()) << "no acknowledgement";
    EXPECT_EQ(ack->first, spingrasp_msg_ACK_REJECTED);
    EXPECT_NE(ack->second.find(c.expected), std::string::npos) << ack->second;
    const auto lines = LinesWith(coordinator->Log(), "rejected: result table " + std::to_string(c.result->table_id) +
                                                         " task " + std::to_string(c.result->task_id));
    ASSERT_FALSE(lines.empty());
    EXPECT_NE(lines.back().find(c.expected), std::string::npos) << lines.back();
  }
  // A work request from another build gets no task.
  spingrasp_msg_WorkRequest request{};
  dds::SetString(request.worker_id, "old-build", "worker_id");
  dds::SetString(request.build_version, "0.0.0-other", "build_version");
  dds::SetScenarioHashes(request, {scenario_hash});
  ASSERT_TRUE(WaitUntil(
      [&] {
        request_writer->Write(request);
        return !LinesWith(coordinator->Log(), "no task for 'old-build': worker build '0.0.0-other' differs").empty();
      },
      Seconds(30)));
  dds::ClearSequence(request.scenario_hashes);
  for (const auto& a : assignment_reader->Take()) EXPECT_NE(dds::GetString(a->worker_id), "old-build");

  const std::string& db = args.db;
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts"), 0);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'pending' AND attempts = 0 AND error IS NULL "
                         "AND duplicates = 0"),
            4);

  // The same malformation from the holder of a lease counts as a failed attempt (the task does not
  // wait for the lease to run out), still without a row.
  spingrasp_msg_WorkRequest holder{};
  dds::SetString(holder.worker_id, "impostor", "worker_id");
  dds::SetString(holder.build_version, protocol::BuildVersion(), "build_version");
  dds::SetScenarioHashes(holder, {scenario_hash});
  std::optional<std::int64_t> task;
  ASSERT_TRUE(WaitUntil(
      [&] {
        for (const auto& a : assignment_reader->Take()) {
          if (dds::GetString(a->worker_id) == "impostor") task = a->task_id;
        }
        if (!task) request_writer->Write(holder);
        return task.has_value();
      },
      Seconds(30)));
  dds::ClearSequence(holder.scenario_hashes);
  auto nan_result = Result("impostor", *task, 1, n, kParams);
  nan_result->starts._buffer[0].worst_violation = std::nan("");
  const auto ack = SendUntilAcked(*nan_result);
  ASSERT_TRUE(ack.has_value());
  EXPECT_EQ(ack->first, spingrasp_msg_ACK_REJECTED);
  // The coordinator's answer to the first copy: a re-send that crossed its acknowledgement finds the
  // lease gone (and is rejected as not the holder's), and the ack reader keeps the last sample only,
  // so the first answer is read from the coordinator's log, which keeps every one.
  const auto answers = LinesWith(coordinator->Log(), "rejected: result table " + std::to_string(nan_result->table_id) +
                                                         " task " + std::to_string(*task) + " attempt 1 from 'impostor'");
  ASSERT_FALSE(answers.empty());
  EXPECT_NE(answers.front().find("counted as failed, task requeued"), std::string::npos) << answers.front();
  EXPECT_NE(answers.front().find("worst_violation: not finite"), std::string::npos) << answers.front();
  const auto row = Query(db, "SELECT state, attempts, error FROM tasks WHERE task_id = " + std::to_string(*task));
  ASSERT_EQ(row.size(), 1u);
  EXPECT_EQ(row[0][0], "pending");
  EXPECT_EQ(row[0][1], "1");
  EXPECT_EQ(row[0][2], "NULL") << "storage keeps the reason of the last attempt only";
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts"), 0);

  coordinator->Signal(SIGTERM);
  EXPECT_EQ(coordinator->WaitExit(Seconds(30)), std::optional<int>(4));
}

}  // namespace
}  // namespace spingrasp::integration
