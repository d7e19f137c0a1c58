// nets/behaviour_encoder: gradient check of the behaviour encoder, input included; padded steps get
// no gradient.
#include "models/nets/behaviour_encoder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tests/models/nets/tiny_net.h"
#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

using test_nets::tiny_batch;
using test_nets::tiny_config;

TEST(Nets, BehaviourEncoderGradCheckIncludingInput) {
  Rng rng(2);
  const ClaspNetConfig c = tiny_config(true, 0.0);
  BehaviourEncoderT<double> enc("behaviour", c.behaviour, rng);
  auto batch = tiny_batch();
  const MatD rm = test::random_matrix(3, 4, 5), rs = test::random_matrix(3, 4, 6);
  GaussianOut<double> out;
  typename BehaviourEncoderT<double>::Cache cache;
  enc.forward(batch.steps, batch.layout, out, cache, nullptr);
  MatD dx;
  enc.backward(cache, rm, rs, dx);
  // Padded steps must get no gradient: they are invisible to the CLS token.
  EXPECT_EQ(dx.row(3).norm(), 0.0);  // sequence 0 has 3 real steps of 4
  ParamList<double> params;
  enc.collect(params);
  auto loss = [&] {
    GaussianOut<double> o;
    typename BehaviourEncoderT<double>::Cache cc;
    enc.forward(batch.steps, batch.layout, o, cc, nullptr);
    return test::weighted_sum(o.mu, rm) + test::weighted_sum(o.sigma, rs);
  };
  test::GradCheckOptions opt;
  opt.max_coords = 12;
  auto targets = test::param_targets(params);
  targets.push_back(test::target("steps", batch.steps, dx));
  const auto res = test::gradcheck(loss, targets, opt);
  EXPECT_TRUE(res.ok) << res.worst;
}

}  // namespace
}  // namespace clasp::models
