// The DDS domain a test process uses. Tests take 1..115 from their pid (parallel ctest processes do
// not meet); the local jobs (deploy/run-local.sh, deploy/evaluate-local.sh, bench/table_throughput.sh)
// draw from 116..230, so a table being built on a developer's loopback never answers a test's
// participants (it did: a security test met an unsecured coordinator on the same domain).
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <string>

namespace spingrasp::testing {

inline constexpr int kFirstTestDomain = 1;
inline constexpr int kTestDomainCount = 115;  // local jobs: 116..230

inline int TestDomainForPid(pid_t pid) { return kFirstTestDomain + static_cast<int>(pid % kTestDomainCount); }

/// Points Cyclone DDS at the loopback configuration `loopback_xml` (CYCLONEDDS_URI) and returns this
/// process's test domain. Call before the process creates its first participant.
inline int UseLoopbackTestDomain(const std::string& loopback_xml) {
  setenv("CYCLONEDDS_URI", ("file://" + loopback_xml).c_str(), 1);
  return TestDomainForPid(getpid());
}

}  // namespace spingrasp::testing
