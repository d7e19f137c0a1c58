#include "sim/render/media.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "common/error.h"

namespace clasp::sim::render {
namespace {

namespace fs = std::filesystem;

void check_frames(const std::vector<cv::Mat>& frames, const char* what) {
  CLASP_CHECK(!frames.empty(), what, ": no frames");
  const cv::Size size = frames[0].size();
  for (size_t i = 0; i < frames.size(); ++i) {
    CLASP_CHECK(frames[i].type() == CV_8UC3, what, ": frame ", i, " is not CV_8UC3 (BGR)");
    CLASP_CHECK(frames[i].size() == size, what, ": frame ", i, " is ", frames[i].cols, "x",
                frames[i].rows, ", frame 0 is ", size.width, "x", size.height);
  }
}

// A temporary name next to `path` with the same extension (OpenCV picks the codec by it).
std::string temp_path(const std::string& path) {
  const fs::path p(path);
  return (p.parent_path() / (p.stem().string() + ".tmp" + p.extension().string())).string();
}

void commit(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(ErrorCode::kIo, "cannot rename " + tmp + " to " + path);
  }
}

// Greedy word wrap so each line fits `width` pixels at the given font scale.
std::vector<std::string> wrap(const std::string& text, int width, double scale, int thickness) {
  std::istringstream in(text);
  std::vector<std::string> lines;
  std::string word, line;
  while (in >> word) {
    const std::string trial = line.empty() ? word : line + " " + word;
    int base = 0;
    if (!line.empty() &&
        cv::getTextSize(trial, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &base).width > width) {
      lines.push_back(line);
      line = word;
    } else {
      line = trial;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

}  // namespace

void write_clip(const std::vector<cv::Mat>& frames, const std::string& path, double fps) {
  check_frames(frames, "write_clip");
  CLASP_CHECK(fps > 0 && fps <= 240, "write_clip: fps ", fps, " outside (0, 240]");
  const std::string tmp = temp_path(path);
  {
    cv::VideoWriter writer(tmp, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps,
                           frames[0].size());
    CLASP_CHECK_CODE(writer.isOpened(), ErrorCode::kIo, "write_clip: cannot open ", tmp,
                     " for writing (FFmpeg, mp4v)");
    for (const cv::Mat& f : frames) writer.write(f);
    writer.release();
  }
  commit(tmp, path);
}

std::vector<cv::Mat> read_clip(const std::string& path) {
  CLASP_CHECK_CODE(fs::exists(path), ErrorCode::kNotFound, "read_clip: no such file ", path);
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  CLASP_CHECK_CODE(cap.isOpened(), ErrorCode::kCorrupt, "read_clip: cannot decode ", path);
  std::vector<cv::Mat> frames;
  cv::Mat f;
  while (cap.read(f)) frames.push_back(f.clone());
  return frames;
}

void draw_caption(cv::Mat& frame, const std::string& text) {
  CLASP_CHECK(frame.type() == CV_8UC3 && !frame.empty(), "draw_caption: need a CV_8UC3 frame");
  const double scale = std::max(0.3, frame.cols / 900.0);
  const int thickness = 1;
  const auto lines = wrap(text, frame.cols - 8, scale, thickness);
  int base = 0;
  const int line_h = cv::getTextSize("Ag", cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &base).height + base + 3;
  const int strip = std::min(frame.rows, static_cast<int>(lines.size()) * line_h + 4);
  cv::Mat roi = frame.rowRange(frame.rows - strip, frame.rows);
  roi *= 0.3;  // darken what is behind the text
  for (size_t i = 0; i < lines.size(); ++i) {
    const int y = frame.rows - strip + 2 + static_cast<int>(i + 1) * line_h - base - 2;
    cv::putText(frame, lines[i], {4, y}, cv::FONT_HERSHEY_SIMPLEX, scale, {255, 255, 255},
                thickness, cv::LINE_AA);
  }
}

cv::Mat contact_sheet(const std::vector<cv::Mat>& frames, int columns, const std::string& title) {
  check_frames(frames, "contact_sheet");
  CLASP_CHECK(columns >= 1 && columns <= 64, "contact_sheet: columns ", columns, " outside [1, 64]");
  const int n = static_cast<int>(frames.size());
  const int cols = std::min(columns, n), rows = (n + cols - 1) / cols;
  const int fw = frames[0].cols, fh = frames[0].rows, gap = 2;
  const int width = cols * fw + (cols + 1) * gap;
  const double scale = 0.5;
  const auto lines = wrap(title, width - 12, scale, 1);
  int base = 0;
  const int line_h = cv::getTextSize("Ag", cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base).height + base + 4;
  const int banner = static_cast<int>(std::max<size_t>(lines.size(), 1)) * line_h + 8;
  cv::Mat sheet(banner + rows * fh + (rows + 1) * gap, width, CV_8UC3, cv::Scalar(32, 32, 32));
  for (size_t i = 0; i < lines.size(); ++i)
    cv::putText(sheet, lines[i], {6, 4 + static_cast<int>(i + 1) * line_h - base}, cv::FONT_HERSHEY_SIMPLEX,
                scale, {255, 255, 255}, 1, cv::LINE_AA);
  for (int k = 0; k < n; ++k) {
    const int r = k / cols, c = k % cols;
    cv::Mat cell = sheet(cv::Rect(gap + c * (fw + gap), banner + gap + r * (fh + gap), fw, fh));
    frames[k].copyTo(cell);
    cv::putText(cell, std::to_string(k), {3, 12}, cv::FONT_HERSHEY_SIMPLEX, 0.35, {255, 255, 255},
                1, cv::LINE_AA);
  }
  return sheet;
}

void write_image(const cv::Mat& image, const std::string& path) {
  CLASP_CHECK(!image.empty(), "write_image: empty image for ", path);
  const std::string tmp = temp_path(path);
  bool ok = false;
  try {
    ok = cv::imwrite(tmp, image);
  } catch (const cv::Exception& e) {
    throw Error(ErrorCode::kIo, "write_image: " + path + ": " + e.what());
  }
  CLASP_CHECK_CODE(ok, ErrorCode::kIo, "write_image: cannot write ", path);
  commit(tmp, path);
}

cv::Mat read_image(const std::string& path) {
  CLASP_CHECK_CODE(fs::exists(path), ErrorCode::kNotFound, "read_image: no such file ", path);
  cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
  CLASP_CHECK_CODE(!m.empty(), ErrorCode::kCorrupt, "read_image: cannot decode ", path);
  return m;
}

}  // namespace clasp::sim::render
