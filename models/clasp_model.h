// The trained CLASP model as other modules use it: tokenizer + text encoder + behaviour encoder +
// config, loaded from ONE file (a CLASPMDL checkpoint, core/checkpoint.h), with a small, stable
// inference API. Inference is const and keeps no state, so one model serves many threads.
//
//   auto model = clasp::models::ClaspModel::load("deploy/data/clasp-default.model");
//   GaussianEmbedding t = model.encode_text("push the red moon to the blue cube");
//   GaussianEmbedding b = model.encode_behaviour(features, actions, T);
//
// Behaviour input: `actions` is T x 2 (metres, row-major); `features` is either (T+1) x
// feature_dim (an Episode's layout: the state after the last action included) or T x
// feature_dim. Each step row is [features[t], actions[t] / sim::kOracleMaxStep]; the extra final
// state row gets a zero action; with behaviour.deltas the row is [features[t], features[t] -
// features[0], action]; with behaviour.effector_relative the per-block (x, y) - effector (x, y)
// columns (16) go before the action. With behaviour.stride k only rows 0, k, 2k, ... and the last
// are kept, each carrying the sum of the actions up to the next kept row; with
// behaviour.block_tokens one row per block (start, end, displacement, identity; config.h) comes
// first. Empty, NaN/Inf, wrong widths or longer than max_steps -> clasp::Error (kInvalidArgument).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "models/config.h"
#include "models/nets/clasp_net.h"
#include "models/text/tokenizer.h"

namespace clasp::models {

/// A diagonal Gaussian embedding: mean and per-dimension standard deviation (embed_dim each).
struct GaussianEmbedding {
  std::vector<float> mean, sigma;
};

/// One trajectory for batched encoding (views; see the layout above).
struct BehaviourInput {
  std::span<const float> features;
  std::span<const float> actions;
  int steps = 0;  // T
};

class ClaspModel {
 public:
  /// A freshly initialised model (seeded) for training.
  static ClaspModel create(const ClaspConfig& config, Tokenizer tokenizer, int feature_dim,
                           uint64_t seed);
  /// Loads a model file; missing/corrupt/truncated/foreign files -> clasp::Error.
  static ClaspModel load(const std::string& path);
  /// Writes the model (and, with `train_state` non-null, the AdamW moments and that JSON for
  /// resuming) atomically.
  void save(const std::string& path, const nlohmann::json* train_state = nullptr) const;

  GaussianEmbedding encode_text(std::string_view text) const;
  std::vector<GaussianEmbedding> encode_texts(std::span<const std::string> texts) const;
  GaussianEmbedding encode_behaviour(std::span<const float> features,
                                     std::span<const float> actions, int T) const;
  std::vector<GaussianEmbedding> encode_behaviours(std::span<const BehaviourInput> inputs) const;

  int embed_dim() const { return config_.embed_dim; }
  int feature_dim() const { return feature_dim_; }
  bool distributional() const { return config_.distributional(); }

  // --- training access (models/train) ---------------------------------------------------------
  const ClaspConfig& config() const { return config_; }
  const Tokenizer& tokenizer() const { return tokenizer_; }
  ClaspNetT<float>& net() { return net_; }
  const ClaspNetT<float>& net() const { return net_; }
  /// Token ids of `text` (bos/eos, truncated to max_tokens).
  std::vector<int> tokens(std::string_view text) const;
  /// Validated step rows for one trajectory: (rows, config().behaviour_row_width(feature_dim)).
  MatF step_rows(std::span<const float> features, std::span<const float> actions, int T) const;
  /// Packs step matrices into a padded batch (B*Tmax, row width) and its layout.
  static void pack_steps(const std::vector<const MatF*>& steps, MatF& packed, SeqLayout& layout);
  /// Train state JSON saved with the model (empty object if none).
  const nlohmann::json& train_state() const;
  /// Loads the AdamW moments saved with the model into the net's parameters (resume).
  void restore_moments(const std::string& path);

 private:
  ClaspConfig config_;
  Tokenizer tokenizer_;
  int feature_dim_ = 0;
  ClaspNetT<float> net_;
  std::shared_ptr<nlohmann::json> train_state_;
};

}  // namespace clasp::models
