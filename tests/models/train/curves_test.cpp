// train/curves: the training-curve PNG has its fixed size, a train-loss line always, a validation
// line only when a validation loss was measured, and an unwritable path is a clear I/O error.
#include <opencv2/imgcodecs.hpp>

#include <filesystem>

#include <gtest/gtest.h>

#include "common/error.h"
#include "models/train/trainer.h"

namespace clasp::models {
namespace {

// Pixels within a few levels of a BGR colour.
int count_colour(const cv::Mat& img, cv::Vec3b bgr) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      n += std::abs(p[0] - bgr[0]) < 8 && std::abs(p[1] - bgr[1]) < 8 && std::abs(p[2] - bgr[2]) < 8;
    }
  return n;
}

std::vector<EpochStats> epochs(bool with_val) {
  std::vector<EpochStats> s;
  for (int e = 1; e <= 5; ++e) {
    EpochStats st;
    st.epoch = e;
    st.loss = 3.0 / e;
    st.val_loss = with_val ? 3.2 / e : -1;
    st.temperature = 0.07 + 0.01 * e;
    s.push_back(st);
  }
  return s;
}

TEST(Curves, DrawsTrainAndValidationLinesAtTheFixedSize) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string with = (dir / "clasp_curves_val.png").string(), without = (dir / "clasp_curves_noval.png").string();
  write_curves_png(epochs(true), with);
  write_curves_png(epochs(false), without);
  const cv::Mat a = cv::imread(with, cv::IMREAD_COLOR), b = cv::imread(without, cv::IMREAD_COLOR);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a.cols, 800);
  EXPECT_EQ(a.rows, 480);
  const cv::Vec3b train{200, 60, 0}, val{0, 120, 220};
  EXPECT_GT(count_colour(a, train), 200);
  EXPECT_GT(count_colour(a, val), 200);
  EXPECT_GT(count_colour(b, train), 200);
  // Only the legend's text is drawn in the validation colour without a validation loss.
  EXPECT_LT(count_colour(b, val), count_colour(a, val) / 2);
  std::filesystem::remove(with);
  std::filesystem::remove(without);
}

TEST(Curves, EmptyStatsStillDrawAndUnwritablePathsFail) {
  const std::string p = (std::filesystem::temp_directory_path() / "clasp_curves_empty.png").string();
  EXPECT_NO_THROW(write_curves_png({}, p));
  EXPECT_FALSE(cv::imread(p).empty());
  std::filesystem::remove(p);
  try {
    write_curves_png(epochs(true), "/nonexistent-dir/curves.png");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kIo);
  } catch (const cv::Exception&) {
    FAIL() << "OpenCV's exception escaped instead of a clasp::Error";
  }
}

}  // namespace
}  // namespace clasp::models
