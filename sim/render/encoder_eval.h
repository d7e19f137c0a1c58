// Measures the frame encoder against the true state: render held-out layouts, encode the pixels,
// compare. Used by the accuracy tests, `clasp-render-demo eval` and docs/rendering.md.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/render/layout.h"
#include "sim/render/renderer.h"

namespace clasp::sim::render {

struct EncoderAccuracy {
  int frames = 0;
  int blocks_visible = 0;          // truly visible (centre on the board) block instances
  int blocks_invisible = 0;
  double visibility_accuracy = 0;  // fraction of block instances with the right visible flag
  double identity_accuracy = 0;    // of visible ones: reported visible within 15 mm of the truth
  double position_mean_mm = 0;     // over correctly identified blocks
  double position_p95_mm = 0;
  double position_max_mm = 0;
  double yaw_mean_deg = 0;         // modulo each shape's symmetry, over identified blocks
  double yaw_p95_deg = 0;
  int split_blocks = 0;            // identified blocks that came out of a merged blob
  double split_identity_accuracy = 0;
  double split_position_mean_mm = 0;
  double effector_mean_mm = 0;
  double effector_max_mm = 0;
  double state_vector_mae = 0;     // mean |encoded - true| over all kStateDim entries
  /// The first few misses ("frame 12 block blue_moon: ..."), for inspection.
  std::vector<std::string> failures;
};

/// n layouts from independent streams of `seed` (Rng::stream(seed, i)).
std::vector<BoardState> held_out_layouts(uint64_t seed, int n, const LayoutOptions& options);

/// Renders each state at `config`, encodes it, and scores the estimate.
EncoderAccuracy evaluate_encoder(const RenderConfig& config, const std::vector<BoardState>& states);
/// Scores the encoder on given frames: frame_of(i, frame) must fill the picture of states[i]
/// (e.g. decoded from a video), CV_8UC3 at config's size.
EncoderAccuracy score_encoder(const RenderConfig& config, const std::vector<BoardState>& states,
                              const std::function<void(size_t, cv::Mat&)>& frame_of);

nlohmann::json to_json(const EncoderAccuracy& a);

/// Yaw difference (radians, >= 0) modulo 2*pi/order.
double yaw_error(double a, double b, int order);

}  // namespace clasp::sim::render
