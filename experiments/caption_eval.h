// Evaluation of the captioner (the paper's Table II, measured automatically): each episode's
// behaviour embedding (its mean) is captioned by beam search, the caption parsed with the
// instruction grammar and compared with the episode's label and with what the behaviour did;
// beside it, retrieval of the nearest grammar phrasing, a k-NN probe of the label fields and the
// captioner's ceiling with a perfect encoder.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "models/caption/captioner.h"
#include "models/clasp_model.h"
#include "models/heads/heads.h"
#include "sim/episode_io.h"

namespace clasp::experiments {

struct CaptionExample {
  std::string truth, caption;
  bool well_formed = false, correct = false;
  bool family = false, block = false, target = false;  // per-field judgement (caption::CaptionJudgement)
  // Judged by what the behaviour did, not by its label (sim::label_describes): the caption's
  // command, posed at the episode's first state, is achieved at its last. The paper judged its
  // captions by watching the behaviour; this is the automatic stand-in.
  bool describes = false;
  int describing_labels = 0;    // how many grammar labels describe it (its own among them)
  std::string truth_label, caption_label;  // SemanticLabel::key(); caption_label empty if unparsed
  bool held_out_label = false;  // the episode's label is a held-out combination (sim::label_held_out)
  // The true label is among the captioner's hypotheses (its whole beam, plus any retrieved
  // phrasings): the ceiling of every ordering of them.
  bool in_beam = false;
  double log_prob = 0;
  /// The share of all grammar labels that describe this episode (a random label's chance).
  double chance_describes() const;
  /// 1 / describing_labels: the chance that a random one of the describing labels is the truth.
  double uniform_describer() const { return describing_labels > 0 ? 1.0 / describing_labels : 0.0; }
};
struct CaptionEval {
  int episodes = 0, correct = 0, well_formed = 0;
  int family = 0, block = 0, target = 0;  // captions with that label field right
  int describes = 0;                      // captions that describe what the behaviour did
  int in_beam = 0;                        // episodes whose hypotheses hold the true label
  double chance_describes = 0;            // sum over episodes of CaptionExample::chance_describes()
  double uniform_describer = 0;           // sum over episodes of CaptionExample::uniform_describer()
  std::vector<CaptionExample> examples;  // every episode, in dataset order
  double accuracy() const { return share(correct); }
  /// What naming a uniformly random grammar label would score on `describes`.
  double chance_describes_share() const { return episodes ? chance_describes / episodes : 0; }
  /// The exact-label accuracy of a captioner whose every caption describes the behaviour, naming
  /// one of the labels that do uniformly at random: how far "describes" is from the exact label
  /// when nothing in the behaviour tells the commanded label from the other true descriptions.
  double uniform_describer_exact() const { return episodes ? uniform_describer / episodes : 0; }
  double well_formed_share() const { return share(well_formed); }
  double share(int n) const { return episodes ? double(n) / episodes : 0; }
  void add(CaptionExample ex);
  /// Accuracy and "describes" per half of the split: held-out label combinations, seen labels.
  nlohmann::json by_subgroup() const;
  nlohmann::json to_json(size_t max_examples = 20) const;
};
/// How evaluate_captions decodes (the paper: beam search from the behaviour embedding's mean).
struct CaptionOptions {
  int beam = 5, max_length = 24;
  double length_penalty = 1;  // alpha of the beam's score log_prob / length^alpha
  /// Set: the beam's whole n-best is re-ranked in the aligned space (caption::caption_nbest with
  /// text_embedder(model) and this LM weight) and its best is judged. Unset: the beam's best.
  /// (`clasp-eval caption` sets it from the heads' "caption" section unless told otherwise.)
  std::optional<double> rerank_lm_weight;
  /// With re-ranking: grammar-parsed captions first (caption::CaptionRerank::well_formed_first).
  bool well_formed_first = false;
  /// > 0: decode from z' = the softmax(cos / T)-weighted mean of the text embeddings of every
  /// grammar_sentences() phrasing (normalised) instead of z_b itself, T this temperature: the
  /// behaviour embedding projected onto the text side of the space (as DeCap), for a mapper
  /// trained on text embeddings.
  double project_temperature = 0;
  /// > 0 (with re-ranking): the `retrieved` grammar phrasings nearest to z_b (PhrasingIndex) join
  /// the beam's hypotheses, scored by the decoder's own log-probability (caption::score_captions), before
  /// the re-ranking judges them all: retrieval proposes beside the decoder (beyond the paper).
  int retrieved = 0;
};
/// Captions every episode of `data`.
CaptionEval evaluate_captions(const models::ClaspModel& model, const heads::Heads& heads,
                              const sim::Dataset& data, const CaptionOptions& options);
/// The paper's decoding: beam `beam`, at most `max_length` tokens.
CaptionEval evaluate_captions(const models::ClaspModel& model, const heads::Heads& heads,
                              const sim::Dataset& data, int beam, int max_length);

/// The model's text encoder as caption::rerank_hypotheses' embedder (means of the decoded captions).
caption::TextEmbedFn text_embedder(const models::ClaspModel& model);

/// A captioner without a decoder (a diagnostic beside the paper's): each episode's behaviour
/// embedding (mean) takes the phrasing whose text embedding (mean) is nearest by cosine among
/// every phrasing the instruction grammar gives every label (sim::all_labels), held-out label
/// combinations included and phrasings with held-out words left out (as the "grammar" LM corpus).
/// Retrieval in the aligned space, judged as evaluate_captions.
CaptionEval retrieve_captions(const models::ClaspModel& model, const sim::Dataset& data);

/// retrieve_captions' candidates: every grammar phrasing without held-out words, its label and
/// its text-embedding mean (unit length), for nearest-command look-ups in the aligned space.
struct PhrasingIndex {
  std::vector<std::string> sentences;
  std::vector<sim::SemanticLabel> labels;
  models::MatF means;  // (sentences, D)
  static PhrasingIndex build(const models::ClaspModel& model);
  /// The phrasing of largest cosine with z (1, D) (z need not be unit length): index and cosine.
  std::pair<Eigen::Index, double> nearest(const models::MatF& z) const;
  /// The k phrasings of largest cosine with z (1, D), best first (k is capped at the index size).
  std::vector<Eigen::Index> nearest_k(const models::MatF& z, int k) const;
};

/// How much of each label field the behaviour embedding carries, independent of any head: each
/// test episode takes the majority field value of its k nearest training embeddings (cosine of
/// the means). A diagnostic for the captioner, whose accuracy cannot exceed what z_b holds.
struct LabelProbe {
  int episodes = 0, k = 0;
  double label = 0, family = 0, block = 0, target = 0;  // shares of test episodes
  // Reference without any model: how often the label's pushed block is the block that moved
  // furthest between the first and last state (the block is that easy to read off the input).
  double most_moved_block = 0;
  nlohmann::json to_json() const;
};
LabelProbe probe_labels(const models::ClaspModel& model, const sim::Dataset& train,
                        const sim::Dataset& test, int k);

/// The captioner's ceiling with a perfect encoder: each label is embedded as the normalised sum
/// of fixed random vectors of its three fields (family, pushed block, target), the LM and the
/// mapper train on those embeddings of `train` (config.train, as heads::train_heads's stages 1-2), and the
/// captions of `test` decoded from its episodes' oracle embeddings are judged as above.
CaptionEval oracle_captions(const heads::HeadsConfig& config, const sim::Dataset& train,
                            const sim::Dataset& test, int beam, int max_length);

}  // namespace clasp::experiments
