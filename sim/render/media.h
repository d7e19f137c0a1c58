// Things a person looks at: MP4 clips, contact sheets (a grid of frames with a title) and image
// files, all through OpenCV (FFmpeg backend for video).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace clasp::sim::render {

/// Writes BGR frames (CV_8UC3, all the same size) as an MP4 (fourcc mp4v, FFmpeg) at fps frames
/// per second. Written to a temporary file and renamed. Throws clasp::Error on bad input or I/O.
void write_clip(const std::vector<cv::Mat>& frames, const std::string& path, double fps);
/// Reads every frame of a video file back (BGR). Throws clasp::Error if it cannot be opened.
std::vector<cv::Mat> read_clip(const std::string& path);

/// A grid of frames, `columns` wide, row-major, under a title banner (wrapped to the sheet width).
/// Each cell is a frame with its index in the corner. Frames must all be CV_8UC3 of one size.
cv::Mat contact_sheet(const std::vector<cv::Mat>& frames, int columns, const std::string& title);

/// Draws `text` as a caption on a dark strip along the bottom of `frame` (in place, BGR).
void draw_caption(cv::Mat& frame, const std::string& text);

/// Image I/O by extension (PNG recommended); write is atomic (temp file + rename). Throw on failure.
void write_image(const cv::Mat& image, const std::string& path);
cv::Mat read_image(const std::string& path);

}  // namespace clasp::sim::render
