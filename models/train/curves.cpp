// Training curves as a PNG, drawn with OpenCV: loss and validation loss (left axis) and the
// temperature (right axis, scaled) per epoch.
#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "models/train/trainer.h"

namespace clasp::models {

void write_curves_png(const std::vector<EpochStats>& stats, const std::string& path) {
  constexpr int kW = 800, kH = 480, kL = 70, kR = 70, kT = 40, kB = 50;
  cv::Mat img(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  double lo = 1e30, hi = -1e30, tmax = 1e-9;
  for (const auto& s : stats) {
    lo = std::min(lo, s.loss);
    hi = std::max(hi, s.loss);
    if (s.val_loss >= 0) {
      lo = std::min(lo, s.val_loss);
      hi = std::max(hi, s.val_loss);
    }
    tmax = std::max(tmax, s.temperature);
  }
  lo = std::min(lo, 0.0);
  if (hi <= lo) hi = lo + 1;
  const int n = static_cast<int>(stats.size());
  auto px = [&](int i) { return kL + (n > 1 ? i * (kW - kL - kR) / (n - 1) : 0); };
  auto py = [&](double v) { return kH - kB - static_cast<int>((v - lo) / (hi - lo) * (kH - kT - kB)); };
  auto pt = [&](double v) { return kH - kB - static_cast<int>(v / tmax * (kH - kT - kB)); };
  cv::rectangle(img, {kL, kT}, {kW - kR, kH - kB}, cv::Scalar(0, 0, 0), 1);
  for (int i = 1; i < n; ++i) {
    cv::line(img, {px(i - 1), py(stats[i - 1].loss)}, {px(i), py(stats[i].loss)},
             cv::Scalar(200, 60, 0), 2, cv::LINE_AA);
    if (stats[i - 1].val_loss >= 0 && stats[i].val_loss >= 0)
      cv::line(img, {px(i - 1), py(stats[i - 1].val_loss)}, {px(i), py(stats[i].val_loss)},
               cv::Scalar(0, 120, 220), 2, cv::LINE_AA);
    cv::line(img, {px(i - 1), pt(stats[i - 1].temperature)}, {px(i), pt(stats[i].temperature)},
             cv::Scalar(0, 160, 0), 1, cv::LINE_AA);
  }
  char buf[96];
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  std::snprintf(buf, sizeof buf, "%.3f", hi);
  cv::putText(img, buf, {5, kT + 5}, font, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  std::snprintf(buf, sizeof buf, "%.3f", lo);
  cv::putText(img, buf, {5, kH - kB}, font, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  std::snprintf(buf, sizeof buf, "tau %.3f", tmax);
  cv::putText(img, buf, {kW - kR + 3, kT + 5}, font, 0.4, cv::Scalar(0, 160, 0), 1, cv::LINE_AA);
  std::snprintf(buf, sizeof buf, "epoch 1 .. %d", stats.empty() ? 0 : stats.back().epoch);
  cv::putText(img, buf, {kW / 2 - 50, kH - 15}, font, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, "train loss", {kL + 10, 25}, font, 0.5, cv::Scalar(200, 60, 0), 1, cv::LINE_AA);
  cv::putText(img, "val loss", {kL + 130, 25}, font, 0.5, cv::Scalar(0, 120, 220), 1, cv::LINE_AA);
  cv::putText(img, "temperature", {kL + 230, 25}, font, 0.5, cv::Scalar(0, 160, 0), 1,
              cv::LINE_AA);
  CLASP_CHECK_CODE(cv::imwrite(path, img), ErrorCode::kIo, "could not write curves to '", path,
                   "'");
}

}  // namespace clasp::models
