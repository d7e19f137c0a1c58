#include "models/losses/bce.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

TEST(Bce, ValueMatchesDefinitionAndGradCheck) {
  MatD x = test::random_matrix(5, 2, 1) * 3.0, y(5, 2), d;
  y << 0, 1, 1, 0, 0.3, 1, 0, 0, 1, 0.5;
  double want = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double p = 1 / (1 + std::exp(-x.data()[i]));
    want -= y.data()[i] * std::log(p) + (1 - y.data()[i]) * std::log(1 - p);
  }
  EXPECT_NEAR(bce_with_logits_loss(x, y, &d), want / 10, 1e-12);
  auto loss = [&] { return bce_with_logits_loss<double>(x, y, nullptr); };
  const auto res = test::gradcheck(loss, {test::target("logits", x, d)});
  EXPECT_TRUE(res.ok) << res.worst;
}

TEST(Bce, StableForLargeLogits) {
  MatD x(1, 2), y(1, 2), d;
  x << 800, -800;
  y << 1, 0;
  EXPECT_NEAR(bce_with_logits_loss(x, y, &d), 0.0, 1e-12);  // confident and right
  y << 0, 1;
  EXPECT_NEAR(bce_with_logits_loss(x, y, &d), 800.0, 1e-9);  // confident and wrong: finite
  EXPECT_TRUE(d.allFinite());
  EXPECT_NEAR(sigmoid<double>(x)(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(sigmoid<double>(x)(0, 1), 0.0, 1e-12);
}

TEST(Bce, RejectsBadInput) {
  MatD x = MatD::Zero(2, 1), y = MatD::Zero(2, 1);
  EXPECT_THROW(bce_with_logits_loss<double>(x, MatD::Zero(3, 1), nullptr), Error);
  y(0, 0) = 1.5;
  EXPECT_THROW(bce_with_logits_loss<double>(x, y, nullptr), Error);
  y(0, 0) = std::nan("");
  EXPECT_THROW(bce_with_logits_loss<double>(x, y, nullptr), Error);
  EXPECT_THROW(bce_with_logits_loss<double>(MatD(0, 1), MatD(0, 1), nullptr), Error);
}

}  // namespace
}  // namespace clasp::models
