#include "models/layers/dropout.h"

#include <gtest/gtest.h>

#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

TEST(Dropout, IdentityAtInference) {
  MatD x = test::random_matrix(3, 4, 1), y;
  DropoutCache<double> c;
  dropout_forward(0.5, x, y, c, nullptr);
  EXPECT_EQ(y, x);
  EXPECT_THROW(dropout_forward(1.0, x, y, c, nullptr), Error);
}

TEST(Dropout, KeepsExpectation) {
  MatD x = MatD::Ones(200, 200), y;
  DropoutCache<double> c;
  Rng rng(5);
  dropout_forward(0.3, x, y, c, &rng);
  EXPECT_NEAR(y.mean(), 1.0, 0.02);
  const double zeros = (y.array() == 0.0).cast<double>().mean();
  EXPECT_NEAR(zeros, 0.3, 0.02);
}

TEST(Dropout, GradCheckWithFixedMask) {
  MatD x = test::random_matrix(5, 6, 2), r = test::random_matrix(5, 6, 3), y, dx;
  DropoutCache<double> c;
  Rng rng(7);
  dropout_forward(0.4, x, y, c, &rng);
  dropout_backward(c, r, dx);
  auto loss = [&] {
    Rng same(7);  // reseeded: every probe sees the same mask
    MatD out;
    DropoutCache<double> cc;
    dropout_forward(0.4, x, out, cc, &same);
    return test::weighted_sum(out, r);
  };
  const auto res = test::gradcheck(loss, {test::target("x", x, dx)});
  EXPECT_TRUE(res.ok) << res.worst;
}

}  // namespace
}  // namespace clasp::models
