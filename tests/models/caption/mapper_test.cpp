#include "models/caption/mapper.h"
#include "models/caption/captioner.h"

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

CausalLmConfig lm_config() {
  CausalLmConfig c;
  c.vocab = 8;
  c.dim = 8;
  c.layers = 1;
  c.heads = 2;
  c.ffn_dim = 12;
  c.max_len = 10;
  return c;
}
MapperConfig mapper_config() {
  MapperConfig c;
  c.z_dim = 5;
  c.dim = 8;
  c.prefix_len = 3;
  c.layers = 2;
  c.heads = 2;
  c.ffn_dim = 12;
  return c;
}

TEST(Mapper, GradCheckForward) {
  Rng rng(7);
  MapperT<double> m("map", mapper_config(), rng);
  models::MatD z = test::random_matrix(2, 5, 21), r = test::random_matrix(6, 8, 22), y, dz;
  typename MapperT<double>::Cache c;
  m.forward(z, y, c);
  ASSERT_EQ(y.rows(), 6);
  ASSERT_EQ(y.cols(), 8);
  models::ParamList<double> params;
  m.collect(params);
  models::zero_grads(params);
  m.backward(c, r, dz);
  auto loss = [&] {
    models::MatD out;
    typename MapperT<double>::Cache cc;
    m.forward(z, out, cc);
    return test::weighted_sum(out, r);
  };
  auto targets = test::param_targets(params);
  targets.push_back(test::target("z", z, dz));
  const auto res = test::gradcheck(loss, targets, fast_check());
  EXPECT_TRUE(res.ok) << res.worst;
}

TEST(Mapper, SamplesAreIndependent) {
  // Sample 0's prefix must not depend on sample 1's z (the batch is not mixed by attention).
  Rng rng(8);
  Mapper m("map", mapper_config(), rng);
  models::MatF z = models::MatF::Random(2, 5), y1, y2;
  typename Mapper::Cache c;
  m.forward(z, y1, c);
  z.row(1).setConstant(3.0f);
  m.forward(z, y2, c);
  EXPECT_LT((y1.topRows(3) - y2.topRows(3)).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_GT((y1.bottomRows(3) - y2.bottomRows(3)).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(Mapper, GradCheckCaptionLoss) {
  // The whole prefix-tuning path: mapper parameters and dL/dz through the (frozen) decoder.
  Rng rng(9);
  CausalLmT<double> lm("lm", lm_config(), rng);
  MapperT<double> m("map", mapper_config(), rng);
  models::MatD z = test::random_matrix(3, 5, 31), dz;
  const std::vector<std::vector<int>> caps = {{4, 5, 6}, {7}, {5, 5}};
  models::ParamList<double> mp, lp;
  m.collect(mp);
  lm.collect(lp);
  models::zero_grads(mp);
  models::zero_grads(lp);
  caption_loss(lm, m, z, caps, &dz);
  auto loss = [&] { return static_cast<double>(caption_loss(lm, m, z, caps, nullptr)); };
  // caption_loss runs backward each call; only values are used, gradients are re-zeroed below.
  auto targets = test::param_targets(mp);
  std::vector<models::MatD> grads;
  for (auto* p : mp) grads.push_back(p->grad);
  const models::MatD dz_saved = dz;
  for (size_t i = 0; i < mp.size(); ++i) targets[i].grad = grads[i].data();
  targets.push_back(test::target("z", z, dz_saved));
  const auto res = test::gradcheck(loss, targets, fast_check());
  EXPECT_TRUE(res.ok) << res.worst;
}

TEST(Mapper, PrefixTuningLearnsToCaptionThroughAFrozenDecoder) {
  // The CLIPCap recipe on a toy: pre-train the LM on the captions (it cannot know which one to
  // start, so it keeps ~ln 2 of uncertainty on the first word), freeze it, then train only the
  // mapper so that the prefix of z picks the caption. Loss must fall well below the LM's own and
  // greedy decoding from each z must give its caption.
  Rng rng(10);
  CausalLm lm("lm", lm_config(), rng);
  Mapper m("map", mapper_config(), rng);
  const std::vector<std::vector<int>> caps = {{4, 5, 6}, {7, 6}};
  models::ParamList<float> mp, lp;
  m.collect(mp);
  lm.collect(lp);
  models::AdamW lm_opt({.lr = 1e-2, .weight_decay = 0.0, .clip_norm = 0.0});
  const LmBatch batch = make_lm_batch(caps, 0);
  float lm_only = 0;
  for (int step = 1; step <= 150; ++step) {
    models::zero_grads(lp);
    lm_only = lm_loss(lm, batch, true, nullptr);
    lm_opt.step(lp, 1e-2);
  }
  EXPECT_GT(lm_only, 0.05f);  // the first word stays ambiguous without the prefix
  std::vector<models::MatF> frozen;
  for (auto* p : lp) frozen.push_back(p->value);

  models::MatF z(2, 5);
  z << 1, 0, 0, 1, 0, 0, 1, 1, 0, -1;
  float last = 0;
  models::AdamW opt({.lr = 3e-3, .weight_decay = 0.0, .clip_norm = 0.0});
  for (int step = 1; step <= 150; ++step) {
    models::zero_grads(mp);
    last = caption_loss(lm, m, z, caps, nullptr);
    opt.step(mp, 3e-3);
  }
  EXPECT_LT(last, 0.5f * lm_only);
  for (size_t i = 0; i < lp.size(); ++i) EXPECT_EQ(lp[i]->value, frozen[i]) << lp[i]->name;
  for (int b = 0; b < 2; ++b) {
    const models::MatF zb = z.row(b);
    const auto greedy = caption_greedy(lm, m, zb, 6);
    std::vector<int> want = caps[static_cast<size_t>(b)];
    want.push_back(kEosToken);
    EXPECT_EQ(greedy.tokens, want) << "sample " << b;
    BeamOptions o;
    o.beam_width = 3;
    o.max_length = 6;
    const auto beam = caption_beam(lm, m, zb, o);
    ASSERT_FALSE(beam.empty());
    EXPECT_EQ(beam[0].tokens, want) << "sample " << b;
  }
}

TEST(Mapper, RejectsBadInput) {
  Rng rng(11);
  CausalLm lm("lm", lm_config(), rng);
  Mapper m("map", mapper_config(), rng);
  models::MatF z = models::MatF::Zero(2, 5), y;
  typename Mapper::Cache c;
  EXPECT_THROW(m.forward(models::MatF::Zero(2, 4), y, c), Error);
  z(0, 0) = std::nanf("");
  EXPECT_THROW(m.forward(z, y, c), Error);
  z.setZero();
  EXPECT_THROW(caption_loss(lm, m, z, {{4}}, nullptr), Error);  // 1 caption for 2 rows
  MapperConfig wide = mapper_config();
  wide.dim = 16;
  Mapper w("w", wide, rng);
  EXPECT_THROW(caption_loss(lm, w, z, {{4}, {5}}, nullptr), Error);
}

}  // namespace
}  // namespace clasp::caption
