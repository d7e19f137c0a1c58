#include "models/prior/real_nvp.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "models/optim/adamw.h"
#include "tests/support/gradcheck.h"

namespace clasp::prior {
namespace {

RealNvpConfig tiny(int dim = 5, int cond = 3, bool standardise = false) {
  RealNvpConfig c;
  c.standardise = standardise;
  c.dim = dim;
  c.cond_dim = cond;
  c.couplings = 4;
  c.hidden = 8;
  c.hidden_layers = 2;
  return c;
}

// Makes the flow far from the identity so the tests exercise real scales and shifts.
void perturb(models::ParamList<double>& params, uint64_t seed) {
  Rng rng(seed);
  for (auto* p : params)
    for (Eigen::Index i = 0; i < p->value.size(); ++i) p->value.data()[i] += 0.3 * rng.normal();
}

TEST(RealNvp, InverseUndoesForward) {
  for (bool standardise : {false, true})
  for (int dim : {2, 5, 6}) {
    Rng rng(1);
    RealNvpT<double> flow("prior", tiny(dim, 3, standardise), rng);
    models::ParamList<double> params;
    flow.collect(params);
    perturb(params, 2);
    const models::MatD z = test::random_matrix(7, dim, 3), cond = test::random_matrix(7, 3, 4);
    models::MatD g, back;
    ColVec<double> ld;
    typename RealNvpT<double>::Cache c;
    flow.forward(z, cond, g, ld, c);
    EXPECT_GT((g - z).cwiseAbs().maxCoeff(), 0.05) << "flow is trivially the identity";
    flow.inverse(g, cond, back);
    EXPECT_LT((back - z).cwiseAbs().maxCoeff(), 1e-10) << "dim " << dim;
    // And the other way round: forward(inverse(g)) = g.
    models::MatD g2;
    flow.forward(back, cond, g2, ld, c);
    EXPECT_LT((g2 - g).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(RealNvp, LogDetMatchesNumericalJacobian) {
  for (bool standardise : {false, true}) {
  Rng rng(5);
  const int D = 5;
  RealNvpT<double> flow("prior", tiny(D, 3, standardise), rng);
  models::ParamList<double> params;
  flow.collect(params);
  perturb(params, 6);
  const models::MatD cond = test::random_matrix(1, 3, 7);
  for (uint64_t s = 0; s < 4; ++s) {
    const models::MatD z = test::random_matrix(1, D, 10 + s);
    models::MatD g;
    ColVec<double> ld;
    typename RealNvpT<double>::Cache c;
    flow.forward(z, cond, g, ld, c);
    // Central differences of f, one input coordinate per column.
    Eigen::MatrixXd J(D, D);
    const double eps = 1e-6;
    for (int j = 0; j < D; ++j) {
      models::MatD up = z, down = z, gu, gd;
      up(0, j) += eps;
      down(0, j) -= eps;
      flow.forward(up, cond, gu, ld, c);
      flow.forward(down, cond, gd, ld, c);
      J.col(j) = ((gu - gd) / (2 * eps)).transpose();
    }
    flow.forward(z, cond, g, ld, c);
    const double numeric = std::log(std::abs(J.determinant()));
    EXPECT_NEAR(ld(0), numeric, 1e-6) << "sample " << s;
    EXPECT_GT(std::abs(ld(0)), 1e-3) << "log-det is trivially zero";
  }
  }
}

TEST(RealNvp, GradCheckNll) {
  for (bool standardise : {false, true}) {
  Rng rng(8);
  RealNvpT<double> flow("prior", tiny(5, 3, standardise), rng);
  models::ParamList<double> params;
  flow.collect(params);
  perturb(params, 9);
  models::MatD z = test::random_matrix(6, 5, 11), cond = test::random_matrix(6, 3, 12), dz;
  models::zero_grads(params);
  nll_loss(flow, z, cond, &dz);
  std::vector<models::MatD> grads;
  for (auto* p : params) grads.push_back(p->grad);
  auto targets = test::param_targets(params);
  for (size_t i = 0; i < params.size(); ++i) targets[i].grad = grads[i].data();
  targets.push_back(test::target("z", z, dz));
  auto loss = [&] { return nll_loss<double>(flow, z, cond, nullptr); };
  test::GradCheckOptions o;
  o.max_coords = 20;
  const auto res = test::gradcheck(loss, targets, o);
  EXPECT_TRUE(res.ok) << "standardise " << standardise << ": " << res.worst;
  }
}

// The standardisation layer: set from the data, it lets the flow fit data far narrower than its
// base Gaussian (sd 0.01 per dimension), which the tanh-bounded couplings alone cannot reach; its
// samples then have the data's spread. Without `standardise` the call is refused.
TEST(RealNvp, StandardisationFitsNarrowData) {
  const int D = 4, N = 256;
  Rng data_rng(40);
  models::MatF z(N, D), cond = models::MatF::Zero(N, 1);
  for (Eigen::Index i = 0; i < z.size(); ++i)
    z.data()[i] = 0.5f + 0.01f * static_cast<float>(data_rng.normal());
  double nll[2] = {0, 0};
  for (bool standardise : {false, true}) {
    Rng rng(41);
    RealNvpT<float> flow("prior", tiny(D, 1, standardise), rng);
    if (standardise) flow.init_standardisation(z);
    models::ParamList<float> params;
    flow.collect(params);
    models::AdamW opt({.lr = 3e-3, .weight_decay = 0.0, .clip_norm = 5.0});
    for (int s = 0; s < 300; ++s) {
      models::zero_grads(params);
      nll[standardise] = nll_loss<float>(flow, z, cond, nullptr);
      opt.step(params, 3e-3);
    }
    if (standardise) {
      Rng srng(42);
      const models::MatF x = flow.sample(models::MatF::Zero(2000, 1), srng);
      const Eigen::RowVectorXf mean = x.colwise().mean();
      const double sd = std::sqrt((x.rowwise() - mean).squaredNorm() / (2000.0 * D));
      EXPECT_NEAR(mean.mean(), 0.5, 0.005);
      EXPECT_NEAR(sd, 0.01, 0.004);
    }
  }
  // A Gaussian of sd 0.01 has NLL 4 * (0.5 log(2 pi e) + log 0.01) = -12.7 nats.
  EXPECT_LT(nll[1], -11.0);
  EXPECT_LT(nll[1], nll[0] - 4.0) << "without " << nll[0];
  Rng rng(43);
  RealNvpT<float> plain("prior", tiny(D, 1, false), rng);
  EXPECT_THROW(plain.init_standardisation(z), Error);
  RealNvpT<float> std_flow("prior", tiny(D, 1, true), rng);
  EXPECT_THROW(std_flow.init_standardisation(z.topRows(1)), Error);
}

TEST(RealNvp, GradCheckCondition) {
  // dcond, via the general backward with arbitrary upstream gradients on g and log-det.
  Rng rng(13);
  RealNvpT<double> flow("prior", tiny(), rng);
  models::ParamList<double> params;
  flow.collect(params);
  perturb(params, 14);
  const models::MatD z = test::random_matrix(4, 5, 15);
  models::MatD cond = test::random_matrix(4, 3, 16), g, dcond;
  const models::MatD rg = test::random_matrix(4, 5, 17);
  const ColVec<double> rl = test::random_matrix(4, 1, 18);
  ColVec<double> ld;
  typename RealNvpT<double>::Cache c;
  flow.forward(z, cond, g, ld, c);
  flow.backward(c, rg, rl, nullptr, &dcond);
  auto loss = [&] {
    models::MatD gg;
    ColVec<double> l;
    typename RealNvpT<double>::Cache cc;
    flow.forward(z, cond, gg, l, cc);
    return test::weighted_sum(gg, rg) + l.dot(rl);
  };
  const auto res = test::gradcheck(loss, {test::target("cond", cond, dcond)});
  EXPECT_TRUE(res.ok) << res.worst;
}

TEST(RealNvp, LogProbIsNormalisedIn2D) {
  // Integrate p(z | c) over a grid: a density must sum to ~1 whatever the parameters.
  Rng rng(19);
  RealNvpT<double> flow("prior", tiny(2, 1), rng);
  models::ParamList<double> params;
  flow.collect(params);
  perturb(params, 20);
  const int n = 160;
  const double lo = -12, hi = 12, h = (hi - lo) / n;
  models::MatD z(n * n, 2), cond = models::MatD::Constant(n * n, 1, 0.7);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) z.row(i * n + j) << lo + (i + 0.5) * h, lo + (j + 0.5) * h;
  const double mass = flow.log_prob(z, cond).array().exp().sum() * h * h;
  EXPECT_NEAR(mass, 1.0, 0.02);
}

TEST(RealNvp, LearnsAConditionalDensityAndSamplesFromIt) {
  // Data: z = [c, -c, 2c] * 1.5 + 0.1 noise, c ~ U(-1, 1). After training, the NLL must drop far
  // below the base density's, and samples at a fixed c must sit near the conditional mean.
  RealNvpConfig cfg = tiny(3, 1);
  cfg.hidden = 32;
  Rng rng(21);
  RealNvp flow("prior", cfg, rng);
  models::ParamList<float> params;
  flow.collect(params);
  auto batch = [&](int n, models::MatF& z, models::MatF& c) {
    z.resize(n, 3);
    c.resize(n, 1);
    for (int i = 0; i < n; ++i) {
      const float ci = static_cast<float>(rng.uniform(-1, 1));
      c(i, 0) = ci;
      z.row(i) << 1.5f * ci, -1.5f * ci, 3.0f * ci;
      for (int d = 0; d < 3; ++d) z(i, d) += 0.1f * static_cast<float>(rng.normal());
    }
  };
  models::MatF z, c;
  batch(256, z, c);
  const float before = -flow.log_prob(z, c).mean();
  models::AdamW opt({.lr = 3e-3, .weight_decay = 0.0, .clip_norm = 5.0});
  for (int step = 0; step < 600; ++step) {
    batch(64, z, c);
    models::zero_grads(params);
    nll_loss<float>(flow, z, c, nullptr);
    opt.step(params, 3e-3);
  }
  batch(256, z, c);
  const float after = -flow.log_prob(z, c).mean();
  // True conditional entropy: 3 * (0.5 ln(2 pi e) + ln 0.1) = -2.65 nats.
  EXPECT_GT(before, 3.0f);
  EXPECT_LT(after, -1.0f);
  const models::MatF at = models::MatF::Constant(500, 1, 0.5f);
  Rng srng(22);
  const models::MatF s = flow.sample(at, srng);
  const Eigen::RowVectorXf mean = s.colwise().mean();
  EXPECT_NEAR(mean(0), 0.75f, 0.1f);
  EXPECT_NEAR(mean(1), -0.75f, 0.1f);
  EXPECT_NEAR(mean(2), 1.5f, 0.1f);
}

// Sampling at temperature T draws the latent from N(0, T^2 I): mapping the samples back through
// the flow gives latents of standard deviation T, from the same noise (T = 1: the plain sample).
TEST(RealNvp, TemperatureScalesTheBaseGaussian) {
  Rng rng(31);
  RealNvpT<double> flow("prior", tiny(), rng);
  models::ParamList<double> params;
  flow.collect(params);
  perturb(params, 32);
  const models::MatD cond = test::random_matrix(4000, 3, 33);
  for (double T : {1.0, 0.5, 0.2}) {
    Rng a(34), b(34);
    const models::MatD z = flow.sample(cond, a, T);
    models::MatD g;
    ColVec<double> ld;
    typename RealNvpT<double>::Cache c;
    flow.forward(z, cond, g, ld, c);
    const double sd = std::sqrt(g.squaredNorm() / static_cast<double>(g.size()));
    EXPECT_NEAR(sd, T, 0.03 * T) << "T " << T;
    if (T == 1.0) EXPECT_EQ(z, flow.sample(cond, b));  // config temperature 1 by default
  }
  Rng r(35);
  EXPECT_THROW(flow.sample(cond, r, 0.0), Error);
  EXPECT_THROW(flow.sample(cond, r, -1.0), Error);
}

TEST(RealNvp, RejectsBadInput) {
  Rng rng(23);
  RealNvp flow("prior", tiny(), rng);
  models::MatF z = models::MatF::Zero(2, 5), c = models::MatF::Zero(2, 3), g;
  ColVec<float> ld;
  typename RealNvp::Cache cache;
  EXPECT_THROW(flow.forward(models::MatF::Zero(2, 4), c, g, ld, cache), Error);
  EXPECT_THROW(flow.forward(z, models::MatF::Zero(3, 3), g, ld, cache), Error);
  z(1, 1) = std::nanf("");
  EXPECT_THROW(flow.forward(z, c, g, ld, cache), Error);
  EXPECT_THROW(flow.inverse(z, c, g), Error);
  EXPECT_THROW(flow.sample(models::MatF::Zero(0, 3), rng), Error);
  RealNvpConfig bad = tiny();
  bad.dim = 1;
  EXPECT_THROW(RealNvp("p", bad, rng), Error);
}

}  // namespace
}  // namespace clasp::prior
