// The model + training configuration, read from JSON (experiments/configs/*.json). Every field has a
// default sized for the 2-core machine; experiments/configs/clasp-paper.json holds the paper's sizes.
//   {
//     "variant": "distributional" | "deterministic",
//     "embed_dim": 64,                       // D of mu and sigma (paper: 512)
//     "text":      {"d_model":64, "layers":2, "heads":2, "ffn":128, "dropout":0.1, "max_tokens":32,
//                   "unk_dropout":0.0},  // training: share of words replaced by <unk>
//     "behaviour": {"d_model":64, "layers":2, "heads":2, "ffn":128, "dropout":0.1, "max_steps":512,
//                   "deltas":false,      // also feed each step's change since the first state
//                   "effector_relative":false,   // and each block's position minus the effector's
//                   "stride":1,          // keep every stride-th step (actions averaged over it)
//                   "block_tokens":false,  // one input row per block: start, end, identity
//                   "step_features":"all"},  // or "effector": step rows without block columns
//     "head": {"hidden":128, "sigma":"softplus"|"exp", "normalize_mean":true, "sigma_init_raw":-3,
//              "sigma_detach":false},  // sigma's gradient stops at the head's last layer
//     "loss": {"temperature":0.07, "learn_temperature":true, "kl_weight":0.0,
//              "samples":1},  // reparameterised samples per side averaged in the CLIP term
//     "train": {"epochs":40, "batch_size":64, "lr":1e-3, "min_lr_ratio":0.05, "warmup_steps":100,
//               "decay":"cosine", "weight_decay":0.01, "clip_norm":1.0, "threads":2,
//               "seed":1, "checkpoint_every":5, "length_buckets":0, "hard_negative_group":0,
//               "episodes":0, "text_negatives":0, "text_negatives_after":0}
//   }
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "models/nets/clasp_net.h"
#include "models/optim/adamw.h"

namespace clasp::models {

struct TrainConfig {
  int epochs = 40;
  int batch_size = 64;       // episodes per step (the contrastive batch)
  double lr = 1e-3;          // peak learning rate
  double min_lr_ratio = 0.05;
  int warmup_steps = 100;
  std::string decay = "cosine";
  double weight_decay = 0.01;
  double clip_norm = 1.0;
  int threads = 2;           // Eigen/OpenMP threads: results are deterministic per count
  uint64_t seed = 1;
  int checkpoint_every = 5;  // epochs between checkpoints (and the last epoch)
  // > 0: batches are cut from runs of length_buckets * batch_size shuffled episodes sorted by
  // length (then the batches are shuffled), so a batch pads to a similar length, not to its
  // longest outlier. 0: plain shuffled batches.
  int length_buckets = 0;
  // > 0: batches are made of groups of this many episodes sharing the task family and pushed
  // block (models/train/batch_order.h): in-batch negatives that differ only in the target.
  int hard_negative_group = 0;
  // > 0: clasp-train uses only the first this many episodes of its --data (episode i of a split
  // depends only on (seed, i), so the first N of a larger set ARE the N-episode set).
  int episodes = 0;
  // > 0 (beyond the paper): each episode of a batch brings this many near-miss commands as extra
  // text negatives: commands about its pushed block that the behaviour did not achieve
  // (models/train/text_negatives.h).
  int text_negatives = 0;
  // With text_negatives: the number of epochs trained without them before they join (a
  // curriculum: the plain contrastive task first, the near misses once it is learnt). 0 = from
  // the first epoch.
  int text_negatives_after = 0;
};

struct ClaspConfig {
  std::string variant = "distributional";
  int embed_dim = 64;
  TransformerConfig text{64, 2, 2, 128, 0.1};
  int max_tokens = 32;
  // Training only: each word of a training text becomes <unk> with this probability
  // (models/train/word_dropout.h).
  double text_unk_dropout = 0.0;
  TransformerConfig behaviour{64, 2, 2, 128, 0.1};
  int max_steps = 512;       // longest accepted trajectory (steps)
  // Behaviour input rows [f_t, f_t - f_0, a_t] instead of [f_t, a_t]: what moved, and how far, is
  // then a linear read-out of every row rather than something attention must learn to subtract.
  bool behaviour_deltas = false;
  // Also append, per block, its (x, y) minus the effector's (x, y) (0 for invisible blocks): at
  // the end of a push the effector sits at the pushed block, so where that block ended relative
  // to the others is a linear read-out. Needs the sim::state_vector layout (feature_dim 42; the
  // frame encoder writes the same layout).
  bool behaviour_effector_relative = false;
  // Keep every stride-th step row (and the final state); each kept row's action is the sum of
  // the actions it stands for over the stride. Attention and the per-row MLPs cost ~1/stride.
  int behaviour_stride = 1;
  // Prepend one row per block (sim::kNumBlocks) to the step rows: the block's start and end
  // [x, y, cos, sin, visible], its displacement and a one-hot of its identity, in columns of
  // their own (step rows leave them 0 and block rows leave the step columns 0). The same
  // weights read every block, so "a block moved next to another" is learned once for all
  // pairs instead of per column pair, which held-out (pushed, anchor) combinations need.
  bool behaviour_block_tokens = false;
  // Also give each block token its offset to every other block, at the start and at the end
  // (block b's row: start_b - start_j and end_b - end_j for each block j, (x, y), 0 where either
  // block is off the board). The target of every anchored family is such an offset of the pushed
  // block (block2block: a short end offset; block-relative: an end offset in a direction;
  // separate: a start offset that grows), so attending to the moved block's token reads it,
  // instead of attention first having to pair two block tokens. Needs block_tokens.
  bool behaviour_block_relations = false;
  // "all": a step row holds the whole state; "effector": only the effector's (x, y), so the
  // blocks enter through the block tokens alone (needs block_tokens).
  std::string behaviour_step_features = "all";
  int head_hidden = 128;
  std::string sigma = "softplus";
  bool normalize_mean = true;
  double sigma_init_raw = -3.0;
  // Stop the sigma half's gradient at the head's last layer (GaussianHeadConfig::sigma_detach).
  bool sigma_detach = false;
  double temperature = 0.07;
  bool learn_temperature = true;
  double kl_weight = 0.0;
  int samples = 1;
  TrainConfig train;

  bool distributional() const { return variant == "distributional"; }
  /// The network configuration for a vocabulary and a per-step feature width.
  ClaspNetConfig net_config(int vocab, int feature_dim) const;
  /// Width of one behaviour input row for a per-step feature width (step and block columns).
  int behaviour_row_width(int feature_dim) const;
  /// The step columns of a row: [features (, deltas)(, effector-relative), action].
  int behaviour_step_width(int feature_dim) const;
  /// The state columns a step row reads: feature_dim, or 2 with step_features "effector".
  int behaviour_step_feature_width(int feature_dim) const;
  /// Block-token columns: start and end [x, y, cos, sin, visible], displacement (x, y), a
  /// one-hot of the block (sim::kNumBlocks) and a 1 marking the row as a block.
  static constexpr int kBlockTokenWidth = 5 + 5 + 2 + 8 + 1;
  /// Block-relation columns (behaviour.block_relations): per other block, start and end (x, y).
  static constexpr int kBlockRelationWidth = 4 * 8;

  /// Parses and validates (unknown keys and bad values -> clasp::Error naming the key).
  static ClaspConfig from_json(const nlohmann::json& j);
  static ClaspConfig load(const std::string& path);
  nlohmann::json to_json() const;
};

}  // namespace clasp::models
