// Training the behaviour heads on a frozen CLASP encoder: the RealNVP prior p(z | s_0), the
// closed-loop policy pi(z, s_t) on L_pi and the optional done head, on clean and noise-injected
// demonstrations.
#pragma once

#include <vector>

#include "models/clasp_model.h"
#include "models/heads/heads.h"
#include "models/heads/training_data.h"

namespace clasp::heads {
/// Stage 3 alone: fits heads.prior to the behaviour embeddings of `episodes` (sampled when
/// `sample`, the distributional model; the means otherwise) given their start states.
void train_prior(Heads& heads, bool sample, const std::vector<EncodedEpisode>& episodes,
                 TrainStats* stats, bool progress);

/// Stage 4 alone: the policy on L_pi from text embeddings z_l (sampled when `sample`), on the
/// state-action pairs of `episodes` and `extra` (e.g. prepare_noisy_episodes), drawn uniformly;
/// Stage 5 (when the heads have a done head): its BCE on (z_l, s_0, s_t) -> done label, pairs
/// drawn uniformly over `episodes` and `extra` (train.done_steps x train.done_batch).
void train_policy_head(Heads& heads, bool sample, const std::vector<EncodedEpisode>& episodes,
                       TrainStats* stats, bool progress,
                       const std::vector<EncodedEpisode>& extra = {});
void train_done_head(Heads& heads, bool sample, const std::vector<EncodedEpisode>& episodes,
                     TrainStats* stats, bool progress, const std::vector<EncodedEpisode>& extra = {});
/// config.dart_episodes noise-injected demonstrations (policy/noisy_demos.h) with the text
/// embeddings of their instructions; only z_l, s0, states, actions and done are filled.
std::vector<EncodedEpisode> prepare_noisy_episodes(const models::ClaspModel& model,
                                               const HeadsTrainConfig& config);

}  // namespace clasp::heads
