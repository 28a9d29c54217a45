// The daemon's request queue: one FIFO per client, the clients served in turn (round robin), and at
// most `per_client_cap` requests of one client queued. So a client that floods the daemon (or never
// reads its replies) delays another client's request by at most one plan per other queued client,
// where a single FIFO made it wait for every request queued before it.
#pragma once

#include <algorithm>
#include <cassert>
#include <cstddef>
#include <deque>
#include <map>
#include <string>
#include <utility>

namespace spingrasp::services {

template <typename T>
class FairQueue {
 public:
  explicit FairQueue(std::size_t per_client_cap = 1) : cap_(per_client_cap) {}

  // Whether `client` has the cap queued: Push would refuse its next request.
  bool Full(const std::string& client) const {
    const auto it = by_client_.find(client);
    return it != by_client_.end() && it->second.size() >= cap_;
  }

  // Queues `item` as `client`'s latest; false (nothing queued) when Full(client).
  bool Push(const std::string& client, T item) {
    if (Full(client)) return false;
    std::deque<T>& own = by_client_[client];
    if (own.empty()) turn_.push_back(client);
    own.push_back(std::move(item));
    ++size_;
    return true;
  }

  // The oldest request of the client whose turn it is; that client's turn moves to the back.
  T Pop() {
    assert(!turn_.empty());
    const std::string client = turn_.front();
    turn_.pop_front();
    std::deque<T>& own = by_client_[client];
    T item = std::move(own.front());
    own.pop_front();
    --size_;
    if (own.empty()) {
      by_client_.erase(client);
    } else {
      turn_.push_back(client);
    }
    return item;
  }

  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }
  std::size_t cap() const { return cap_; }

  // How many queued requests are planned before `client`'s latest (which must be queued): its own
  // older ones, and of every other client as many as it has turns before that one.
  std::size_t PlannedBeforeLatestOf(const std::string& client) const {
    const std::size_t own = by_client_.at(client).size() - 1;
    const auto at = std::find(turn_.begin(), turn_.end(), client);
    std::size_t before = own;
    for (auto it = turn_.begin(); it != turn_.end(); ++it) {
      if (it == at) continue;
      before += std::min(by_client_.at(*it).size(), it < at ? own + 1 : own);
    }
    return before;
  }

 private:
  std::size_t cap_;
  std::size_t size_ = 0;
  std::map<std::string, std::deque<T>> by_client_;
  std::deque<std::string> turn_;  // the clients with queued requests, in the order they are served
};

}  // namespace spingrasp::services
