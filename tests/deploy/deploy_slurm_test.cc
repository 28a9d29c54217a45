// deploy/spingrasp.slurm under a real Slurm (tests/deploy/slurm_lab.h): two nodes, each a slurmd in
// its own network namespace, from a tree installed by `cmake --install` into a temporary prefix (the
// script the cluster user submits: <prefix>/share/spingrasp/deploy/spingrasp.slurm), one worker per
// node, the tiny grid at 2 starts with the table-generation preset (--max-iterations 0). Every check
// reads the database the job copies back to the submit folder, by SQL.
//  - Bad input: the job's exit code is the coordinator's (2, a missing grid), not the script's.
//  - A complete table (sbatch --wait): exit 0, every task done with one row per start, workers on both
//    nodes committed (held by the hold hook until each node's worker holds a result: by event), and
//    every worker logged its stop on the step's SIGTERM.
//  - A plain scancel while one task is committed and another is held: the database is copied back
//    as the script says, the coordinator's exit code is 4 (stopped); submitting again with the same
//    arguments resumes it: complete, every task committed once, the tasks done before kept as they were.
//  - A graceful stop (scancel --batch --signal=TERM, what the time limit's --signal does): the workers
//    stop first, so the task in flight is finished or given back: no task is left leased.
// Needs root, the slurm and munge packages and network namespaces; skipped with the reason otherwise.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "tests/deploy/netns_lab.h"
#include "tests/deploy/slurm_lab.h"
#include "tests/integration/table_support.h"

namespace spingrasp::integration {
namespace {

namespace fs = std::filesystem;
using deploy_test::RunCommand;
using deploy_test::SlurmLab;

constexpr int kTasks = 4;  // grids/tiny
constexpr int kStarts = 2;

class DeploySlurmTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const auto why = SlurmLab::Unavailable()) GTEST_SKIP() << "no Slurm cluster here: " << *why;
    dir = TestEnv::Dir() + "/slurm";
    fs::remove_all(dir);
    fs::create_directories(dir);
    prefix = dir + "/prefix";
    std::string out;
    ASSERT_EQ(RunCommand({SPINGRASP_CMAKE_COMMAND, "--install", SPINGRASP_TEST_BINARY_DIR, "--prefix", prefix}, &out), 0)
        << out;
    script = prefix + "/share/spingrasp/deploy/spingrasp.slurm";
    lab = std::make_unique<SlurmLab>(dir + "/cluster", std::vector<std::string>{"n1", "n2"});
  }

  void TearDown() override {
    if (HasFailure() && lab) std::cerr << lab->Logs();
    lab.reset();
  }

  // The submit folder `name` (made empty) and the environment of a job submitted from it.
  std::string Submit(const std::string& name) {
    const std::string folder = dir + "/" + name;
    fs::remove_all(folder);
    fs::create_directories(folder);
    return folder;
  }
  std::vector<std::string> JobEnv(const std::vector<std::string>& more = {}) const {
    std::vector<std::string> env = {"SPINGRASP_WORKERS_PER_NODE=1", "SPINGRASP_DOMAIN=" + std::to_string(TestEnv::Domain())};
    env.insert(env.end(), more.begin(), more.end());
    return env;
  }
  // sbatch in `folder` with `env` (NAME=value), then the script and the coordinator's arguments.
  std::vector<std::string> Sbatch(const std::string& folder, const std::vector<std::string>& env,
                                  const std::vector<std::string>& sbatch_options,
                                  const std::vector<std::string>& coordinator_args) const {
    std::vector<std::string> argv = env;
    argv.push_back("/usr/bin/sbatch");
    argv.insert(argv.end(), sbatch_options.begin(), sbatch_options.end());
    argv.push_back(script);
    argv.insert(argv.end(), coordinator_args.begin(), coordinator_args.end());
    return lab->On("n1", folder, argv);
  }
  static std::vector<std::string> TinyTable() {
    return {"--grid", "grids/tiny", "--starts", std::to_string(kStarts), "--max-iterations", "0", "--lease-s", "20"};
  }
  // The job's output file (slurm-<job>.out in its submit folder).
  static std::string JobOutput(const std::string& folder, const std::string& job) {
    return ReadFile(folder + "/slurm-" + job + ".out");
  }
  static std::string JobIdOf(const std::string& sbatch_output) {
    const std::string marker = "Submitted batch job ";
    const size_t at = sbatch_output.find(marker);
    if (at == std::string::npos) return "";
    const size_t begin = at + marker.size();
    return sbatch_output.substr(begin, sbatch_output.find_first_not_of("0123456789", begin) - begin);
  }

  // Every task of the only table done once: one row per start, no start twice, no duplicate result.
  void ExpectCompleteOnce(const std::string& db, const std::string& context) {
    SCOPED_TRACE(context);
    EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tables"), 1);
    EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tables WHERE status = 'complete' AND grid_name = 'tiny'"), 1);
    EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done' AND result_attempt IS NOT NULL"), kTasks);
    EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state <> 'done'"), 0);
    EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts"), kTasks * kStarts);
    EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM (SELECT task_id FROM starts GROUP BY table_id, task_id "
                           "HAVING count(*) <> " + std::to_string(kStarts) +
                               " OR count(DISTINCT start_index) <> " + std::to_string(kStarts) + ")"),
              0);
    EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks t WHERE NOT EXISTS (SELECT 1 FROM starts s WHERE "
                           "s.table_id = t.table_id AND s.task_id = t.task_id)"),
              0);
  }

  std::string dir, prefix, script;
  std::unique_ptr<SlurmLab> lab;
};

TEST_F(DeploySlurmTest, TheJobsExitCodeIsTheCoordinators) {
  const std::string folder = Submit("bad-input");
  std::string out;
  const int code = RunCommand(Sbatch(folder, JobEnv(), {"--wait", "--nodes=1"}, {"--grid", "grids/no-such-grid"}), &out);
  const std::string job = JobIdOf(out);
  ASSERT_FALSE(job.empty()) << out;
  const std::string output = JobOutput(folder, job);
  EXPECT_EQ(code, 2) << out << output;
  EXPECT_NE(output.find("coordinator exited with code 2"), std::string::npos) << output;
  EXPECT_NE(ReadFile(folder + "/spingrasp-" + job + "-logs/coordinator.log").find("grids/no-such-grid"), std::string::npos);
  EXPECT_FALSE(fs::exists(folder + "/spingrasp.db")) << "a table that was never made was copied back";
}

TEST_F(DeploySlurmTest, BuildsATableOnTwoNodesAndTheWorkersStopOnTheStepsTerm) {
  const std::string folder = Submit("complete");
  HoldGate gate(dir + "/hold-complete");
  Process sbatch(Sbatch(folder, JobEnv({gate.Env()}), {"--wait", "--nodes=2"}, TinyTable()), folder + "/sbatch.log");
  // Both nodes' workers hold a result at once before any is let through: each node commits a task.
  ASSERT_TRUE(gate.WaitHeld(Seconds(120), "n1-1")) << sbatch.Log();
  ASSERT_TRUE(gate.WaitHeld(Seconds(120), "n2-1")) << sbatch.Log() << ReadFile(folder + "/sbatch.log");
  gate.Open();
  const auto code = sbatch.WaitExit(Seconds(180));
  const std::string job = JobIdOf(sbatch.Log());
  ASSERT_FALSE(job.empty()) << sbatch.Log();
  const std::string output = JobOutput(folder, job);
  ASSERT_EQ(code, std::optional<int>(0)) << sbatch.Log() << output;
  EXPECT_NE(output.find("2 nodes, coordinator on n1"), std::string::npos) << output;
  EXPECT_NE(output.find("database copied to " + folder + "/spingrasp.db"), std::string::npos) << output;
  EXPECT_NE(output.find("coordinator exited with code 0"), std::string::npos) << output;
  EXPECT_EQ(output.find("Killed"), std::string::npos) << "a worker was killed, not stopped:\n" << output;

  const std::string db = folder + "/spingrasp.db";
  ExpectCompleteOnce(db, "complete");
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tables WHERE name = 'tiny-s2-seed1'"), 1)
      << "--max-iterations 0 is the preset: the default name has no -it<N>";
  EXPECT_GE(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done' AND worker = 'n1-1'"), 1);
  EXPECT_GE(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done' AND worker = 'n2-1'"), 1);
  for (const char* worker : {"n1-1", "n2-1"}) {
    const std::string log = ReadFile(folder + "/spingrasp-" + job + "-logs/worker-" + worker + ".log");
    EXPECT_FALSE(LinesWith(log, "stopping on signal 15").empty()) << worker << ":\n" << log;
    EXPECT_FALSE(LinesWith(log, "stopped after").empty()) << worker << ":\n" << log;
  }
}

TEST_F(DeploySlurmTest, AScancelledTableIsCopiedBackAndASecondSubmissionCompletesIt) {
  const std::string folder = Submit("scancel");
  const std::string work_db = folder + "/node-local.db", db = folder + "/spingrasp.db";
  HoldGate gate(dir + "/hold-scancel");
  const std::vector<std::string> env = JobEnv({gate.Env(), "SPINGRASP_DB=" + work_db});
  std::string out;
  ASSERT_EQ(RunCommand(Sbatch(folder, env, {"--nodes=2"}, TinyTable()), &out), 0) << out;
  const std::string job = JobIdOf(out);
  ASSERT_FALSE(job.empty()) << out;
  // One result let through and committed, another held: the build is in the middle.
  const auto first = gate.WaitHeld(Seconds(120));
  ASSERT_TRUE(first) << lab->JobState(job);
  gate.Release(*first);
  ASSERT_TRUE(WaitUntil([&] { return QueryInt(work_db, "SELECT count(*) FROM tasks WHERE state = 'done'") >= 1; },
                        Seconds(120)));
  ASSERT_TRUE(gate.WaitHeld(Seconds(120)));
  ASSERT_EQ(lab->Client({"/usr/bin/scancel", job}, &out), 0) << out;
  ASSERT_TRUE(WaitUntil([&] { return lab->JobEnded(job); }, Seconds(120))) << lab->JobState(job);
  const std::string output = JobOutput(folder, job);
  EXPECT_NE(output.find("database copied to " + db), std::string::npos) << output;
  EXPECT_NE(output.find("coordinator exited with code 4"), std::string::npos) << output;
  ASSERT_TRUE(fs::exists(db)) << output;
  const long long done = QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done'");
  EXPECT_GE(done, 1);
  EXPECT_LT(done, kTasks) << "the table was complete before the cancel: nothing was interrupted";
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tables WHERE status = 'complete'"), 0);
  const auto before = Query(db, "SELECT task_id, worker, result_attempt, finished_at FROM tasks WHERE state = 'done' ORDER BY task_id");

  // The same arguments again, every result let through: the job resumes the copied-back table.
  gate.Open();
  const int code = RunCommand(Sbatch(folder, env, {"--wait", "--nodes=2"}, TinyTable()), &out);
  const std::string second = JobIdOf(out);
  ASSERT_FALSE(second.empty()) << out;
  const std::string second_output = JobOutput(folder, second);
  ASSERT_EQ(code, 0) << out << second_output;
  EXPECT_NE(second_output.find("(from " + db + ")"), std::string::npos) << second_output;
  ExpectCompleteOnce(db, "resumed");
  // What was committed before the cancel was not run again.
  for (const auto& row : before) {
    EXPECT_EQ(Query(db, "SELECT task_id, worker, result_attempt, finished_at FROM tasks WHERE task_id = " + row[0]),
              std::vector<std::vector<std::string>>{row})
        << "task " << row[0];
  }
}

TEST_F(DeploySlurmTest, AGracefulStopFinishesOrGivesBackTheTaskInFlight) {
  const std::string folder = Submit("graceful");
  const std::string work_db = folder + "/node-local.db", db = folder + "/spingrasp.db";
  HoldGate gate(dir + "/hold-graceful");
  std::string out;
  ASSERT_EQ(RunCommand(Sbatch(folder, JobEnv({gate.Env(), "SPINGRASP_DB=" + work_db}), {"--nodes=2"}, TinyTable()), &out), 0)
      << out;
  const std::string job = JobIdOf(out);
  ASSERT_FALSE(job.empty()) << out;
  // A worker holds a finished task; the stop must not lose it.
  const auto held = gate.WaitHeld(Seconds(120));
  ASSERT_TRUE(held) << lab->JobState(job);
  ASSERT_EQ(lab->Client({"/usr/bin/scancel", "--batch", "--signal=TERM", job}, &out), 0) << out;
  ASSERT_TRUE(WaitUntil([&] { return lab->JobEnded(job); }, Seconds(120))) << lab->JobState(job);
  const std::string output = JobOutput(folder, job);
  EXPECT_NE(output.find("stop requested; stopping the workers, then the coordinator"), std::string::npos) << output;
  EXPECT_NE(output.find("database copied to " + db), std::string::npos) << output;
  EXPECT_EQ(output.find("Killed"), std::string::npos) << "a worker was killed, not stopped:\n" << output;
  ASSERT_TRUE(fs::exists(db)) << output;
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'leased'"), 0) << "a task in flight was lost";
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE task_id = " + HoldGate::TaskOf(*held) + " AND state = 'done'"), 1)
      << "the held task was not finished";
  for (const char* worker : {"n1-1", "n2-1"}) {
    const std::string log = ReadFile(folder + "/spingrasp-" + job + "-logs/worker-" + worker + ".log");
    EXPECT_FALSE(LinesWith(log, "stopped after").empty()) << worker << ":\n" << log;
  }
}

}  // namespace
}  // namespace spingrasp::integration
