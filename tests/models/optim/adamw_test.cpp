#include "models/optim/adamw.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace clasp::models {
namespace {

TEST(AdamW, MinimisesAQuadratic) {
  Parameter<float> p("p", 1, 3);
  p.value << 5.0f, -3.0f, 1.0f;
  AdamWConfig c;
  c.lr = 0.1;
  c.weight_decay = 0.0;
  c.clip_norm = 0.0;
  AdamW opt(c);
  for (int i = 0; i < 500; ++i) {
    p.grad = 2.0f * (p.value.array() - 1.0f).matrix();  // d/dx (x - 1)^2
    opt.step({&p}, c.lr);
  }
  EXPECT_LT((p.value.array() - 1.0f).abs().maxCoeff(), 1e-2);
  EXPECT_EQ(opt.steps(), 500);
}

TEST(AdamW, FirstStepHasLearningRateSize) {
  // With bias correction the first update is lr * sign(g) (|m/sqrt(v)| = 1).
  Parameter<float> p("p", 1, 2, false);
  p.grad << 3.0f, -0.001f;
  AdamWConfig c;
  c.clip_norm = 0.0;
  AdamW opt(c);
  opt.step({&p}, 0.01);
  EXPECT_NEAR(p.value(0, 0), -0.01f, 1e-5);
  EXPECT_NEAR(p.value(0, 1), 0.01f, 1e-4);
}

TEST(AdamW, DecoupledWeightDecayOnlyWhereAllowed) {
  Parameter<float> w("w", 1, 1, true), b("b", 1, 1, false);
  w.value(0, 0) = b.value(0, 0) = 2.0f;
  AdamWConfig c;
  c.weight_decay = 0.5;
  AdamW opt(c);
  opt.step({&w, &b}, 0.1);  // zero gradients: only decay moves w
  EXPECT_NEAR(w.value(0, 0), 2.0f * (1 - 0.05f), 1e-6);
  EXPECT_EQ(b.value(0, 0), 2.0f);
}

TEST(AdamW, ClipsGlobalNormAndRefusesNonFinite) {
  Parameter<float> a("a", 1, 2), b("b", 1, 1);
  a.grad << 3.0f, 0.0f;
  b.grad << 4.0f;
  EXPECT_NEAR(clip_grad_norm({&a, &b}, 1.0), 5.0, 1e-6);
  EXPECT_NEAR(std::sqrt(a.grad.squaredNorm() + b.grad.squaredNorm()), 1.0, 1e-5);
  b.grad(0, 0) = std::numeric_limits<float>::quiet_NaN();
  AdamW opt;
  const float before = a.value(0, 0);
  EXPECT_THROW(opt.step({&a, &b}, 0.1), Error);
  EXPECT_EQ(a.value(0, 0), before);
}

TEST(LrSchedule, WarmupThenCosineAndLinear) {
  LrSchedule s{1.0, 10, 110, DecayKind::kCosine, 0.1};
  EXPECT_NEAR(s.at(0), 0.1, 1e-12);
  EXPECT_NEAR(s.at(9), 1.0, 1e-12);
  EXPECT_NEAR(s.at(10), 1.0, 1e-12);
  EXPECT_NEAR(s.at(60), 0.55, 1e-12);
  EXPECT_NEAR(s.at(110), 0.1, 1e-12);
  s.kind = DecayKind::kLinear;
  EXPECT_NEAR(s.at(60), 0.55, 1e-12);
  EXPECT_NEAR(s.at(35), 0.775, 1e-12);
  EXPECT_THROW(parse_decay("step"), Error);
}

}  // namespace
}  // namespace clasp::models
