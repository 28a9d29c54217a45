// The daemon's fair queue (services/daemon/fair_queue.h): clients in turn, a cap per client, and the
// position it reports for a request equal to the order Pop then gives.
#include "services/daemon/fair_queue.h"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

namespace spingrasp::services {
namespace {

TEST(FairQueue, ClientsTakeTurnsAndOneClientIsCapped) {
  FairQueue<std::string> queue(3);
  for (int i = 1; i <= 5; ++i) {
    EXPECT_EQ(queue.Push("flood", "f" + std::to_string(i)), i <= 3) << i;
  }
  EXPECT_TRUE(queue.Full("flood"));
  EXPECT_FALSE(queue.Full("other"));
  ASSERT_TRUE(queue.Push("other", "o1"));
  EXPECT_EQ(queue.PlannedBeforeLatestOf("other"), 1u);
  std::vector<std::string> order;
  while (!queue.empty()) order.push_back(queue.Pop());
  EXPECT_EQ(order, (std::vector<std::string>{"f1", "o1", "f2", "f3"}));
}

// Random pushes and pops (seeded): after each push, the position reported for the request is how
// many pops a copy of the queue makes before it (with no more pushes; a later push of a client ahead
// in turn may move it back, by at most one per turn of that client).
TEST(FairQueue, TheReportedPositionIsThePopOrder) {
  std::mt19937 rng(11);
  for (int round = 0; round < 200; ++round) {
    FairQueue<int> queue(1 + static_cast<std::size_t>(rng() % 4));
    for (int id = 0; id < 40; ++id) {
      if (rng() % 3 == 0 && !queue.empty()) queue.Pop();
      const std::string client = "c" + std::to_string(rng() % 4);
      if (!queue.Push(client, id)) continue;
      FairQueue<int> copy = queue;
      std::size_t before = 0;
      while (copy.Pop() != id) ++before;
      EXPECT_EQ(queue.PlannedBeforeLatestOf(client), before) << "round " << round << " item " << id;
    }
  }
}

}  // namespace
}  // namespace spingrasp::services
