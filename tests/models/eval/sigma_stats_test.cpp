// Sigma statistics on hand-built embeddings whose answers are known in closed form.
#include "models/eval/sigma_stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

namespace clasp::models {
namespace {

// Four items with orthonormal means in D = 4; text item i has sigma s_i on every dimension,
// behaviours have sigma 0. Text 3 is paired with behaviour 3 but its mean points at behaviour 2,
// so it is the one text query wrong at rank 1.
SplitEmbeddings four_items() {
  SplitEmbeddings e;
  const float s[4] = {0.01f, 0.02f, 0.03f, 0.2f};
  for (int i = 0; i < 4; ++i) {
    std::vector<float> t(4, 0.0f), b(4, 0.0f);
    t[i == 3 ? 2 : i] = 1.0f;
    b[i] = 1.0f;
    e.text.push_back({t, std::vector<float>(4, s[i])});
    e.behaviour.push_back({b, std::vector<float>(4, 0.0f)});
  }
  return e;
}

TEST(SigmaStats, ClosedFormFiguresOnHandBuiltEmbeddings) {
  const SigmaStats st = sigma_stats(four_items(), 0.5, 4000, 1);
  EXPECT_EQ(st.items, 4);
  EXPECT_NEAR(st.text.sigma_mean, (0.01 + 0.02 + 0.03 + 0.2) / 4, 1e-6);
  EXPECT_NEAR(st.text.noise_norm_min, 0.01 * 2, 1e-6);  // ||sigma|| = s * sqrt(4)
  EXPECT_NEAR(st.text.noise_norm_max, 0.2 * 2, 1e-6);
  EXPECT_EQ(st.text.hits, 3);
  EXPECT_EQ(st.text.misses, 1);
  EXPECT_NEAR(st.text.noise_norm_miss, 0.4, 1e-6);  // the uncertain text is the miss
  EXPECT_NEAR(st.text.noise_norm_hit, (0.02 + 0.04 + 0.06) / 3, 1e-6);
  EXPECT_EQ(st.behaviour.noise_norm_max, 0.0);
  // No text points at e_3, so behaviour 3 is the one wrong behaviour query.
  EXPECT_EQ(st.behaviour.misses, 1);
  // sampled - mean logit for pair (i, j) = s_i eps . mu_b_j ~ N(0, s_i^2): its RMS over the 16
  // pairs is sqrt(mean s_i^2), over the temperature.
  const double rms = std::sqrt((1e-4 + 4e-4 + 9e-4 + 4e-2) / 4) / 0.5;
  EXPECT_NEAR(st.logit_noise_std, rms, 0.05 * rms);
  // Margins (means): 2 for the three right texts (1 vs 0, over 0.5), 0 - 2 for text 3.
  EXPECT_NEAR(st.margin_median, 2.0, 1e-6);
  EXPECT_TRUE(st.to_json().contains("logit_noise_std"));
}

TEST(SigmaStats, RefusesBadInput) {
  EXPECT_THROW(sigma_stats(four_items(), 0.0, 1, 1), Error);
  EXPECT_THROW(sigma_stats(four_items(), 0.5, 0, 1), Error);
  SplitEmbeddings one = four_items();
  one.behaviour.pop_back();
  EXPECT_THROW(sigma_stats(one, 0.5, 1, 1), Error);
  SplitEmbeddings wide = four_items();
  wide.behaviour[0].mean.push_back(0.0f);
  EXPECT_THROW(sigma_stats(wide, 0.5, 1, 1), Error);
}

}  // namespace
}  // namespace clasp::models
