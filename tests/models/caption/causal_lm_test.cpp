#include "models/caption/causal_lm.h"

#include <gtest/gtest.h>

#include <cmath>

#include "models/optim/adamw.h"
#include "tests/support/gradcheck.h"

namespace clasp::caption {
namespace {

// A few coordinates per tensor keep the whole-network checks fast; every tensor is still probed.
test::GradCheckOptions fast_check() {
  test::GradCheckOptions o;
  o.max_coords = 12;
  return o;
}

CausalLmConfig tiny_config() {
  CausalLmConfig c;
  c.vocab = 9;
  c.dim = 8;
  c.layers = 2;
  c.heads = 2;
  c.ffn_dim = 12;
  c.max_len = 8;
  return c;
}

TEST(CausalLm, GradCheckLmLoss) {
  Rng rng(3);
  CausalLmT<double> lm("lm", tiny_config(), rng);
  const LmBatch batch = make_lm_batch({{4, 5, 6}, {7, 8}, {4}}, 0);
  models::ParamList<double> params;
  lm.collect(params);
  models::zero_grads(params);
  lm_loss(lm, batch, true, nullptr);
  auto loss = [&] { return static_cast<double>(lm_loss(lm, batch, false, nullptr)); };
  const auto res = test::gradcheck(loss, test::param_targets(params), fast_check());
  EXPECT_TRUE(res.ok) << res.worst;
  EXPECT_GT(res.checked, 100u);
}

TEST(CausalLm, GradCheckInputEmbeddings) {
  // dx is what carries the caption loss into the mapper: check it directly on a padded batch.
  Rng rng(4);
  CausalLmT<double> lm("lm", tiny_config(), rng);
  const auto layout = models::SeqLayout::from_lengths({5, 3});
  models::MatD x = test::random_matrix(layout.rows(), 8, 11, 0.5);
  models::MatD r = test::random_matrix(layout.rows(), 9, 12);
  for (int t = 3; t < 5; ++t) r.row(5 + t).setZero();  // padding rows of sequence 1
  models::MatD logits, dx;
  typename CausalLmT<double>::Cache c;
  lm.forward(x, layout, logits, c, nullptr);
  lm.backward(c, r, dx);
  auto loss = [&] {
    models::MatD out;
    typename CausalLmT<double>::Cache cc;
    lm.forward(x, layout, out, cc, nullptr);
    return test::weighted_sum(out, r);
  };
  const auto res = test::gradcheck(loss, {test::target("x", x, dx)});
  EXPECT_TRUE(res.ok) << res.worst;
}

TEST(CausalLm, IsCausal) {
  Rng rng(5);
  CausalLmT<float> lm("lm", tiny_config(), rng);
  std::vector<int> a = {1, 4, 5, 6, 7}, b = {1, 4, 5, 8, 3};
  models::MatF xa, xb, la, lb;
  lm.embed(a, xa);
  lm.embed(b, xb);
  const auto layout = models::SeqLayout::from_lengths({5});
  typename CausalLm::Cache c;
  lm.forward(xa, layout, la, c, nullptr);
  lm.forward(xb, layout, lb, c, nullptr);
  EXPECT_LT((la.topRows(3) - lb.topRows(3)).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_GT((la.row(3) - lb.row(3)).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(CausalLm, BatchTargetsAndErrors) {
  const LmBatch b = make_lm_batch({{5, 6}, {7}}, 2);
  ASSERT_EQ(b.layout.max_len, 5);
  EXPECT_EQ(b.ids, (std::vector<int>{0, 0, kBosToken, 5, 6, 0, 0, kBosToken, 7, 0}));
  EXPECT_EQ(b.targets, (std::vector<int>{-1, -1, 5, 6, kEosToken, -1, -1, 7, kEosToken, -1}));
  EXPECT_THROW(make_lm_batch({{}}, 0), Error);
  EXPECT_THROW(make_lm_batch({}, 0), Error);
  Rng rng(1);
  CausalLm lm("lm", tiny_config(), rng);
  EXPECT_THROW(lm_loss(lm, make_lm_batch({{1, 2, 3, 4, 5, 6, 7, 8}}, 0), false, nullptr), Error);
  EXPECT_THROW(lm_loss(lm, make_lm_batch({{42}}, 0), false, nullptr), Error);  // id >= vocab
  models::MatF x = models::MatF::Zero(3, 8), logits;
  x(1, 2) = std::nanf("");
  typename CausalLm::Cache c;
  EXPECT_THROW(lm.forward(x, models::SeqLayout::from_lengths({3}), logits, c, nullptr), Error);
  CausalLmConfig bad = tiny_config();
  bad.heads = 3;
  EXPECT_THROW(CausalLm("lm", bad, rng), Error);
}

TEST(CausalLm, LanguageModellingLossFalls) {
  // A deterministic toy grammar: "4 5 6", "7 8", "4 8 5": the LM must learn it well below the
  // uniform loss log(9).
  Rng rng(6);
  CausalLm lm("lm", tiny_config(), rng);
  const LmBatch batch = make_lm_batch({{4, 5, 6}, {7, 8}, {4, 8, 5}}, 0);
  models::ParamList<float> params;
  lm.collect(params);
  const float first = lm_loss(lm, batch, false, nullptr);
  float last = first;
  models::AdamW opt({.lr = 1e-2, .weight_decay = 0.0, .clip_norm = 0.0});
  for (int step = 1; step <= 150; ++step) {
    models::zero_grads(params);
    last = lm_loss(lm, batch, true, nullptr);
    opt.step(params, 1e-2);
  }
  EXPECT_GT(first, 1.5f);
  // Irreducible: after BOS, "4" vs "7" (2/3, 1/3) and after "4", "5" vs "8": about 0.45 nats mean.
  EXPECT_LT(last, 0.6f);
}

}  // namespace
}  // namespace clasp::caption
