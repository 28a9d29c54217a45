// Packet loss (docs/reliability.md): the tiny table built by a coordinator and two workers
// whose Cyclone DDS drops 30 % of the packets it sends (Internal/Test/XmitLossiness, per
// mille, honoured by Cyclone 0.10's transmit path for data, heartbeats, acknowledgements and
// discovery alike). Reliable retransmission, the result re-sends and the leases must still give
// every task done with exactly one row per (task, start), the same rows as a run without loss.
//
// That the loss happened is read from Cyclone's own trace of every process: each UDP send is
// logged with its destination, and a send the loss setting swallowed carries "(dropped)"; a
// writer answering a reader's NACK logs "rexmit#<n>". The kernel cannot be asked instead: this
// machine's kernel has neither netem nor tc actions nor netfilter to drop and count packets.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include "tests/integration/table_support.h"

namespace spingrasp::integration {
namespace {

constexpr int kLossPerMille = 300;

// deploy/cyclonedds-loopback.xml plus the loss, and Cyclone's full trace (one file per process, a
// few MB: every setting with its value, every send and every retransmission).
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
       "    <Tracing><Category>trace</Category><OutputFile>"
    << TestEnv::Dir()
    << "/cyclone-trace-${CYCLONEDDS_PID}.log</OutputFile></Tracing>\n"
       "  </Domain>\n"
       "</CycloneDDS>\n";
  return path;
}

// What one process's trace says it sent: UDP datagrams handed to a destination (each send line lists
// its destinations between "[" and "]"), how many of them the loss setting dropped, and how many
// messages its writers retransmitted on a NACK.
struct Traffic {
  long long sends = 0, dropped = 0, retransmitted = 0;
};

long long Count(const std::string& text, const std::string& needle, size_t from = 0) {
  long long n = 0;
  for (size_t at = text.find(needle, from); at != std::string::npos; at = text.find(needle, at + needle.size())) ++n;
  return n;
}

Traffic ReadTraffic(const std::string& trace) {
  Traffic t;
  std::istringstream in(trace);
  std::string line;
  while (std::getline(in, line)) {
    const size_t send = line.find("xpack_send ");
    const size_t list = send == std::string::npos ? std::string::npos : line.find(" [", send);
    if (list != std::string::npos) {
      t.sends += Count(line, " udp/", list);
      t.dropped += Count(line, "(dropped)", list);
    }
    for (size_t at = line.find(" rexmit#"); at != std::string::npos; at = line.find(" rexmit#", at + 1)) {
      t.retransmitted += std::atoll(line.c_str() + at + 8);
    }
  }
  return t;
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

  // Cyclone took the setting in every process (it rejects an unknown element instead), and it had an
  // effect: each process lost sends, at about the configured rate. Each send is dropped on its own
  // draw, so the observed fraction lies within 6 standard deviations of 0.3 (sqrt(0.21 / sends))
  // but for odds below 1e-8, however many sends a run makes: a fast machine makes fewer heartbeats.
  // The run's messages alone (discovery of every endpoint by both peers, and per task a request, an
  // assignment, a result and its acknowledgement, each re-sent until it gets through) are well over
  // 100 sends. Retransmissions are shown, not asserted: a late joiner's request for transient-local
  // history is one too, with or without loss.
  std::vector<pid_t> pids = {coordinator->pid()};
  for (const auto& w : workers) pids.push_back(w->pid());
  Traffic all;
  for (pid_t pid : pids) {
    const std::string trace = ReadFile(TestEnv::Dir() + "/cyclone-trace-" + std::to_string(pid) + ".log");
    EXPECT_FALSE(LinesWith(trace, "Internal/Test/XmitLossiness/#text: " + std::to_string(kLossPerMille)).empty())
        << "pid " << pid << " trace:\n" << trace.substr(0, 2000);
    const Traffic t = ReadTraffic(trace);
    std::cerr << "pid " << pid << ": " << t.sends << " sends, " << t.dropped << " dropped, " << t.retransmitted
              << " retransmitted\n";
    EXPECT_GT(t.dropped, 0) << "pid " << pid << " lost nothing of its " << t.sends << " sends";
    all.sends += t.sends;
    all.dropped += t.dropped;
    all.retransmitted += t.retransmitted;
  }
  ASSERT_GE(all.sends, 100) << "too few sends traced to judge the loss rate";
  const double p = kLossPerMille / 1000.0;
  const double fraction = static_cast<double>(all.dropped) / static_cast<double>(all.sends);
  EXPECT_NEAR(fraction, p, 6.0 * std::sqrt(p * (1.0 - p) / static_cast<double>(all.sends)))
      << all.dropped << " of " << all.sends << " sends dropped";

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
