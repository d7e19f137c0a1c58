#include "models/layers/transformer_block.h"

#include <gtest/gtest.h>

#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

void check_block(double dropout, bool causal) {
  Rng rng(8);
  TransformerBlockT<double> block("blk", 8, 2, 16, dropout, rng);
  const SeqLayout l = SeqLayout::from_lengths({3, 4});
  MatD x = test::random_matrix(l.rows(), 8, 1), r = test::random_matrix(l.rows(), 8, 2), y, dx;
  for (int t = 3; t < 4; ++t) r.row(t).setZero();
  typename TransformerBlockT<double>::Cache c;
  Rng drop(99);
  block.forward(x, l, causal, y, c, dropout > 0 ? &drop : nullptr);
  block.backward(c, r, dx);
  ParamList<double> params;
  block.collect(params);
  auto loss = [&] {
    Rng same(99);
    MatD out;
    typename TransformerBlockT<double>::Cache cc;
    block.forward(x, l, causal, out, cc, dropout > 0 ? &same : nullptr);
    return test::weighted_sum(out, r);
  };
  auto targets = test::param_targets(params);
  targets.push_back(test::target("x", x, dx));
  const auto res = test::gradcheck(loss, targets);
  EXPECT_TRUE(res.ok) << res.worst;
  EXPECT_EQ(params.size(), 12u);
}

TEST(TransformerBlock, GradCheck) { check_block(0.0, false); }
TEST(TransformerBlock, GradCheckWithDropoutAndCausal) { check_block(0.2, true); }

}  // namespace
}  // namespace clasp::models
