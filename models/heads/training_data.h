// What the heads train on: each episode encoded once by the frozen CLASP encoders (EncodedEpisode),
// and the loss figures a training run reports (TrainStats).
#pragma once

#include <optional>
#include <vector>

#include "models/clasp_model.h"
#include "sim/episode_io.h"

namespace clasp::heads {
/// Per-episode inputs the heads train on, computed once with the frozen encoders.
struct EncodedEpisode {
  models::MatF z_b_mu, z_b_sigma;      // (1, D) behaviour embedding
  models::MatF z_l_mu, z_l_sigma;      // (1, D) text embedding of the instruction
  std::vector<int> caption;            // instruction token ids, no BOS/EOS
  std::optional<sim::SemanticLabel> label;  // the caption's command (caption_target "canonical")
  models::MatF s0;                     // (1, kStateDim)
  models::MatF states, actions;        // (T, kStateDim), (T, 2) normalised
  models::MatF done;                   // (T, 1) the done head's labels (policy::episode_done_labels)
};

/// Encodes `data` with `model` (feature width checked; bad episodes -> clasp::Error).
std::vector<EncodedEpisode> encode_episodes(const models::ClaspModel& model,
                                             const sim::Dataset& data);

struct TrainStats {
  double lm_loss = 0, caption_loss = 0, prior_nll = 0, policy_loss = 0;  // last-100-step means
  double lm_loss_first = 0, caption_loss_first = 0, prior_nll_first = 0, policy_loss_first = 0;
  double done_loss = 0, done_loss_first = 0;  // the done head's BCE (policy.done)
};
}  // namespace clasp::heads
