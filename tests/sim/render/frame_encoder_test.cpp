#include "sim/render/frame_encoder.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "common/error.h"
#include "sim/render/encoder_eval.h"
#include "sim/render/layout.h"

namespace clasp::sim::render {
namespace {

// Held-out seeds: the encoder was developed on layouts from seeds 1000 and 2000.
constexpr uint64_t kTestSeed = 777;

int index_of(std::string_view id) {
  for (int i = 0; i < kNumBlocks; ++i)
    if (kBlocks[i].id == id) return i;
  return -1;
}

BoardState parked() {
  BoardState s;
  for (int i = 0; i < kNumBlocks; ++i) s.blocks[i].position = {5.0 + i, 5.0};
  s.effector = {0.3, 0.2};
  return s;
}

TEST(FrameEncoder, AccuracyOnSeparatedLayouts) {
  const EncoderAccuracy a = evaluate_encoder({}, held_out_layouts(kTestSeed, 120, {0.0, 0.0}));
  ASSERT_EQ(a.blocks_visible, 120 * kNumBlocks);
  EXPECT_GE(a.identity_accuracy, 0.995);
  EXPECT_GE(a.visibility_accuracy, 0.995);
  EXPECT_LT(a.position_mean_mm, 1.5);
  EXPECT_LT(a.position_p95_mm, 4.0);
  EXPECT_LT(a.yaw_mean_deg, 2.0);
  EXPECT_LT(a.yaw_p95_deg, 5.0);
  EXPECT_LT(a.effector_mean_mm, 1.0);
  EXPECT_LT(a.state_vector_mae, 0.02);
}

TEST(FrameEncoder, AccuracyWithTouchingPairsAndOffBoardBlocks) {
  const EncoderAccuracy a = evaluate_encoder({}, held_out_layouts(kTestSeed + 1, 120, {0.6, 0.15}));
  EXPECT_GT(a.split_blocks, 100);  // the touching pairs really merged into one blob
  EXPECT_GT(a.blocks_invisible, 50);
  EXPECT_GE(a.visibility_accuracy, 0.985);
  EXPECT_GE(a.identity_accuracy, 0.98);
  EXPECT_GE(a.split_identity_accuracy, 0.97);
  EXPECT_LT(a.split_position_mean_mm, 2.0);
  EXPECT_LT(a.position_mean_mm, 1.5);
  EXPECT_LT(a.yaw_mean_deg, 3.0);
}

TEST(FrameEncoder, TellsSameColouredShapesApart) {
  // With only one block of a colour on the board, the encoder must say which of the two it is.
  Renderer r;
  FrameEncoder enc;
  cv::Mat img;
  const std::pair<const char*, const char*> pairs[] = {{"yellow_pentagon", "yellow_star"},
                                                       {"green_cube", "green_star"},
                                                       {"red_moon", "red_pentagon"},
                                                       {"blue_moon", "blue_cube"}};
  Rng rng(3);
  for (const auto& [first, second] : pairs) {
    for (const char* shown : {first, second}) {
      const int i = index_of(shown), other = index_of(shown == first ? second : first);
      for (int trial = 0; trial < 5; ++trial) {
        BoardState s = parked();
        s.blocks[i] = {{rng.uniform(0.25, 0.5), rng.uniform(-0.2, 0.2)}, rng.uniform(0, 6.283)};
        r.render(s, img);
        const FrameEstimate e = enc.estimate(img);
        EXPECT_TRUE(e.blocks[i].visible) << shown;
        EXPECT_FALSE(e.blocks[other].visible) << shown << " reported as " << kBlocks[other].name;
        EXPECT_NEAR(e.blocks[i].position.x, s.blocks[i].position.x, 0.004) << shown;
        EXPECT_NEAR(e.blocks[i].position.y, s.blocks[i].position.y, 0.004) << shown;
      }
    }
  }
}

TEST(FrameEncoder, SplitsTouchingSameColouredBlocks) {
  Renderer r;
  FrameEncoder enc;
  cv::Mat img;
  int split = 0;
  for (uint64_t k = 0; k < 30; ++k) {
    Rng rng = Rng::stream(kTestSeed + 2, k);
    const BoardState s = random_layout(rng, {1.0, 0.0});
    r.render(s, img);
    const FrameEstimate e = enc.estimate(img);
    for (int i = 0; i < kNumBlocks; ++i) {
      split += e.blocks[i].split;
      const double err = std::hypot(e.blocks[i].position.x - s.blocks[i].position.x,
                                    e.blocks[i].position.y - s.blocks[i].position.y);
      EXPECT_LT(err, 0.006) << "layout " << k << " block " << kBlocks[i].name;
      const int order = symmetry_order(kBlocks[i].shape);
      EXPECT_LT(yaw_error(e.blocks[i].yaw, s.blocks[i].yaw, order), 10 * std::numbers::pi / 180)
          << "layout " << k << " block " << kBlocks[i].name;
    }
  }
  EXPECT_GT(split, 100);
}

TEST(FrameEncoder, OffBoardBlocksAreInvisible) {
  Renderer r;
  FrameEncoder enc;
  cv::Mat img;
  BoardState s = parked();
  // Half the blocks on the visible table beyond the board's top edge, apart from each other.
  for (int i = 0; i < 4; ++i) s.blocks[2 * i].position = {0.085, -0.18 + 0.12 * i};
  r.render(s, img);
  std::array<float, kStateDim> v{};
  enc.encode(img, v);
  for (int i = 0; i < kNumBlocks; ++i)
    for (int k = 0; k < kPerBlockDim; ++k) EXPECT_EQ(v[i * kPerBlockDim + k], 0.0f) << kBlocks[i].name;
  std::array<float, kStateDim> truth{};
  state_vector(s, truth);
  EXPECT_NEAR(v[kStateDim - 2], truth[kStateDim - 2], 0.01);
  EXPECT_NEAR(v[kStateDim - 1], truth[kStateDim - 1], 0.01);
}

TEST(FrameEncoder, EncodeMatchesTrueStateVector) {
  Renderer r;
  FrameEncoder enc;
  cv::Mat img;
  Rng rng(kTestSeed + 3);
  const BoardState s = random_layout(rng);
  r.render(s, img);
  std::array<float, kStateDim> v{}, truth{};
  enc.encode(img, v);
  state_vector(s, truth);
  for (int k = 0; k < kStateDim; ++k) EXPECT_NEAR(v[k], truth[k], 0.08) << "entry " << k;
}

TEST(FrameEncoder, RejectsBadInput) {
  FrameEncoder enc;
  std::array<float, kStateDim> v{};
  std::array<float, kStateDim - 1> short_out{};
  EXPECT_THROW(enc.encode(cv::Mat(), v), Error);
  EXPECT_THROW(enc.encode(cv::Mat(180, 320, CV_8UC4, cv::Scalar(0)), v), Error);
  EXPECT_THROW(enc.encode(cv::Mat(180, 320, CV_32FC3, cv::Scalar(0)), v), Error);
  EXPECT_THROW(enc.encode(cv::Mat(90, 160, CV_8UC3, cv::Scalar(0)), v), Error);
  EXPECT_THROW(enc.encode(cv::Mat(180, 320, CV_8UC3, cv::Scalar(0)), short_out), Error);
  // A frame of noise is valid input: it must not crash, and whatever it reports is finite.
  cv::Mat noise(180, 320, CV_8UC3);
  cv::RNG cv_rng(12345);  // fixed seed
  cv_rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  enc.encode(noise, v);
  for (float x : v) EXPECT_TRUE(std::isfinite(x));
}

}  // namespace
}  // namespace clasp::sim::render
