#include "common/rng.h"

#include <gtest/gtest.h>

#include <cmath>

namespace clasp {
namespace {

TEST(Rng, SameSeedSameStream) {
  Rng a(7), b(7), c(8);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    differs |= x != c.next_u64();
  }
  EXPECT_TRUE(differs);
}

TEST(Rng, NormalHasUnitMoments) {
  Rng r(1);
  double s = 0, s2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    s += x;
    s2 += x * x;
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.02);
}

TEST(Rng, BelowStaysInRangeAndCoversIt) {
  Rng r(3);
  int hist[7] = {};
  for (int i = 0; i < 70000; ++i) {
    const uint64_t k = r.below(7);
    ASSERT_LT(k, 7u);
    ++hist[k];
  }
  for (int h : hist) EXPECT_NEAR(h, 10000, 500);
}

TEST(Rng, StreamsAreIndependentOfOrder) {
  Rng s3 = Rng::stream(11, 3);
  Rng s3again = Rng::stream(11, 3);
  EXPECT_EQ(s3.next_u64(), s3again.next_u64());
  EXPECT_NE(Rng::stream(11, 3).next_u64(), Rng::stream(11, 4).next_u64());
}

}  // namespace
}  // namespace clasp
