#include "models/layers/activations.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

void check_activation(Activation a, bool kink) {
  MatD x = test::random_matrix(6, 5, 11, 2.0), r = test::random_matrix(6, 5, 12), y, dx;
  activation_forward(a, x, y);
  activation_backward(a, x, r, dx);
  auto loss = [&] {
    MatD out;
    activation_forward(a, x, out);
    return test::weighted_sum(out, r);
  };
  test::GradCheckOptions o;
  if (kink) {
    const MatD x0 = x;
    o.skip = [x0](const std::string&, size_t i) { return std::abs(x0.data()[i]) < 1e-3; };
  }
  const auto res = test::gradcheck(loss, {test::target("x", x, dx)}, o);
  EXPECT_TRUE(res.ok) << res.worst;
}

TEST(Activations, GeluGradCheck) { check_activation(Activation::kGelu, false); }
TEST(Activations, ReluGradCheck) { check_activation(Activation::kRelu, true); }
TEST(Activations, TanhGradCheck) { check_activation(Activation::kTanh, false); }

TEST(Activations, KnownValues) {
  MatD x(1, 3), y;
  x << -1.0, 0.0, 2.0;
  activation_forward(Activation::kRelu, x, y);
  EXPECT_EQ(y(0, 0), 0.0);
  EXPECT_EQ(y(0, 2), 2.0);
  activation_forward(Activation::kGelu, x, y);
  EXPECT_NEAR(y(0, 2), 1.9545977, 1e-6);  // tanh-approximate GELU(2)
  EXPECT_NEAR(y(0, 1), 0.0, 1e-15);
  softplus_forward(x, y);
  EXPECT_NEAR(y(0, 1), std::log(2.0), 1e-12);
  MatD big(1, 1);
  big << 1000.0;
  softplus_forward(big, y);
  EXPECT_NEAR(y(0, 0), 1000.0, 1e-9);  // no overflow
  EXPECT_THROW(parse_activation("swish"), Error);
}

TEST(Activations, SoftplusGradCheck) {
  MatD x = test::random_matrix(4, 4, 3, 3.0), r = test::random_matrix(4, 4, 4), y, dx;
  softplus_forward(x, y);
  softplus_backward(x, r, dx);
  auto loss = [&] {
    MatD out;
    softplus_forward(x, out);
    return test::weighted_sum(out, r);
  };
  const auto res = test::gradcheck(loss, {test::target("x", x, dx)});
  EXPECT_TRUE(res.ok) << res.worst;
}

}  // namespace
}  // namespace clasp::models
