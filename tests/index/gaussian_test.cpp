// index/gaussian: score names, input checks, and the double-precision reference scores against
// values worked out by hand.
#include "index/gaussian.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "common/error.h"

namespace clasp::index {
namespace {

TEST(Gaussian, ScoreNamesRoundTripAndUnknownNamesAreRefused) {
  for (Score s : {Score::kInnerProduct, Score::kCosine, Score::kExpectedSqDist, Score::kWasserstein2,
                  Score::kMatchProb})
    EXPECT_EQ(parse_score(score_name(s)), s);
  EXPECT_STREQ(score_name(Score::kExpectedSqDist), "csd");
  try {
    parse_score("l2");
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(std::string(e.what()).find("unknown score 'l2'"), std::string::npos);
  }
  EXPECT_THROW(parse_score("IP"), Error);
  EXPECT_THROW(parse_score(""), Error);
}

TEST(Gaussian, ReferenceScoresMatchHandComputedValues) {
  // q = N([1, 2], diag([0.5, 1])^2), x = N([3, -1], diag([0.1, 0.2])^2)
  const std::vector<float> qm{1, 2}, qs{0.5f, 1.0f}, xm{3, -1}, xs{0.1f, 0.2f};
  const GaussianView q{qm, qs}, x{xm, xs};
  EXPECT_DOUBLE_EQ(score_reference(Score::kInnerProduct, q, x, 0), 1.0);  // 3 - 2
  EXPECT_NEAR(score_reference(Score::kCosine, q, x, 0), 1.0 / std::sqrt(5.0 * 10.0), 1e-12);
  // |mu_q - mu_x|^2 = 4 + 9 = 13; sum s_q^2 = 1.25; sum s_x^2 = 0.05
  EXPECT_NEAR(score_reference(Score::kExpectedSqDist, q, x, 0), -(13.0 + 1.25 + 0.05), 1e-6);
  // |s_q - s_x|^2 = 0.16 + 0.64
  EXPECT_NEAR(score_reference(Score::kWasserstein2, q, x, 0), -(13.0 + 0.8), 1e-6);
  // Mean-only views: sigma counts as zero.
  const GaussianView qp{qm, {}}, xp{xm, {}};
  EXPECT_NEAR(score_reference(Score::kExpectedSqDist, qp, xp, 0), -13.0, 1e-12);
  EXPECT_NEAR(score_reference(Score::kWasserstein2, qp, xp, 0), -13.0, 1e-12);
  // Cosine against a zero mean is defined as 0, not NaN.
  const std::vector<float> zero{0, 0};
  EXPECT_EQ(score_reference(Score::kCosine, q, GaussianView{zero, {}}, 0), 0.0);
  const std::vector<float> three{1, 2, 3};
  EXPECT_THROW(score_reference(Score::kInnerProduct, q, GaussianView{three, {}}, 0), Error);
}

TEST(Gaussian, MatchProbOfPointsIsTheSigmoidOfTheirDistance) {
  // With zero sigma every sample is the mean: the probability is sigmoid(shift - scale * d).
  const std::vector<float> a{0, 0, 0}, b{3, 4, 0};  // distance 5
  MatchProbParams mc;
  mc.samples = 4;
  mc.scale = 0.5f;
  mc.shift = 1.0f;
  const double want = 1.0 / (1.0 + std::exp(-(1.0 - 0.5 * 5.0)));
  EXPECT_NEAR(score_reference(Score::kMatchProb, {a, {}}, {b, {}}, 3, mc), want, 1e-7);
  EXPECT_NEAR(score_reference(Score::kMatchProb, {a, {}}, {a, {}}, 3, mc), 1.0 / (1.0 + std::exp(-1.0)), 1e-7);
}

TEST(Gaussian, SamplesAreReproduciblePerStreamAndFollowSigma) {
  const std::vector<float> m{1, -2}, s{0.0f, 2.0f};
  MatchProbParams mc;
  mc.samples = 64;
  const auto z1 = draw_samples({m, s}, 7, mc), z2 = draw_samples({m, s}, 7, mc), z3 = draw_samples({m, s}, 8, mc);
  ASSERT_EQ(z1.size(), 128u);
  EXPECT_EQ(z1, z2);
  EXPECT_NE(z1, z3);
  double mean1 = 0, var1 = 0;
  for (int j = 0; j < 64; ++j) {
    EXPECT_EQ(z1[j * 2], 1.0f);  // zero sigma: exactly the mean
    mean1 += z1[j * 2 + 1] / 64.0;
  }
  for (int j = 0; j < 64; ++j) var1 += (z1[j * 2 + 1] - mean1) * (z1[j * 2 + 1] - mean1) / 63.0;
  EXPECT_NEAR(mean1, -2.0, 1.0);           // 4 standard errors of 0.25
  EXPECT_NEAR(std::sqrt(var1), 2.0, 0.8);  // loose: 64 samples
  mc.seed = 1;
  EXPECT_NE(draw_samples({m, s}, 7, mc), z1);
}

TEST(Gaussian, CheckGaussianRefusesBadShapesAndValues) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const std::vector<float> m{1, 2, 3}, s{0.1f, 0.0f, 0.3f};
  EXPECT_NO_THROW(check_gaussian({m, s}, 3, false, "q"));
  EXPECT_NO_THROW(check_gaussian({m, {}}, 3, true, "q"));
  EXPECT_THROW(check_gaussian({m, {}}, 3, false, "q"), Error);  // sigma required
  EXPECT_THROW(check_gaussian({m, s}, 4, false, "q"), Error);   // wrong dimension
  const std::vector<float> two{0.1f, 0.2f};
  EXPECT_THROW(check_gaussian({m, two}, 3, true, "q"), Error);
  for (float bad : {nan, inf}) {
    std::vector<float> mb = m;
    mb[1] = bad;
    EXPECT_THROW(check_gaussian({mb, s}, 3, false, "q"), Error);
  }
  for (float bad : {nan, inf, -0.01f}) {
    std::vector<float> sb = s;
    sb[2] = bad;
    try {
      check_gaussian({m, sb}, 3, false, "item 9");
      ADD_FAILURE() << "accepted sigma " << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
      EXPECT_EQ(std::string(e.what()).rfind("item 9: sigma[2] must be finite and >= 0", 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace clasp::index
