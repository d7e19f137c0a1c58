// The Model over the real trained CLASP model (models/clasp_model.h) and, for a model whose
// features are the simulator's state vector, the frame encoder (sim/render/frame_encoder.h) for
// behaviours sent as PNG/JPEG frames. With a captioner file (the captioning heads trained on the
// same model, or a model file bundling them), caption() runs the causal LM + mapper beam search
// on an embedding's mean.
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include "models/clasp_model.h"
#include "server/engine.h"

namespace clasp::server {

class ClaspModelAdapter : public Model {
 public:
  /// Loads the CLASPMDL file at `path` and, when `captioner_path` is not empty, the captioning heads
  /// there (throws clasp::Error naming the fault; heads of another vocabulary or width are refused).
  explicit ClaspModelAdapter(const std::string& path, const std::string& captioner_path = "");
  ~ClaspModelAdapter() override;
  std::string version() const override { return version_; }
  uint32_t embed_dim() const override { return static_cast<uint32_t>(model_.embed_dim()); }
  uint32_t feature_dim() const override { return static_cast<uint32_t>(model_.feature_dim()); }
  api::Embedding encode_text(std::string_view text) override;
  api::Embedding encode_behaviour(std::span<const float> features, std::span<const float> actions,
                                  uint32_t steps) override;
  std::vector<float> encode_frames(const std::vector<std::vector<uint8_t>>& frames) override;
  bool can_caption() const override { return heads_ != nullptr; }
  bool reranks() const;
  /// Beam search (width `beam`, length penalty 1 as in docs/captioning.md) from z's mean (D). With
  /// the heads' "caption" section on (caption.rerank), the whole beam is re-ranked in the aligned
  /// space (cos(z, text embedding of the caption) + W x mean token log-prob) and the best n_best
  /// come back in that order; without it (older heads) the n_best by summed log-probability,
  /// highest first. log_prob is the summed log-probability either way. max_length is capped at
  /// what the LM's positions allow after the mapper's prefix (lm.max_len - prefix_len).
  /// reranks() says which order this captioner serves. beam, n_best <= beam and max_length are
  /// >= 1 (the service validated them; an adapter called otherwise aborts).
  std::vector<api::Caption> caption(const api::Embedding& z, uint32_t beam, uint32_t n_best,
                                    uint32_t max_length) override;

 private:
  models::ClaspModel model_;
  std::string version_;
  struct Frames;
  std::unique_ptr<Frames> frames_;  // null unless the features are the simulator's state
  struct Heads;
  std::unique_ptr<Heads> heads_;    // null without a captioner
};

}  // namespace clasp::server
