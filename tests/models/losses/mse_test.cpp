#include "models/losses/mse.h"

#include <gtest/gtest.h>

#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

TEST(Mse, ValueAndGradCheck) {
  MatD a = test::random_matrix(4, 3, 1), b = test::random_matrix(4, 3, 2), d;
  const double v = mse_loss(a, b, &d);
  EXPECT_NEAR(v, (a - b).squaredNorm() / 12.0, 1e-12);
  auto loss = [&] { return mse_loss<double>(a, b, nullptr); };
  const auto res = test::gradcheck(loss, {test::target("pred", a, d)});
  EXPECT_TRUE(res.ok) << res.worst;
  EXPECT_THROW(mse_loss<double>(a, MatD(2, 3), nullptr), Error);
}

}  // namespace
}  // namespace clasp::models
