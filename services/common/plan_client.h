// The client side of the planning daemon's request/reply over DDS: one participant, a PlanRequest
// writer and a PlanReply reader in the client's reply partition (dds::ReplyPartition: the daemon
// writes a client's replies there only, once a reader is matched there), and a request writer of
// protocol version 1 that never writes: matched while the version-2 writer is not, it shows a
// daemon of version 1. A request is re-sent every `resend_period` until its reply arrives:
// the daemon computes a repeated (client_id, request_id) once and re-sends the cached reply, so
// re-sending is safe and covers a daemon that started, or matched, after the first write.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "proto/messages.h"

namespace spingrasp::services {

class PlanClient {
 public:
  // Throws dds::DdsError when DDS cannot start (e.g. no free participant index).
  PlanClient(dds_domainid_t domain, std::string client_id);

  const std::string& client_id() const { return client_id_; }

  // Writes `request` (its client_id must be this client's) once the daemon's request reader is
  // matched, re-sends it every `resend_period`, and returns the reply with its request id, or nullopt
  // when `timeout` passes first. Replies to other request ids are dropped. Throws std::runtime_error
  // (DaemonVersionProblem) when only a daemon of protocol version 1 is there for resend_period.
  std::optional<dds::Owned<spingrasp_msg_PlanReply>> Plan(const spingrasp_msg_PlanRequest& request,
                                                         dds::Duration timeout,
                                                         dds::Duration resend_period = std::chrono::seconds(2));

  // Writes `request` once, without waiting for the daemon (tests: malformed and repeated requests).
  void Send(const spingrasp_msg_PlanRequest& request);
  // Waits up to `timeout` for a reply to `request_id`.
  std::optional<dds::Owned<spingrasp_msg_PlanReply>> AwaitReply(const std::string& request_id, dds::Duration timeout);
  // Waits until the daemon's request reader is matched.
  bool WaitForDaemon(dds::Duration timeout);
  // What the reply reader has taken so far: every valid sample, whichever client it was for (another
  // client's reply here would be a failure of the reply partitions), and their CDR bytes.
  struct Received {
    std::int64_t replies = 0;
    std::int64_t foreign_replies = 0;  // samples whose client_id is not this client's
    std::int64_t bytes = 0;            // dds::SerializedSize of every sample taken
  };
  const Received& received() const { return received_; }
  // "" unless a daemon of protocol version 1 is matched and none of this client's version: then the
  // error, naming both versions.
  std::string DaemonVersionProblem() const;

 private:
  std::string client_id_;
  Received received_;
  dds::Participant participant_;
  dds::Topic<spingrasp_msg_PlanRequest> request_topic_;
  dds::Topic<spingrasp_msg_PlanReply> reply_topic_;
  dds::Writer<spingrasp_msg_PlanRequest> request_writer_;
  dds::Reader<spingrasp_msg_PlanReply> reply_reader_;
  dds::Topic<spingrasp_msg_v1_PlanRequest> version1_topic_;
  dds::Writer<spingrasp_msg_v1_PlanRequest> version1_probe_;
  dds::WaitSet waitset_;
  dds::ReadCondition reply_condition_;
};

}  // namespace spingrasp::services
