// Joint training (the paper's total loss b1 L_align + b2 L_caption + b3 L_pi): the gradient of
// the whole objective through the CLASP net's AuxLoss hook into both encoders, the mapper and the
// policy; the joint trainer on a tiny model (losses fall, ablations leave their parts untouched,
// the Seq2Seq setting never touches the text encoder); the one-file bundle.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "experiments/caption_eval.h"
#include "models/heads/generation.h"
#include "models/heads/joint_training.h"
#include "models/nets/clasp_net.h"
#include "models/train/episode_data.h"
#include "sim/generate.h"
#include "tests/support/gradcheck.h"

namespace clasp::heads {
using namespace clasp::experiments;
using namespace clasp::caption;  // the heads' nets and decoding
namespace {

using models::MatD;

models::ClaspNetConfig tiny_net(bool distributional) {
  models::ClaspNetConfig c;
  c.text.vocab = 9;
  c.text.transformer = {8, 1, 2, 16, 0.0};
  c.behaviour.in_dim = 5;
  c.behaviour.transformer = {8, 1, 2, 12, 0.0};
  models::GaussianHeadConfig h;
  h.hidden = 10;
  h.embed_dim = 4;
  h.sigma_init_raw = -1.0;
  c.text.head = c.behaviour.head = h;
  c.distributional = distributional;
  c.init_temperature = 0.5;
  return c;
}

void check_joint_objective(bool distributional) {
  Rng rng(3);
  models::ClaspNetT<double> net(tiny_net(distributional), rng);
  CausalLmConfig lc;
  lc.vocab = 9;
  lc.dim = 8;
  lc.layers = 1;
  lc.heads = 2;
  lc.ffn_dim = 12;
  lc.max_len = 12;
  CausalLmT<double> lm("lm", lc, rng);
  MapperConfig mc;
  mc.z_dim = 4;
  mc.dim = 8;
  mc.prefix_len = 2;
  mc.layers = 1;
  mc.heads = 2;
  mc.ffn_dim = 12;
  MapperT<double> mapper("mapper", mc, rng);
  policy::PolicyT<double> pi("policy", {4, 3, 10, 6}, rng);

  models::ClaspBatch<double> batch;
  batch.tokens = {{2, 5, 6, 3}, {2, 7, 3}, {2, 8, 4, 4, 3}};
  batch.layout = models::SeqLayout::from_lengths({3, 4, 2});
  batch.steps = test::random_matrix(batch.layout.rows(), 5, 77);
  const std::vector<std::vector<int>> captions = {{5, 6}, {7}, {8, 4, 4}};
  const MatD states = test::random_matrix(6, 3, 78), actions = test::random_matrix(6, 2, 79, 0.5);
  models::AuxLoss<double> aux;
  aux.align_weight = 0.5;
  // The heads' losses take no weight: their contribution to the accumulated gradients is scaled
  // after each call (the joint trainer does the same).
  models::ParamList<double> mapper_params, pi_params;
  mapper.collect(mapper_params);
  pi.collect(pi_params);
  auto weighted = [](models::ParamList<double>& ps, double w, auto&& f) {
    std::vector<MatD> before;
    for (auto* p : ps) before.push_back(p->grad);
    const double v = f();
    for (size_t i = 0; i < ps.size(); ++i) ps[i]->grad = before[i] + w * (ps[i]->grad - before[i]);
    return v;
  };
  aux.terms = [&](const MatD& zt, const MatD& zb, MatD& dzt, MatD& dzb) {
    MatD dz, z(6, 4), dzp;
    const double lc = weighted(mapper_params, 0.7,
                               [&] { return caption_loss<double>(lm, mapper, zb, captions, &dz); });
    dzb = 0.7 * dz;
    for (int r = 0; r < 6; ++r) z.row(r) = zt.row(r / 2);
    const double lp = weighted(pi_params, 0.3, [&] {
      return policy::policy_loss<double>(pi, z, states, actions, &dzp);
    });
    for (int r = 0; r < 6; ++r) dzt.row(r / 2) += 0.3 * dzp.row(r);
    return 0.7 * lc + 0.3 * lp;
  };
  models::ParamList<double> params;
  net.collect(params);
  mapper.collect(params);
  pi.collect(params);
  models::ParamList<double> lm_params;
  lm.collect(lm_params);
  models::zero_grads(params);
  models::zero_grads(lm_params);
  const models::ClaspLosses l = net.compute(batch, 42, true, true, aux);
  EXPECT_GT(l.extra, 0.0);
  EXPECT_NEAR(l.total, 0.5 * l.clip + l.extra, 1e-12);
  // The heads' losses accumulate their gradients on every call, so the analytic gradients are
  // copied before the finite differences run.
  std::vector<MatD> grads;
  for (auto* p : params) grads.push_back(p->grad);
  std::vector<test::GradTarget> targets;
  for (size_t i = 0; i < params.size(); ++i)
    targets.push_back(test::target(params[i]->name, params[i]->value, grads[i]));
  auto loss = [&] { return net.compute(batch, 42, true, false, aux).total; };
  test::GradCheckOptions opt;
  opt.max_coords = 6;
  const auto res = test::gradcheck(loss, targets, opt);
  EXPECT_TRUE(res.ok) << res.worst;
  // The extra terms reach the encoders: the behaviour encoder through L_caption, the text
  // encoder through L_pi.
  double text_grad = 0, behaviour_grad = 0;
  for (size_t i = 0; i < params.size(); ++i) {
    if (params[i]->name.rfind("text.", 0) == 0) text_grad += grads[i].norm();
    if (params[i]->name.rfind("behaviour.", 0) == 0) behaviour_grad += grads[i].norm();
  }
  EXPECT_GT(text_grad, 0.0);
  EXPECT_GT(behaviour_grad, 0.0);
}

TEST(JointLoss, DistributionalGradCheck) { check_joint_objective(true); }
TEST(JointLoss, DeterministicGradCheck) { check_joint_objective(false); }

TEST(JointLoss, AlignWeightZeroLeavesOnlyTheExtraTerms) {
  Rng rng(4);
  models::ClaspNetT<double> net(tiny_net(true), rng);
  models::ClaspBatch<double> batch;
  batch.tokens = {{2, 5, 3}, {2, 7, 3}};
  batch.layout = models::SeqLayout::from_lengths({3, 2});
  batch.steps = test::random_matrix(batch.layout.rows(), 5, 7);
  models::AuxLoss<double> aux;
  aux.align_weight = 0.0;
  aux.terms = [](const MatD&, const MatD& zb, MatD&, MatD& dzb) {
    dzb = 2 * zb;
    return zb.squaredNorm();
  };
  models::ParamList<double> params;
  net.collect(params);
  models::zero_grads(params);
  const auto l = net.compute(batch, 1, true, true, aux);
  EXPECT_NEAR(l.total, l.extra, 1e-12);
  for (auto* p : params)
    if (p->name.rfind("text.", 0) == 0 || p->name == "log_scale")
      EXPECT_EQ(p->grad.norm(), 0.0) << p->name;
  aux.align_weight = -1;
  EXPECT_THROW(net.compute(batch, 1, true, false, aux), Error);
  aux.align_weight = 1;
  aux.terms = [](const MatD&, const MatD&, MatD& dzt, MatD&) {
    dzt.resize(1, 1);
    return 0.0;
  };
  EXPECT_THROW(net.compute(batch, 1, true, false, aux), Error);
}

struct Tiny {
  sim::Dataset data;
  models::ClaspConfig clasp;
  heads::HeadsConfig aux;
};

Tiny tiny_setup() {
  sim::GenerateConfig gc;
  gc.episodes = 12;
  gc.seed = 5;
  gc.max_steps = 80;  // long enough for the demonstrations to succeed (failed ones are left out)
  Tiny t{sim::generate_dataset(gc, sim::make_true_state_features), {}, {}};
  auto& c = t.clasp;
  c.embed_dim = 8;
  c.text = {16, 1, 2, 32, 0.0};
  c.behaviour = {16, 1, 2, 32, 0.0};
  c.head_hidden = 16;
  c.train.epochs = 8;
  c.train.batch_size = 4;
  c.train.lr = 3e-3;
  c.train.warmup_steps = 2;
  c.train.threads = 1;
  auto& a = t.aux;
  a = heads::HeadsConfig::from_json(nullptr);
  a.lm = {0, 16, 1, 2, 32, 40, 0.0};
  a.mapper.prefix_len = 3;
  a.mapper.layers = 1;
  a.mapper.heads = 2;
  a.mapper.ffn_dim = 32;
  a.prior.hidden = 16;
  a.policy.hidden = 16;
  a.train.lm_steps = 40;
  a.train.prior_steps = 20;
  a.train.batch_size = 8;
  a.train.lr = 3e-3;
  return t;
}

models::ClaspModel fresh_model(const Tiny& t) {
  return models::ClaspModel::create(
      t.clasp, models::Tokenizer::build(models::all_phrasings(t.data)),
      t.data.episodes[0].feature_dim, 9);
}

std::vector<models::MatF> values(const models::ParamList<float>& p) {
  std::vector<models::MatF> v;
  for (auto* q : p) v.push_back(q->value);
  return v;
}

TEST(JointTrain, LossesFallAndTheBundleRoundTrips) {
  const Tiny t = tiny_setup();
  auto model = fresh_model(t);
  std::vector<JointEpoch> epochs;
  heads::TrainStats st;
  const heads::Heads h = train_joint(model, t.aux, t.data, {"", false}, &epochs, &st);
  ASSERT_EQ(epochs.size(), 8u);
  EXPECT_LT(epochs.back().caption, epochs.front().caption);
  EXPECT_LT(epochs.back().policy, epochs.front().policy);
  EXPECT_LT(st.lm_loss, st.lm_loss_first);

  const std::string path = std::string(CLASP_BINARY_DIR) + "/joint_test.model";
  save_bundle(model, h, path);
  EXPECT_TRUE(heads::Heads::bundled(path));
  const auto back = models::ClaspModel::load(path);  // a bundle is a plain model file too
  const auto& e = t.data.episodes[0];
  const auto actions = models::flat_actions(e);
  EXPECT_EQ(back.encode_behaviour(e.features, actions, e.num_steps()).mean,
            model.encode_behaviour(e.features, actions, e.num_steps()).mean);
  EXPECT_EQ(back.encode_text(e.instruction).mean, model.encode_text(e.instruction).mean);
  heads::Heads heads = heads::Heads::load(path);
  EXPECT_EQ(values(heads.params()), values(const_cast<heads::Heads&>(h).params()));
  const auto ce = evaluate_captions(back, heads, t.data, 2, 16);
  EXPECT_EQ(ce.episodes, 12);

  // A model without heads: not bundled, and loading heads from it fails clearly.
  model.save(path + ".plain");
  EXPECT_FALSE(heads::Heads::bundled(path + ".plain"));
  EXPECT_THROW(heads::Heads::load(path + ".plain"), Error);
  // Heads of another width do not bundle with this model.
  heads::HeadsConfig other = t.aux;
  EXPECT_THROW(save_bundle(model, heads::Heads::create(other, model.tokenizer().size(), 5), path),
               Error);
  std::remove(path.c_str());
  std::remove((path + ".plain").c_str());
}

// caption_target "canonical" in joint training (the Seq2Seq baseline's): every episode's captions
// become its command's one canonical phrasing, so the caption loss it reaches is lower than with
// the episodes' many phrasings, on the same seeds and steps.
TEST(JointTrain, CanonicalCaptionTargetLowersTheCaptionLoss) {
  Tiny a = tiny_setup();
  a.clasp.variant = "deterministic";
  a.clasp.train.epochs = 40;
  a.aux.train.beta_align = 0;
  a.aux.train.beta_policy = 0;
  double last[2];
  for (const bool canonical : {false, true}) {
    Tiny b = a;
    b.aux.train.caption_target = canonical ? "canonical" : "instruction";
    auto model = fresh_model(b);
    std::vector<JointEpoch> epochs;
    train_joint(model, b.aux, b.data, {"", false}, &epochs, nullptr);
    last[canonical] = epochs.back().caption;
  }
  EXPECT_LT(last[1], last[0]);  // 2.96 against 3.23 at these seeds
}

// train.text_negatives in joint training: each episode's near-miss commands join L_align as
// extra text negatives, as in the models trainer, so the same seeds give a higher align loss.
TEST(JointTrain, NearMissNegativesJoinTheAlignLoss) {
  Tiny a = tiny_setup();
  a.clasp.train.epochs = 2;
  std::vector<JointEpoch> plain, with;
  {
    auto model = fresh_model(a);
    train_joint(model, a.aux, a.data, {"", false}, &plain, nullptr);
  }
  a.clasp.train.text_negatives = 2;
  auto model = fresh_model(a);
  const auto prepared = models::prepare_episodes(model, a.data);
  ASSERT_TRUE(std::any_of(prepared.begin(), prepared.end(), [](const auto& e) { return !e.near_misses.empty(); }));
  train_joint(model, a.aux, a.data, {"", false}, &with, nullptr);
  ASSERT_EQ(with.size(), 2u);
  // More negatives in the softmax over texts: a higher contrastive loss on the first epoch.
  EXPECT_GT(with[0].align, plain[0].align);
  EXPECT_TRUE(std::isfinite(with[1].align));
}

// train.text_negatives_after (the joint row's curriculum): the plain epochs train exactly as
// without negatives (their draws come from a stream of their own), the later ones with them.
TEST(JointTrain, NegativesAfterPlainEpochsLeaveThoseEpochsUnchanged) {
  Tiny a = tiny_setup();
  a.clasp.train.epochs = 2;
  std::vector<JointEpoch> plain, curriculum, from_start;
  {
    auto model = fresh_model(a);
    train_joint(model, a.aux, a.data, {"", false}, &plain, nullptr);
  }
  a.clasp.train.text_negatives = 2;
  {
    auto model = fresh_model(a);
    train_joint(model, a.aux, a.data, {"", false}, &from_start, nullptr);
  }
  a.clasp.train.text_negatives_after = 1;
  auto model = fresh_model(a);
  train_joint(model, a.aux, a.data, {"", false}, &curriculum, nullptr);
  ASSERT_EQ(curriculum.size(), 2u);
  EXPECT_EQ(curriculum[0].align, plain[0].align);  // bit for bit: nothing drawn in epoch 1
  EXPECT_EQ(curriculum[0].caption, plain[0].caption);
  EXPECT_NE(curriculum[0].align, from_start[0].align);
  EXPECT_GT(curriculum[1].align, plain[1].align);  // the negatives join from epoch 2 on
}

TEST(JointTrain, AblationsLeaveTheirPartsUntouched) {
  const Tiny t = tiny_setup();
  // No caption term: the mapper stays at its initialisation.
  {
    Tiny a = t;
    a.clasp.train.epochs = 2;
    a.aux.train.beta_caption = 0;
    auto model = fresh_model(a);
    heads::Heads h = train_joint(model, a.aux, a.data, {"", false}, nullptr, nullptr);
    heads::Heads init = heads::Heads::create(a.aux, model.tokenizer().size(), model.embed_dim());
    models::ParamList<float> pm, pi;
    h.mapper.collect(pm);
    init.mapper.collect(pi);
    EXPECT_EQ(values(pm), values(pi));
  }
  // Seq2Seq (caption term only): the text encoder never moves, the behaviour encoder does.
  {
    Tiny a = t;
    a.clasp.variant = "deterministic";
    a.clasp.train.epochs = 2;
    a.aux.train.beta_align = 0;
    a.aux.train.beta_policy = 0;
    auto model = fresh_model(a);
    const auto init = fresh_model(a);
    train_joint(model, a.aux, a.data, {"", false}, nullptr, nullptr);
    models::ParamList<float> p, q;
    model.net().collect(p);
    const_cast<models::ClaspModel&>(init).net().collect(q);
    bool behaviour_moved = false;
    for (size_t i = 0; i < p.size(); ++i) {
      if (p[i]->name.rfind("text.", 0) == 0) {
        EXPECT_EQ(p[i]->value, q[i]->value) << p[i]->name;
      }
      if (p[i]->name.rfind("behaviour.", 0) == 0) behaviour_moved |= p[i]->value != q[i]->value;
    }
    EXPECT_TRUE(behaviour_moved);
  }
  Tiny a = t;
  a.aux.train.beta_align = a.aux.train.beta_caption = a.aux.train.beta_policy = 0;
  auto model = fresh_model(a);
  EXPECT_THROW(train_joint(model, a.aux, a.data, {"", false}, nullptr, nullptr), Error);
}

}  // namespace
}  // namespace clasp::heads
