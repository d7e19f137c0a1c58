#include "models/losses/clip_loss.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

TEST(ClipLoss, GradCheckIncludingTemperature) {
  MatD za = test::random_matrix(5, 4, 1), zb = test::random_matrix(5, 4, 2), dza, dzb;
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

TEST(ClipLoss, KnownValues) {
  // Orthogonal, perfectly matched pairs with a big scale: loss -> 0. Zero scale: log N.
  MatD z = MatD::Identity(4, 4);
  ClipLossCache<double> c;
  EXPECT_LT(clip_loss_forward(z, z, std::log(100.0), c), 1e-30);
  EXPECT_NEAR(clip_loss_forward(z, z, -1e9, c), std::log(4.0), 1e-9);
  // Symmetric: swapping sides gives the same loss.
  MatD a = test::random_matrix(6, 3, 5), b = test::random_matrix(6, 3, 6);
  EXPECT_NEAR(clip_loss_forward(a, b, 0.3, c), clip_loss_forward(b, a, 0.3, c), 1e-12);
  EXPECT_THROW(clip_loss_forward(a, MatD(test::random_matrix(5, 3, 1)), 0.0, c), Error);
}

}  // namespace
}  // namespace clasp::models
