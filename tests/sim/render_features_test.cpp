// sim/render_features: rendered features go through the renderer and the frame encoder: the
// recovered state vector is close to the true one and the kept frame is a decodable PNG.
#include "sim/render_features.h"

#include <cmath>

#include <gtest/gtest.h>

#include "common/error.h"
#include "sim/world.h"

#ifdef CLASP_HAVE_RENDER
#include <opencv2/imgcodecs.hpp>
#endif

namespace clasp::sim {
namespace {

#ifdef CLASP_HAVE_RENDER
TEST(RenderFeatures, RecoversTheTrueStateFromPixels) {
  ASSERT_TRUE(have_renderer());
  auto src = make_rendered_features();
  EXPECT_EQ(src->dim(), kStateDim);
  EXPECT_EQ(src->name(), "frame_encoder");
  BoardState s;
  for (int i = 0; i < kNumBlocks; ++i)
    s.blocks[i] = {{0.22 + 0.07 * (i % 4), -0.15 + 0.25 * (i / 4) + 0.01 * (i % 4)}, 0.2 * i};
  s.effector = s.effector_target = {0.5, 0.0};
  std::vector<float> got(kStateDim), want(kStateDim);
  std::vector<uint8_t> png;
  src->encode(s, got, &png);
  state_vector(s, want);
  for (int i = 0; i < kNumBlocks; ++i) {
    EXPECT_EQ(got[i * kPerBlockDim + 4], 1.0f) << "block " << i << " not seen";
    EXPECT_NEAR(got[i * kPerBlockDim + 0], want[i * kPerBlockDim + 0], 0.05) << i;  // ~1 cm
    EXPECT_NEAR(got[i * kPerBlockDim + 1], want[i * kPerBlockDim + 1], 0.05) << i;
  }
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');
  const cv::Mat img = cv::imdecode(png, cv::IMREAD_COLOR);
  EXPECT_EQ(img.cols, 320);
  EXPECT_EQ(img.rows, 180);
  std::vector<float> again(kStateDim);
  src->encode(s, again, nullptr);  // no frame asked: features only, and deterministic
  EXPECT_EQ(again, got);
}
#else
TEST(RenderFeatures, WithoutTheRendererFramesAreUnsupported) {
  EXPECT_FALSE(have_renderer());
  try {
    make_rendered_features();
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kUnsupported);
  }
}
#endif

}  // namespace
}  // namespace clasp::sim
