#include "models/layers/positional_encoding.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

TEST(PositionalEncoding, TableValues) {
  const MatD pe = positional_table<double>(5, 4);
  EXPECT_DOUBLE_EQ(pe(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(pe(0, 1), 1.0);
  EXPECT_NEAR(pe(3, 0), std::sin(3.0), 1e-12);
  EXPECT_NEAR(pe(3, 2), std::sin(3.0 / 100.0), 1e-12);
}

TEST(PositionalEncoding, AddsPerSequencePositions) {
  const SeqLayout l = SeqLayout::from_lengths({2, 3});
  MatD x = MatD::Zero(l.rows(), 4);
  positional_encoding_forward(l, x);
  const MatD pe = positional_table<double>(3, 4);
  EXPECT_EQ(x.middleRows(0, 3), pe);
  EXPECT_EQ(x.middleRows(3, 3), pe);
}

TEST(PositionalEncoding, GradCheckIdentityBackward) {
  // y = x + PE, so dx = dy: check that claim numerically.
  const SeqLayout l = SeqLayout::from_lengths({3, 1});
  MatD x = test::random_matrix(l.rows(), 6, 1), r = test::random_matrix(l.rows(), 6, 2);
  MatD dx = r;
  auto loss = [&] {
    MatD y = x;
    positional_encoding_forward(l, y);
    return test::weighted_sum(y, r);
  };
  const auto res = test::gradcheck(loss, {test::target("x", x, dx)});
  EXPECT_TRUE(res.ok) << res.worst;
}

}  // namespace
}  // namespace clasp::models
