#include "models/caption/captioner.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include "sim/instructions.h"

namespace clasp::caption {

namespace {
void check_prefix(const CausalLm& lm, const models::MatF& prefix) {
  CLASP_CHECK(prefix.rows() > 0 && prefix.cols() == lm.config().dim, "prefix step: prefix is ",
              prefix.rows(), "x", prefix.cols(), ", decoder width ", lm.config().dim);
}

// out.row(r) = log_softmax(logits.row(i)).
void log_softmax_row(const models::MatF& logits, Eigen::Index i, models::MatF& out, Eigen::Index r) {
  const auto row = logits.row(i);
  const float mx = row.maxCoeff();
  const float lse = mx + std::log((row.array() - mx).exp().sum());
  out.row(r) = row.array() - lse;
}
}  // namespace

std::vector<int> caption_words(const std::vector<int>& tokens) {
  std::vector<int> words;
  for (int t : tokens) {
    if (t == kEosToken) break;
    words.push_back(t);
  }
  return words;
}

StepFn prefix_step(const CausalLm& lm, const models::MatF& prefix) {
  check_prefix(lm, prefix);
  return [&lm, &prefix](const std::vector<std::vector<int>>& prefixes, models::MatF& out) {
    const int K = static_cast<int>(prefix.rows()), C = lm.config().dim;
    std::vector<int> lengths;
    for (const auto& p : prefixes) lengths.push_back(K + 1 + static_cast<int>(p.size()));
    const auto layout = models::SeqLayout::from_lengths(lengths);
    const int T = layout.max_len;
    std::vector<int> ids(static_cast<size_t>(layout.rows()), kPadToken);
    for (size_t b = 0; b < prefixes.size(); ++b) {
      const size_t row0 = b * static_cast<size_t>(T) + static_cast<size_t>(K);
      ids[row0] = kBosToken;
      for (size_t i = 0; i < prefixes[b].size(); ++i) ids[row0 + 1 + i] = prefixes[b][i];
    }
    models::MatF x, logits;
    lm.embed(ids, x);
    for (size_t b = 0; b < prefixes.size(); ++b)
      x.middleRows(static_cast<Eigen::Index>(b) * T, K) = prefix;
    typename CausalLm::Cache cache;
    lm.forward(x, layout, logits, cache, nullptr);
    out.resize(static_cast<Eigen::Index>(prefixes.size()), C > 0 ? logits.cols() : 0);
    for (size_t b = 0; b < prefixes.size(); ++b)
      log_softmax_row(logits, static_cast<Eigen::Index>(b) * T + lengths[b] - 1, out, static_cast<Eigen::Index>(b));
  };
}

StepFn cached_prefix_step(const CausalLm& lm, const models::MatF& prefix) {
  check_prefix(lm, prefix);
  struct Memo {
    CausalLm::DecodeState root;  // after [prefix; BOS]
    models::MatF root_logits;    // (1, V): the last row of the root
    std::map<std::vector<int>, CausalLm::DecodeState> last;  // the previous call's prefixes
  };
  auto memo = std::make_shared<Memo>();
  return [&lm, &prefix, memo](const std::vector<std::vector<int>>& prefixes, models::MatF& out) {
    models::MatF x, logits;
    if (memo->root.len == 0) {
      const int K = static_cast<int>(prefix.rows());
      const int bos = kBosToken;
      lm.embed(std::span<const int>(&bos, 1), x);
      models::MatF in(K + 1, prefix.cols());
      in.topRows(K) = prefix;
      in.row(K) = x.row(0);
      lm.forward_append(in, memo->root, logits);
      memo->root_logits = logits.bottomRows(1);
    }
    // How often each cached parent is still needed in this call: the last use may take it.
    std::map<std::vector<int>, int> uses;
    for (const auto& p : prefixes)
      if (!p.empty()) ++uses[std::vector<int>(p.begin(), p.end() - 1)];
    std::map<std::vector<int>, CausalLm::DecodeState> next;
    out.resize(static_cast<Eigen::Index>(prefixes.size()), memo->root_logits.cols());
    // Each non-empty prefix's parent state (taken over on its last use, copied before), then one
    // batched step appends every prefix's last token.
    std::vector<CausalLm::DecodeState> states;
    std::vector<size_t> rows;  // prefixes[rows[i]] is continued by states[i]
    std::vector<int> last_tokens;
    states.reserve(prefixes.size());
    for (size_t b = 0; b < prefixes.size(); ++b) {
      const auto& p = prefixes[b];
      if (p.empty()) {
        log_softmax_row(memo->root_logits, 0, out, static_cast<Eigen::Index>(b));
        next.emplace(p, memo->root);
        continue;
      }
      const std::vector<int> parent(p.begin(), p.end() - 1);
      CausalLm::DecodeState state;
      auto it = memo->last.find(parent);
      if (it != memo->last.end()) {
        if (--uses[parent] == 0) state = std::move(it->second);
        else state = it->second;
      } else {  // not an extension of the last call's prefixes: rebuild from the root
        state = memo->root;
        if (!parent.empty()) {
          lm.embed(parent, x);
          lm.forward_append(x, state, logits);
        }
      }
      states.push_back(std::move(state));
      rows.push_back(b);
      last_tokens.push_back(p.back());
    }
    if (!states.empty()) {
      std::vector<CausalLm::DecodeState*> batch;
      for (auto& st : states) batch.push_back(&st);
      lm.embed(last_tokens, x);
      lm.forward_append_rows(x, batch, logits);
      for (size_t i = 0; i < rows.size(); ++i) {
        log_softmax_row(logits, static_cast<Eigen::Index>(i), out, static_cast<Eigen::Index>(rows[i]));
        next.insert_or_assign(prefixes[rows[i]], std::move(states[i]));
      }
    }
    memo->last = std::move(next);
  };
}

namespace {
models::MatF prefix_of(const Mapper& mapper, const models::MatF& z) {
  CLASP_CHECK(z.rows() == 1, "captioner: one embedding at a time, got ", z.rows(), " rows");
  models::MatF prefix;
  typename Mapper::Cache c;
  mapper.forward(z, prefix, c);
  return prefix;
}
}  // namespace

std::vector<Hypothesis> caption_beam(const CausalLm& lm, const Mapper& mapper,
                                     const models::MatF& z, const BeamOptions& options) {
  const models::MatF prefix = prefix_of(mapper, z);
  BeamOptions o = options;
  o.end_token = kEosToken;
  return beam_search(cached_prefix_step(lm, prefix), o);
}

Hypothesis caption_greedy(const CausalLm& lm, const Mapper& mapper, const models::MatF& z,
                          int max_length) {
  const models::MatF prefix = prefix_of(mapper, z);
  return greedy_decode(cached_prefix_step(lm, prefix), max_length, kEosToken);
}

std::vector<Hypothesis> score_captions(const CausalLm& lm, const Mapper& mapper, const models::MatF& z,
                                       const std::vector<std::vector<int>>& captions) {
  std::vector<Hypothesis> out(captions.size());
  size_t longest = 0;
  for (size_t i = 0; i < captions.size(); ++i) {
    for (int t : captions[i])
      CLASP_CHECK(t >= 0 && t < lm.config().vocab && t != kEosToken, "score captions: token ", t,
                  " is not a word of the decoder's vocabulary");
    out[i].tokens = captions[i];
    out[i].tokens.push_back(kEosToken);
    out[i].finished = true;
    longest = std::max(longest, out[i].tokens.size());
  }
  if (captions.empty()) return out;
  // One position per step for every caption still running: each prefix extends one the cached
  // step saw last, so the whole set costs one decoder position per token.
  const models::MatF prefix = prefix_of(mapper, z);  // the step holds a reference to it
  const StepFn step = cached_prefix_step(lm, prefix);
  models::MatF log_probs;
  for (size_t t = 0; t < longest; ++t) {
    std::vector<size_t> live;
    std::vector<std::vector<int>> prefixes;
    for (size_t i = 0; i < out.size(); ++i)
      if (t < out[i].tokens.size()) {
        live.push_back(i);
        prefixes.emplace_back(out[i].tokens.begin(), out[i].tokens.begin() + static_cast<std::ptrdiff_t>(t));
      }
    step(prefixes, log_probs);
    for (size_t r = 0; r < live.size(); ++r)
      out[live[r]].log_prob += log_probs(static_cast<Eigen::Index>(r), out[live[r]].tokens[t]);
  }
  for (auto& h : out) h.score = h.log_prob;
  return out;
}

std::vector<Hypothesis> rerank_hypotheses(std::vector<Hypothesis> hyps, const models::MatF& z,
                                          const TextEmbedFn& embed, double lm_weight) {
  if (hyps.empty()) return hyps;
  CLASP_CHECK(z.rows() == 1 && z.allFinite() && z.norm() > 0,
              "rerank: one finite, non-zero embedding expected, got ", z.rows(), " rows");
  std::vector<std::vector<int>> captions;
  for (const auto& h : hyps) captions.push_back(caption_words(h.tokens));
  const models::MatF e = embed(captions);
  CLASP_CHECK(e.rows() == static_cast<Eigen::Index>(hyps.size()) && e.cols() == z.cols(),
              "rerank: ", e.rows(), "x", e.cols(), " text embeddings for ", hyps.size(),
              " hypotheses of width ", z.cols());
  const Eigen::RowVectorXf zn = z.row(0) / z.norm();
  for (size_t i = 0; i < hyps.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    const float n = e.row(r).norm();
    const double cos = n > 0 ? zn.dot(e.row(r)) / n : -1.0;
    const double per_token = hyps[i].log_prob / std::max<size_t>(hyps[i].tokens.size(), 1);
    hyps[i].score = cos + lm_weight * per_token;
  }
  std::stable_sort(hyps.begin(), hyps.end(),
                   [](const Hypothesis& a, const Hypothesis& b) { return a.score > b.score; });
  return hyps;
}

CaptionParsesFn grammar_parser(const models::Tokenizer& tokenizer) {
  return [&tokenizer](const std::vector<int>& caption) {
    return sim::parse_instruction(tokenizer.decode(caption)).has_value();
  };
}

std::vector<Hypothesis> caption_nbest(const CausalLm& lm, const Mapper& mapper,
                                      const models::MatF& z, const BeamOptions& options,
                                      const CaptionRerank& rerank, const TextEmbedFn& embed,
                                      const CaptionParsesFn& parses) {
  if (!rerank.enabled) return caption_beam(lm, mapper, z, options);
  CLASP_CHECK(embed != nullptr, "caption: re-ranking needs a text embedder");
  CLASP_CHECK(!rerank.well_formed_first || parses != nullptr,
              "caption: well-formed-first re-ranking needs a grammar parser");
  CLASP_CHECK(options.n_best >= 0 && options.n_best <= options.beam_width,
              "caption: n_best must be in [0, beam width], got ", options.n_best, " for beam ",
              options.beam_width);
  BeamOptions whole = options;
  whole.n_best = options.beam_width;  // the shared space judges every hypothesis the beam holds
  auto hyps = rerank_hypotheses(caption_beam(lm, mapper, z, whole), z, embed, rerank.lm_weight);
  if (rerank.well_formed_first)
    std::stable_partition(hyps.begin(), hyps.end(),
                          [&](const Hypothesis& h) { return parses(caption_words(h.tokens)); });
  const size_t keep = static_cast<size_t>(options.n_best > 0 ? options.n_best : options.beam_width);
  if (hyps.size() > keep) hyps.resize(keep);
  return hyps;
}

CaptionJudgement judge_caption(const models::Tokenizer& tokenizer, const std::vector<int>& tokens,
                               const std::string& true_instruction) {
  const auto truth = sim::parse_instruction(true_instruction);
  CLASP_CHECK(truth.has_value(), "judge caption: true instruction '", true_instruction,
              "' is not in the instruction grammar");
  CaptionJudgement j;
  j.text = tokenizer.decode(caption_words(tokens));
  j.label = sim::parse_instruction(j.text);
  const auto& label = j.label;
  j.well_formed = label.has_value();
  j.correct = j.well_formed && *label == *truth;
  if (j.well_formed) {
    j.family = label->family == truth->family;
    j.block = label->block == truth->block;
    auto sorted = [](std::vector<int8_t> v) {
      std::sort(v.begin(), v.end());
      return v;
    };
    j.target = label->target_block == truth->target_block && label->location == truth->location &&
               sorted(label->avoid_blocks) == sorted(truth->avoid_blocks);
  }
  return j;
}

}  // namespace clasp::caption
