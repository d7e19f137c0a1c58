// nets/mlp: Linear -> act -> ... -> Linear by gradient check, the stop-gradient variant of backward,
// and its shape contract.
#include "models/nets/mlp.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

TEST(Mlp, GradCheckEveryActivationIncludingInput) {
  for (Activation act : {Activation::kGelu, Activation::kRelu, Activation::kTanh}) {
    Rng rng(4);
    MlpT<double> mlp("mlp", {5, 7, 6, 3}, act, rng);
    MatD x = test::random_matrix(4, 5, 1), r = test::random_matrix(4, 3, 2), y, dx;
    typename MlpT<double>::Cache c;
    mlp.forward(x, y, c);
    ASSERT_EQ(y.rows(), 4);
    ASSERT_EQ(y.cols(), 3);
    ParamList<double> params;
    mlp.collect(params);
    EXPECT_EQ(params.size(), 6u);  // weight and bias of three layers
    zero_grads(params);
    mlp.backward(c, r, dx);
    auto loss = [&] {
      MatD out;
      typename MlpT<double>::Cache cc;
      mlp.forward(x, out, cc);
      return test::weighted_sum(out, r);
    };
    auto targets = test::param_targets(params);
    targets.push_back(test::target("x", x, dx));
    const auto res = test::gradcheck(loss, targets);
    EXPECT_TRUE(res.ok) << res.worst;
  }
}

TEST(Mlp, IdentityActivationIsOneAffineMap) {
  // With no nonlinearity the network is affine: f(a) + f(b) - f(0) == f(a + b) for every row.
  Rng rng(5);
  MlpT<double> mlp("lin", {3, 4, 2}, Activation::kIdentity, rng);
  const MatD a = test::random_matrix(2, 3, 7), b = test::random_matrix(2, 3, 8), z = MatD::Zero(2, 3);
  MatD fa, fb, fz, fab;
  typename MlpT<double>::Cache c;
  mlp.forward(a, fa, c);
  mlp.forward(b, fb, c);
  mlp.forward(z, fz, c);
  mlp.forward(a + b, fab, c);
  EXPECT_LT((fa + fb - fz - fab).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Mlp, StopGradientBelowTheLastLayer) {
  // backward(dy, dy_below): the last layer learns from dy, the layers below and dx from dy_below.
  Rng rng(6);
  MlpT<double> mlp("mlp", {4, 6, 2}, Activation::kGelu, rng);
  const MatD x = test::random_matrix(3, 4, 1);
  MatD dy = test::random_matrix(3, 2, 2), below = dy, y, dx_split, dx_below;
  below.col(1).setZero();
  typename MlpT<double>::Cache c;
  mlp.forward(x, y, c);
  ParamList<double> params;
  mlp.collect(params);
  zero_grads(params);
  mlp.backward(c, dy, below, dx_split);
  std::vector<MatD> split;
  for (const auto* p : params) split.push_back(p->grad);
  zero_grads(params);
  mlp.backward(c, below, dx_below);
  EXPECT_LT((dx_split - dx_below).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((split[0] - params[0]->grad).cwiseAbs().maxCoeff(), 1e-14);  // first layer: dy_below only
  zero_grads(params);
  mlp.backward(c, dy, dx_below);
  EXPECT_LT((split[2] - params[2]->grad).cwiseAbs().maxCoeff(), 1e-14);  // last layer: the full dy
}

TEST(Mlp, RefusesBadShapes) {
  Rng rng(7);
  EXPECT_THROW(MlpT<double>("one", {3}, Activation::kGelu, rng), Error);
  MlpT<double> mlp("mlp", {3, 2}, Activation::kGelu, rng);
  MatD y, dx;
  typename MlpT<double>::Cache c;
  mlp.forward(test::random_matrix(2, 3, 1), y, c);
  EXPECT_THROW(mlp.backward(c, MatD::Zero(2, 2), MatD::Zero(2, 3), dx), Error);
}

}  // namespace
}  // namespace clasp::models
