// The frame encoder: recovers the per-step state vector (sim/state.h layout) from a rendered BGR
// frame alone. It stands in for the paper's frozen CLIP image encoder but, unlike it, tells every
// BLOCK_8 block apart (yellow pentagon vs yellow star, green cube vs green star).
//
// Pipeline: HSV thresholds pick each colour's top faces (sides are darker and drop out); contours
// are mapped to the top-face plane z = kBlockHeight through the camera model, so all shape
// measures are metric and free of perspective; each colour holds exactly two known shapes (one
// convex, one concave), told apart by which posed footprint explains the blob's pixels better
// (symmetric difference over the blob's window); a blob too big for one block is split by fitting
// both footprints; position is the metric centroid and yaw comes from the phase of the complex
// moment of order k (k = symmetry order; the moon uses orders 2 and 3). See docs/rendering.md.
#pragma once

#include <array>
#include <memory>
#include <span>

#include <opencv2/core/mat.hpp>

#include "sim/render/renderer.h"
#include "sim/state.h"

namespace clasp::sim::render {

/// What the encoder recovered for one block.
struct BlockEstimate {
  bool visible = false;  // found, with its centre on the board
  Vec2 position;         // metres, board frame (meaningful when visible)
  double yaw = 0.0;      // radians, in [0, 2*pi / symmetry order)
  bool split = false;    // came out of a merged blob of both same-coloured blocks
};

struct FrameEstimate {
  std::array<BlockEstimate, kNumBlocks> blocks{};  // kBlocks order
  bool effector_found = false;
  Vec2 effector;  // metres; the workspace centre when not found
};

/// Not thread-safe (keeps scratch images); one per thread. Stateless across frames otherwise.
class FrameEncoder {
 public:
  explicit FrameEncoder(RenderConfig config = {});
  ~FrameEncoder();
  FrameEncoder(const FrameEncoder&) = delete;
  FrameEncoder& operator=(const FrameEncoder&) = delete;

  /// Fills out (kStateDim floats) like sim::state_vector would for the pictured state. Throws
  /// clasp::Error on a frame that is not CV_8UC3 of the configured size or a wrong-sized span.
  void encode(const cv::Mat& bgr, std::span<float> out);
  /// The same, with the metric estimates.
  FrameEstimate estimate(const cv::Mat& bgr);

  /// Turns an estimate into the state vector layout (kStateDim floats).
  static void to_state_vector(const FrameEstimate& e, std::span<float> out);

  const CameraModel& camera() const { return camera_; }

 private:
  struct Impl;
  RenderConfig config_;
  CameraModel camera_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace clasp::sim::render
