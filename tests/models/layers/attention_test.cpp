#include "models/layers/attention.h"

#include <gtest/gtest.h>

#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

void check_attention(bool causal) {
  Rng rng(4);
  MultiHeadAttentionT<double> attn("attn", 8, 2, rng);
  const SeqLayout l = SeqLayout::from_lengths({4, 2, 3});
  MatD x = test::random_matrix(l.rows(), 8, 5), r = test::random_matrix(l.rows(), 8, 6), y, dx;
  // Padded rows carry no loss (callers ignore them), as in real use.
  for (int b = 0; b < l.batch; ++b)
    for (int t = l.lengths[b]; t < l.max_len; ++t) r.row(b * l.max_len + t).setZero();
  typename MultiHeadAttentionT<double>::Cache c;
  attn.forward(x, l, causal, y, c);
  attn.backward(c, r, dx);
  ParamList<double> params;
  attn.collect(params);
  auto loss = [&] {
    MatD out;
    typename MultiHeadAttentionT<double>::Cache cc;
    attn.forward(x, l, causal, out, cc);
    return test::weighted_sum(out, r);
  };
  auto targets = test::param_targets(params);
  targets.push_back(test::target("x", x, dx));
  const auto res = test::gradcheck(loss, targets);
  EXPECT_TRUE(res.ok) << res.worst;
}

TEST(Attention, GradCheckPadded) { check_attention(false); }
TEST(Attention, GradCheckCausal) { check_attention(true); }

TEST(Attention, PaddingDoesNotLeak) {
  // Changing a padded token must not change any real token's output.
  Rng rng(4);
  MultiHeadAttentionT<double> attn("attn", 8, 2, rng);
  const SeqLayout l = SeqLayout::from_lengths({2, 4});
  MatD x = test::random_matrix(l.rows(), 8, 5), y1, y2;
  typename MultiHeadAttentionT<double>::Cache c;
  attn.forward(x, l, false, y1, c);
  x.row(3).setConstant(100.0);  // sequence 0, position 3 is padding
  attn.forward(x, l, false, y2, c);
  EXPECT_LT((y1.topRows(2) - y2.topRows(2)).norm(), 1e-12);
  EXPECT_LT((y1.bottomRows(4) - y2.bottomRows(4)).norm(), 1e-12);
}

TEST(Attention, CausalDoesNotSeeTheFuture) {
  Rng rng(4);
  MultiHeadAttentionT<double> attn("attn", 8, 4, rng);
  const SeqLayout l = SeqLayout::from_lengths({5});
  MatD x = test::random_matrix(5, 8, 5), y1, y2;
  typename MultiHeadAttentionT<double>::Cache c;
  attn.forward(x, l, true, y1, c);
  x.row(4).setConstant(3.0);
  attn.forward(x, l, true, y2, c);
  EXPECT_LT((y1.topRows(4) - y2.topRows(4)).norm(), 1e-12);
  EXPECT_GT((y1.row(4) - y2.row(4)).norm(), 1e-6);
}

TEST(Attention, RejectsIndivisibleHeads) {
  Rng rng(1);
  EXPECT_THROW(MultiHeadAttentionT<float>("a", 10, 3, rng), Error);
}

}  // namespace
}  // namespace clasp::models
