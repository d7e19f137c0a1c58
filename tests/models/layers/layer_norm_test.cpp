#include "models/layers/layer_norm.h"

#include <gtest/gtest.h>

#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

TEST(LayerNorm, NormalisesRows) {
  LayerNormT<double> ln("ln", 8);
  MatD x = test::random_matrix(3, 8, 1, 5.0), y;
  x.array() += 3.0;
  typename LayerNormT<double>::Cache c;
  ln.forward(x, y, c);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(y.row(i).mean(), 0.0, 1e-12);
    EXPECT_NEAR((y.row(i).array().square()).mean(), 1.0, 1e-5);
  }
}

TEST(LayerNorm, GradCheck) {
  LayerNormT<double> ln("ln", 7);
  ln.gamma().value = test::random_matrix(1, 7, 3);
  ln.beta().value = test::random_matrix(1, 7, 4);
  MatD x = test::random_matrix(5, 7, 5, 2.0), r = test::random_matrix(5, 7, 6), y, dx;
  typename LayerNormT<double>::Cache c;
  ln.forward(x, y, c);
  ln.backward(c, r, dx);
  ParamList<double> params;
  ln.collect(params);
  auto loss = [&] {
    MatD out;
    typename LayerNormT<double>::Cache cc;
    ln.forward(x, out, cc);
    return test::weighted_sum(out, r);
  };
  auto targets = test::param_targets(params);
  targets.push_back(test::target("x", x, dx));
  const auto res = test::gradcheck(loss, targets);
  EXPECT_TRUE(res.ok) << res.worst;
}

}  // namespace
}  // namespace clasp::models
