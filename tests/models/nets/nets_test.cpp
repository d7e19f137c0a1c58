// Whole-network gradient checks on tiny configurations: each encoder alone (mean and sigma
// paths) and the full CLASP objective (both encoders, reparameterisation, KL, CLIP loss with a
// learnable temperature), for both variants.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "models/nets/clasp_net.h"
#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

ClaspNetConfig tiny_config(bool distributional, double dropout) {
  ClaspNetConfig c;
  c.text.vocab = 9;
  c.text.transformer = {8, 1, 2, 16, dropout};
  c.behaviour.in_dim = 5;
  c.behaviour.transformer = {8, 2, 2, 12, dropout};
  GaussianHeadConfig h;
  h.hidden = 10;
  h.embed_dim = 4;
  h.sigma_init_raw = -1.0;
  c.text.head = c.behaviour.head = h;
  c.distributional = distributional;
  c.kl_weight = 0.05;
  c.init_temperature = 0.5;
  return c;
}

ClaspBatch<double> tiny_batch() {
  ClaspBatch<double> b;
  b.tokens = {{2, 5, 6, 3}, {2, 7, 3}, {2, 8, 4, 4, 3}};
  b.layout = SeqLayout::from_lengths({3, 4, 2});
  b.steps = test::random_matrix(b.layout.rows(), 5, 77);
  return b;
}

TEST(Nets, TextEncoderGradCheck) {
  Rng rng(1);
  const ClaspNetConfig c = tiny_config(true, 0.0);
  TextEncoderT<double> enc("text", c.text, rng);
  const auto batch = tiny_batch();
  const MatD rm = test::random_matrix(3, 4, 5), rs = test::random_matrix(3, 4, 6);
  GaussianOut<double> out;
  typename TextEncoderT<double>::Cache cache;
  enc.forward(batch.tokens, out, cache, nullptr);
  enc.backward(cache, rm, rs);
  ParamList<double> params;
  enc.collect(params);
  auto loss = [&] {
    GaussianOut<double> o;
    typename TextEncoderT<double>::Cache cc;
    enc.forward(batch.tokens, o, cc, nullptr);
    return test::weighted_sum(o.mu, rm) + test::weighted_sum(o.sigma, rs);
  };
  test::GradCheckOptions opt;
  opt.max_coords = 12;
  const auto res = test::gradcheck(loss, test::param_targets(params), opt);
  EXPECT_TRUE(res.ok) << res.worst;
  EXPECT_GT(res.checked, 100u);
}

TEST(Nets, BehaviourEncoderGradCheckIncludingInput) {
  Rng rng(2);
  const ClaspNetConfig c = tiny_config(true, 0.0);
  BehaviourEncoderT<double> enc("behaviour", c.behaviour, rng);
  auto batch = tiny_batch();
  const MatD rm = test::random_matrix(3, 4, 5), rs = test::random_matrix(3, 4, 6);
  GaussianOut<double> out;
  typename BehaviourEncoderT<double>::Cache cache;
  enc.forward(batch.steps, batch.layout, out, cache, nullptr);
  MatD dx;
  enc.backward(cache, rm, rs, dx);
  // Padded steps must get no gradient: they are invisible to the CLS token.
  EXPECT_EQ(dx.row(3).norm(), 0.0);  // sequence 0 has 3 real steps of 4
  ParamList<double> params;
  enc.collect(params);
  auto loss = [&] {
    GaussianOut<double> o;
    typename BehaviourEncoderT<double>::Cache cc;
    enc.forward(batch.steps, batch.layout, o, cc, nullptr);
    return test::weighted_sum(o.mu, rm) + test::weighted_sum(o.sigma, rs);
  };
  test::GradCheckOptions opt;
  opt.max_coords = 12;
  auto targets = test::param_targets(params);
  targets.push_back(test::target("steps", batch.steps, dx));
  const auto res = test::gradcheck(loss, targets, opt);
  EXPECT_TRUE(res.ok) << res.worst;
}

void check_objective(bool distributional, double dropout, int samples = 1, bool negatives = false) {
  Rng rng(3);
  ClaspNetConfig c = tiny_config(distributional, dropout);
  c.samples = samples;
  ClaspNetT<double> net(c, rng);
  auto batch = tiny_batch();
  if (negatives) batch.negative_tokens = {{2, 6, 5, 3}, {2, 8, 3}};
  ParamList<double> params;
  net.collect(params);
  zero_grads(params);
  const ClaspLosses l = net.compute(batch, 42, true, true);
  EXPECT_GT(l.clip, 0.0);
  auto loss = [&] { return net.compute(batch, 42, true, false).total; };
  test::GradCheckOptions opt;
  opt.max_coords = 8;
  const auto res = test::gradcheck(loss, test::param_targets(params), opt);
  EXPECT_TRUE(res.ok) << res.worst;
}

// sigma_detach: the sigma half trains the last layer's sigma columns (checked against central
// differences of the whole loss) and nothing below it: dx and the hidden layers' gradients are
// exactly those of the mean's loss alone.
TEST(Nets, GaussianHeadSigmaDetachStopsAtLastLayer) {
  GaussianHeadConfig hc;
  hc.in_dim = 6;
  hc.hidden = 10;
  hc.embed_dim = 4;
  hc.sigma_init_raw = -1.0;
  GaussianHeadConfig dc = hc;
  dc.sigma_detach = true;
  Rng r1(3), r2(3);
  GaussianHeadT<double> shared("head", hc, r1), detached("head", dc, r2);
  const MatD x = test::random_matrix(5, 6, 11);
  const MatD rm = test::random_matrix(5, 4, 12), rs = test::random_matrix(5, 4, 13);
  auto run = [&](GaussianHeadT<double>& head, const MatD& dsigma, MatD& dx) {
    GaussianOut<double> out;
    typename GaussianHeadT<double>::Cache cache;
    head.forward(x, out, cache);
    head.backward(cache, rm, dsigma, dx);
  };
  MatD dx_mean_only, dx_detached;
  run(shared, MatD::Zero(5, 4), dx_mean_only);
  run(detached, rs, dx_detached);
  EXPECT_GT(dx_mean_only.norm(), 0.0);
  EXPECT_LT((dx_detached - dx_mean_only).norm(), 1e-12);

  ParamList<double> ps, pd;
  shared.collect(ps);
  detached.collect(pd);
  ASSERT_EQ(ps.size(), pd.size());
  std::vector<Parameter<double>*> last;
  for (size_t i = 0; i < pd.size(); ++i) {
    const bool is_last = pd[i]->name.find(".fc2.") != std::string::npos;
    if (is_last) {
      last.push_back(pd[i]);
      // The sigma columns get the sigma loss's gradient; the mean columns only the mean's.
      const long d = hc.embed_dim;
      EXPECT_GT((pd[i]->grad.rightCols(d) - ps[i]->grad.rightCols(d)).norm(), 1e-6) << pd[i]->name;
      EXPECT_LT((pd[i]->grad.leftCols(d) - ps[i]->grad.leftCols(d)).norm(), 1e-12) << pd[i]->name;
    } else {
      EXPECT_LT((pd[i]->grad - ps[i]->grad).norm(), 1e-12) << pd[i]->name;
    }
  }
  ASSERT_EQ(last.size(), 2u);  // weight and bias
  auto loss = [&] {
    GaussianOut<double> o;
    typename GaussianHeadT<double>::Cache c;
    detached.forward(x, o, c);
    return test::weighted_sum(o.mu, rm) + test::weighted_sum(o.sigma, rs);
  };
  const auto res = test::gradcheck(loss, test::param_targets(last));
  EXPECT_TRUE(res.ok) << res.worst;
  EXPECT_GT(res.checked, 40u);
}

TEST(Nets, DistributionalObjectiveGradCheck) { check_objective(true, 0.0); }
TEST(Nets, DeterministicObjectiveGradCheck) { check_objective(false, 0.0); }
TEST(Nets, ObjectiveGradCheckWithDropout) { check_objective(true, 0.3); }
TEST(Nets, ObjectiveGradCheckWithSeveralSamples) { check_objective(true, 0.0, 3); }
TEST(Nets, ObjectiveGradCheckWithTextNegatives) {
  check_objective(true, 0.0, 1, true);
  check_objective(false, 0.0, 1, true);
}

// Text-only negatives join every behaviour's softmax over texts: the loss grows, and the text
// encoder is run once over pairs and negatives, so the pairs' own terms are those of the plain
// batch (deterministic variant: no noise draws differ).
TEST(Nets, TextNegativesRaiseTheLossAndLeaveThePairsAlone) {
  Rng rng(3);
  ClaspNetT<double> net(tiny_config(false, 0.0), rng);
  auto plain = tiny_batch(), with = tiny_batch();
  with.negative_tokens = {{2, 6, 5, 3}, {2, 8, 3}};
  const ClaspLosses a = net.compute(plain, 5, false, false), b = net.compute(with, 5, false, false);
  EXPECT_GT(b.clip, a.clip);
  EXPECT_DOUBLE_EQ(b.sigma_text, a.sigma_text);  // reported over the paired texts
  // A negative identical to a batch text is a false negative: the loss rises further still.
  auto copy = tiny_batch();
  copy.negative_tokens = {copy.tokens[0], copy.tokens[1]};
  EXPECT_GT(net.compute(copy, 5, false, false).clip, a.clip);
}

// Averaging the CLIP term over S samples keeps its expectation and divides its variance over
// noise draws by ~S: over 40 seeds, 8 samples must cut the spread of the loss by well over 2x
// (expected ~sqrt(8) = 2.8x in standard deviation) and move its mean by less than the 1-sample
// run's standard error allows.
TEST(Nets, SeveralSamplesLowerTheLossVarianceNotItsMean) {
  auto spread = [](int samples, double& mean) {
    Rng rng(3);
    ClaspNetConfig c = tiny_config(true, 0.0);
    c.kl_weight = 0;
    c.samples = samples;
    ClaspNetT<double> net(c, rng);
    const auto batch = tiny_batch();
    std::vector<double> v;
    for (uint64_t seed = 1; seed <= 40; ++seed) v.push_back(net.compute(batch, seed, true, false).clip);
    mean = 0;
    for (double x : v) mean += x / v.size();
    double var = 0;
    for (double x : v) var += (x - mean) * (x - mean) / (v.size() - 1);
    return std::sqrt(var);
  };
  double m1 = 0, m8 = 0;
  const double s1 = spread(1, m1), s8 = spread(8, m8);
  EXPECT_GT(s1, 0.0);
  EXPECT_LT(s8, s1 / 2);
  EXPECT_LT(std::abs(m8 - m1), 3 * s1 / std::sqrt(40.0));
}

TEST(Nets, DeterministicVariantIgnoresSamples) {
  // z = mean: extra samples would only repeat the same loss.
  Rng r1(3), r2(3);
  ClaspNetConfig c = tiny_config(false, 0.0);
  ClaspNetT<double> a(c, r1);
  c.samples = 4;
  ClaspNetT<double> b(c, r2);
  const auto batch = tiny_batch();
  EXPECT_EQ(a.compute(batch, 5, true, false).total, b.compute(batch, 5, true, false).total);
}

TEST(Nets, SameSeedSameLoss) {
  Rng rng(3);
  ClaspNetT<double> net(tiny_config(true, 0.2), rng);
  const auto batch = tiny_batch();
  EXPECT_EQ(net.compute(batch, 7, true, false).total, net.compute(batch, 7, true, false).total);
  EXPECT_NE(net.compute(batch, 7, true, false).total, net.compute(batch, 8, true, false).total);
}

TEST(Nets, RejectsMismatchedBatch) {
  Rng rng(3);
  ClaspNetT<double> net(tiny_config(true, 0.0), rng);
  auto batch = tiny_batch();
  batch.tokens.pop_back();
  EXPECT_THROW(net.compute(batch, 1, false, false), Error);
  auto wide = tiny_batch();
  wide.steps = test::random_matrix(wide.layout.rows(), 6, 1);
  EXPECT_THROW(net.compute(wide, 1, false, false), Error);
  ClaspNetConfig zero = tiny_config(true, 0.0);
  zero.samples = 0;
  Rng r(1);
  EXPECT_THROW(ClaspNetT<double>(zero, r), Error);
}

}  // namespace
}  // namespace clasp::models
