#include "experiments/caption_eval.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <functional>
#include <numeric>

#include "models/caption/captioner.h"
#include "models/heads/caption_training.h"
#include "models/heads/heads_training.h"
#include "models/train/episode_data.h"
#include "sim/describes.h"
#include "sim/generate.h"
#include "sim/instructions.h"
#include "sim/split.h"
#include "sim/tasks.h"
#include "sim/state.h"
namespace clasp::experiments {

using nlohmann::json;
using heads::grammar_phrasings;
using heads::lm_corpus;

namespace {
// The best hypothesis judged against the episode: its true instruction, and what it did.
CaptionExample judged(const models::Tokenizer& tok, const std::vector<caption::Hypothesis>& hyps,
                      const sim::Episode& episode) {
  CaptionExample ex;
  ex.truth = episode.instruction;
  ex.describing_labels = static_cast<int>(sim::describing_labels(episode).size());
  ex.truth_label = episode.label.key();
  ex.held_out_label = sim::label_held_out(episode.label);
  if (hyps.empty()) return ex;
  const auto j = caption::judge_caption(tok, hyps[0].tokens, episode.instruction);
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
  ex.in_beam = std::any_of(hyps.begin(), hyps.end(), [&](const caption::Hypothesis& h) {
    const auto label = sim::parse_instruction(tok.decode(caption::caption_words(h.tokens)));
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

CaptionEval evaluate_captions(const models::ClaspModel& model, const heads::Heads& heads,
                              const sim::Dataset& data, const CaptionOptions& options) {
  CLASP_CHECK(options.beam >= 1 && options.max_length >= 1,
              "caption eval: beam and max length must be >= 1");
  CLASP_CHECK(options.project_temperature >= 0, "caption eval: projection temperature must be >= 0");
  CaptionEval ev;
  const auto zb = models::encode_dataset_behaviours(model, data);
  caption::BeamOptions o;
  o.beam_width = options.beam;
  o.max_length = options.max_length;
  o.n_best = options.beam;  // the best is judged, the whole beam tells in_beam
  o.length_penalty = options.length_penalty;
  caption::CaptionRerank rerank;
  if (options.rerank_lm_weight) rerank = {true, *options.rerank_lm_weight, options.well_formed_first};
  CLASP_CHECK(rerank.enabled || !options.well_formed_first,
              "caption eval: well-formed-first needs re-ranking");
  const auto embed = text_embedder(model);
  const auto parses = caption::grammar_parser(model.tokenizer());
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
      auto hyps = caption::caption_beam(heads.lm, heads.mapper, from, o);
      std::vector<std::vector<int>> extra;
      for (const Eigen::Index k : phrasings.nearest_k(z, options.retrieved)) {
        auto tokens = model.tokenizer().encode(phrasings.sentences[static_cast<size_t>(k)], false, false);
        std::vector<int> with_end = tokens;
        with_end.push_back(caption::kEosToken);
        const bool proposed =
            std::any_of(hyps.begin(), hyps.end(), [&](const caption::Hypothesis& h) { return h.tokens == with_end; });
        if (!proposed) extra.push_back(std::move(tokens));
      }
      for (auto& h : caption::score_captions(heads.lm, heads.mapper, from, extra)) hyps.push_back(std::move(h));
      if (rerank.enabled) hyps = caption::rerank_hypotheses(std::move(hyps), z, embed, rerank.lm_weight);
      ev.add(judged(model.tokenizer(), hyps, data.episodes[i]));
      continue;
    }
    // The daemon's path (server/clasp_model_adapter.cpp): the same call, the same n-best order.
    const auto hyps = caption::caption_nbest(heads.lm, heads.mapper, z, o, rerank, embed, parses);
    ev.add(judged(model.tokenizer(), hyps, data.episodes[i]));
  }
  return ev;
}

CaptionEval evaluate_captions(const models::ClaspModel& model, const heads::Heads& heads,
                              const sim::Dataset& data, int beam, int max_length) {
  CaptionOptions o;
  o.beam = beam;
  o.max_length = max_length;
  return evaluate_captions(model, heads, data, o);
}

caption::TextEmbedFn text_embedder(const models::ClaspModel& model) {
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
    caption::Hypothesis h;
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

CaptionEval oracle_captions(const heads::HeadsConfig& config, const sim::Dataset& train,
                            const sim::Dataset& test, int beam, int max_length) {
  CLASP_CHECK(!train.episodes.empty() && !test.episodes.empty(), "oracle captions: empty dataset");
  const auto tok = models::Tokenizer::build(models::all_phrasings(train));
  constexpr int D = 64;
  heads::Heads h = heads::Heads::create(config, tok.size(), D);
  std::vector<heads::EncodedEpisode> eps;
  for (const auto& e : train.episodes) {
    heads::EncodedEpisode a;
    a.z_b_mu = oracle_embedding(e.label, D);
    a.z_b_sigma = models::MatF::Zero(1, D);
    a.z_l_mu = a.z_b_mu;  // the oracle's "text embedding" is the label's own vector
    a.z_l_sigma = a.z_b_sigma;
    a.caption = tok.encode(e.instruction, false, false);
    eps.push_back(std::move(a));
  }
  pretrain_lm(h, lm_corpus(config.train.lm_corpus, tok, train), nullptr, false);
  train_caption_head(h, false, eps, nullptr, false);
  caption::BeamOptions o;
  o.beam_width = beam;
  o.max_length = max_length;
  o.n_best = beam;  // the whole beam, for in_beam
  CaptionEval ev;
  for (const auto& e : test.episodes) {
    const auto hyps = caption::caption_beam(h.lm, h.mapper, oracle_embedding(e.label, D), o);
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
}  // namespace clasp::experiments
