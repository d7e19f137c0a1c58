// Training the auxiliary heads on a FROZEN, already trained CLASP encoder (models::ClaspModel):
// post-hoc heads for a model trained by the models core alone, and the heads an ablation switched
// off in joint training (joint_train.h trains the paper's total loss). Four stages on embeddings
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

#include "models/caption/aux_heads.h"
#include "models/clasp_model.h"
#include "sim/episode_io.h"

namespace clasp::caption {

/// Per-episode inputs the heads train on, computed once with the frozen encoders.
struct AuxEpisode {
  models::MatF z_b_mu, z_b_sigma;      // (1, D) behaviour embedding
  models::MatF z_l_mu, z_l_sigma;      // (1, D) text embedding of the instruction
  std::vector<int> caption;            // instruction token ids, no BOS/EOS
  std::optional<sim::SemanticLabel> label;  // the caption's command (caption_target "canonical")
  models::MatF s0;                     // (1, kStateDim)
  models::MatF states, actions;        // (T, kStateDim), (T, 2) normalised
  models::MatF done;                   // (T, 1) the done head's labels (policy::episode_done_labels)
};

/// Encodes `data` with `model` (feature width checked; bad episodes -> clasp::Error).
std::vector<AuxEpisode> prepare_aux_episodes(const models::ClaspModel& model,
                                             const sim::Dataset& data);

struct AuxTrainStats {
  double lm_loss = 0, caption_loss = 0, prior_nll = 0, policy_loss = 0;  // last-100-step means
  double lm_loss_first = 0, caption_loss_first = 0, prior_nll_first = 0, policy_loss_first = 0;
  double done_loss = 0, done_loss_first = 0;  // the done head's BCE (policy.done)
};

/// Every phrasing the instruction grammar gives every label (sim::all_labels), held-out label
/// combinations included, phrasings with a held-out word left out (sim::phrasing_held_out), with
/// the label each phrases (labels[i] of sentences[i]).
struct GrammarPhrasings {
  std::vector<std::string> sentences;
  std::vector<sim::SemanticLabel> labels;
};
GrammarPhrasings grammar_phrasings();
/// grammar_phrasings().sentences.
std::vector<std::string> grammar_sentences();

/// The LM's pre-training sentences as token ids (no BOS/EOS), by `kind` (AuxTrainConfig::lm_corpus):
///   "train":   every phrasing of every episode of `data` (the training split's phrasings, each
///              label as often as it occurs in the data); held-out labels never appear;
///   "grammar": every phrasing the instruction grammar produces for every label (sim::all_labels),
///              held-out label combinations included, without the phrasings that use a held-out
///              word (those words are not in the tokenizer). Text only, never paired with a
///              behaviour: the stand-in for GPT-2's web-scale pre-training text.
/// Unknown kind -> clasp::Error.
std::vector<std::vector<int>> lm_corpus(const std::string& kind, const models::Tokenizer& tokenizer,
                                        const sim::Dataset& data);

/// Stage 1 alone: pre-trains heads.lm on `corpus` (token ids, no BOS/EOS); the caller then keeps
/// it frozen. Seeded by heads.config.train.seed.
void pretrain_lm(AuxHeads& heads, const std::vector<std::vector<int>>& corpus,
                 AuxTrainStats* stats, bool progress);
/// Stage 3 alone: fits heads.prior to the behaviour embeddings of `episodes` (sampled when
/// `sample`, the distributional model; the means otherwise) given their start states.
void train_prior(AuxHeads& heads, bool sample, const std::vector<AuxEpisode>& episodes,
                 AuxTrainStats* stats, bool progress);

/// The one phrasing of `label` a "canonical" captioner says (AuxTrainConfig::caption_target): the
/// first of sim::all_phrasings(label) without a held-out word.
std::string canonical_phrasing(const sim::SemanticLabel& label);
/// What the mapper learns to say (token ids, no BOS/EOS) for a row with its own caption (token
/// ids) and the label of its command, if known.
using CaptionTargetFn = std::function<std::vector<int>(
    const std::vector<int>& caption, const std::optional<sim::SemanticLabel>& label)>;
/// train.caption_target as a CaptionTargetFn in `tokenizer`'s ids: empty for "instruction" (each
/// row's own caption), the canonical_phrasing of the row's label for "canonical" (a row without a
/// label -> clasp::Error when it is asked for).
CaptionTargetFn caption_target_fn(const AuxTrainConfig& config, const models::Tokenizer& tokenizer);

/// Stage 2 alone: the mapper on the caption loss through the frozen LM (z_b sampled when `sample`).
/// With train.caption_text_share > 0 a share of the rows are text embeddings z_l with their
/// captions: of `texts` (prepare_caption_texts) when given, else of the episodes' instructions.
/// `target`, when given, maps each row's caption to the sentence the mapper learns (caption_target_fn).
void train_caption_head(AuxHeads& heads, bool sample, const std::vector<AuxEpisode>& episodes,
                        AuxTrainStats* stats, bool progress,
                        const std::vector<AuxEpisode>& texts = {},
                        const CaptionTargetFn& target = {});
/// The text-only caption pairs of train.caption_text_corpus "grammar" (every grammar_sentences()
/// phrasing with its text embedding; only z_l, caption and label filled); empty for "train" or
/// share 0.
std::vector<AuxEpisode> prepare_caption_texts(const models::ClaspModel& model,
                                              const AuxTrainConfig& config);
/// Stage 4 alone: the policy on L_pi from text embeddings z_l (sampled when `sample`), on the
/// state-action pairs of `episodes` and `extra` (e.g. prepare_noisy_episodes), drawn uniformly;
/// Stage 5 (when the heads have a done head): its BCE on (z_l, s_0, s_t) -> done label, pairs
/// drawn uniformly over `episodes` and `extra` (train.done_steps x train.done_batch).
void train_policy_head(AuxHeads& heads, bool sample, const std::vector<AuxEpisode>& episodes,
                       AuxTrainStats* stats, bool progress,
                       const std::vector<AuxEpisode>& extra = {});
void train_done_head(AuxHeads& heads, bool sample, const std::vector<AuxEpisode>& episodes,
                     AuxTrainStats* stats, bool progress, const std::vector<AuxEpisode>& extra = {});
/// Replaces one head of trained heads by a fresh one trained as in train_aux, the others kept:
/// stage "done" (config.done, train.done_*; with the heads' own noise-injected demonstrations)
/// or "prior" (config.prior, train.prior_steps / prior_z / prior_sample_z, the prior draw rule),
/// or "policy" (config.policy, train.policy_* / dart_*, then the done head as for "done" when the
/// config has one, since it learns from the same z sources). Each head has its own initialisation
/// and sampling streams, so the result equals training all heads with the merged config.
/// Unknown stage, no "done" section for "done", width mismatch -> clasp::Error.
void retrain_heads(AuxHeads& heads, const AuxConfig& config, const std::string& stage,
                   const models::ClaspModel& model, const std::vector<AuxEpisode>& episodes,
                   AuxTrainStats* stats, bool progress);
/// config.dart_episodes noise-injected demonstrations (policy/noisy_demos.h) with the text
/// embeddings of their instructions; only z_l, s0, states, actions and done are filled.
std::vector<AuxEpisode> prepare_noisy_episodes(const models::ClaspModel& model,
                                               const AuxTrainConfig& config);

/// Trains fresh heads (config.train) on `episodes`; `corpus` are the LM's sentences (token ids,
/// no BOS/EOS). Deterministic for a fixed seed and thread count. `progress` prints a bar.
AuxHeads train_aux(const AuxConfig& config, const models::ClaspModel& model,
                   const std::vector<AuxEpisode>& episodes,
                   const std::vector<std::vector<int>>& corpus, AuxTrainStats* stats,
                   bool progress);

}  // namespace clasp::caption
