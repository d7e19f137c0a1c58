#include "models/losses/gaussian.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

// Full chain used by the encoders: raw head -> (mu, sigma) -> z -> sum(z .* r) + w * KL.
void check_chain(SigmaKind kind) {
  MatD mu = test::random_matrix(4, 3, 1), raw = test::random_matrix(4, 3, 2);
  const MatD eps = test::random_matrix(4, 3, 3), r = test::random_matrix(4, 3, 4);
  const double w = 0.3;
  auto loss = [&] {
    MatD sigma, z;
    sigma_forward(kind, raw, sigma);
    reparam_forward(mu, sigma, eps, z);
    return test::weighted_sum(z, r) + w * kl_standard_normal<double>(mu, sigma, 0.0, nullptr,
                                                                     nullptr);
  };
  MatD sigma, z;
  sigma_forward(kind, raw, sigma);
  reparam_forward(mu, sigma, eps, z);
  MatD dmu = MatD::Zero(4, 3), dsigma = MatD::Zero(4, 3), draw;
  reparam_backward(eps, r, dmu, dsigma);
  kl_standard_normal(mu, sigma, w, &dmu, &dsigma);
  sigma_backward(kind, raw, sigma, dsigma, draw);
  const auto res =
      test::gradcheck(loss, {test::target("mu", mu, dmu), test::target("raw", raw, draw)});
  EXPECT_TRUE(res.ok) << res.worst;
}

TEST(Gaussian, SoftplusChainGradCheck) { check_chain(SigmaKind::kSoftplus); }
TEST(Gaussian, ExpChainGradCheck) { check_chain(SigmaKind::kExp); }

TEST(Gaussian, SamplesHaveTheRightMoments) {
  Rng rng(1);
  const MatD eps = standard_normal<double>(20000, 2, rng);
  MatD mu(20000, 2), sigma(20000, 2), z;
  mu.col(0).setConstant(1.0);
  mu.col(1).setConstant(-2.0);
  sigma.col(0).setConstant(0.5);
  sigma.col(1).setConstant(2.0);
  reparam_forward(mu, sigma, eps, z);
  EXPECT_NEAR(z.col(0).mean(), 1.0, 0.02);
  EXPECT_NEAR(z.col(1).mean(), -2.0, 0.06);
  const double sd1 = std::sqrt((z.col(1).array() + 2.0).square().mean());
  EXPECT_NEAR(sd1, 2.0, 0.05);
}

TEST(Gaussian, KlIsZeroAtStandardNormal) {
  MatD mu = MatD::Zero(3, 4), sigma = MatD::Ones(3, 4);
  EXPECT_NEAR(kl_standard_normal<double>(mu, sigma, 0.0, nullptr, nullptr), 0.0, 1e-12);
  sigma.setConstant(2.0);
  EXPECT_NEAR(kl_standard_normal<double>(mu, sigma, 0.0, nullptr, nullptr),
              4 * 0.5 * (4.0 - 1.0 - 2.0 * std::log(2.0)), 1e-12);
}

}  // namespace
}  // namespace clasp::models
