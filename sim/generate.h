// Dataset generation: N seeded episodes of a split, each from Rng::stream(seed, i), in parallel
// over threads (the output does not depend on the thread count). Per-step features come from a
// FeatureSource: the true state here; rendering + frame encoder in sim/render_features.h.
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "sim/demonstrator.h"
#include "sim/episode_io.h"
#include "sim/split.h"
#include "sim/world.h"

namespace clasp::sim {

/// Turns a state into per-step features (and optionally an encoded frame). One per thread.
class FeatureSource {
 public:
  virtual ~FeatureSource() = default;
  /// Width of one feature row.
  virtual int dim() const = 0;
  /// "true_state" or "frame_encoder" (recorded in the manifest).
  virtual std::string name() const = 0;
  /// Fills `out` (dim() floats) for `s`; if `png` is non-null, also stores the encoded frame.
  virtual void encode(const BoardState& s, std::span<float> out, std::vector<uint8_t>* png) = 0;
};
using FeatureSourceFactory = std::function<std::unique_ptr<FeatureSource>()>;

/// Features = sim::state_vector of the true state (kStateDim floats); no frames.
std::unique_ptr<FeatureSource> make_true_state_features();

struct GenerateConfig {
  Split split = Split::kTrain;
  uint64_t episodes = 100;
  uint64_t seed = 0;
  int threads = 1;
  int max_steps = 200;     // LT eval horizon (20 s at 10 Hz)
  int extra_steps = 3;     // idle steps recorded after success
  bool frames = false;     // store PNG frames (the feature source must produce them)
  double unseen_combo_fraction = 0.5;  // unseen split: share of episodes with held-out labels
  WorldConfig world;
  DemonstratorConfig demonstrator;
};

/// The family of episode `index`: families cycle so every split is balanced.
TaskFamily episode_family(uint64_t index);

/// Draws the layout, task, instruction and phrasings of episode `index` into `world` (which then
/// holds the start state). Deterministic in (config.seed, index, config.split).
Task setup_episode(const GenerateConfig& config, uint64_t index, World& world, Episode& episode);

/// One complete episode: setup, demonstration, features (and frames).
Episode generate_episode(const GenerateConfig& config, uint64_t index, World& world, FeatureSource& features);

/// All episodes of a split; `progress(done)` is called from worker threads, serialised.
Dataset generate_dataset(const GenerateConfig& config, const FeatureSourceFactory& features,
                         const std::function<void(uint64_t done, uint64_t successes)>& progress = {});

}  // namespace clasp::sim
