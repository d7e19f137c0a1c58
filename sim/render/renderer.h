// OSMesa offscreen renderer of the Language-Table board: a dark table, the dark-grey board, the
// eight BLOCK_8 blocks as extruded prisms (top face in the block's colour, side faces darker) and
// the grey effector cylinder, seen through Language-Table's camera (camera.h). Pure software
// rasterising (llvmpipe), no anti-aliasing, no lighting on top faces: the same state always gives
// the same bytes, and top faces keep the exact block colour for the frame encoder.
#pragma once

#include <memory>

#include <opencv2/core/mat.hpp>

#include "sim/render/camera.h"
#include "sim/state.h"

namespace clasp::sim::render {

/// Image size (Language-Table's 320 x 180 by default). The camera intrinsics scale with width.
struct RenderConfig {
  int width = 320;
  int height = 180;
};

/// Colours the renderer uses besides the blocks' (RGB in [0, 1]); the encoder keys on them.
inline constexpr Rgb kTableRgb{0.10f, 0.08f, 0.07f};     // floor around the board
inline constexpr Rgb kBoardRgb{0.20f, 0.20f, 0.20f};     // Language-Table's board grey
inline constexpr Rgb kEffectorTopRgb{0.78f, 0.78f, 0.78f};
inline constexpr Rgb kEffectorSideRgb{0.45f, 0.45f, 0.47f};
/// Side faces are the top colour times a factor in [kSideShadeMin, kSideShadeMax] (by facing).
inline constexpr float kSideShadeMin = 0.40f;
inline constexpr float kSideShadeMax = 0.62f;
/// The effector is drawn as a cylinder of radius kEffectorRadius up to this height (metres): the
/// same as the blocks, so nothing ever hides a top face (all tops share the plane z = kBlockHeight).
inline constexpr double kEffectorDrawHeight = kBlockHeight;

/// One OSMesa context per object; not thread-safe (use one Renderer per thread). Creating one
/// costs ~20-80 ms; render() reuses all buffers.
class Renderer {
 public:
  explicit Renderer(RenderConfig config = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Draws `state` into `bgr` (reallocated to CV_8UC3, height x width, only if needed).
  void render(const BoardState& state, cv::Mat& bgr);

  const RenderConfig& config() const { return config_; }
  const CameraModel& camera() const { return camera_; }

 private:
  struct Impl;
  RenderConfig config_;
  CameraModel camera_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace clasp::sim::render
