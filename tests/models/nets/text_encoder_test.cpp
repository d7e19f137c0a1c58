// nets/text_encoder: gradient check of the text encoder (mean and sigma paths) on a tiny configuration.
#include "models/nets/text_encoder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tests/models/nets/tiny_net.h"
#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

using test_nets::tiny_batch;
using test_nets::tiny_config;

TEST(Nets, TextEncoderGradCheck) {
  Rng rng(1);
  const ClaspNetConfig c = tiny_config(true, 0.0);
  TextEncoderT<double> enc("text", c.text, rng);
  const auto batch = tiny_batch();
  const MatD rm = test::random_matrix(3, 4, 5), rs = test::random_matrix(3, 4, 6);
  GaussianOut<double> out;
  typename TextEncoderT<double>::Cache cache;
  enc.forward(batch.tokens, out, cache, nullptr);
  enc.backward(cache, rm, rs);
  ParamList<double> params;
  enc.collect(params);
  auto loss = [&] {
    GaussianOut<double> o;
    typename TextEncoderT<double>::Cache cc;
    enc.forward(batch.tokens, o, cc, nullptr);
    return test::weighted_sum(o.mu, rm) + test::weighted_sum(o.sigma, rs);
  };
  test::GradCheckOptions opt;
  opt.max_coords = 12;
  const auto res = test::gradcheck(loss, test::param_targets(params), opt);
  EXPECT_TRUE(res.ok) << res.worst;
  EXPECT_GT(res.checked, 100u);
}

}  // namespace
}  // namespace clasp::models
