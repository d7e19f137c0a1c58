// index/topk: the bounded heap keeps the k best (key desc, row asc) whatever the arrival order.
#include "index/topk.h"

#include <algorithm>
#include <limits>
#include <random>

#include <gtest/gtest.h>

namespace clasp::index {
namespace {

TEST(TopK, KeepsTheBestKWithTiesToTheSmallerRow) {
  std::vector<std::pair<float, uint32_t>> all;
  for (uint32_t r = 0; r < 200; ++r) all.push_back({static_cast<float>(r % 17), r});  // many ties
  auto want = all;
  std::sort(want.begin(), want.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  want.resize(10);
  std::mt19937 gen(3);
  for (int trial = 0; trial < 5; ++trial) {
    std::shuffle(all.begin(), all.end(), gen);
    TopK t(10);
    for (const auto& [k, r] : all) t.push(k, r);
    EXPECT_EQ(t.sorted(), want) << trial;
    EXPECT_EQ(t.threshold(), 16.0f);
  }
  // The best row of key 16 is 16, then 33, 50, ...
  EXPECT_EQ(want[0], (std::pair<float, uint32_t>{16.0f, 16}));
  EXPECT_EQ(want[1], (std::pair<float, uint32_t>{16.0f, 33}));
}

TEST(TopK, ThresholdIsMinusInfinityUntilFull) {
  TopK t(3);
  EXPECT_EQ(t.threshold(), -std::numeric_limits<float>::infinity());
  t.push(1.0f, 0);
  t.push(5.0f, 1);
  EXPECT_FALSE(t.full());
  EXPECT_EQ(t.threshold(), -std::numeric_limits<float>::infinity());
  t.push(3.0f, 2);
  EXPECT_TRUE(t.full());
  EXPECT_EQ(t.threshold(), 1.0f);
  t.push(0.5f, 3);  // worse than everything kept: ignored
  EXPECT_EQ(t.size(), 3u);
  t.push(1.0f, 9);  // equal key, larger row: loses the tie
  EXPECT_EQ(t.sorted().back(), (std::pair<float, uint32_t>{1.0f, 0}));
  t.push(4.0f, 4);
  EXPECT_EQ(t.threshold(), 3.0f);
}

TEST(TopK, MergeOfPartialHeapsEqualsOneHeap) {
  TopK a(4), b(4), one(4);
  for (uint32_t r = 0; r < 50; ++r) {
    const float key = static_cast<float>((r * 37) % 23);
    (r % 2 ? a : b).push(key, r);
    one.push(key, r);
  }
  a.merge(b);
  EXPECT_EQ(a.sorted(), one.sorted());
}

}  // namespace
}  // namespace clasp::index
