#include "models/layers/linear.h"

#include <gtest/gtest.h>

#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

TEST(Linear, MatchesReferenceProduct) {
  Rng rng(1);
  LinearT<double> fc("fc", 3, 2, rng);
  fc.bias().value << 0.5, -1.0;
  MatD x = test::random_matrix(4, 3, 2), y;
  typename LinearT<double>::Cache c;
  fc.forward(x, y, c);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 2; ++j) {
      double ref = fc.bias().value(0, j);
      for (int k = 0; k < 3; ++k) ref += x(i, k) * fc.weight().value(k, j);
      EXPECT_NEAR(y(i, j), ref, 1e-12);
    }
}

TEST(Linear, GradCheck) {
  Rng rng(3);
  LinearT<double> fc("fc", 5, 4, rng);
  MatD x = test::random_matrix(6, 5, 4), r = test::random_matrix(6, 4, 5), y, dx;
  typename LinearT<double>::Cache c;
  ParamList<double> params;
  fc.collect(params);
  fc.forward(x, y, c);
  fc.backward(c, r, dx);
  auto loss = [&] {
    MatD out;
    fc.apply(x, out);
    return test::weighted_sum(out, r);
  };
  auto targets = test::param_targets(params);
  targets.push_back(test::target("x", x, dx));
  const auto res = test::gradcheck(loss, targets);
  EXPECT_TRUE(res.ok) << res.worst;
}

TEST(Linear, BackwardAccumulates) {
  Rng rng(3);
  LinearT<double> fc("fc", 2, 2, rng);
  MatD x = test::random_matrix(3, 2, 1), r = test::random_matrix(3, 2, 2), y, dx;
  typename LinearT<double>::Cache c;
  fc.forward(x, y, c);
  fc.backward(c, r, dx);
  const MatD once = fc.weight().grad;
  fc.backward(c, r, dx);
  EXPECT_LT((fc.weight().grad - 2 * once).norm(), 1e-12);
  EXPECT_GT(once.norm(), 0.0);
}

TEST(Linear, RejectsBadShape) {
  Rng rng(1);
  EXPECT_THROW(LinearT<float>("fc", 0, 3, rng), Error);
}

}  // namespace
}  // namespace clasp::models
