// Bursts of requests: stale ones are replaced, never computed.
#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <vector>

#include "anamorph/mesh/error.h"
#include "anamorph/studio/latest_wins.h"

namespace anamorph::studio {
namespace {

TEST(LatestWins, ABurstComputesTheFirstAndTheLastOnly) {
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  std::atomic<int> started{0};
  std::vector<int> seen;
  LatestWins<int, int> queue([&](const int& x) {
    if (started++ == 0) gate.wait();  // the first computation blocks until the burst is queued
    seen.push_back(x);
    return x * 10;
  });
  const long first = queue.Submit(1);
  while (started == 0) std::this_thread::yield();
  std::vector<long> tickets;
  for (int x = 2; x <= 10; ++x) tickets.push_back(queue.Submit(x));
  auto waiter = std::async(std::launch::async, [&] { return queue.WaitFor(tickets[2]); });  // waits for 4
  release.set_value();
  // The first request's waiter gets its result, or the newer one if that is already done.
  const auto done_first = queue.WaitFor(first);
  ASSERT_TRUE(done_first.ticket == first || done_first.ticket == tickets.back()) << done_first.ticket;
  EXPECT_EQ(*done_first.result, done_first.ticket == first ? 10 : 100);
  const auto done = waiter.get();
  EXPECT_EQ(done.ticket, tickets.back());  // 4 was replaced: its waiter gets 10's result
  EXPECT_EQ(*done.result, 100);
  EXPECT_EQ(queue.computed(), 2);
  EXPECT_EQ(queue.replaced(), 8);
  EXPECT_EQ(seen, (std::vector<int>{1, 10}));
}

TEST(LatestWins, AnErrorReachesTheWaiterAndTheQueueGoesOn) {
  LatestWins<int, int> queue([](const int& x) {
    if (x < 0) throw Error("negative");
    return x;
  });
  const auto bad = queue.WaitFor(queue.Submit(-1));
  EXPECT_FALSE(bad.result);
  ASSERT_TRUE(bad.error);
  EXPECT_THROW(std::rethrow_exception(bad.error), Error);
  const auto good = queue.WaitFor(queue.Submit(7));
  ASSERT_TRUE(good.result);
  EXPECT_EQ(*good.result, 7);
}

}  // namespace
}  // namespace anamorph::studio
