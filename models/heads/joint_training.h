// Joint training of CLASP and its auxiliary heads with the paper's total loss
//   L = b1 L_align + b2 L_caption + b3 L_pi
// (b1..b3 = HeadsTrainConfig::beta_align/caption/policy). Stages:
//   1. the causal LM is pre-trained on the training phrasings, then frozen (as the paper's GPT-2);
//   2. epochs over the successful episodes (the models trainer's recipe: shuffled, one random
//      phrasing per episode, the CLASP config's batch, learning-rate schedule, AdamW and thread count); each
//      step the CLASP net computes L_align on the batch, and through its AuxLoss hook the caption
//      loss on the behaviour samples z_b (target: the sampled phrasing) and the policy loss on the
//      text samples z_l (policy_pairs state-action pairs of each episode); one AdamW step updates
//      both encoders, the temperature, the mapper and the policy; with the CLASP config's
//      train.text_negatives, L_align also gets the models trainer's near-miss text negatives;
//   3. the RealNVP prior is fitted on the final model's behaviour embeddings (it is not part of
//      the paper's total loss).
// b1 = 0, b3 = 0 on the deterministic variant is the Seq2Seq baseline: the behaviour encoder
// trained by the caption loss alone, no aligned space.
#pragma once

#include <string>
#include <vector>

#include "models/heads/heads.h"
#include "models/heads/heads_training.h"
#include "models/clasp_model.h"
#include "sim/episode_io.h"

namespace clasp::heads {

struct JointEpoch {
  int epoch = 0;  // 1-based
  double total = 0, align = 0, caption = 0, policy = 0;  // means over the epoch's steps
  double seconds = 0;
};

struct JointRun {
  std::string log_path;  // JSON lines, one per epoch ("" = none)
  bool progress = true;
};

/// Trains `model` (in place, from its current parameters, usually freshly created) and fresh heads
/// on `data`. Deterministic for fixed seeds (model.config().train.seed, config.train.seed) and
/// thread count. `epochs` gets the per-epoch means.
Heads train_joint(models::ClaspModel& model, const HeadsConfig& config, const sim::Dataset& data,
                     const JointRun& run, std::vector<JointEpoch>* epochs, TrainStats* stats);

}  // namespace clasp::heads
