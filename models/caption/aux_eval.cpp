#include "models/caption/aux_eval.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <functional>
#include <numeric>

#include "models/caption/aux_train.h"
#include "models/caption/captioner.h"
#include "models/losses/bce.h"
#include "models/policy/rollout.h"
#include "models/train/episode_data.h"
#include "sim/demonstrator.h"
#include "sim/describes.h"
#include "sim/generate.h"
#include "sim/instructions.h"
#include "sim/split.h"
#include "sim/tasks.h"
#include "sim/state.h"

namespace clasp::caption {

using nlohmann::json;

namespace {
// The best hypothesis judged against the episode: its true instruction, and what it did.
CaptionExample judged(const models::Tokenizer& tok, const std::vector<Hypothesis>& hyps,
                      const sim::Episode& episode) {
  CaptionExample ex;
  ex.truth = episode.instruction;
  ex.describing_labels = static_cast<int>(sim::describing_labels(episode).size());
  ex.truth_label = episode.label.key();
  ex.held_out_label = sim::label_held_out(episode.label);
  if (hyps.empty()) return ex;
  const auto j = judge_caption(tok, hyps[0].tokens, episode.instruction);
  if (j.label) {
    ex.describes = sim::label_describes(*j.label, episode);
    ex.caption_label = j.label->key();
  }
  ex.caption = j.text;
  ex.well_formed = j.well_formed;
  ex.correct = j.correct;
  ex.family = j.family;
  ex.block = j.block;
  ex.target = j.target;
  ex.log_prob = hyps[0].log_prob;
  ex.in_beam = std::any_of(hyps.begin(), hyps.end(), [&](const Hypothesis& h) {
    const auto label = sim::parse_instruction(tok.decode(caption_words(h.tokens)));
    return label && *label == episode.label;
  });
  return ex;
}
}  // namespace

double CaptionExample::chance_describes() const {
  return static_cast<double>(describing_labels) / static_cast<double>(sim::all_labels().size());
}

json CaptionEval::to_json(size_t max_examples) const {
  json ex = json::array();
  for (size_t i = 0; i < examples.size() && i < max_examples; ++i)
    ex.push_back({{"truth", examples[i].truth}, {"caption", examples[i].caption},
                  {"well_formed", examples[i].well_formed}, {"correct", examples[i].correct},
                  {"family", examples[i].family}, {"block", examples[i].block},
                  {"target", examples[i].target}, {"describes", examples[i].describes},
                  {"truth_label", examples[i].truth_label},
                  {"caption_label", examples[i].caption_label},
                  {"describing_labels", examples[i].describing_labels}});
  return {{"episodes", episodes},          {"accuracy", accuracy()},
          {"well_formed", well_formed_share()}, {"family", share(family)},
          {"block", share(block)},         {"target", share(target)},
          {"describes", share(describes)}, {"chance_describes", chance_describes_share()},
          {"uniform_describer_exact", uniform_describer_exact()},
          {"in_beam", share(in_beam)},     {"by_subgroup", by_subgroup()},
          {"examples", ex}};
}

json CaptionEval::by_subgroup() const {
  // Half the unseen split carries held-out label combinations, half seen labels in held-out words.
  json out = json::object();
  for (const bool held_out : {true, false}) {
    int n = 0, right = 0, described = 0;
    double uniform = 0;
    for (const auto& e : examples)
      if (e.held_out_label == held_out) {
        ++n;
        right += e.correct;
        described += e.describes;
        uniform += e.uniform_describer();
      }
    if (n == 0) continue;
    out[held_out ? "held_out_label" : "seen_label"] = {{"episodes", n},
                                                       {"accuracy", double(right) / n},
                                                       {"describes", double(described) / n},
                                                       {"uniform_describer_exact", uniform / n}};
  }
  return out;
}

void CaptionEval::add(CaptionExample ex) {
  episodes += 1;
  correct += ex.correct;
  well_formed += ex.well_formed;
  family += ex.family;
  block += ex.block;
  target += ex.target;
  describes += ex.describes;
  in_beam += ex.in_beam;
  chance_describes += ex.chance_describes();
  uniform_describer += ex.uniform_describer();
  examples.push_back(std::move(ex));
}

namespace {
// Row-stacked text-embedding means of `texts`.
models::MatF text_means(const models::ClaspModel& model, const std::vector<std::string>& texts) {
  const auto zl = model.encode_texts(texts);
  models::MatF m(static_cast<Eigen::Index>(zl.size()), model.embed_dim());
  for (size_t i = 0; i < zl.size(); ++i)
    for (int d = 0; d < model.embed_dim(); ++d)
      m(static_cast<Eigen::Index>(i), d) = zl[i].mean[static_cast<size_t>(d)];
  return m;
}
}  // namespace

CaptionEval evaluate_captions(const models::ClaspModel& model, const AuxHeads& heads,
                              const sim::Dataset& data, const CaptionOptions& options) {
  CLASP_CHECK(options.beam >= 1 && options.max_length >= 1,
              "caption eval: beam and max length must be >= 1");
  CLASP_CHECK(options.project_temperature >= 0, "caption eval: projection temperature must be >= 0");
  CaptionEval ev;
  const auto zb = models::encode_dataset_behaviours(model, data);
  BeamOptions o;
  o.beam_width = options.beam;
  o.max_length = options.max_length;
  o.n_best = options.beam;  // the best is judged, the whole beam tells in_beam
  o.length_penalty = options.length_penalty;
  CaptionRerank rerank;
  if (options.rerank_lm_weight) rerank = {true, *options.rerank_lm_weight, options.well_formed_first};
  CLASP_CHECK(rerank.enabled || !options.well_formed_first,
              "caption eval: well-formed-first needs re-ranking");
  const auto embed = text_embedder(model);
  const auto parses = grammar_parser(model.tokenizer());
  CLASP_CHECK(options.retrieved >= 0 && (options.retrieved == 0 || rerank.enabled),
              "caption eval: retrieved candidates need re-ranking and a count >= 0");
  CLASP_CHECK(options.retrieved == 0 || options.project_temperature == 0,
              "caption eval: retrieved candidates and projection do not combine");
  const PhrasingIndex phrasings =
      options.project_temperature > 0 || options.retrieved > 0 ? PhrasingIndex::build(model) : PhrasingIndex();
  const models::MatF& memory = phrasings.means;
  for (size_t i = 0; i < data.episodes.size(); ++i) {
    models::MatF z(1, static_cast<Eigen::Index>(zb[i].mean.size()));
    for (size_t d = 0; d < zb[i].mean.size(); ++d) z(0, static_cast<Eigen::Index>(d)) = zb[i].mean[d];
    if (options.project_temperature > 0 || options.retrieved > 0) {
      // Evaluation-only decoding: from z_b or its projection onto the text side, the whole beam
      // plus any retrieved phrasings, re-ranked against z_b itself.
      models::MatF from = z;
      if (options.project_temperature > 0) {
        Eigen::VectorXf w = memory * z.row(0).transpose() / options.project_temperature;
        w = (w.array() - w.maxCoeff()).exp();
        from = (w.transpose() * memory) / w.sum();
        from /= from.norm();
      }
      auto hyps = caption_beam(heads.lm, heads.mapper, from, o);
      std::vector<std::vector<int>> extra;
      for (const Eigen::Index k : phrasings.nearest_k(z, options.retrieved)) {
        auto tokens = model.tokenizer().encode(phrasings.sentences[static_cast<size_t>(k)], false, false);
        std::vector<int> with_end = tokens;
        with_end.push_back(kEosToken);
        const bool proposed =
            std::any_of(hyps.begin(), hyps.end(), [&](const Hypothesis& h) { return h.tokens == with_end; });
        if (!proposed) extra.push_back(std::move(tokens));
      }
      for (auto& h : score_captions(heads.lm, heads.mapper, from, extra)) hyps.push_back(std::move(h));
      if (rerank.enabled) hyps = rerank_hypotheses(std::move(hyps), z, embed, rerank.lm_weight);
      ev.add(judged(model.tokenizer(), hyps, data.episodes[i]));
      continue;
    }
    // The daemon's path (server/clasp_model_adapter.cpp): the same call, the same n-best order.
    const auto hyps = caption_nbest(heads.lm, heads.mapper, z, o, rerank, embed, parses);
    ev.add(judged(model.tokenizer(), hyps, data.episodes[i]));
  }
  return ev;
}

CaptionEval evaluate_captions(const models::ClaspModel& model, const AuxHeads& heads,
                              const sim::Dataset& data, int beam, int max_length) {
  CaptionOptions o;
  o.beam = beam;
  o.max_length = max_length;
  return evaluate_captions(model, heads, data, o);
}

TextEmbedFn text_embedder(const models::ClaspModel& model) {
  return [&model](const std::vector<std::vector<int>>& captions) {
    std::vector<std::string> texts;
    for (const auto& c : captions) texts.push_back(model.tokenizer().decode(c));
    return text_means(model, texts);
  };
}

PhrasingIndex PhrasingIndex::build(const models::ClaspModel& model) {
  PhrasingIndex ix;
  auto grammar = grammar_phrasings();
  ix.sentences = std::move(grammar.sentences);
  ix.labels = std::move(grammar.labels);
  const auto zl = model.encode_texts(ix.sentences);
  const int D = model.embed_dim();
  ix.means.resize(static_cast<Eigen::Index>(zl.size()), D);
  for (size_t i = 0; i < zl.size(); ++i)
    for (int d = 0; d < D; ++d)
      ix.means(static_cast<Eigen::Index>(i), d) = zl[i].mean[static_cast<size_t>(d)];
  return ix;
}

std::pair<Eigen::Index, double> PhrasingIndex::nearest(const models::MatF& z) const {
  CLASP_CHECK(z.rows() == 1 && z.cols() == means.cols() && means.rows() > 0,
              "phrasing index: one embedding of width ", means.cols(), " expected");
  const Eigen::VectorXf scores = means * z.transpose();  // means are unit length
  Eigen::Index best = 0;
  scores.maxCoeff(&best);
  const double n = z.norm();
  return {best, n > 0 ? scores(best) / n : 0.0};
}

std::vector<Eigen::Index> PhrasingIndex::nearest_k(const models::MatF& z, int k) const {
  CLASP_CHECK(z.rows() == 1 && z.cols() == means.cols() && means.rows() > 0 && k >= 0,
              "phrasing index: one embedding of width ", means.cols(), " and k >= 0 expected");
  const Eigen::VectorXf scores = means * z.transpose();
  std::vector<Eigen::Index> order(static_cast<size_t>(scores.size()));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  const auto keep = std::min<size_t>(static_cast<size_t>(k), order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(keep), order.end(),
                    [&](Eigen::Index a, Eigen::Index b) { return scores(a) > scores(b); });
  order.resize(keep);
  return order;
}

CaptionEval retrieve_captions(const models::ClaspModel& model, const sim::Dataset& data) {
  CLASP_CHECK(!data.episodes.empty(), "caption retrieval: no episodes");
  const PhrasingIndex ix = PhrasingIndex::build(model);
  const auto zb = models::encode_dataset_behaviours(model, data);
  const int D = model.embed_dim();
  CaptionEval ev;
  for (size_t i = 0; i < data.episodes.size(); ++i) {
    models::MatF b(1, D);
    for (int d = 0; d < D; ++d) b(0, d) = zb[i].mean[static_cast<size_t>(d)];
    const auto [best, score] = ix.nearest(b);
    Hypothesis h;
    h.tokens = model.tokenizer().encode(ix.sentences[static_cast<size_t>(best)], false, false);
    h.log_prob = score;
    ev.add(judged(model.tokenizer(), {h}, data.episodes[i]));
  }
  return ev;
}

namespace {

// Row-stacked behaviour-embedding means of every episode.
models::MatF behaviour_means(const models::ClaspModel& model, const sim::Dataset& data) {
  const auto zb = models::encode_dataset_behaviours(model, data);
  models::MatF m(static_cast<Eigen::Index>(zb.size()), model.embed_dim());
  for (size_t i = 0; i < zb.size(); ++i)
    for (int d = 0; d < model.embed_dim(); ++d)
      m(static_cast<Eigen::Index>(i), d) = zb[i].mean[static_cast<size_t>(d)];
  return m;
}

// The label fields the caption judgement compares, as strings.
std::array<std::string, 4> label_fields(const sim::SemanticLabel& l) {
  sim::SemanticLabel rest = l;
  rest.family = sim::TaskFamily::kBlockToBlock;
  rest.block = -1;
  return {l.key(), std::string(sim::family_name(l.family)), std::to_string(l.block), rest.key()};
}

// The oracle embedding of a label (width D): normalised sum of one fixed random vector per field.
models::MatF oracle_embedding(const sim::SemanticLabel& l, int D) {
  const auto f = label_fields(l);
  models::MatF v = models::MatF::Zero(1, D);
  for (size_t k = 1; k < 4; ++k) {
    Rng r = Rng::stream(0x0CA11ull, std::hash<std::string>{}(std::to_string(k) + f[k]));
    for (int d = 0; d < D; ++d) v(0, d) += static_cast<float>(r.normal());
  }
  return v / v.norm();
}

}  // namespace

CaptionEval oracle_captions(const AuxConfig& config, const sim::Dataset& train,
                            const sim::Dataset& test, int beam, int max_length) {
  CLASP_CHECK(!train.episodes.empty() && !test.episodes.empty(), "oracle captions: empty dataset");
  const auto tok = models::Tokenizer::build(models::all_phrasings(train));
  constexpr int D = 64;
  AuxHeads h = AuxHeads::create(config, tok.size(), D);
  std::vector<AuxEpisode> eps;
  for (const auto& e : train.episodes) {
    AuxEpisode a;
    a.z_b_mu = oracle_embedding(e.label, D);
    a.z_b_sigma = models::MatF::Zero(1, D);
    a.z_l_mu = a.z_b_mu;  // the oracle's "text embedding" is the label's own vector
    a.z_l_sigma = a.z_b_sigma;
    a.caption = tok.encode(e.instruction, false, false);
    eps.push_back(std::move(a));
  }
  pretrain_lm(h, lm_corpus(config.train.lm_corpus, tok, train), nullptr, false);
  train_caption_head(h, false, eps, nullptr, false);
  BeamOptions o;
  o.beam_width = beam;
  o.max_length = max_length;
  o.n_best = beam;  // the whole beam, for in_beam
  CaptionEval ev;
  for (const auto& e : test.episodes) {
    const auto hyps = caption_beam(h.lm, h.mapper, oracle_embedding(e.label, D), o);
    ev.add(judged(tok, hyps, e));
  }
  return ev;
}

json LabelProbe::to_json() const {
  return {{"episodes", episodes}, {"k", k},         {"label", label},
          {"family", family},     {"block", block}, {"target", target},
          {"most_moved_block", most_moved_block}};
}

LabelProbe probe_labels(const models::ClaspModel& model, const sim::Dataset& train,
                        const sim::Dataset& test, int k) {
  CLASP_CHECK(k >= 1 && static_cast<size_t>(k) <= train.episodes.size(),
              "label probe: k must be in [1, training episodes], got ", k);
  CLASP_CHECK(!test.episodes.empty(), "label probe: no test episodes");
  const models::MatF a = behaviour_means(model, train), b = behaviour_means(model, test);
  const models::MatF sim = b * a.transpose();  // (test, train) cosines: means are unit length
  std::vector<std::array<std::string, 4>> fields;
  for (const auto& e : train.episodes) fields.push_back(label_fields(e.label));
  std::array<int, 4> hits{};
  std::vector<int> order(train.episodes.size());
  for (Eigen::Index i = 0; i < sim.rows(); ++i) {
    std::iota(order.begin(), order.end(), 0);
    std::partial_sort(order.begin(), order.begin() + k, order.end(),
                      [&](int x, int y) { return sim(i, x) > sim(i, y); });
    const auto truth = label_fields(test.episodes[static_cast<size_t>(i)].label);
    for (size_t f = 0; f < 4; ++f) {
      std::map<std::string, double> votes;  // ties go to the nearer neighbour (larger sum)
      for (int n = 0; n < k; ++n) votes[fields[static_cast<size_t>(order[n])][f]] += 1.0 + 1e-3 * sim(i, order[n]);
      const auto best = std::max_element(votes.begin(), votes.end(),
                                         [](auto& x, auto& y) { return x.second < y.second; });
      hits[f] += best->first == truth[f];
    }
  }
  int moved = 0;
  for (const auto& e : test.episodes) {
    int best = 0;
    double far = -1;
    for (int b = 0; b < sim::kNumBlocks; ++b) {
      const double d = sim::distance(e.states.front().blocks[static_cast<size_t>(b)].position,
                                     e.states.back().blocks[static_cast<size_t>(b)].position);
      if (d > far) far = d, best = b;
    }
    moved += best == e.label.block;
  }
  LabelProbe p;
  p.most_moved_block = moved / static_cast<double>(test.episodes.size());
  p.episodes = static_cast<int>(test.episodes.size());
  p.k = k;
  const double n = p.episodes;
  p.label = hits[0] / n;
  p.family = hits[1] / n;
  p.block = hits[2] / n;
  p.target = hits[3] / n;
  return p;
}

json ImitationEval::to_json() const {
  json j = {{"episodes", episodes}, {"pairs", pairs}, {"mse", mse}, {"zero_action_mse", zero_mse}};
  if (has_done)
    j["done"] = {{"accuracy", done_accuracy}, {"share_done", done_share}, {"bce", done_bce},
                 {"recall", done_recall}, {"precision", done_precision}};
  return j;
}

ImitationEval evaluate_imitation(const models::ClaspModel& model, const AuxHeads& heads,
                                 const sim::Dataset& data) {
  CLASP_CHECK(!data.episodes.empty(), "imitation eval: no episodes");
  std::vector<std::string> texts;
  for (const auto& e : data.episodes) texts.push_back(e.instruction);
  const auto zl = model.encode_texts(texts);
  ImitationEval ev;
  ev.has_done = heads.config.done.enabled;
  const double threshold = heads.config.done.threshold;
  double se = 0, zero = 0, bce = 0;
  long right = 0, positives = 0, predicted = 0, hits = 0;
  for (size_t i = 0; i < data.episodes.size(); ++i) {
    models::MatF states, actions, pred, logits;
    policy::episode_pairs(data.episodes[i], states, actions);
    models::MatF z(states.rows(), model.embed_dim());
    for (Eigen::Index d = 0; d < z.cols(); ++d) z.col(d).setConstant(zl[i].mean[static_cast<size_t>(d)]);
    typename policy::Policy::Cache cache;
    heads.policy.forward(z, states, pred, cache);
    se += (pred - actions).squaredNorm();
    zero += actions.squaredNorm();
    if (ev.has_done) {
      const models::MatF done = policy::episode_done_labels(data.episodes[i]);
      const models::MatF s0 = states.topRows(1).replicate(states.rows(), 1);
      typename policy::DoneHead::Cache dc;
      heads.done.forward(z, s0, states, logits, dc);
      const models::MatF p = models::sigmoid<float>(logits);
      bce += models::bce_with_logits_loss<float>(logits, done, nullptr) *
             static_cast<double>(done.rows());
      for (Eigen::Index t = 0; t < done.rows(); ++t) {
        const bool truth = done(t, 0) > 0.5f, said = p(t, 0) >= threshold;
        right += truth == said;
        positives += truth;
        predicted += said;
        hits += truth && said;
      }
    }
    ev.pairs += states.rows();
    ev.episodes += 1;
  }
  const double n = static_cast<double>(ev.pairs) * policy::kActionDim;
  ev.mse = se / n;
  ev.zero_mse = zero / n;
  if (ev.has_done) {
    const double m = static_cast<double>(ev.pairs);
    ev.done_accuracy = right / m;
    ev.done_share = positives / m;
    ev.done_bce = bce / m;
    ev.done_recall = positives ? double(hits) / positives : 0;
    ev.done_precision = predicted ? double(hits) / predicted : 0;
  }
  return ev;
}

GenerationMode parse_generation_mode(const std::string& name) {
  if (name == "random") return GenerationMode::kRandom;
  if (name == "text") return GenerationMode::kText;
  if (name == "prior") return GenerationMode::kPrior;
  if (name == "demonstrator") return GenerationMode::kDemonstrator;
  throw Error(ErrorCode::kInvalidArgument,
              "generation mode must be random|text|prior|demonstrator, got '" + name + "'");
}

StopMode parse_stop_mode(const std::string& name) {
  if (name == "auto") return StopMode::kAuto;
  if (name == "none") return StopMode::kNone;
  if (name == "done") return StopMode::kDone;
  if (name == "oracle") return StopMode::kOracle;
  if (name == "still") return StopMode::kStill;
  throw Error(ErrorCode::kInvalidArgument,
              "stop mode must be auto|none|done|oracle|still, got '" + name + "'");
}

json GenerationEval::to_json() const {
  json fam = json::object();
  for (int f = 0; f < sim::kNumTaskFamilies; ++f) {
    const int n = family_episodes[static_cast<size_t>(f)];
    fam[std::string(sim::family_name(static_cast<sim::TaskFamily>(f)))] = {
        {"episodes", n},
        {"success_rate", n ? double(family_success[static_cast<size_t>(f)]) / n : 0.0},
        {"final_success_rate", n ? double(family_final_success[static_cast<size_t>(f)]) / n : 0.0},
        {"useful_rate", n ? double(family_useful[static_cast<size_t>(f)]) / n : 0.0}};
  }
  const double n = episodes ? episodes : 1;
  return {{"episodes", episodes},         {"useful_rate", useful_rate()},
          {"success_rate", success_rate()}, {"by_family", fam},
          {"pushed_off_rate", pushed_off / n}, {"still_rate", still / n},
          {"final_success_rate", final_success / n}, {"stopped_rate", stopped / n},
          {"mean_steps", static_cast<double>(steps) / n},
          {"prior_draws_per_episode", prior_draws / n}};
}

namespace {
// What the heads say about following z from s_0, before acting (GenerationTrace).
void describe_start(const AuxHeads& heads, const models::MatF& z, const sim::BoardState& start,
                    GenerationTrace& trace) {
  models::MatF s0(1, sim::kStateDim), a;
  sim::state_vector(start, std::span<float>(s0.data(), static_cast<size_t>(sim::kStateDim)));
  typename policy::Policy::Cache cache;
  heads.policy.forward(z, s0, a, cache);
  trace.action0 = a.norm();
  if (heads.config.done.enabled) trace.done_p0 = heads.done.probability(z, s0, s0);
  trace.z.assign(z.data(), z.data() + z.size());
}

// What happened along a rollout (GenerationTrace): the first step a stop would have left a useful
// behaviour, the first step a block was off the board, the done head's largest p(done), and the
// imagined reach of the followed z.
void describe_path(const AuxHeads& heads, const std::vector<sim::BoardState>& states,
                   int reach_steps, GenerationTrace& trace) {
  const sim::BoardState& start = states.front();
  models::MatF z(1, static_cast<Eigen::Index>(trace.z.size())), s0(1, sim::kStateDim),
      st(1, sim::kStateDim);
  for (size_t d = 0; d < trace.z.size(); ++d) z(0, static_cast<Eigen::Index>(d)) = trace.z[d];
  sim::state_vector(start, std::span<float>(s0.data(), static_cast<size_t>(sim::kStateDim)));
  trace.reach = policy::imagined_reach(heads.policy, z, start, reach_steps);
  for (size_t t = 0; t < states.size(); ++t) {
    if (trace.useful_step < 0 && policy::useful_trajectory(start, states[t]))
      trace.useful_step = static_cast<int>(t);
    for (int b = 0; b < sim::kNumBlocks && trace.off_step < 0; ++b)
      if (sim::on_board(start.blocks[static_cast<size_t>(b)].position) &&
          !sim::on_board(states[t].blocks[static_cast<size_t>(b)].position))
        trace.off_step = static_cast<int>(t);
    if (heads.config.done.enabled) {
      sim::state_vector(states[t], std::span<float>(st.data(), static_cast<size_t>(sim::kStateDim)));
      trace.done_max = std::max(trace.done_max, heads.done.probability(z, s0, st));
    }
  }
}
}  // namespace

namespace {
// cos(z_b of the trajectory, z): the behaviour encoder on its state vectors and actions (metres).
double command_cosine(const models::ClaspModel& model, const policy::Trajectory& tr,
                      const models::MatF& z) {
  const int T = static_cast<int>(tr.actions.size());
  CLASP_CHECK(static_cast<int>(tr.states.size()) == T + 1 && z.rows() == 1 &&
                  z.cols() == model.embed_dim(),
              "alignment: ", tr.states.size(), " states for ", T, " actions, z ", z.rows(), "x",
              z.cols());
  CLASP_CHECK(model.feature_dim() == sim::kStateDim,
              "alignment: the model reads features of width ", model.feature_dim(),
              ", not the true state vectors (", sim::kStateDim, ")");
  std::vector<float> features(static_cast<size_t>(T + 1) * sim::kStateDim), actions;
  for (int t = 0; t <= T; ++t)
    sim::state_vector(tr.states[static_cast<size_t>(t)],
                      std::span<float>(features.data() + static_cast<size_t>(t) * sim::kStateDim,
                                       static_cast<size_t>(sim::kStateDim)));
  for (const auto& a : tr.actions) {
    actions.push_back(static_cast<float>(a.x));
    actions.push_back(static_cast<float>(a.y));
  }
  const auto g = model.encode_behaviour(features, actions, T);
  double dot = 0, nb = 0, nz = 0;
  for (int d = 0; d < z.cols(); ++d) {
    dot += g.mean[static_cast<size_t>(d)] * z(0, d);
    nb += g.mean[static_cast<size_t>(d)] * g.mean[static_cast<size_t>(d)];
    nz += z(0, d) * z(0, d);
  }
  return nb > 0 && nz > 0 ? dot / std::sqrt(nb * nz) : 0.0;
}
}  // namespace

bool aligned_with_command(const models::ClaspModel& model, const policy::Trajectory& so_far,
                          const models::MatF& z, double threshold) {
  return !so_far.actions.empty() && command_cosine(model, so_far, z) >= threshold;
}

models::MatF draw_prior_command(const AuxHeads& heads, const sim::BoardState& start, Rng& rng,
                                double temperature, bool normalise, const PriorDrawConfig& rule,
                                int* draws, double* raw_norm) {
  CLASP_CHECK(rule.resample >= 1 && rule.min_action >= 0 && rule.reach_steps >= 0 &&
                  rule.reach_distance > 0,
              "prior draw: resample must be >= 1, min_action and reach_steps >= 0, "
              "reach_distance > 0");
  models::MatF s0(1, sim::kStateDim);
  sim::state_vector(start, std::span<float>(s0.data(), static_cast<size_t>(sim::kStateDim)));
  CLASP_CHECK(!rule.reject_done || heads.config.done.enabled,
              "prior draw: reject_done needs heads with a done head");
  const double threshold = heads.config.done.threshold;
  models::MatF z, a;
  int n = 0;
  while (true) {
    z = heads.prior.sample(s0, rng, temperature);
    ++n;
    if (raw_norm) *raw_norm = z.norm();
    // The text means the policy follows are unit length; a flow sample need not be.
    if (normalise && z.norm() > 0) z /= z.norm();
    if (n >= rule.resample) break;
    bool pass = true;
    if (rule.reject_done) pass = heads.done.probability(z, s0, s0) < threshold;
    if (pass && rule.min_action > 0) {
      typename policy::Policy::Cache cache;
      heads.policy.forward(z, s0, a, cache);
      pass = a.norm() >= rule.min_action;
    }
    if (pass && rule.reach_steps > 0)
      pass = policy::imagined_reach(heads.policy, z, start, rule.reach_steps) <=
             rule.reach_distance;
    if (pass) break;
  }
  if (draws) *draws = n;
  return z;
}

GenerationEval evaluate_generation(const models::ClaspModel* model, const AuxHeads* heads,
                                   const GenerationOptions& o) {
  CLASP_CHECK(o.episodes >= 1 && o.horizon >= 1, "generation eval: episodes and horizon >= 1");
  const bool needs_model = o.mode == GenerationMode::kText || o.mode == GenerationMode::kPrior;
  CLASP_CHECK(!needs_model || (model && heads), "generation eval: mode needs a model and heads");
  sim::GenerateConfig gc;
  gc.split = sim::parse_split(o.split);
  gc.seed = o.seed;
  gc.max_steps = o.horizon;
  policy::StopRule stop;
  if (needs_model) {
    const bool head = heads->config.done.enabled;
    CLASP_CHECK(o.stop != StopMode::kDone || head,
                "generation eval: --stop done needs heads with a done head (these have none: use "
                "--stop none, or train them with a \"done\" section)");
    if (head && (o.stop == StopMode::kAuto || o.stop == StopMode::kDone))
      stop = policy::StopRule::from_head(heads->done);
    if (o.mode == GenerationMode::kPrior) {  // the prior's own stop settings, when set
      const auto& r = heads->config.prior_rollout;
      if (r.stop_threshold > 0) stop.threshold = r.stop_threshold;
      if (r.stop_patience > 0) stop.patience = r.stop_patience;
    }
    if (o.stop_threshold > 0) stop.threshold = o.stop_threshold;
    if (o.stop_patience > 0) stop.patience = o.stop_patience;
    if (o.stop_hold >= 0) stop.hold = o.stop_hold == 1;
    if (o.stop == StopMode::kStill) {
      CLASP_CHECK(o.stop_still_action > 0, "generation eval: --stop still needs --stop-action > 0");
      stop.still_action = o.stop_still_action;
    }
  }
  const double temperature =
      o.prior_temperature > 0 ? o.prior_temperature : (heads ? heads->config.prior.temperature : 1.0);
  const bool normalise = o.prior_normalise >= 0 ? o.prior_normalise == 1
                                               : (heads && heads->config.prior.normalise);
  PriorDrawConfig draw = heads ? heads->config.prior_draw : PriorDrawConfig{};
  if (o.prior_resample > 0) draw.resample = o.prior_resample;
  if (o.prior_reject_done >= 0) draw.reject_done = o.prior_reject_done == 1;
  if (o.prior_min_action >= 0) draw.min_action = o.prior_min_action;
  if (o.prior_reach_steps >= 0) draw.reach_steps = o.prior_reach_steps;
  if (o.prior_reach_distance > 0) draw.reach_distance = o.prior_reach_distance;
  CLASP_CHECK(!draw.reject_done || !heads || heads->config.done.enabled,
              "generation eval: prior.reject_done needs heads with a done head");
  CLASP_CHECK(o.prior_horizon >= -1, "generation eval: --prior-horizon must be >= 0");
  const double align = !needs_model ? 0
                       : o.stop_align >= 0 ? o.stop_align
                                           : heads->config.done.align;
  CLASP_CHECK(align >= 0 && align < 1, "generation eval: the alignment threshold must be in [0, 1)");
  // Control steps per behaviour: prior-driven ones may have a shorter budget of their own.
  int horizon = o.horizon;
  if (o.mode == GenerationMode::kPrior) {
    const int own = o.prior_horizon >= 0 ? o.prior_horizon : heads->config.prior_rollout.horizon;
    if (own > 0) horizon = std::min(horizon, own);
  }
  GenerationEval ev;
  sim::World world(gc.world);
  Rng noise = Rng::stream(o.seed, 0xA11CEull);
  for (int i = 0; i < o.episodes; ++i) {
    sim::Episode e;
    const sim::Task task = sim::setup_episode(gc, static_cast<uint64_t>(i), world, e);
    const sim::BoardState start = world.state();
    bool success = false;
    std::vector<sim::BoardState> states;
    GenerationTrace trace;
    if (o.mode == GenerationMode::kDemonstrator) {
      std::vector<sim::Vec2> actions;
      success = sim::run_demonstration(world, task, o.horizon, 0, states, actions, gc.demonstrator);
    } else {
      policy::Trajectory tr;
      if (o.mode == GenerationMode::kRandom) {
        tr = policy::rollout_random(world, o.horizon, noise);
      } else {
        models::MatF z(1, model->embed_dim());
        if (o.mode == GenerationMode::kText) {
          const auto g = model->encode_text(e.instruction);
          for (int d = 0; d < z.cols(); ++d) z(0, d) = g.mean[static_cast<size_t>(d)];
        } else {
          z = draw_prior_command(*heads, start, noise, temperature, normalise, draw,
                                 &trace.samples, &trace.raw_norm);
          ev.prior_draws += trace.samples;
        }
        if (o.traces) describe_start(*heads, z, start, trace);
        if (o.stop == StopMode::kOracle)
          stop.oracle = [&task](const sim::BoardState& s) { return task.succeeded(s); };
        if (align > 0)
          stop.confirm = [&](const policy::Trajectory& so_far) {
            return aligned_with_command(*model, so_far, z, align);
          };
        tr = policy::rollout_policy(world, heads->policy, z, horizon, stop);
        if (o.traces && !tr.actions.empty()) trace.align_end = command_cosine(*model, tr, z);
        ev.stopped += tr.stopped_at >= 0;
        trace.stopped_at = tr.stopped_at;
      }
      double executed = 0;
      for (const auto& a : tr.actions) executed += std::hypot(a.x, a.y) / sim::kOracleMaxStep;
      trace.mean_action =
          tr.actions.empty() ? 0 : executed / static_cast<double>(tr.actions.size());
      for (const auto& s : tr.states) success = success || task.succeeded(s);
      if (o.traces && o.mode != GenerationMode::kRandom)
        describe_path(*heads, tr.states, draw.reach_steps > 0 ? draw.reach_steps : 15, trace);
      states = std::move(tr.states);
    }
    ev.steps += static_cast<long>(states.size()) - 1;
    const int f = static_cast<int>(task.label().family);
    const bool useful = policy::useful_trajectory(start, states.back());
    bool off = false, moved = false;
    for (int b = 0; b < sim::kNumBlocks; ++b) {
      const auto& p0 = start.blocks[static_cast<size_t>(b)].position;
      const auto& p1 = states.back().blocks[static_cast<size_t>(b)].position;
      off = off || (sim::on_board(p0) && !sim::on_board(p1));
      moved = moved || sim::distance(p0, p1) >= policy::kRearrangedDistance;
    }
    ev.pushed_off += off;
    ev.still += !moved;
    ev.final_success += task.succeeded(states.back());
    if (o.on_episode) o.on_episode(i, e.instruction, states, useful, success);
    if (o.traces) {
      trace.index = i;
      trace.instruction = e.instruction;
      trace.label = task.label();
      trace.start = start;
      trace.steps = static_cast<int>(states.size()) - 1;
      trace.useful = useful;
      trace.success = success;
      trace.moved = moved;
      trace.pushed_off = off;
      o.traces->push_back(std::move(trace));
    }
    ev.episodes += 1;
    ev.useful += useful;
    ev.success += success;
    ev.family_episodes[static_cast<size_t>(f)] += 1;
    ev.family_success[static_cast<size_t>(f)] += success;
    ev.family_final_success[static_cast<size_t>(f)] += task.succeeded(states.back());
    ev.family_useful[static_cast<size_t>(f)] += useful;
  }
  return ev;
}

}  // namespace clasp::caption
