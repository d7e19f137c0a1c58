#include "models/caption/captioner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "sim/instructions.h"

namespace clasp::caption {
namespace {

models::Tokenizer instruction_tokenizer() {
  std::vector<std::string> texts;
  for (const auto& label : sim::all_labels())
    for (const auto& p : sim::all_phrasings(label)) texts.push_back(p);
  return models::Tokenizer::build(texts);
}

// A tiny LM and mapper (z of width 4, prefix of 3) for the decoding tests.
CausalLmConfig tiny_lm_config(int vocab, int max_len) {
  CausalLmConfig c;
  c.vocab = vocab;
  c.dim = 8;
  c.heads = 2;
  c.ffn_dim = 8;
  c.max_len = max_len;
  return c;
}

MapperConfig tiny_mapper_config() {
  MapperConfig c;
  c.z_dim = 4;
  c.dim = 8;
  c.prefix_len = 3;
  c.heads = 2;
  c.ffn_dim = 8;
  return c;
}

TEST(Captioner, JudgesCaptionsWithTheInstructionGrammar) {
  const auto tok = instruction_tokenizer();
  const auto& labels = sim::all_labels();
  ASSERT_GE(labels.size(), 2u);
  const auto a = sim::all_phrasings(labels[0]), b = sim::all_phrasings(labels[1]);
  ASSERT_GE(a.size(), 2u);
  // Another phrasing of the same label is correct; EOS ends the caption.
  auto ids = tok.encode(a[1], false, true);
  ids.push_back(tok.id("red"));  // after EOS: ignored
  auto j = judge_caption(tok, ids, a[0]);
  EXPECT_TRUE(j.well_formed);
  EXPECT_TRUE(j.correct) << j.text;
  EXPECT_EQ(j.text, sim::normalise_text(a[1]));
  // A phrasing of a different label is well formed but wrong.
  j = judge_caption(tok, tok.encode(b[0], false, false), a[0]);
  EXPECT_TRUE(j.well_formed);
  EXPECT_FALSE(j.correct);
  // A truncated phrasing is not an instruction.
  auto cut = tok.encode(a[0], false, false);
  cut.resize(cut.size() / 2);
  j = judge_caption(tok, cut, a[0]);
  EXPECT_FALSE(j.well_formed);
  EXPECT_FALSE(j.correct);
  EXPECT_THROW(judge_caption(tok, cut, "dance a little jig"), Error);
}

TEST(Captioner, JudgesEachFieldOfTheLabel) {
  const auto tok = instruction_tokenizer();
  const auto& labels = sim::all_labels();
  // Two labels of one family and pushed block that differ in the rest, and one of another family.
  const sim::SemanticLabel* a = &labels[0];
  const sim::SemanticLabel *same_block = nullptr, *other_family = nullptr;
  for (const auto& l : labels) {
    if (!same_block && l.family == a->family && l.block == a->block && !(l == *a)) same_block = &l;
    if (!other_family && l.family != a->family && l.block != a->block) other_family = &l;
  }
  ASSERT_TRUE(same_block && other_family);
  const std::string truth = sim::all_phrasings(*a)[0];
  auto judge = [&](const sim::SemanticLabel& l) {
    return judge_caption(tok, tok.encode(sim::all_phrasings(l)[0], false, false), truth);
  };
  auto j = judge(*a);
  EXPECT_TRUE(j.correct && j.family && j.block && j.target);
  j = judge(*same_block);
  EXPECT_FALSE(j.correct);
  EXPECT_TRUE(j.family && j.block);
  EXPECT_FALSE(j.target) << j.text;
  j = judge(*other_family);
  EXPECT_FALSE(j.correct || j.family || j.block) << j.text;
  // An ill-formed caption gets no field right.
  auto cut = tok.encode(truth, false, false);
  cut.resize(cut.size() - 1);
  j = judge_caption(tok, cut, truth);
  EXPECT_FALSE(j.well_formed || j.family || j.block || j.target) << j.text;
}

TEST(Captioner, RejectsBadEmbeddings) {
  Rng rng(1);
  CausalLm lm("lm", tiny_lm_config(10, 12), rng);
  Mapper m("map", tiny_mapper_config(), rng);
  EXPECT_THROW(caption_greedy(lm, m, models::MatF::Zero(2, 4), 5), Error);
  EXPECT_THROW(caption_greedy(lm, m, models::MatF::Zero(1, 3), 5), Error);
  // max_length beyond the position table: a clear error, not a crash.
  EXPECT_THROW(caption_greedy(lm, m, models::MatF::Zero(1, 4), 20), Error);
  const auto h = caption_greedy(lm, m, models::MatF::Zero(1, 4), 5);
  EXPECT_LE(h.tokens.size(), 5u);
}

// Re-ranking in the aligned space: the hypothesis whose caption embeds nearest to z wins whatever
// its beam order; a large LM weight restores the order of mean log-probability; bad input -> Error.
TEST(Captioner, RerankOrdersHypothesesByTheTextEmbedding) {
  // Toy embedder: caption [t, ...] -> the unit vector of axis t (width 3); EOS never reaches it.
  const TextEmbedFn embed = [](const std::vector<std::vector<int>>& captions) {
    models::MatF e = models::MatF::Zero(static_cast<Eigen::Index>(captions.size()), 3);
    for (size_t i = 0; i < captions.size(); ++i) {
      EXPECT_FALSE(captions[i].empty());
      for (int t : captions[i]) EXPECT_NE(t, kEosToken);
      e(static_cast<Eigen::Index>(i), captions[i][0] % 3) = 1;
    }
    return e;
  };
  std::vector<Hypothesis> hyps(3);
  hyps[0].tokens = {6, 7, kEosToken};  // axis 0, best log-probability
  hyps[0].log_prob = -0.3;
  hyps[1].tokens = {7, kEosToken};     // axis 1
  hyps[1].log_prob = -1.0;
  hyps[2].tokens = {8, 8, 8, 8};       // axis 2, unfinished
  hyps[2].log_prob = -2.0;
  models::MatF z(1, 3);
  z << 0.1f, 0.2f, 2.0f;  // nearest to axis 2 (not unit length: cosine)
  auto r = rerank_hypotheses(hyps, z, embed, 0.0);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].tokens, hyps[2].tokens);
  EXPECT_EQ(r[1].tokens, hyps[1].tokens);
  EXPECT_EQ(r[2].tokens, hyps[0].tokens);
  EXPECT_NEAR(r[0].score, 2.0 / z.norm(), 1e-6);
  EXPECT_EQ(r[0].log_prob, -2.0);  // log-probabilities are kept
  // A large LM weight: mean per-token log-prob decides (-0.1, -0.5, -0.5 -> hyp 0 first).
  r = rerank_hypotheses(hyps, z, embed, 100.0);
  EXPECT_EQ(r[0].tokens, hyps[0].tokens);
  EXPECT_NEAR(r[0].score, 0.1 / z.norm() + 100.0 * (-0.3 / 3), 1e-6);
  EXPECT_TRUE(rerank_hypotheses({}, z, embed, 0.0).empty());
  EXPECT_THROW(rerank_hypotheses(hyps, models::MatF::Zero(1, 3), embed, 0.0), Error);
  EXPECT_THROW(rerank_hypotheses(hyps, models::MatF::Ones(2, 3), embed, 0.0), Error);
  models::MatF nan = z;
  nan(0, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(rerank_hypotheses(hyps, nan, embed, 0.0), Error);
  const TextEmbedFn short_embed = [](const std::vector<std::vector<int>>&) {
    return models::MatF::Ones(1, 3);
  };
  EXPECT_THROW(rerank_hypotheses(hyps, z, short_embed, 0.0), Error);
}

// caption_nbest, the one call behind the daemon's and the evaluation's captions: off, it is the
// beam's n-best; on, the WHOLE beam is re-ranked before the n-best are cut (a hypothesis below the
// beam's n_best can win); bad options -> Error.
TEST(Captioner, CaptionNbestReranksTheWholeBeamWhenOn) {
  Rng rng(5);
  CausalLm lm("lm", tiny_lm_config(12, 14), rng);
  Mapper m("map", tiny_mapper_config(), rng);
  models::MatF z(1, 4);
  z << 0.3f, -0.2f, 0.9f, 0.1f;
  BeamOptions o;
  o.beam_width = 6;
  o.n_best = 2;
  o.max_length = 6;
  // A deterministic toy embedder: caption -> (sum of token ids mod 4)-th axis plus a little of z.
  int calls = 0;
  const TextEmbedFn embed = [&](const std::vector<std::vector<int>>& captions) {
    ++calls;
    models::MatF e = models::MatF::Constant(static_cast<Eigen::Index>(captions.size()), 4, 0.01f);
    for (size_t i = 0; i < captions.size(); ++i) {
      int sum = 0;
      for (int t : captions[i]) sum += t;
      e(static_cast<Eigen::Index>(i), sum % 4) += 1;
    }
    return e;
  };
  const auto beam = caption_beam(lm, m, z, o);
  const auto off = caption_nbest(lm, m, z, o, CaptionRerank{}, embed);
  ASSERT_EQ(off.size(), beam.size());
  for (size_t i = 0; i < off.size(); ++i) EXPECT_EQ(off[i].tokens, beam[i].tokens);
  EXPECT_EQ(calls, 0);  // off: no text encoder at all

  BeamOptions whole = o;
  whole.n_best = o.beam_width;
  const auto all = caption_beam(lm, m, z, whole);
  ASSERT_EQ(all.size(), 6u);
  const auto want = rerank_hypotheses(all, z, embed, 0.5);
  const auto on = caption_nbest(lm, m, z, o, CaptionRerank{true, 0.5}, embed);
  ASSERT_EQ(on.size(), 2u);
  for (size_t i = 0; i < on.size(); ++i) {
    EXPECT_EQ(on[i].tokens, want[i].tokens);
    EXPECT_EQ(on[i].score, want[i].score);
  }
  EXPECT_GE(on[0].score, on[1].score);
  o.n_best = 0;  // 0: the whole beam
  EXPECT_EQ(caption_nbest(lm, m, z, o, CaptionRerank{true, 0.5}, embed).size(), 6u);
  o.n_best = 7;
  EXPECT_THROW(caption_nbest(lm, m, z, o, CaptionRerank{true, 0.5}, embed), Error);
  o.n_best = 2;
  EXPECT_THROW(caption_nbest(lm, m, z, o, CaptionRerank{true, 0.5}, TextEmbedFn{}), Error);

  // Well-formed first: the re-ranked whole beam partitioned, captions that parse (here, the toy
  // "grammar" of captions without token 6) before those that do not, each group in the re-ranked
  // order; without a parser it is an error.
  o.n_best = 0;
  const auto reranked = caption_nbest(lm, m, z, o, CaptionRerank{true, 0.5}, embed);
  const CaptionParsesFn no_six = [](const std::vector<int>& c) {
    return std::find(c.begin(), c.end(), 6) == c.end();
  };
  std::vector<std::vector<int>> partitioned;
  for (bool parsed : {true, false})
    for (const auto& h : reranked)
      if (no_six({h.tokens.begin(), h.tokens.end() - (h.tokens.back() == kEosToken)}) == parsed)
        partitioned.push_back(h.tokens);
  bool reordered = false;  // the toy beam must rank some non-parsing caption above a parsing one
  for (size_t i = 0; i < partitioned.size(); ++i) reordered |= partitioned[i] != reranked[i].tokens;
  EXPECT_TRUE(reordered);
  const auto first = caption_nbest(lm, m, z, o, CaptionRerank{true, 0.5, true}, embed, no_six);
  ASSERT_EQ(first.size(), partitioned.size());
  for (size_t i = 0; i < first.size(); ++i) EXPECT_EQ(first[i].tokens, partitioned[i]) << i;
  EXPECT_THROW(caption_nbest(lm, m, z, o, CaptionRerank{true, 0.5, true}, embed), Error);
}

// grammar_parser: an instruction of the grammar parses, a word salad does not.
TEST(Captioner, GrammarParserAcceptsInstructionsOnly) {
  const std::vector<std::string> corpus = {"push the blue cube to the top left", "left the cube"};
  const auto tok = models::Tokenizer::build(corpus);
  const auto parses = grammar_parser(tok);
  EXPECT_TRUE(parses(tok.encode("push the blue cube to the top left", false, false)));
  EXPECT_FALSE(parses(tok.encode("left the cube", false, false)));
}

// Teacher forcing scores a caption as the decoder would have generated it: the sum over its
// tokens and the end token of the step's log-probabilities (the uncached reference step), and a
// finished beam hypothesis gets back the log-probability the beam gave it.
TEST(Captioner, ScoreCaptionsIsTheDecodersLogProbabilityOfEachCaption) {
  Rng rng(9);
  CausalLm lm("lm", tiny_lm_config(12, 14), rng);
  Mapper m("map", tiny_mapper_config(), rng);
  models::MatF z(1, 4);
  z << -0.4f, 0.1f, 0.7f, 0.5f;
  const std::vector<std::vector<int>> captions = {{4, 5, 6}, {4, 5}, {7}, {}, {4, 5, 6}};
  const auto scored = score_captions(lm, m, z, captions);
  ASSERT_EQ(scored.size(), captions.size());
  models::MatF prefix;
  Mapper::Cache cache;
  m.forward(z, prefix, cache);
  const StepFn reference = prefix_step(lm, prefix);
  models::MatF lp;
  for (size_t i = 0; i < captions.size(); ++i) {
    std::vector<int> full = captions[i];
    full.push_back(kEosToken);
    double want = 0;
    for (size_t t = 0; t < full.size(); ++t) {
      reference({std::vector<int>(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(t))}, lp);
      want += lp(0, full[t]);
    }
    EXPECT_EQ(scored[i].tokens, full);
    EXPECT_TRUE(scored[i].finished);
    EXPECT_NEAR(scored[i].log_prob, want, 1e-4) << "caption " << i;
    EXPECT_EQ(scored[i].score, scored[i].log_prob);
  }
  EXPECT_NEAR(scored[0].log_prob, scored[4].log_prob, 1e-6);  // a repeated caption scores the same

  BeamOptions o;
  o.beam_width = 6;
  o.max_length = 6;
  int finished = 0;
  for (const auto& h : caption_beam(lm, m, z, o)) {
    if (!h.finished) continue;
    ++finished;
    const std::vector<int> words(h.tokens.begin(), h.tokens.end() - 1);
    EXPECT_NEAR(score_captions(lm, m, z, {words})[0].log_prob, h.log_prob, 1e-4);
  }
  EXPECT_GT(finished, 0);

  EXPECT_TRUE(score_captions(lm, m, z, {}).empty());
  EXPECT_THROW(score_captions(lm, m, z, {{4, 12}}), Error);         // beyond the vocabulary
  EXPECT_THROW(score_captions(lm, m, z, {{4, kEosToken, 5}}), Error);  // the end token inside
  EXPECT_THROW(score_captions(lm, m, z, {{-1}}), Error);
}

}  // namespace
}  // namespace clasp::caption
