// The planning daemon's client over DDS (plan_client.h).
#include "services/common/plan_client.h"

#include <stdexcept>
#include <utility>

namespace spingrasp::services {

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

PlanClient::PlanClient(dds_domainid_t domain, std::string client_id)
    : client_id_(std::move(client_id)),
      participant_(domain),
      request_topic_(participant_),
      reply_topic_(participant_),
      request_writer_(participant_, request_topic_),
      reply_reader_(participant_, reply_topic_,
                    dds::MessageTraits<spingrasp_msg_PlanReply>::DefaultQos().Partition(dds::ReplyPartition(client_id_))),
      version1_topic_(participant_),
      version1_probe_(participant_, version1_topic_),
      waitset_(participant_),
      reply_condition_(reply_reader_) {
  waitset_.Attach(reply_condition_, 1);
}

bool PlanClient::WaitForDaemon(dds::Duration timeout) { return dds::WaitForReaders(request_writer_, 1, timeout); }

std::string PlanClient::DaemonVersionProblem() const {
  if (request_writer_.MatchedReaders() > 0 || version1_probe_.MatchedReaders() == 0) return "";
  return "the daemon on this domain speaks plan protocol 1 (its request reader matches only version-1 "
         "PlanRequests); this client speaks plan protocol " + std::to_string(spingrasp_msg_PLAN_PROTOCOL_VERSION) +
         ": update the daemon, or use a client of its build";
}

void PlanClient::Send(const spingrasp_msg_PlanRequest& request) { request_writer_.Write(request); }

std::optional<dds::Owned<spingrasp_msg_PlanReply>> PlanClient::AwaitReply(const std::string& request_id,
                                                                        dds::Duration timeout) {
  const auto end = Clock::now() + timeout;
  while (true) {
    std::optional<dds::Owned<spingrasp_msg_PlanReply>> mine;
    for (auto& reply : reply_reader_.Take()) {
      ++received_.replies;
      received_.bytes += static_cast<std::int64_t>(dds::SerializedSize(reply.get()));
      const bool ours = dds::GetString(reply->client_id) == client_id_;
      if (!ours) ++received_.foreign_replies;
      if (ours && !mine && dds::GetString(reply->request_id) == request_id) mine = std::move(reply);
    }
    if (mine) return mine;
    const auto now = Clock::now();
    if (now >= end) return std::nullopt;
    waitset_.Wait(std::chrono::duration_cast<dds::Duration>(end - now));
  }
}

std::optional<dds::Owned<spingrasp_msg_PlanReply>> PlanClient::Plan(const spingrasp_msg_PlanRequest& request,
                                                                  dds::Duration timeout,
                                                                  dds::Duration resend_period) {
  if (dds::GetString(request.client_id) != client_id_) {
    throw std::invalid_argument("PlanClient: request client_id '" + std::string(dds::GetString(request.client_id)) +
                                "' is not this client's ('" + client_id_ + "')");
  }
  const std::string request_id(dds::GetString(request.request_id));
  const auto end = Clock::now() + timeout;
  std::optional<dds::Owned<spingrasp_msg_PlanReply>> reply;
  bool sent = false;
  while (!reply) {
    const auto now = Clock::now();
    if (now >= end) break;
    const auto left = std::chrono::duration_cast<dds::Duration>(end - now);
    if (!WaitForDaemon(std::min(left, resend_period))) {
      const std::string problem = DaemonVersionProblem();
      if (!problem.empty()) throw std::runtime_error(problem);
      continue;
    }
    Send(request);
    sent = true;
    reply = AwaitReply(request_id, std::min(left, resend_period));
  }
  // The request instance is finished either way: free it in the daemon's reader.
  if (sent) request_writer_.Unregister(request);
  return reply;
}

}  // namespace spingrasp::services
