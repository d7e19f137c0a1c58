#include "sim/render/renderer.h"

#include <cmath>
#include <limits>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "common/error.h"
#include "sim/render/layout.h"

namespace clasp::sim::render {
namespace {

cv::Vec3b bgr_of(Rgb c) {
  return {static_cast<uint8_t>(std::lround(c.b * 255)), static_cast<uint8_t>(std::lround(c.g * 255)),
          static_cast<uint8_t>(std::lround(c.r * 255))};
}

bool near(cv::Vec3b a, cv::Vec3b b, int tol) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(a[k] - b[k]) > tol) return false;
  return true;
}

cv::Vec3b pixel_at(const cv::Mat& img, Pixel p) {
  return img.at<cv::Vec3b>(static_cast<int>(std::floor(p.v)), static_cast<int>(std::floor(p.u)));
}

// A state with every block parked far out of view.
BoardState empty_board() {
  BoardState s;
  for (int i = 0; i < kNumBlocks; ++i) s.blocks[i].position = {5.0 + i, 5.0};
  s.effector = {5.0, -5.0};
  return s;
}

// A point well inside a footprint (local frame): the vertex mean of its largest convex piece.
Vec2 inside_point(Shape shape) {
  const auto& pieces = footprint(shape);
  double best = -1;
  Vec2 out;
  for (const auto& p : pieces) {
    double a = 0, sx = 0, sy = 0;
    for (size_t k = 0; k < p.size(); ++k) {
      const Vec2 u = p[k], v = p[(k + 1) % p.size()];
      a += u.x * v.y - v.x * u.y;
      sx += u.x;
      sy += u.y;
    }
    if (a > best) {
      best = a;
      out = {sx / p.size(), sy / p.size()};
    }
  }
  return out;
}

TEST(Renderer, OutputIsBgrOfConfiguredSize) {
  Renderer r({160, 90});
  cv::Mat img(7, 7, CV_32F);  // wrong type and size: must be reallocated
  r.render(empty_board(), img);
  EXPECT_EQ(img.type(), CV_8UC3);
  EXPECT_EQ(img.cols, 160);
  EXPECT_EQ(img.rows, 90);
}

TEST(Renderer, SameStateSameBytes) {
  Rng rng(21);
  const BoardState a = random_layout(rng), b = random_layout(rng);
  Renderer r1, r2;
  cv::Mat f1, f2, f3, g;
  r1.render(a, f1);
  r2.render(b, g);   // the other renderer draws something else in between
  r1.render(b, f3);
  r2.render(a, f2);
  EXPECT_EQ(cv::norm(f1, f2, cv::NORM_INF), 0.0) << "two renderers disagree on one state";
  EXPECT_EQ(cv::norm(f3, g, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(f1, f3, cv::NORM_L1), 1000.0) << "different states rendered alike";
  cv::Mat again;
  r1.render(a, again);
  EXPECT_EQ(cv::norm(f1, again, cv::NORM_INF), 0.0);
}

TEST(Renderer, RenderersInThreadsAgree) {
  // One renderer per thread (each with its own OSMesa context), as parallel generation does.
  Rng rng(77);
  const BoardState s = random_layout(rng);
  cv::Mat a, b, ref;
  std::thread ta([&] { Renderer r; for (int k = 0; k < 20; ++k) r.render(s, a); });
  std::thread tb([&] { Renderer r; for (int k = 0; k < 20; ++k) r.render(s, b); });
  ta.join();
  tb.join();
  Renderer r;
  r.render(s, ref);
  EXPECT_EQ(cv::norm(a, ref, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(b, ref, cv::NORM_INF), 0.0);
}

TEST(Renderer, BlockTopsHaveTheirColourAtProjectedPositions) {
  Renderer r;
  cv::Mat img;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    Rng rng(100 + seed);
    const BoardState s = random_layout(rng);
    r.render(s, img);
    for (int i = 0; i < kNumBlocks; ++i) {
      const BlockPose& b = s.blocks[i];
      const Vec2 l = inside_point(kBlocks[i].shape);
      const double c = std::cos(b.yaw), sn = std::sin(b.yaw);
      const Pixel p = r.camera().project(b.position.x + c * l.x - sn * l.y,
                                         b.position.y + sn * l.x + c * l.y, kBlockHeight);
      EXPECT_TRUE(near(pixel_at(img, p), bgr_of(color_rgb(kBlocks[i].color)), 1))
          << "seed " << seed << " block " << kBlocks[i].name << " at " << p.u << "," << p.v;
    }
    const Pixel e = r.camera().project(s.effector.x, s.effector.y, kEffectorDrawHeight);
    EXPECT_TRUE(near(pixel_at(img, e), bgr_of(kEffectorTopRgb), 1)) << "seed " << seed;
  }
}

TEST(Renderer, SideFacesAreDarkerThanTops) {
  // A cube at yaw 0 shows its +x face (towards the camera) just below its top in the image.
  BoardState s = empty_board();
  const int cube = 3;  // blue cube
  s.blocks[cube] = {{0.35, 0.0}, 0.0};
  Renderer r;
  cv::Mat img;
  r.render(s, img);
  const Pixel side = r.camera().project(0.35 + 0.0397 / 2, 0.0, kBlockHeight / 2);
  const cv::Vec3b px = pixel_at(img, side);
  const cv::Vec3b top = bgr_of(color_rgb(Color::kBlue));
  EXPECT_LT(px[0], top[0] * kSideShadeMax + 2);
  EXPECT_GT(px[0], top[0] * kSideShadeMin - 2);
  EXPECT_GT(px[0], px[2]) << "side face should keep the block's hue";
}

TEST(Renderer, BoardAndTablePixels) {
  Renderer r;
  cv::Mat img;
  r.render(empty_board(), img);
  const cv::Vec3b board = bgr_of(kBoardRgb), table = bgr_of(kTableRgb);
  EXPECT_TRUE(near(pixel_at(img, r.camera().project(0.35, 0.0, 0)), board, 1));
  EXPECT_TRUE(near(pixel_at(img, r.camera().project(0.13, -0.29, 0)), board, 1));
  EXPECT_TRUE(near(pixel_at(img, r.camera().project(0.55, 0.29, 0)), board, 1));
  // Just beyond the board's top edge, and the image's top row, are table.
  EXPECT_TRUE(near(pixel_at(img, r.camera().project(0.11, 0.0, 0)), table, 1));
  EXPECT_TRUE(near(img.at<cv::Vec3b>(0, 160), table, 1));
  // Every pixel is one of the two colours when nothing is on the board.
  int other = 0;
  for (int j = 0; j < img.rows; ++j)
    for (int i = 0; i < img.cols; ++i)
      other += !near(img.at<cv::Vec3b>(j, i), board, 1) && !near(img.at<cv::Vec3b>(j, i), table, 1);
  EXPECT_EQ(other, 0);
}

TEST(Renderer, RejectsBadInput) {
  EXPECT_THROW(Renderer({8, 8}), Error);
  Renderer r;
  cv::Mat img;
  BoardState s = empty_board();
  s.blocks[2].yaw = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(r.render(s, img), Error);
  s = empty_board();
  s.effector.x = std::numeric_limits<double>::infinity();
  EXPECT_THROW(r.render(s, img), Error);
}

}  // namespace
}  // namespace clasp::sim::render
