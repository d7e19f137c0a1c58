// nets/transformer_stack: L blocks and a final LayerNorm by gradient check (padding, causal masks,
// dropout), the zero-layer stack as a bare LayerNorm, and its size checks.
#include "models/nets/transformer_stack.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

void check_stack(double dropout, bool causal) {
  Rng rng(9);
  TransformerStackT<double> stack("tf", {8, 2, 2, 12, dropout}, rng);
  const SeqLayout l = SeqLayout::from_lengths({2, 4, 3});
  MatD x = test::random_matrix(l.rows(), 8, 1), r = test::random_matrix(l.rows(), 8, 2), y, dx;
  typename TransformerStackT<double>::Cache c;
  Rng drop(5);
  stack.forward(x, l, causal, y, c, dropout > 0 ? &drop : nullptr);
  ParamList<double> params;
  stack.collect(params);
  EXPECT_EQ(params.size(), 2 * 12u + 2u);  // two blocks and the final norm's gain and bias
  zero_grads(params);
  stack.backward(c, r, dx);
  auto loss = [&] {
    Rng same(5);
    MatD out;
    typename TransformerStackT<double>::Cache cc;
    stack.forward(x, l, causal, out, cc, dropout > 0 ? &same : nullptr);
    return test::weighted_sum(out, r);
  };
  auto targets = test::param_targets(params);
  targets.push_back(test::target("x", x, dx));
  test::GradCheckOptions opt;
  opt.max_coords = 10;
  const auto res = test::gradcheck(loss, targets, opt);
  EXPECT_TRUE(res.ok) << res.worst;
}

TEST(TransformerStack, GradCheck) { check_stack(0.0, false); }
TEST(TransformerStack, GradCheckCausalWithDropout) { check_stack(0.2, true); }

TEST(TransformerStack, CausalOutputsDoNotSeeLaterSteps) {
  Rng rng(10);
  TransformerStackT<double> stack("tf", {8, 2, 2, 12, 0.0}, rng);
  const SeqLayout l = SeqLayout::from_lengths({4});
  MatD x = test::random_matrix(4, 8, 3), y1, y2;
  typename TransformerStackT<double>::Cache c;
  stack.forward(x, l, true, y1, c, nullptr);
  x.row(3).setConstant(5.0);  // change the last step only
  stack.forward(x, l, true, y2, c, nullptr);
  EXPECT_LT((y1.topRows(3) - y2.topRows(3)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT((y1.row(3) - y2.row(3)).cwiseAbs().maxCoeff(), 1e-3);
  stack.forward(x, l, false, y2, c, nullptr);  // not causal: the change reaches every step
  stack.forward(test::random_matrix(4, 8, 3), l, false, y1, c, nullptr);
  EXPECT_GT((y1.row(0) - y2.row(0)).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(TransformerStack, ZeroLayersIsTheFinalLayerNorm) {
  Rng rng(11);
  TransformerStackT<double> stack("tf", {6, 0, 2, 12, 0.0}, rng);
  const SeqLayout l = SeqLayout::from_lengths({3});
  const MatD x = test::random_matrix(3, 6, 4, 3.0);
  MatD y;
  typename TransformerStackT<double>::Cache c;
  stack.forward(x, l, false, y, c, nullptr);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(y.row(i).mean(), 0.0, 1e-9);
    EXPECT_NEAR((y.row(i).array() - y.row(i).mean()).square().mean(), 1.0, 1e-3);  // unit gain at init
  }
}

TEST(TransformerStack, RefusesBadSizes) {
  Rng rng(12);
  EXPECT_THROW(TransformerStackT<double>("tf", {0, 1, 1, 4, 0.0}, rng), Error);
  EXPECT_THROW(TransformerStackT<double>("tf", {8, -1, 2, 12, 0.0}, rng), Error);
  EXPECT_THROW(TransformerStackT<double>("tf", {8, 1, 2, 0, 0.0}, rng), Error);
}

}  // namespace
}  // namespace clasp::models
