// Epoch orders: a permutation every time; hard-negative groups share (family, pushed block).
#include "models/train/batch_order.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

namespace clasp::models {
namespace {

// 300 episodes over 5 families x 8 pushed blocks, lengths 1..7.
std::vector<PreparedEpisode> episodes() {
  std::vector<PreparedEpisode> d(300);
  for (size_t i = 0; i < d.size(); ++i) {
    d[i].steps = MatF::Zero(static_cast<Eigen::Index>(1 + i % 7), 4);
    d[i].label.family = sim::TaskFamily(i % sim::kNumTaskFamilies);
    d[i].label.block = static_cast<int8_t>((i / 7) % sim::kNumBlocks);
  }
  return d;
}

bool is_permutation_of_all(std::vector<size_t> order, size_t n) {
  std::sort(order.begin(), order.end());
  std::vector<size_t> all(n);
  std::iota(all.begin(), all.end(), size_t{0});
  return order == all;
}

TEST(BatchOrder, PlainShuffleMatchesOneRngShuffle) {
  const auto d = episodes();
  Rng a(5), b(5);
  const auto order = epoch_order(d, {64, 0, 0}, a);
  std::vector<size_t> want(d.size());
  std::iota(want.begin(), want.end(), size_t{0});
  b.shuffle(want);
  EXPECT_EQ(order, want);
  EXPECT_EQ(a.next_u64(), b.next_u64());  // nothing else drawn: old runs reproduce
}

TEST(BatchOrder, HardNegativeGroupsShareFamilyAndBlock) {
  const auto d = episodes();
  Rng rng(11);
  const int k = 4;
  const auto order = epoch_order(d, {32, 0, k}, rng);
  ASSERT_TRUE(is_permutation_of_all(order, d.size()));
  // Walk the groups: runs of the same (family, block) come in full groups of k except one
  // trailing partial group per task.
  auto task = [&](size_t i) {
    return static_cast<int>(d[i].label.family) * 16 + d[i].label.block;
  };
  std::vector<int> partial_groups(5 * 16, 0);
  size_t s = 0, same_task_neighbours = 0;
  while (s < order.size()) {
    size_t e = s + 1;
    while (e < order.size() && e - s < static_cast<size_t>(k) && task(order[e]) == task(order[s]))
      ++e;
    if (e - s < static_cast<size_t>(k)) ++partial_groups[task(order[s])];
    same_task_neighbours += e - s - 1;
    s = e;
  }
  for (int p : partial_groups) EXPECT_LE(p, 1);
  // With plain shuffling, neighbours rarely share a task (1 in 40); here most do.
  EXPECT_GT(same_task_neighbours, order.size() / 2);
}

TEST(BatchOrder, LengthBucketsKeepEveryEpisodeAndSortInsideBatches) {
  const auto d = episodes();
  Rng rng(3);
  const auto order = epoch_order(d, {16, 4, 0}, rng);
  ASSERT_TRUE(is_permutation_of_all(order, d.size()));
  double spread = 0;  // mean (max - min) length inside a batch: small when sorted
  for (size_t b = 0; b + 16 <= order.size(); b += 16) {
    Eigen::Index lo = 1 << 20, hi = 0;
    for (size_t i = b; i < b + 16; ++i) {
      lo = std::min(lo, d[order[i]].steps.rows());
      hi = std::max(hi, d[order[i]].steps.rows());
    }
    spread += static_cast<double>(hi - lo);
  }
  EXPECT_LT(spread / static_cast<double>(order.size() / 16), 3.0);  // plain: ~6
}

TEST(BatchOrder, RefusesCombinedOptions) {
  Rng rng(1);
  EXPECT_THROW(epoch_order(episodes(), {16, 2, 4}, rng), Error);
}

}  // namespace
}  // namespace clasp::models
