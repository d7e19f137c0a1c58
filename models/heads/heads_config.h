// The heads' configuration as the "aux" section of a model file's meta JSON (the file format keeps
// that key) and as a heads config file (experiments/configs/heads-default.json):
//   {
//     "lm":     {"dim":64, "layers":2, "heads":4, "ffn":128, "max_len":40},
//     "mapper": {"prefix_len":10, "layers":2, "heads":4, "ffn":128},
//     "prior":  {"couplings":4, "hidden":128, "hidden_layers":2, "temperature":1,
//                "normalise":false, "standardise":false, (generation's draws, when used:)
//                "resample":1, "reject_done":false, "min_action":0, "reach_steps":0,
//                "reach_distance":0.05, "horizon":0, "stop_threshold":0, "stop_patience":0},
//     "policy": {"hidden":128, "layers":6},
//     "done":   {"hidden":128, "layers":4, "threshold":0.5, "patience":2, "hold":true}, (optional: the done head)
//     "caption": {"rerank":true, "rerank_lm_weight":0}, (optional: how the captioner orders its n-best;
//                absent = the beam's order)
//     "train":  {"lm_steps":800, "lm_corpus":"train", "caption_steps":1500, "prior_steps":1500, "policy_steps":3000,
//                "batch_size":32, "lr":1e-3, "seed":1, "beta_align":1.0, "beta_caption":1.0,
//                "beta_policy":1.0, "policy_pairs":4, "policy_batch":128, "policy_lr":0,
//                "dart_episodes":0, "dart_noise":0.3, "dart_seed":3003, "dart_idle_steps":3,
//                "done_steps":0, "done_batch":512, "done_lr":0}
//   }
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "models/caption/captioner.h"
#include "models/caption/causal_lm.h"
#include "models/caption/mapper.h"
#include "models/clasp_model.h"
#include "models/policy/done_head.h"
#include "models/policy/policy.h"
#include "models/prior/real_nvp.h"

namespace clasp::heads {

struct HeadsTrainConfig {
  int lm_steps = 800;        // LM pre-training on the instruction corpus
  std::string lm_corpus = "train";  // what the LM pre-trains on (caption_training.h, lm_corpus())
  int caption_steps = 1500;  // mapper (prefix tuning) on sampled behaviour embeddings
  // Beyond the paper (docs/captioning.md): each row of a mapper batch is, with probability
  // caption_text_share, a text embedding z_l instead of z_b. In the aligned space the two are
  // interchangeable, so the mapper also learns the regions the text side of the space reaches. caption_text_corpus: "train" = z_l of the episode's own instruction;
  // "grammar" = z_l of a phrasing drawn from every label of the instruction grammar (the
  // "grammar" LM corpus: held-out label combinations included, held-out words not), text only,
  // never paired with a behaviour. caption_noise: std of Gaussian noise added to every z.
  double caption_text_share = 0.0;
  std::string caption_text_corpus = "train";
  double caption_noise = 0.0;
  // Beyond the paper: the text rows are moved across the modality gap before the mapper sees
  // them, z_l + mean(z_b - z_l) over the training episodes (scaled back to z_l's length), so the
  // text side teaches the mapper the region behaviour embeddings occupy.
  bool caption_text_shift = false;
  // What the mapper learns to say (beyond the paper): "instruction" = each row's own sentence
  // (the paper); "canonical" = one fixed phrasing of the row's command (canonical_phrasing), so
  // the decoder's probability for a command is not spread over its up to 50 phrasings and a beam
  // of 5 holds 5 commands, not 5 wordings of one.
  std::string caption_target = "instruction";
  int prior_steps = 1500;
  int policy_steps = 3000;
  int batch_size = 32;
  double lr = 1e-3;
  uint64_t seed = 1;
  // The paper's total loss b1 L_align + b2 L_caption + b3 L_pi. In joint training
  // (joint_training.h) all three reach the encoders; 0 turns a term off (the ablations; b1 = 0 with
  // b3 = 0 is the Seq2Seq baseline). On a frozen encoder (train_heads) the heads share no
  // parameters, so a beta would only rescale its head's gradient, which Adam undoes: there b2,
  // b3 only switch a head off (0).
  double beta_align = 1.0;
  double beta_caption = 1.0;
  double beta_policy = 1.0;
  int policy_pairs = 4;  // joint training: state-action pairs per episode per step for L_pi
  // Heads on a frozen encoder: the policy's own budget. State-action pairs per step (drawn
  // uniformly over all pairs) and learning rate (0: `lr`).
  int policy_batch = 128;
  double policy_lr = 0.0;
  // z_l = mu + eps * sigma every step (the paper's sampled text embedding) or mu alone.
  bool policy_sample_z = true;
  // What z the policy learns from: "text" (the paper: z_l) or "text+behaviour" (each pair of a
  // demonstration draws z_l or that episode's own behaviour embedding z_b with equal odds, so
  // the policy also decodes the behaviour embeddings the prior samples).
  std::string policy_z = "text";
  // Isotropic Gaussian noise (sd per dimension) added to each z the policy and the done head
  // learn from, length kept (beyond the paper): with collapsed encoder sigmas the "sampled" z_l
  // are the means, and the policy never sees the neighbourhood of a command a prior sample lands
  // in. 0: off.
  double policy_z_noise = 0.0;
  // What the prior p(z | s_0) is fitted to: "behaviour" (the paper: the behaviour embeddings z_b)
  // or "text" (the text embeddings z_l of the episodes' commands, the z the policy learned to
  // follow; in a perfectly aligned space the two coincide).
  std::string prior_z = "behaviour";
  // The prior learns from samples mu + eps * sigma of those embeddings (the paper's sampled z) or,
  // false, from their means alone: the unit-length points the policy follows at run time (with
  // this encoder's broad Gaussians a sample is mostly noise: docs/captioning.md).
  bool prior_sample_z = true;
  // Noise-injected demonstrations for the policy (policy/noisy_demos.h; beyond the paper): this
  // many extra train-split episodes, seed `dart_seed`, executed-action noise `dart_noise` (std,
  // units of the demonstrator's step). 0 episodes: clean demonstrations only, as the paper.
  int dart_episodes = 0;
  double dart_noise = 0.3;
  uint64_t dart_seed = 3003;
  int dart_idle_steps = 3;  // idle (zero-action) steps recorded after success, as sim's extra_steps
  // The done head (HeadsConfig::done; heads on a frozen encoder): steps of done_batch (state, done
  // label) pairs drawn uniformly over the clean and noise-injected demonstrations, learning rate
  // (0: `lr`).
  int done_steps = 0;
  int done_batch = 512;
  double done_lr = 0.0;
};

/// How generation draws a command from the prior (beyond the paper; heads::draw_prior_command):
/// up to `resample` draws from p(z | s_0), keeping the first that passes every enabled check, else
/// the last. Checks: `reject_done`: the done head must not already say done at s_0 (p(done | z,
/// s_0, s_0) < done.threshold); `min_action`: the policy's first normalised action |pi(z, s_0)| is
/// at least this; `reach_steps` > 0: the policy, imagined on the effector alone for that many
/// steps (policy::imagined_reach), brings the effector within `reach_distance` m of some block
/// centre. resample 1 (the default) is the paper's single draw.
struct PriorDrawConfig {
  int resample = 1;
  bool reject_done = false;
  double min_action = 0.0;
  int reach_steps = 0;
  double reach_distance = 0.05;
  bool any() const { return resample != 1 || reject_done || min_action > 0 || reach_steps > 0; }
};

/// How a prior-driven behaviour ends (beyond the paper; evaluate_generation, prior mode): at most
/// `horizon` control steps (0: the evaluation's horizon), and the done head's stop rule with
/// `stop_threshold` / `stop_patience` in place of the "done" section's (0: those). A prior sample
/// is a behaviour embedding, i.e. a behaviour of a training demonstration's length, and it names
/// no goal the done head was trained to recognise; text-conditioned generation keeps "done".
struct PriorRolloutConfig {
  int horizon = 0;
  double stop_threshold = 0;
  int stop_patience = 0;
  bool any() const { return horizon != 0 || stop_threshold != 0 || stop_patience != 0; }
};

struct HeadsConfig {
  caption::CausalLmConfig lm;       // vocab is set from the tokenizer
  caption::MapperConfig mapper;     // z_dim, dim set from the encoder and the LM
  prior::RealNvpConfig prior;  // dim, cond_dim set from the encoder and sim::kStateDim
  PriorDrawConfig prior_draw;  // read from and written to the "prior" section
  PriorRolloutConfig prior_rollout;  // likewise
  policy::PolicyConfig policy;  // z_dim, state_dim likewise
  policy::DoneHeadConfig done;  // enabled by a "done" section; z_dim, state_dim likewise
  caption::CaptionRerank caption;       // the "caption" section: what caption::caption_nbest serves (daemon, eval)
  HeadsTrainConfig train;

  /// Defaults sized for 2 cores (null JSON: all defaults); unknown keys or bad values -> clasp::Error naming the key.
  static HeadsConfig from_json(const nlohmann::json& j);
  /// from_json of a JSON file; an empty path gives the defaults. Unreadable file -> Error.
  static HeadsConfig load(const std::string& path);
  nlohmann::json to_json() const;
};
}  // namespace clasp::heads
