#include "experiments/results_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "experiments/seed_stats.h"
#include "sim/render/media.h"

namespace clasp::experiments {

namespace {

constexpr int kWidth = 1400, kLabelWidth = 520, kAxisWidth = 560, kRow = 24, kPad = 12;
constexpr double kFont = 0.45;
const cv::Scalar kInk(230, 230, 230), kDim(130, 130, 130), kBar(200, 140, 60), kSeed(255, 255, 255),
    kPaper(60, 60, 235), kGrid(70, 70, 70), kBackground(32, 30, 28);

void text(cv::Mat& img, const std::string& s, int x, int y, const cv::Scalar& colour, double scale = kFont) {
  cv::putText(img, s, {x, y}, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

// Labels longer than the label column are cut with an ellipsis.
std::string fit(const std::string& s, int width) {
  int baseline = 0;
  std::string out = s;
  while (!out.empty() && cv::getTextSize(out + "...", cv::FONT_HERSHEY_SIMPLEX, kFont, 1, &baseline).width > width)
    out.pop_back();
  return out.size() == s.size() ? s : out + "...";
}

std::string figures(const ChartBar& b, double mean, double sd) {
  std::string s = percent_text(mean);
  if (b.seeds.size() > 1) s += " +- " + percent_text(sd);
  if (b.paper) s += "  (paper " + percent_text(*b.paper) + ")";
  return s;
}

}  // namespace

std::string percent_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  // (1e-9: a spread of equal values is zero up to rounding error.)
  if ((v < 100 && std::string(buf) == "100.0") || (v > 1e-9 && std::string(buf) == "0.0"))
    std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

void write_results_chart(const std::vector<ChartPanel>& panels, const std::string& title,
                         const std::string& path) {
  int rows = 0;
  for (const auto& p : panels) rows += static_cast<int>(p.bars.size()) + 2;  // title + axis
  for (const auto& p : panels)
    for (const auto& b : p.bars) {
      CLASP_CHECK(!b.seeds.empty(), "results chart: bar '", b.label, "' has no value");
      for (double v : b.seeds)
        CLASP_CHECK(std::isfinite(v) && v >= 0 && v <= 100, "results chart: bar '", b.label,
                    "' has a value outside [0, 100]: ", v);
      CLASP_CHECK(!b.paper || (std::isfinite(*b.paper) && *b.paper >= 0 && *b.paper <= 100),
                  "results chart: bar '", b.label, "' has a paper figure outside [0, 100]");
    }
  cv::Mat img(kPad * 2 + kRow * (rows + 2), kWidth, CV_8UC3, kBackground);
  text(img, title, kPad, kPad + 16, kInk, 0.55);
  text(img, "bar: mean over seeds (white dots: each seed; whisker: +- 1 sd); red tick: the paper", kPad,
       kPad + 16 + kRow, kDim);
  int y = kPad + kRow * 3;
  const int x0 = kPad + kLabelWidth;
  auto at = [&](double v) { return x0 + static_cast<int>(std::lround(v / 100.0 * kAxisWidth)); };
  for (const auto& p : panels) {
    text(img, p.title, kPad, y + 16, kInk, 0.5);
    for (int t = 0; t <= 100; t += 25) {
      cv::line(img, {at(t), y + kRow / 2}, {at(t), y + kRow * (1 + static_cast<int>(p.bars.size()))}, kGrid, 1);
      text(img, std::to_string(t), at(t) - 8, y + 16, kDim);
    }
    y += kRow;
    for (const auto& b : p.bars) {
      const auto [mean, sd] = seed_stats(b.seeds);
      text(img, fit(b.label, kLabelWidth - 10), kPad, y + 16, kInk);
      cv::rectangle(img, cv::Point(x0, y + 5), cv::Point(at(mean), y + kRow - 5), kBar, cv::FILLED);
      if (sd > 0)
        cv::line(img, {at(std::max(0.0, mean - sd)), y + kRow / 2}, {at(std::min(100.0, mean + sd)), y + kRow / 2},
                 kInk, 1, cv::LINE_AA);
      if (b.seeds.size() > 1)
        for (double v : b.seeds) cv::circle(img, {at(v), y + kRow / 2}, 2, kSeed, cv::FILLED, cv::LINE_AA);
      if (b.paper) cv::line(img, {at(*b.paper), y + 2}, {at(*b.paper), y + kRow - 2}, kPaper, 2);
      text(img, figures(b, mean, sd), at(100) + 12, y + 16, kInk);
      y += kRow;
    }
    y += kRow;
  }
  sim::render::write_image(img, path);
}

}  // namespace clasp::experiments
