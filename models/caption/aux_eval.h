// Evaluation of the auxiliary heads (the paper's Tables II and III, measured automatically):
//   caption accuracy: each episode's behaviour embedding (its mean) is captioned by beam search,
//     the caption parsed with the instruction grammar and compared with the episode's label;
//   generation: from freshly set-up episodes of a split, run random exploration, the policy on
//     the instruction's text embedding, or the policy on a prior sample z ~ p(z | s_0), and count
//     useful trajectories (policy/rollout.h) and, for text, task success; the scripted
//     demonstrator on the same episodes gives the success ceiling.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "models/caption/aux_heads.h"
#include "models/caption/captioner.h"
#include "models/clasp_model.h"
#include "models/policy/rollout.h"
#include "sim/episode.h"
#include "sim/episode_io.h"

namespace clasp::caption {

struct CaptionExample {
  std::string truth, caption;
  bool well_formed = false, correct = false;
  bool family = false, block = false, target = false;  // per-field judgement (CaptionJudgement)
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
  /// Set: the beam's whole n-best is re-ranked in the aligned space (caption_nbest with
  /// text_embedder(model) and this LM weight) and its best is judged. Unset: the beam's best.
  /// (`clasp-eval-aux caption` sets it from the heads' "caption" section unless told otherwise.)
  std::optional<double> rerank_lm_weight;
  /// With re-ranking: grammar-parsed captions first (CaptionRerank::well_formed_first).
  bool well_formed_first = false;
  /// > 0: decode from z' = the softmax(cos / T)-weighted mean of the text embeddings of every
  /// grammar_sentences() phrasing (normalised) instead of z_b itself, T this temperature: the
  /// behaviour embedding projected onto the text side of the space (as DeCap), for a mapper
  /// trained on text embeddings.
  double project_temperature = 0;
  /// > 0 (with re-ranking): the `retrieved` grammar phrasings nearest to z_b (PhrasingIndex) join
  /// the beam's hypotheses, scored by the decoder's own log-probability (score_captions), before
  /// the re-ranking judges them all: retrieval proposes beside the decoder (beyond the paper).
  int retrieved = 0;
};
/// Captions every episode of `data`.
CaptionEval evaluate_captions(const models::ClaspModel& model, const AuxHeads& heads,
                              const sim::Dataset& data, const CaptionOptions& options);
/// The paper's decoding: beam `beam`, at most `max_length` tokens.
CaptionEval evaluate_captions(const models::ClaspModel& model, const AuxHeads& heads,
                              const sim::Dataset& data, int beam, int max_length);

/// The model's text encoder as rerank_hypotheses' embedder (means of the decoded captions).
TextEmbedFn text_embedder(const models::ClaspModel& model);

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
/// mapper train on those embeddings of `train` (config.train, as train_aux's stages 1-2), and the
/// captions of `test` decoded from its episodes' oracle embeddings are judged as above.
CaptionEval oracle_captions(const AuxConfig& config, const sim::Dataset& train,
                            const sim::Dataset& test, int beam, int max_length);

/// The policy's open-loop imitation error on demonstrations (held-out ones: another split or
/// seed): the mean squared error of pi(z, s_t), z the mean text embedding of the instruction (as
/// in text-conditioned generation), against the demonstrator's normalised actions at every step;
/// zero_mse is that of the zero action, the reference a policy must beat. With a done head, also
/// its classification of every state (p(done) >= the done head's threshold against
/// policy::episode_done_labels) and the share of done states (a constant guess's reference).
struct ImitationEval {
  int episodes = 0;
  long pairs = 0;
  double mse = 0, zero_mse = 0;
  bool has_done = false;
  double done_accuracy = 0, done_share = 0, done_bce = 0;
  double done_recall = 0, done_precision = 0;  // of the "done" class
  nlohmann::json to_json() const;
};
ImitationEval evaluate_imitation(const models::ClaspModel& model, const AuxHeads& heads,
                                 const sim::Dataset& data);

enum class GenerationMode { kRandom, kText, kPrior, kDemonstrator };
/// "random" | "text" | "prior" | "demonstrator"; anything else -> clasp::Error.
GenerationMode parse_generation_mode(const std::string& name);

/// When a generated behaviour ends (policy/rollout.h, StopRule): kAuto = the done head if the
/// heads have one, else the full horizon; kNone = the full horizon; kDone = the done head (heads
/// without one -> clasp::Error); kOracle = the task's own success predicate (a diagnostic:
/// the ceiling of a perfect done head); kStill = the policy's own action norm falls below
/// stop_still_action (no head needed).
enum class StopMode { kAuto, kNone, kDone, kOracle, kStill };
/// "auto" | "none" | "done" | "oracle" | "still"; anything else -> clasp::Error.
StopMode parse_stop_mode(const std::string& name);

struct GenerationEval {
  int episodes = 0, useful = 0, success = 0;
  // Why a trajectory is not useful, and whether the task still holds at the end (success counts
  // the predicate at any step): diagnostics beside the paper's figures.
  int pushed_off = 0, still = 0, final_success = 0;
  int stopped = 0;      // behaviours the stop rule ended before the horizon
  long steps = 0;       // control steps executed, all episodes
  long prior_draws = 0;  // prior mode: samples drawn (PriorDrawConfig resampling), all episodes
  std::array<int, sim::kNumTaskFamilies> family_episodes{}, family_success{};
  std::array<int, sim::kNumTaskFamilies> family_final_success{}, family_useful{};
  double useful_rate() const { return episodes ? double(useful) / episodes : 0; }
  double success_rate() const { return episodes ? double(success) / episodes : 0; }
  nlohmann::json to_json() const;
};
/// One generated behaviour, for diagnosis (GenerationOptions::traces): the embedding it followed
/// and what the heads said about it at the start state, with the outcome.
struct GenerationTrace {
  int index = 0;
  std::string instruction;        // the layout's command (text mode follows it, prior ignores it)
  sim::SemanticLabel label;       // its label
  sim::BoardState start;          // s_0
  std::vector<float> z;           // the embedding the policy followed (after normalising)
  double raw_norm = 0;            // |z| before normalising (prior samples)
  double done_p0 = -1;            // p(done | z, s_0, s_0); -1 without a done head
  double action0 = 0;             // |pi(z, s_0)| (normalised action units, before clipping)
  double mean_action = 0;         // mean |executed action| / kOracleMaxStep
  int samples = 1;                // prior draws made (resampling)
  double reach = -1;              // policy::imagined_reach of z over the draw rule's steps (15 if 0)
  double done_max = -1;           // the largest p(done | z, s_0, s_t) over the visited states
  double align_end = -2;          // cos(z_b of the whole behaviour, z) (text and prior modes)
  int useful_step = -1;           // first step whose state would be useful if the behaviour ended there
  int off_step = -1;              // first step with a block pushed off the board
  int steps = 0, stopped_at = -1;
  bool useful = false, success = false, moved = false, pushed_off = false;
};

struct GenerationOptions {
  GenerationMode mode = GenerationMode::kText;
  int episodes = 200;
  uint64_t seed = 1;         // episode layouts (sim::setup_episode) and sampling noise
  std::string split = "unseen";
  int horizon = 100;         // control steps per generated behaviour (at most)
  StopMode stop = StopMode::kAuto;
  double stop_threshold = 0;                     // > 0: override the done head's threshold
  int stop_patience = 0;                         // > 0: override the done head's patience
  int stop_hold = -1;                            // 0 / 1: override the done head's hold
  double stop_still_action = 0;                  // > 0: kStill's action-norm threshold
  double stop_align = -1;                        // >= 0: override done.align (0: off)
  double prior_temperature = 0;                  // > 0: override the heads' prior.temperature
  int prior_normalise = -1;                      // 0 / 1: override the heads' prior.normalise
  int prior_resample = 0;                        // > 0: override the heads' prior.resample
  int prior_reject_done = -1;                    // 0 / 1: override prior.reject_done
  double prior_min_action = -1;                  // >= 0: override prior.min_action
  int prior_reach_steps = -1;                    // >= 0: override prior.reach_steps
  double prior_reach_distance = 0;               // > 0: override prior.reach_distance
  int prior_horizon = -1;                        // >= 0: override prior.horizon (0: `horizon`)
  /// Called after each episode with its command, the states visited (start first) and the
  /// outcome (for contact sheets); may be empty.
  std::function<void(int index, const std::string& instruction,
                     const std::vector<sim::BoardState>& states, bool useful, bool success)>
      on_episode;
  std::vector<GenerationTrace>* traces = nullptr;  // when set: one record per episode
};
/// A command for the policy from the prior at start state `start`: z = f^-1(g; s_0),
/// g ~ N(0, T^2 I), scaled to unit length when `normalise`, redrawn under `rule`
/// (PriorDrawConfig: up to rule.resample draws, the first passing its checks, else the last).
/// Writes the number of draws and the last draw's length before normalising when given.
models::MatF draw_prior_command(const AuxHeads& heads, const sim::BoardState& start, Rng& rng,
                                double temperature, bool normalise, const PriorDrawConfig& rule,
                                int* draws = nullptr, double* raw_norm = nullptr);

/// The CLASP encoder's second opinion on a stop (done.align, beyond the paper): true when the
/// behaviour so far, embedded by the model's behaviour encoder, has a cosine of at least
/// `threshold` with the command z (1, D) it follows; an empty behaviour never passes. The encoder
/// was trained to align whole demonstrations, which end at the goal, with their commands, and it
/// reads held-out label combinations far better than the done head does (Table I).
bool aligned_with_command(const models::ClaspModel& model, const policy::Trajectory& so_far,
                          const models::MatF& z, double threshold);

/// Runs `options.episodes` generated behaviours (heads/model unused for random/demonstrator).
GenerationEval evaluate_generation(const models::ClaspModel* model, const AuxHeads* heads,
                                   const GenerationOptions& options);

}  // namespace clasp::caption
