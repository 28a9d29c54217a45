// Shared by the proto tests: the DDS test environment (loopback config, one domain per process) and
// messages of every type with every field set, plus field-by-field comparisons.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

#include "proto/messages.h"

namespace spingrasp::dds::testing {

// Sets CYCLONEDDS_URI to deploy/cyclonedds-loopback.xml (from SPINGRASP_SOURCE_DIR) and returns a
// domain id from the pid (tests/support/dds_test_domain.h: 1..115, clear of the local jobs).
// Call before the process creates its first participant.
dds_domainid_t TestDomain();

// Messages whose fields all hold distinct values derived from `seed` (a swapped or dropped field
// shows up as a mismatch).
Owned<spingrasp_msg_ScenarioAnnouncement> MakeScenarioAnnouncement(uint64_t seed);
Owned<spingrasp_msg_WorkerStatus> MakeWorkerStatus(uint64_t seed);
Owned<spingrasp_msg_WorkRequest> MakeWorkRequest(uint64_t seed);
Owned<spingrasp_msg_TaskAssignment> MakeTaskAssignment(uint64_t seed);
Owned<spingrasp_msg_TaskResult> MakeTaskResult(uint64_t seed, uint32_t n_starts, uint32_t n_params);
Owned<spingrasp_msg_ResultAck> MakeResultAck(uint64_t seed);
Owned<spingrasp_msg_CoordinatorStatus> MakeCoordinatorStatus(uint64_t seed);
Owned<spingrasp_msg_PlanRequest> MakePlanRequest(uint64_t seed);
Owned<spingrasp_msg_PlanReply> MakePlanReply(uint64_t seed, uint32_t n_samples, uint32_t n_params);

// gtest expectations that every field of `a` equals that of `b` (doubles bit for bit: CDR is exact).
void ExpectEqual(const spingrasp_msg_ScenarioAnnouncement& a, const spingrasp_msg_ScenarioAnnouncement& b);
void ExpectEqual(const spingrasp_msg_WorkerStatus& a, const spingrasp_msg_WorkerStatus& b);
void ExpectEqual(const spingrasp_msg_WorkRequest& a, const spingrasp_msg_WorkRequest& b);
void ExpectEqual(const spingrasp_msg_TaskAssignment& a, const spingrasp_msg_TaskAssignment& b);
void ExpectEqual(const spingrasp_msg_TaskResult& a, const spingrasp_msg_TaskResult& b);
void ExpectEqual(const spingrasp_msg_ResultAck& a, const spingrasp_msg_ResultAck& b);
void ExpectEqual(const spingrasp_msg_CoordinatorStatus& a, const spingrasp_msg_CoordinatorStatus& b);
void ExpectEqual(const spingrasp_msg_PlanRequest& a, const spingrasp_msg_PlanRequest& b);
void ExpectEqual(const spingrasp_msg_PlanReply& a, const spingrasp_msg_PlanReply& b);

// Waits (bounded by `timeout`) until `reader` yields `count` valid samples and returns them.
template <typename T>
std::vector<Owned<T>> TakeAtLeast(const Reader<T>& reader, size_t count, Duration timeout) {
  std::vector<Owned<T>> out;
  const auto start = std::chrono::steady_clock::now();
  while (out.size() < count && std::chrono::steady_clock::now() - start < timeout) {
    for (auto& sample : reader.Take()) out.push_back(std::move(sample));
    if (out.size() < count) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return out;
}

}  // namespace spingrasp::dds::testing
