#include "client/client.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace clasp::client {
namespace {

TEST(MergeTopK, OrdersByScoreThenIdAndCuts) {
  std::vector<std::vector<api::Hit>> lists = {
      {{0, 0.9f, "a", ""}, {2, 0.5f, "c", ""}, {4, 0.1f, "e", ""}},
      {{1, 0.9f, "b", ""}, {3, 0.7f, "d", ""}},
      {},
  };
  const auto m = merge_top_k(lists, 4);
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[0].id, 0u);  // tie at 0.9 broken by the smaller id
  EXPECT_EQ(m[1].id, 1u);
  EXPECT_EQ(m[2].id, 3u);
  EXPECT_EQ(m[3].id, 2u);
  EXPECT_TRUE(merge_top_k({}, 3).empty());
  EXPECT_EQ(merge_top_k(lists, 100).size(), 5u);
}

TEST(Client, RejectsBadOptionsAndOutOfRangeDomains) {
  ClientOptions o;
  o.domain = 231;
  EXPECT_THROW(Client{o}, Error);
  o.domain = 5;
  o.timeout_s = 0;
  EXPECT_THROW(Client{o}, Error);
}

}  // namespace
}  // namespace clasp::client
