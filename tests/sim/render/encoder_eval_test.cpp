// sim/render/encoder_eval: the scoring of the frame encoder against the truth (what the accuracy
// figures of docs/rendering.md are made of): yaw modulo symmetry, reproducible layouts, and
// scores that drop, with named failures, when the frames do not show the states.
#include "sim/render/encoder_eval.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "common/error.h"

namespace clasp::sim::render {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(EncoderEval, YawErrorIsModuloTheSymmetryPeriod) {
  EXPECT_NEAR(yaw_error(0.1, 0.3, 1), 0.2, 1e-12);
  EXPECT_NEAR(yaw_error(0.1, 2 * kPi - 0.1, 1), 0.2, 1e-12);  // wraps around
  EXPECT_NEAR(yaw_error(0.0, kPi / 2, 4), 0.0, 1e-12);        // a cube turned a quarter is the same
  EXPECT_NEAR(yaw_error(0.0, kPi / 4, 4), kPi / 4, 1e-12);    // the largest error for order 4
  EXPECT_NEAR(yaw_error(0.05, 2 * kPi / 5 - 0.05, 5), 0.1, 1e-12);
  EXPECT_NEAR(yaw_error(3.0, 3.0, 5), 0.0, 1e-12);
}

TEST(EncoderEval, HeldOutLayoutsAreReproduciblePerSeed) {
  const auto a = held_out_layouts(7, 3, {}), b = held_out_layouts(7, 3, {}), c = held_out_layouts(8, 3, {});
  ASSERT_EQ(a.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(state_hash(a[i]), state_hash(b[i]));
    EXPECT_NE(state_hash(a[i]), state_hash(c[i]));
  }
  EXPECT_NE(state_hash(a[0]), state_hash(a[1]));
  // The first layouts of a longer run are the same: layout i depends on (seed, i) only.
  EXPECT_EQ(state_hash(held_out_layouts(7, 5, {})[2]), state_hash(a[2]));
  EXPECT_TRUE(held_out_layouts(7, 0, {}).empty());
  EXPECT_THROW(held_out_layouts(7, -1, {}), Error);
}

TEST(EncoderEval, TrueFramesScoreWellAndOtherFramesScoreBadly) {
  const RenderConfig config;
  const auto states = held_out_layouts(11, 4, {});
  const EncoderAccuracy good = evaluate_encoder(config, states);
  EXPECT_EQ(good.frames, 4);
  EXPECT_EQ(good.blocks_visible + good.blocks_invisible, 4 * kNumBlocks);
  EXPECT_EQ(good.visibility_accuracy, 1.0);
  EXPECT_GE(good.identity_accuracy, 0.9);
  EXPECT_LT(good.position_mean_mm, 5.0);
  EXPECT_LE(good.position_mean_mm, good.position_max_mm);
  EXPECT_LT(good.state_vector_mae, 0.05);

  // Frames of other layouts: blocks are not where the truth says.
  Renderer renderer(config);
  const auto others = held_out_layouts(12, 4, {});
  const EncoderAccuracy bad =
      score_encoder(config, states, [&](size_t i, cv::Mat& frame) { renderer.render(others[i], frame); });
  EXPECT_EQ(bad.frames, 4);
  EXPECT_LT(bad.identity_accuracy, 0.5);
  EXPECT_GT(bad.state_vector_mae, good.state_vector_mae * 2);
  ASSERT_FALSE(bad.failures.empty());
  EXPECT_EQ(bad.failures[0].rfind("frame 0 block ", 0), 0u) << bad.failures[0];
  EXPECT_LE(bad.failures.size(), 30u);
}

TEST(EncoderEval, NoStatesGiveZerosAndJsonCarriesEveryField) {
  const EncoderAccuracy none = evaluate_encoder({}, {});
  EXPECT_EQ(none.frames, 0);
  EXPECT_EQ(none.visibility_accuracy, 0.0);
  EXPECT_EQ(none.state_vector_mae, 0.0);
  EncoderAccuracy a;
  a.frames = 3;
  a.position_p95_mm = 1.5;
  a.failures = {"frame 1 block red_moon: visible, reported invisible"};
  const auto j = to_json(a);
  EXPECT_EQ(j.size(), 17u);
  EXPECT_EQ(j.at("frames"), 3);
  EXPECT_EQ(j.at("position_p95_mm"), 1.5);
  EXPECT_EQ(j.at("failures")[0], a.failures[0]);
  for (const char* k : {"visibility_accuracy", "identity_accuracy", "yaw_p95_deg", "split_blocks",
                        "effector_max_mm", "state_vector_mae"})
    EXPECT_TRUE(j.contains(k)) << k;
}

}  // namespace
}  // namespace clasp::sim::render
