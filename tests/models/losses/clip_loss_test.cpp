#include "models/losses/clip_loss.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

void check_gradients(int extra_rows) {
  MatD za = test::random_matrix(5 + extra_rows, 4, 1), zb = test::random_matrix(5, 4, 2), dza, dzb;
  MatD log_scale(1, 1);
  log_scale << 0.7;
  ClipLossCache<double> c;
  clip_loss_forward(za, zb, log_scale(0, 0), c);
  MatD dls(1, 1);
  clip_loss_backward(c, dza, dzb, dls(0, 0));
  auto loss = [&] {
    ClipLossCache<double> cc;
    return clip_loss_forward(za, zb, log_scale(0, 0), cc);
  };
  const auto res = test::gradcheck(
      loss, {test::target("za", za, dza), test::target("zb", zb, dzb),
             test::target("log_scale", log_scale, dls)});
  EXPECT_TRUE(res.ok) << res.worst;
}

TEST(ClipLoss, GradCheckIncludingTemperature) { check_gradients(0); }
// Extra rows of za: negatives of every zb row (the column direction) that pair with nothing.
TEST(ClipLoss, GradCheckWithExtraNegatives) { check_gradients(3); }

TEST(ClipLoss, ExtraNegativesEnterOnlyTheColumnDirection) {
  const MatD za = test::random_matrix(4, 3, 7), zb = test::random_matrix(4, 3, 8);
  const MatD extra = test::random_matrix(2, 3, 9);
  MatD zx(6, 3);
  zx << za, extra;
  ClipLossCache<double> c0, c1;
  const double base = clip_loss_forward(za, zb, 0.5, c0);
  const double with = clip_loss_forward(zx, zb, 0.5, c1);
  // The row direction (za -> zb) is unchanged; each column's softmax gains two terms.
  EXPECT_TRUE(c1.p_rows.isApprox(c0.p_rows, 1e-12));
  double cols = 0;
  for (int j = 0; j < 4; ++j) {
    double sum = 0;
    for (int i = 0; i < 6; ++i) sum += std::exp(c1.logits(i, j));
    cols += -(c1.logits(j, j) - std::log(sum));
  }
  double rows = 0;
  for (int i = 0; i < 4; ++i) rows += -std::log(c0.p_rows(i, i));
  EXPECT_NEAR(with, 0.5 * (rows + cols) / 4, 1e-12);
  EXPECT_GT(with, base);
}

TEST(ClipLoss, KnownValues) {
  // Orthogonal, perfectly matched pairs with a big scale: loss -> 0. Zero scale: log N.
  MatD z = MatD::Identity(4, 4);
  ClipLossCache<double> c;
  EXPECT_LT(clip_loss_forward(z, z, std::log(100.0), c), 1e-30);
  EXPECT_NEAR(clip_loss_forward(z, z, -1e9, c), std::log(4.0), 1e-9);
  // Symmetric: swapping sides gives the same loss.
  MatD a = test::random_matrix(6, 3, 5), b = test::random_matrix(6, 3, 6);
  EXPECT_NEAR(clip_loss_forward(a, b, 0.3, c), clip_loss_forward(b, a, 0.3, c), 1e-12);
  // Fewer rows on the first side than pairs, or another width: an Error.
  EXPECT_THROW(clip_loss_forward(MatD(test::random_matrix(5, 3, 1)), a, 0.0, c), Error);
  EXPECT_THROW(clip_loss_forward(a, MatD(test::random_matrix(6, 4, 1)), 0.0, c), Error);
}

}  // namespace
}  // namespace clasp::models
