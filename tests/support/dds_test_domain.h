// The DDS domain a test process uses: one of 1..115 that no other test process holds, so that tests
// run in parallel (ctest -j) never meet on a domain (they use the production topic names). Each
// domain has a lock file in the temporary directory; a process takes the first free one from its
// pid on with flock and holds it until it and the children that inherit the descriptor (daemons,
// workers it started) have exited, so a leftover child keeps its domain reserved too. The local jobs
// (deploy/run-local.sh, deploy/evaluate-local.sh, bench/table_throughput.sh) draw from 116..230, so a
// table being built on a developer's loopback never answers a test's participants (it did: a security
// test met an unsecured coordinator on the same domain).
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

namespace spingrasp::testing {

inline constexpr int kFirstTestDomain = 1;
inline constexpr int kTestDomainCount = 115;  // local jobs: 116..230

inline std::string TestDomainLockPath(int domain) {
  const char* tmp = std::getenv("TMPDIR");
  return std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/spingrasp-test-domain-" + std::to_string(domain) +
         ".lock";
}

/// Takes the first domain free of other test processes, from this pid's slot on (once per process).
/// Throws std::runtime_error when all 115 are held.
inline int AllocateTestDomain() {
  static const int domain = [] {
    const int first = static_cast<int>(getpid() % kTestDomainCount);
    for (int i = 0; i < kTestDomainCount; ++i) {
      const int d = kFirstTestDomain + (first + i) % kTestDomainCount;
      const std::string path = TestDomainLockPath(d);
      const int fd = open(path.c_str(), O_RDWR | O_CREAT, 0666);
      if (fd < 0) continue;
      if (flock(fd, LOCK_EX | LOCK_NB) == 0) return d;  // fd left open: the lock lives with the process
      close(fd);
    }
    throw std::runtime_error("no free DDS test domain: all of " + std::to_string(kFirstTestDomain) + ".." +
                             std::to_string(kFirstTestDomain + kTestDomainCount - 1) + " are locked (" +
                             TestDomainLockPath(kFirstTestDomain) + " ...)");
  }();
  return domain;
}

/// Points Cyclone DDS at the loopback configuration `loopback_xml` (CYCLONEDDS_URI) and returns this
/// process's test domain. Call before the process creates its first participant.
inline int UseLoopbackTestDomain(const std::string& loopback_xml) {
  setenv("CYCLONEDDS_URI", ("file://" + loopback_xml).c_str(), 1);
  return AllocateTestDomain();
}

}  // namespace spingrasp::testing
