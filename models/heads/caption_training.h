// Training the captioner on a frozen CLASP encoder: the LM's pre-training corpus and stage, and
// the mapper's caption loss through the frozen LM (prefix tuning), with what it learns to say.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "models/clasp_model.h"
#include "models/heads/heads.h"
#include "models/heads/training_data.h"
#include "sim/episode_io.h"

namespace clasp::heads {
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

/// The LM's pre-training sentences as token ids (no BOS/EOS), by `kind` (HeadsTrainConfig::lm_corpus):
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
void pretrain_lm(Heads& heads, const std::vector<std::vector<int>>& corpus,
                 TrainStats* stats, bool progress);
/// The one phrasing of `label` a "canonical" captioner says (HeadsTrainConfig::caption_target): the
/// first of sim::all_phrasings(label) without a held-out word.
std::string canonical_phrasing(const sim::SemanticLabel& label);
/// What the mapper learns to say (token ids, no BOS/EOS) for a row with its own caption (token
/// ids) and the label of its command, if known.
using CaptionTargetFn = std::function<std::vector<int>(
    const std::vector<int>& caption, const std::optional<sim::SemanticLabel>& label)>;
/// train.caption_target as a CaptionTargetFn in `tokenizer`'s ids: empty for "instruction" (each
/// row's own caption), the canonical_phrasing of the row's label for "canonical" (a row without a
/// label -> clasp::Error when it is asked for).
CaptionTargetFn caption_target_fn(const HeadsTrainConfig& config, const models::Tokenizer& tokenizer);

/// Stage 2 alone: the mapper on the caption loss through the frozen LM (z_b sampled when `sample`).
/// With train.caption_text_share > 0 a share of the rows are text embeddings z_l with their
/// captions: of `texts` (prepare_caption_texts) when given, else of the episodes' instructions.
/// `target`, when given, maps each row's caption to the sentence the mapper learns (caption_target_fn).
void train_caption_head(Heads& heads, bool sample, const std::vector<EncodedEpisode>& episodes,
                        TrainStats* stats, bool progress,
                        const std::vector<EncodedEpisode>& texts = {},
                        const CaptionTargetFn& target = {});
/// The text-only caption pairs of train.caption_text_corpus "grammar" (every grammar_sentences()
/// phrasing with its text embedding; only z_l, caption and label filled); empty for "train" or
/// share 0.
std::vector<EncodedEpisode> prepare_caption_texts(const models::ClaspModel& model,
                                              const HeadsTrainConfig& config);
}  // namespace clasp::heads
