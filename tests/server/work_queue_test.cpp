#include "server/work_queue.h"

#include <atomic>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace clasp::server {
namespace {

TEST(WorkQueue, RefusesWhenFullAndAfterClose) {
  WorkQueue<int> q(2);
  int a = 1, b = 2, c = 3;
  EXPECT_TRUE(q.try_push(a));
  EXPECT_TRUE(q.try_push(b));
  EXPECT_FALSE(q.try_push(c));
  EXPECT_EQ(c, 3);  // untouched on refusal
  EXPECT_EQ(q.size(), 2u);
  q.close();
  EXPECT_FALSE(q.try_push(c));
  EXPECT_EQ(q.pop(), 1);  // queued items are still handed out after close
  EXPECT_EQ(q.pop(), 2);
  EXPECT_EQ(q.pop(), std::nullopt);
  EXPECT_THROW(WorkQueue<int>(0), Error);
}

TEST(WorkQueue, ManyProducersAndConsumersLoseNothing) {
  WorkQueue<int> q(64);
  std::atomic<long> sum{0}, popped{0}, refused{0};
  std::vector<std::thread> consumers;
  for (int i = 0; i < 3; ++i)
    consumers.emplace_back([&] {
      while (auto v = q.pop()) {
        sum += *v;
        popped++;
      }
    });
  std::vector<std::thread> producers;
  std::atomic<long> pushed_sum{0}, pushed{0};
  for (int p = 0; p < 4; ++p)
    producers.emplace_back([&, p] {
      for (int i = 0; i < 5000; ++i) {
        int v = p * 10000 + i;
        if (q.try_push(v)) {
          pushed_sum += p * 10000 + i;
          pushed++;
        } else {
          refused++;
        }
      }
    });
  for (auto& t : producers) t.join();
  q.close();
  for (auto& t : consumers) t.join();
  EXPECT_EQ(popped.load(), pushed.load());
  EXPECT_EQ(sum.load(), pushed_sum.load());
  EXPECT_EQ(pushed.load() + refused.load(), 20000);
}

}  // namespace
}  // namespace clasp::server
