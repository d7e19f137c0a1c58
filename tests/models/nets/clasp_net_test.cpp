// nets/clasp_net: the full CLASP objective (both encoders, reparameterisation, KL, CLIP loss with a
// learnable temperature) by gradient check for both variants, and its behaviour on negatives, samples,
// seeds and bad batches.
#include "models/nets/clasp_net.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tests/models/nets/tiny_net.h"
#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

using test_nets::tiny_batch;
using test_nets::tiny_config;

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
