// The captioner: a frozen causal LM prefixed by the mapper, decoded with beam search or greedily.
// Also the automatic caption accuracy of the issue: a generated caption is parsed back to a
// semantic label with the instruction grammar (sim::parse_instruction) and compared with the
// episode's true label (the paper judged captions by hand).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "models/caption/beam_search.h"
#include "models/caption/mapper.h"
#include "models/text/tokenizer.h"
#include "sim/episode.h"

namespace clasp::caption {

/// The next-token step of the decoder after a fixed prefix (K, C): prefixes of generated tokens
/// t_1..t_n (no BOS) become inputs [prefix; BOS, t_1..t_n] and the last row's log-softmax is
/// returned. The LM and prefix must outlive the callback.
StepFn prefix_step(const CausalLm& lm, const models::MatF& prefix);
/// The same step with a key/value cache (CausalLm::forward_append): it keeps the decoder state of
/// every prefix it was last called with, so a prefix that extends one of them by a token costs one
/// new position instead of the whole sequence (any other prefix is rebuilt from the fixed prefix).
/// Log-probabilities equal prefix_step's up to float round-off. Used by caption_beam and
/// caption_greedy; prefix_step stays as the reference it is tested against.
StepFn cached_prefix_step(const CausalLm& lm, const models::MatF& prefix);

/// Beam-search captions (token ids, EOS included when finished) for one embedding z (1, Dz).
std::vector<Hypothesis> caption_beam(const CausalLm& lm, const Mapper& mapper,
                                     const models::MatF& z, const BeamOptions& options);
/// Greedy caption for one embedding z (1, Dz).
Hypothesis caption_greedy(const CausalLm& lm, const Mapper& mapper, const models::MatF& z,
                          int max_length);

/// The decoder's own log-probability of given captions (token ids, end token excluded) from one
/// embedding z (1, Dz), by teacher forcing: each comes back as a finished Hypothesis (the end
/// token appended and scored, score = log_prob), in the order given. Lets candidates the beam did
/// not propose (e.g. retrieved phrasings) compete with it under rerank_hypotheses.
std::vector<Hypothesis> score_captions(const CausalLm& lm, const Mapper& mapper, const models::MatF& z,
                                       const std::vector<std::vector<int>>& captions);

/// Text embeddings (N, D) of N captions given as token ids (EOS excluded): the CLASP text encoder's
/// means, for rerank_hypotheses.
using TextEmbedFn = std::function<models::MatF(const std::vector<std::vector<int>>& captions)>;
/// Re-ranks decoded hypotheses in the aligned space (beyond the paper): the caption of each
/// hypothesis (tokens up to EOS) is embedded by `embed`, and the hypotheses are ordered by
///   score = cos(z, embed(caption)) + lm_weight * (log_prob / length)
/// (z (1, D), the behaviour embedding they were decoded from); `score` is overwritten with it,
/// ties keep the beam's order. The decoder proposes, the shared space judges. Empty in, empty out;
/// a width mismatch or non-finite z -> clasp::Error.
std::vector<Hypothesis> rerank_hypotheses(std::vector<Hypothesis> hyps, const models::MatF& z,
                                          const TextEmbedFn& embed, double lm_weight);

/// How a captioner orders its n-best (heads::HeadsConfig::caption, the heads' "caption" section).
/// Off (the default, also for heads files without the section): the beam's own order. On: the
/// beam's whole n-best re-ranked by rerank_hypotheses with this LM weight.
struct CaptionRerank {
  bool enabled = false;
  double lm_weight = 0.0;
  /// (With enabled.) Captions the instruction grammar parses come before those it does not, each
  /// group in the re-ranked order: a sentence that is no instruction ("push the red moon next to
  /// the red moon") is never served while the beam holds one that is.
  bool well_formed_first = false;
};
/// A hypothesis' words: its tokens up to (not including) the end token.
std::vector<int> caption_words(const std::vector<int>& tokens);
/// Whether a caption (token ids, EOS excluded) is an instruction of the grammar.
using CaptionParsesFn = std::function<bool(const std::vector<int>& caption)>;
/// CaptionParsesFn of `tokenizer`'s captions under sim::parse_instruction.
CaptionParsesFn grammar_parser(const models::Tokenizer& tokenizer);
/// The captions a captioner serves for z (1, Dz): beam search with `options`, then, when `rerank`
/// is on, every one of the beam_width finished hypotheses re-ranked in the aligned space (`embed`
/// embeds their captions) and the best options.n_best kept. One code path for the daemon and the
/// evaluation, so Table II's re-ranked cell is what the daemon serves.
/// `parses` is needed only with rerank.well_formed_first.
std::vector<Hypothesis> caption_nbest(const CausalLm& lm, const Mapper& mapper,
                                      const models::MatF& z, const BeamOptions& options,
                                      const CaptionRerank& rerank, const TextEmbedFn& embed,
                                      const CaptionParsesFn& parses = {});

/// Outcome of judging one generated caption against a true instruction.
struct CaptionJudgement {
  std::string text;     // decoded caption
  bool well_formed = false;  // parses to a label under the instruction grammar
  bool correct = false;      // ... and that label equals the true one
  // Per field of the label (false when not well-formed): the task family, the pushed block, and
  // the rest of the label (anchor block, location or direction, avoid set: "target").
  bool family = false, block = false, target = false;
  std::optional<sim::SemanticLabel> label;  // the caption's label, when well-formed
};
/// Decodes `tokens` with `tokenizer` and parses both it and `true_instruction` with the
/// instruction grammar; an unparseable true instruction is a caller error.
CaptionJudgement judge_caption(const models::Tokenizer& tokenizer, const std::vector<int>& tokens,
                               const std::string& true_instruction);

}  // namespace clasp::caption
