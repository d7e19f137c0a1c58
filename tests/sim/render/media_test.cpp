#include "sim/render/media.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "common/error.h"
#include "sim/render/layout.h"
#include "sim/render/renderer.h"

namespace clasp::sim::render {
namespace {

namespace fs = std::filesystem;

class MediaTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("clasp_media_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    Renderer r;
    Rng rng(4);
    BoardState s = random_layout(rng);
    for (int k = 0; k < 12; ++k) {
      s.effector.x += 0.005;  // the effector moves across the frames
      cv::Mat f;
      r.render(s, f);
      frames_.push_back(f);
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::vector<cv::Mat> frames_;
};

TEST_F(MediaTest, ClipRoundTripsFrameCount) {
  const std::string path = (dir_ / "clip.mp4").string();
  write_clip(frames_, path, 10.0);
  ASSERT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(dir_ / "clip.tmp.mp4"));
  const auto back = read_clip(path);
  ASSERT_EQ(back.size(), frames_.size());
  for (size_t k = 0; k < back.size(); ++k) {
    ASSERT_EQ(back[k].size(), frames_[k].size());
    EXPECT_GT(cv::PSNR(back[k], frames_[k]), 25.0) << "frame " << k;
  }
}

TEST_F(MediaTest, ClipRejectsBadInput) {
  const std::string path = (dir_ / "bad.mp4").string();
  EXPECT_THROW(write_clip({}, path, 10), Error);
  auto mixed = frames_;
  mixed.push_back(cv::Mat(90, 160, CV_8UC3, cv::Scalar(0)));
  EXPECT_THROW(write_clip(mixed, path, 10), Error);
  EXPECT_THROW(write_clip({cv::Mat(180, 320, CV_8UC1, cv::Scalar(0))}, path, 10), Error);
  EXPECT_THROW(write_clip(frames_, path, 0), Error);
  EXPECT_THROW(write_clip(frames_, (dir_ / "no" / "such" / "dir.mp4").string(), 10), Error);
  EXPECT_THROW(read_clip((dir_ / "missing.mp4").string()), Error);
  std::ofstream(dir_ / "junk.mp4") << "not a video";
  EXPECT_THROW(read_clip((dir_ / "junk.mp4").string()), Error);
}

TEST_F(MediaTest, ContactSheetSize) {
  const std::vector<cv::Mat> ten(frames_.begin(), frames_.begin() + 10);
  const cv::Mat sheet = contact_sheet(ten, 4, "push the red moon to the blue cube");
  EXPECT_EQ(sheet.type(), CV_8UC3);
  EXPECT_EQ(sheet.cols, 4 * 320 + 5 * 2);
  EXPECT_GT(sheet.rows, 3 * 180 + 4 * 2 + 10);  // three rows of frames under a title banner
  EXPECT_LT(sheet.rows, 3 * 180 + 4 * 2 + 80);
  // The last cell holds frame 9: its bottom-right corner is frame 9's.
  const int banner = sheet.rows - (3 * 180 + 4 * 2);
  const cv::Mat cell = sheet(cv::Rect(2 + 1 * 322, banner + 2 + 2 * 182, 320, 180));
  EXPECT_EQ(cv::norm(cell(cv::Rect(40, 40, 280, 140)), ten[9](cv::Rect(40, 40, 280, 140)), cv::NORM_INF), 0.0);
  // A long title wraps into a taller banner, never a wider sheet.
  const cv::Mat wide = contact_sheet(ten, 2, std::string(40, 'x') + " " + std::string(300, 'y') + " z z z z");
  EXPECT_EQ(wide.cols, 2 * 320 + 3 * 2);
  EXPECT_THROW(contact_sheet({}, 4, "t"), Error);
  EXPECT_THROW(contact_sheet(ten, 0, "t"), Error);
}

TEST_F(MediaTest, CaptionDrawsOnTheBottomOnly) {
  cv::Mat f = frames_[0].clone();
  draw_caption(f, "slide the yellow star to the bottom left corner");
  EXPECT_EQ(cv::norm(f.rowRange(0, 100), frames_[0].rowRange(0, 100), cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(f.rowRange(150, 180), frames_[0].rowRange(150, 180), cv::NORM_L1), 1000.0);
  cv::Mat gray(180, 320, CV_8UC1);
  EXPECT_THROW(draw_caption(gray, "x"), Error);
}

TEST_F(MediaTest, ImageRoundTripAndErrors) {
  const std::string path = (dir_ / "frame.png").string();
  write_image(frames_[3], path);
  const cv::Mat back = read_image(path);
  EXPECT_EQ(cv::norm(back, frames_[3], cv::NORM_INF), 0.0);  // PNG is lossless
  std::ofstream(dir_ / "corrupt.png") << "\x89PNG garbage";
  try {
    read_image((dir_ / "corrupt.png").string());
    FAIL() << "corrupt PNG accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kCorrupt);
  }
  try {
    read_image((dir_ / "missing.png").string());
    FAIL() << "missing file accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kNotFound);
  }
  EXPECT_THROW(write_image(cv::Mat(), path), Error);
  EXPECT_THROW(write_image(frames_[0], (dir_ / "x.unknownext").string()), Error);
}

}  // namespace
}  // namespace clasp::sim::render
