// The Model over the real trained CLASP model (models/clasp_model.h) and, when sim/render is
// built, the frame encoder (sim/render/frame_encoder.h) for behaviours sent as PNG/JPEG frames.
// Captioning joins when models/ exposes its captioner through ClaspModel.
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include "models/clasp_model.h"
#include "server/engine.h"

namespace clasp::server {

class ClaspModelAdapter : public Model {
 public:
  /// Loads the CLASPMDL file at `path` (throws clasp::Error naming the fault).
  explicit ClaspModelAdapter(const std::string& path);
  ~ClaspModelAdapter() override;
  std::string version() const override { return version_; }
  uint32_t embed_dim() const override { return static_cast<uint32_t>(model_.embed_dim()); }
  uint32_t feature_dim() const override { return static_cast<uint32_t>(model_.feature_dim()); }
  api::Embedding encode_text(std::string_view text) override;
  api::Embedding encode_behaviour(std::span<const float> features, std::span<const float> actions,
                                  uint32_t steps) override;
  std::vector<float> encode_frames(const std::vector<std::vector<uint8_t>>& frames) override;

 private:
  models::ClaspModel model_;
  std::string version_;
  struct Frames;
  std::unique_ptr<Frames> frames_;  // null without sim/render
};

}  // namespace clasp::server
