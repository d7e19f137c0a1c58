// A small deterministic engine for the service-core tests: text -> a fixed function of its
// characters, behaviour -> the time-mean of its features, frames -> one feature per byte mean;
// captions are canned ("caption <i>") with decreasing log-probabilities. Optionally slow, to
// fill the work queue in overload tests.
#pragma once

#include <chrono>
#include <cmath>
#include <thread>

#include "server/engine.h"

namespace clasp::server::testing {

class TestModel : public Model {
 public:
  explicit TestModel(uint32_t feature_dim = 4, uint32_t embed_dim = 4, int delay_ms = 0)
      : f_(feature_dim), d_(embed_dim), delay_ms_(delay_ms) {}
  std::string version() const override { return "test-model"; }
  uint32_t embed_dim() const override { return d_; }
  uint32_t feature_dim() const override { return f_; }
  api::Embedding encode_text(std::string_view text) override {
    if (delay_ms_) std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms_));
    api::Embedding e{std::vector<float>(d_, 0.f), std::vector<float>(d_, 0.5f)};
    for (size_t i = 0; i < text.size(); ++i) e.mean[i % d_] += static_cast<float>(static_cast<unsigned char>(text[i])) / 128.f;
    return e;
  }
  api::Embedding encode_behaviour(std::span<const float> features, std::span<const float> actions,
                                  uint32_t steps) override {
    api::Embedding e{std::vector<float>(d_, 0.f), std::vector<float>(d_, 0.25f)};
    for (uint32_t t = 0; t < steps; ++t)
      for (uint32_t j = 0; j < f_; ++j) e.mean[j % d_] += features[size_t{t} * f_ + j] / static_cast<float>(steps);
    return e;
  }
  std::vector<float> encode_frames(const std::vector<std::vector<uint8_t>>& frames) override {
    std::vector<float> out;
    for (const auto& fr : frames) {
      double s = 0;
      for (uint8_t b : fr) s += b;
      for (uint32_t j = 0; j < f_; ++j) out.push_back(static_cast<float>(s / static_cast<double>(fr.size()) / 255.0));
    }
    return out;
  }
  bool can_caption() const override { return true; }
  std::vector<api::Caption> caption(const api::Embedding& z, uint32_t beam, uint32_t n_best,
                                    uint32_t max_length) override {
    std::vector<api::Caption> out;
    for (uint32_t i = 0; i < n_best; ++i)
      out.push_back({"caption " + std::to_string(i) + " m0=" + std::to_string(static_cast<int>(z.mean[0] * 100)),
                     -1.0f - static_cast<float>(i)});
    return out;
  }

 private:
  uint32_t f_, d_;
  int delay_ms_;
};

/// `steps` x feature_dim features all equal to `value` (plus a ramp), zero actions.
inline api::Trajectory make_trajectory(uint32_t steps, uint32_t feature_dim, float value) {
  api::Trajectory t;
  t.steps = steps;
  t.feature_dim = feature_dim;
  for (uint32_t s = 0; s < steps; ++s)
    for (uint32_t j = 0; j < feature_dim; ++j) t.features.push_back(value + 0.01f * static_cast<float>(j));
  t.actions.assign(size_t{steps} * 2, 0.f);
  return t;
}

}  // namespace clasp::server::testing
