#include "sim/render/encoder_eval.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"
#include "sim/render/frame_encoder.h"

namespace clasp::sim::render {
namespace {

constexpr double kIdentityRadius = 0.015;  // metres: less than half a block

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / v.size();
}

}  // namespace

double yaw_error(double a, double b, int order) {
  const double period = 2 * std::numbers::pi / order;
  double d = std::fmod(std::abs(a - b), period);
  return std::min(d, period - d);
}

std::vector<BoardState> held_out_layouts(uint64_t seed, int n, const LayoutOptions& options) {
  CLASP_CHECK(n >= 0, "held_out_layouts: n = ", n);
  std::vector<BoardState> out;
  out.reserve(n);
  for (int i = 0; i < n; ++i) {
    Rng rng = Rng::stream(seed, static_cast<uint64_t>(i));
    out.push_back(random_layout(rng, options));
  }
  return out;
}

EncoderAccuracy evaluate_encoder(const RenderConfig& config, const std::vector<BoardState>& states) {
  Renderer renderer(config);
  return score_encoder(config, states,
                       [&](size_t i, cv::Mat& frame) { renderer.render(states[i], frame); });
}

EncoderAccuracy score_encoder(const RenderConfig& config, const std::vector<BoardState>& states,
                              const std::function<void(size_t, cv::Mat&)>& frame_of) {
  FrameEncoder encoder(config);
  EncoderAccuracy a;
  std::vector<double> pos_mm, yaw_deg, split_mm, eff_mm;
  int vis_right = 0, identified = 0, split_total = 0, split_identified = 0;
  double sv_abs = 0;
  cv::Mat frame;
  std::array<float, kStateDim> truth{}, enc{};
  int frame_index = -1;
  auto note = [&](int i, const std::string& what) {
    if (a.failures.size() < 30)
      a.failures.push_back("frame " + std::to_string(frame_index) + " block " +
                           std::string(kBlocks[i].id) + ": " + what);
  };
  for (const BoardState& s : states) {
    ++frame_index;
    frame_of(static_cast<size_t>(frame_index), frame);
    const FrameEstimate e = encoder.estimate(frame);
    state_vector(s, truth);
    FrameEncoder::to_state_vector(e, enc);
    for (int k = 0; k < kStateDim; ++k) sv_abs += std::abs(truth[k] - enc[k]);
    for (int i = 0; i < kNumBlocks; ++i) {
      const bool vis = on_board(s.blocks[i].position);
      const BlockEstimate& b = e.blocks[i];
      vis_right += (vis == b.visible);
      if (vis != b.visible) note(i, vis ? "visible, reported invisible" : "invisible, reported visible");
      if (!vis) {
        ++a.blocks_invisible;
        continue;
      }
      ++a.blocks_visible;
      const double err = std::hypot(b.position.x - s.blocks[i].position.x,
                                    b.position.y - s.blocks[i].position.y);
      const bool ok = b.visible && err < kIdentityRadius;
      if (b.split) ++split_total;
      if (!ok) {
        if (b.visible) note(i, "off by " + std::to_string(1000 * err) + " mm" + (b.split ? " (split)" : ""));
        continue;
      }
      ++identified;
      pos_mm.push_back(1000 * err);
      yaw_deg.push_back(yaw_error(b.yaw, s.blocks[i].yaw, symmetry_order(kBlocks[i].shape)) * 180 /
                        std::numbers::pi);
      if (yaw_deg.back() > 10)
        note(i, "yaw off by " + std::to_string(yaw_deg.back()) + " deg" + (b.split ? " (split)" : ""));
      if (b.split) {
        ++split_identified;
        split_mm.push_back(1000 * err);
      }
    }
    eff_mm.push_back(1000 * std::hypot(e.effector.x - s.effector.x, e.effector.y - s.effector.y));
  }
  a.frames = static_cast<int>(states.size());
  const int total = a.blocks_visible + a.blocks_invisible;
  a.visibility_accuracy = total ? static_cast<double>(vis_right) / total : 0;
  a.identity_accuracy = a.blocks_visible ? static_cast<double>(identified) / a.blocks_visible : 0;
  a.position_mean_mm = mean(pos_mm);
  a.position_p95_mm = percentile(pos_mm, 0.95);
  a.position_max_mm = pos_mm.empty() ? 0 : *std::max_element(pos_mm.begin(), pos_mm.end());
  a.yaw_mean_deg = mean(yaw_deg);
  a.yaw_p95_deg = percentile(yaw_deg, 0.95);
  a.split_blocks = split_total;
  a.split_identity_accuracy = split_total ? static_cast<double>(split_identified) / split_total : 0;
  a.split_position_mean_mm = mean(split_mm);
  a.effector_mean_mm = mean(eff_mm);
  a.effector_max_mm = eff_mm.empty() ? 0 : *std::max_element(eff_mm.begin(), eff_mm.end());
  a.state_vector_mae = states.empty() ? 0 : sv_abs / (states.size() * kStateDim);
  return a;
}

nlohmann::json to_json(const EncoderAccuracy& a) {
  return {{"frames", a.frames},
          {"blocks_visible", a.blocks_visible},
          {"blocks_invisible", a.blocks_invisible},
          {"visibility_accuracy", a.visibility_accuracy},
          {"identity_accuracy", a.identity_accuracy},
          {"position_mean_mm", a.position_mean_mm},
          {"position_p95_mm", a.position_p95_mm},
          {"position_max_mm", a.position_max_mm},
          {"yaw_mean_deg", a.yaw_mean_deg},
          {"yaw_p95_deg", a.yaw_p95_deg},
          {"split_blocks", a.split_blocks},
          {"split_identity_accuracy", a.split_identity_accuracy},
          {"split_position_mean_mm", a.split_position_mean_mm},
          {"effector_mean_mm", a.effector_mean_mm},
          {"effector_max_mm", a.effector_max_mm},
          {"state_vector_mae", a.state_vector_mae},
          {"failures", a.failures}};
}

}  // namespace clasp::sim::render
