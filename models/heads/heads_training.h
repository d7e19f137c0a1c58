// Training every head on a FROZEN, already trained CLASP encoder (models::ClaspModel): post-hoc
// heads for a model trained by the models core alone, and the heads an ablation switched off in
// joint training (joint_training.h trains the paper's total loss). Stages on embeddings the
// frozen encoders produce once (training_data.h):
// the frozen encoders produce once:
//   1. LM pre-training on every phrasing of the training episodes (next-token cross-entropy);
//      the LM is then frozen, as the paper's GPT-2.
//   2. L_caption: mapper only (prefix tuning), z_b = mu_b + eps * sigma_b sampled every step
//      (z_b = mu_b for a deterministic model), target = the episode's instruction.
//   3. The prior: -log p(z_b | s_0) with z_b sampled likewise, s_0 the start state vector.
//   4. L_pi: pi(z_l, s_t) against the demonstrator's normalised action, z_l a fresh sample of the
//      episode instruction's text Gaussian.
//   5. (optional) the done head: BCE of p(done | z_l, s_0, s_t) on the demonstrator's success
//      oracle, on the same clean and noise-injected demonstrations.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "models/heads/heads.h"
#include "models/heads/behaviour_training.h"
#include "models/heads/caption_training.h"
#include "models/heads/training_data.h"
#include "models/clasp_model.h"
#include "sim/episode_io.h"

namespace clasp::heads {

/// Replaces one head of trained heads by a fresh one trained as in train_heads, the others kept:
/// stage "done" (config.done, train.done_*; with the heads' own noise-injected demonstrations)
/// or "prior" (config.prior, train.prior_steps / prior_z / prior_sample_z, the prior draw rule),
/// or "policy" (config.policy, train.policy_* / dart_*, then the done head as for "done" when the
/// config has one, since it learns from the same z sources). Each head has its own initialisation
/// and sampling streams, so the result equals training all heads with the merged config.
/// Unknown stage, no "done" section for "done", width mismatch -> clasp::Error.
void retrain_heads(Heads& heads, const HeadsConfig& config, const std::string& stage,
                   const models::ClaspModel& model, const std::vector<EncodedEpisode>& episodes,
                   TrainStats* stats, bool progress);
/// Trains fresh heads (config.train) on `episodes`; `corpus` are the LM's sentences (token ids,
/// no BOS/EOS). Deterministic for a fixed seed and thread count. `progress` prints a bar.
Heads train_heads(const HeadsConfig& config, const models::ClaspModel& model,
                   const std::vector<EncodedEpisode>& episodes,
                   const std::vector<std::vector<int>>& corpus, TrainStats* stats,
                   bool progress);

}  // namespace clasp::heads
