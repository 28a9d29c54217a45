// Packet loss (docs/reliability.md): the tiny table built by a coordinator and two workers
// whose Cyclone DDS drops 30 % of the packets it sends (Internal/Test/XmitLossiness, per
// mille, honoured by Cyclone 0.10's transmit path for data, heartbeats, acknowledgements and
// discovery alike). Reliable retransmission, the result re-sends and the leases must still give
// every task done with exactly one row per (task, start), the same rows as a run without loss.
#include <fstream>

#include "tests/integration/table_support.h"

namespace spingrasp::integration {
namespace {

constexpr int kLossPerMille = 300;

// deploy/cyclonedds-loopback.xml plus the loss, and Cyclone's "config" trace (one short file per
// process: every setting with its value) so that the test can see the setting was taken.
std::string WriteLossyConfig() {
  const std::string path = TestEnv::Dir() + "/cyclonedds-lossy.xml";
  std::ofstream f(path);
  f << "<CycloneDDS xmlns=\"https://cdds.io/config\">\n"
       "  <Domain id=\"any\">\n"
       "    <General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
       "<AllowMulticast>false</AllowMulticast></General>\n"
       "    <Discovery><ParticipantIndex>auto</ParticipantIndex>"
       "<MaxAutoParticipantIndex>60</MaxAutoParticipantIndex><LeaseDuration>5 s</LeaseDuration></Discovery>\n"
       "    <Internal><Test><XmitLossiness>"
    << kLossPerMille
    << "</XmitLossiness></Test></Internal>\n"
       "    <Tracing><Category>config</Category><OutputFile>"
    << TestEnv::Dir()
    << "/cyclone-config-${CYCLONEDDS_PID}.log</OutputFile></Tracing>\n"
       "  </Domain>\n"
       "</CycloneDDS>\n";
  return path;
}

// Every stored column that a re-run reproduces bit for bit (not time_s or found_order).
constexpr char kRowsSql[] =
    "SELECT task_id, start_index, seed, approach_status, stabilisation_status, feasible, gamma_energy, "
    "gamma_margin, p1, p3, iterations_approach, iterations_stabilisation, worst_violation "
    "FROM starts ORDER BY task_id, start_index";

class TablePacketLossTest : public TableTest {
 protected:
  // Builds the table with two workers; every process gets `env`. Returns the coordinator's exit code.
  std::optional<int> Build(const CoordinatorArgs& args, const std::string& name, const std::vector<std::string>& env) {
    workers.clear();
    AddWorker(name + "-w1", env);
    AddWorker(name + "-w2", env);
    coordinator = StartCoordinator(args, name + "_coordinator", env);
    const std::optional<int> code = coordinator->WaitExit(Seconds(150));
    ExpectWorkersStopCleanly();
    return code;
  }
};

TEST_F(TablePacketLossTest, AllTasksDoneOnceWithTheRowsOfALosslessRun) {
  CoordinatorArgs args;
  args.starts = 6;  // results of ~2 kB, and more of them on the wire while packets are lost
  args.lease_s = 4.0;

  args.table = "loss";
  args.db = TestEnv::Dir() + "/lossless.db";
  ASSERT_EQ(Build(args, "lossless", {}), std::optional<int>(0));
  const auto reference = Query(args.db, kRowsSql);
  ASSERT_EQ(reference.size(), static_cast<size_t>(4 * args.starts));

  const std::string config = WriteLossyConfig();
  args.db = TestEnv::Dir() + "/lossy.db";
  ASSERT_EQ(Build(args, "lossy", {"CYCLONEDDS_URI=file://" + config}), std::optional<int>(0));

  // Cyclone took the setting in every process (it rejects an unknown element instead).
  std::vector<pid_t> pids = {coordinator->pid()};
  for (const auto& w : workers) pids.push_back(w->pid());
  for (pid_t pid : pids) {
    const std::string trace = ReadFile(TestEnv::Dir() + "/cyclone-config-" + std::to_string(pid) + ".log");
    EXPECT_FALSE(LinesWith(trace, "Internal/Test/XmitLossiness/#text: " + std::to_string(kLossPerMille)).empty())
        << "pid " << pid << " trace:\n" << trace.substr(0, 2000);
  }

  const std::string& db = args.db;
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state = 'done' AND result_attempt IS NOT NULL"), 4);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM tasks WHERE state <> 'done'"), 0);
  // Exactly one committed row per (task, start): the count, and each task's indices 0..starts-1.
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM starts"), 4 * args.starts);
  ASSERT_NO_FATAL_FAILURE(ExpectOneRowPerStart(db, 4, args.starts));
  EXPECT_EQ(Query(db, kRowsSql), reference) << "lost packets must not change what is stored";
  EXPECT_EQ(Query(db, "PRAGMA integrity_check"), (std::vector<std::vector<std::string>>{{"ok"}}));
  // A task may legitimately run twice here (a lease lost with its heartbeats); it is then counted
  // in tasks.duplicates, never stored twice (checked above). Shown for the log:
  std::cerr << "lossy run: " << QueryInt(db, "SELECT sum(attempts) FROM tasks") << " attempts, "
            << QueryInt(db, "SELECT sum(duplicates) FROM tasks") << " duplicates, "
            << LinesWith(coordinator->Log(), "re-sent").size() + LinesWith(workers[0]->Log(), "re-sent").size() +
                   LinesWith(workers[1]->Log(), "re-sent").size()
            << " log lines about re-sends\n";
}

}  // namespace
}  // namespace spingrasp::integration
