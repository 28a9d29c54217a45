// Two planning daemons of one --group on a domain serve one table together (the shipped entries,
// imported with spingrasp-table into a real SQLite file; Cyclone DDS on loopback; spingrasp-plan
// clients as processes): each request is queued and planned by one daemon only, and when one is
// killed (SIGKILL) with requests queued, the other plans those from the clients' re-sends, each once.
// Daemon b holds its queue (the test hook SPINGRASP_TEST_HOLD_DIR), so what it queued is still
// queued when it dies; every wait is for an event (a log line, a process's exit), never a sleep.
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "tests/services/command_support.h"
#include "tests/services/test_support.h"

namespace spingrasp::services::testing {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr char kTable[] = "shipped";

std::vector<std::string> Daemon(const std::string& db, dds_domainid_t domain, const std::string& id) {
  return {Executable("spingrasp-daemon"), "--db", db, "--domain", std::to_string(domain), "--group", "g",
          "--daemon-id", id, "--candidate-threads", "1", "--reply-rate", "20"};
}

// Waits (polling the logs, up to `timeout`) until `done` holds.
template <typename Done>
bool WaitFor(Done done, seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(milliseconds(20));
  }
  return true;
}

TEST(DaemonGroup, EachRequestIsPlannedByOneDaemonAndAKilledOnesQueueByTheOther) {
  const dds_domainid_t domain = TestDomain();
  const std::string dir = TempDir("daemon-group-test");
  const std::string db = dir + "/tables.db";
  ImportShippedEntries(db, kTable);
  if (HasFatalFailure()) return;
  Process a(Daemon(db, domain, "a"), dir + "/a.out", dir + "/a.err");
  { std::ofstream(dir + "/hold") << "hold\n"; }
  setenv("SPINGRASP_TEST_HOLD_DIR", dir.c_str(), 1);
  Process b(Daemon(db, domain, "b"), dir + "/b.out", dir + "/b.err");
  unsetenv("SPINGRASP_TEST_HOLD_DIR");
  ASSERT_TRUE(a.WaitForStderr("group 'g': 2 daemons alive (a, b)", seconds(120))) << a.Stderr();
  ASSERT_TRUE(b.WaitForStderr("group 'g': 2 daemons alive (a, b)", seconds(120))) << b.Stderr();

  // Clients one after another, each at an entry's key, until b holds two requests and a has
  // queued two (which it plans at once): which daemon takes a request is the hash's choice.
  const std::vector<std::string> phi3_spin = {"0 0", "0 2", "0 4", "15 0", "15 2", "15 4", "30 2", "30 4", "45 2",
                                              "45 4"};
  std::vector<std::unique_ptr<Process>> clients;
  std::vector<std::string> names, of_a, of_b;
  for (size_t i = 0; i < 30 && (of_a.size() < 2 || of_b.size() < 2); ++i) {
    const std::string& key = phi3_spin[i % phi3_spin.size()];
    const std::string client = "group-client-" + std::to_string(i);
    clients.push_back(std::make_unique<Process>(
        std::vector<std::string>{Executable("spingrasp-plan"), "--domain", std::to_string(domain), "--table", kTable,
                                 "--client-id", client, "--request-id", "r", "--phi", "30", "0", key.substr(0, key.find(' ')),
                                 "--spin", key.substr(key.find(' ') + 1), "--key-at-grasp", "--send-key", "--scenario",
                                 SourceDir() + "/scenarios/reference/scenario.yaml", "--budget", "120", "--resend", "1",
                                 "--timeout", "500"},
        dir + "/" + client + ".out", dir + "/" + client + ".err"));
    const std::string name = "request " + client + "/r: queued";
    ASSERT_TRUE(WaitFor([&] { return a.Stderr().find(name) != std::string::npos || b.Stderr().find(name) != std::string::npos; },
                        seconds(120)))
        << a.Stderr() << b.Stderr();
    names.push_back(client + "/r");
    (a.Stderr().find(name) != std::string::npos ? of_a : of_b).push_back(client + "/r");
  }
  ASSERT_GE(of_b.size(), 2u) << "b never got a request: " << a.Stderr();
  for (const std::string& n : names) {
    const int queued = CountOccurrences(a.Stderr(), "request " + n + ": queued") +
                       CountOccurrences(b.Stderr(), "request " + n + ": queued");
    EXPECT_EQ(queued, 1) << n << " queued by both daemons";
  }

  ASSERT_EQ(kill(b.pid(), SIGKILL), 0);
  EXPECT_EQ(b.Wait(seconds(60)), 128 + SIGKILL);
  for (size_t i = 0; i < clients.size(); ++i) {
    EXPECT_EQ(clients[i]->Wait(seconds(600)), 0) << names[i] << "\n" << clients[i]->Stdout() << clients[i]->Stderr();
    EXPECT_NE(clients[i]->Stdout().find("status: success"), std::string::npos) << clients[i]->Stdout();
  }
  const std::string log_a = a.Stderr(), log_b = b.Stderr();
  EXPECT_NE(log_a.find("group 'g': 1 daemons alive (a)"), std::string::npos) << log_a;
  const size_t alone = log_a.find("group 'g': 1 daemons alive (a)");
  for (const std::string& n : names) {
    EXPECT_EQ(CountOccurrences(log_a, "request " + n + ": computing") + CountOccurrences(log_b, "request " + n + ": computing"),
              1)
        << n << " was not planned exactly once";
  }
  // b's requests: a left them alone while b lived, and planned them after.
  for (const std::string& n : of_b) {
    EXPECT_EQ(CountOccurrences(log_b, "request " + n + ": computing"), 0) << "b's queue was held";
    const size_t first = log_a.find("request " + n + ":");
    EXPECT_NE(first, std::string::npos) << n << "\n" << log_a;
    EXPECT_GT(first, alone) << n << " was taken by a while b was alive";
  }
  StopDaemonAndTidyUp(&a, dir, true);
}

}  // namespace
}  // namespace spingrasp::services::testing
