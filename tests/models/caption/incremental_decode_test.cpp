// Incremental decoding with a key/value cache (CausalLm::forward_append, cached_prefix_step) must
// give what the full recompute gives: the same logits, log-probabilities and beams.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "models/caption/captioner.h"

namespace clasp::caption {
namespace {

CausalLmConfig lm_config() {
  CausalLmConfig c;
  c.vocab = 23;
  c.dim = 16;
  c.layers = 2;
  c.heads = 4;
  c.ffn_dim = 24;
  c.max_len = 20;
  return c;
}

MapperConfig mapper_config() {
  MapperConfig c;
  c.z_dim = 6;
  c.dim = 16;
  c.prefix_len = 3;
  c.layers = 1;
  c.heads = 4;
  c.ffn_dim = 16;
  return c;
}

template <typename S>
Mat<S> random_rows(int rows, int cols, Rng& rng) {
  Mat<S> x(rows, cols);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = static_cast<S>(rng.normal());
  return x;
}

// Appending a sequence in chunks of 4, 1 and 6 rows gives the rows of one full forward pass.
template <typename S>
void expect_append_equals_forward(double tol) {
  Rng rng(11);
  const CausalLmT<S> lm("lm", lm_config(), rng);
  const Mat<S> x = random_rows<S>(11, lm_config().dim, rng);
  Mat<S> full;
  typename CausalLmT<S>::Cache cache;
  lm.forward(x, models::SeqLayout::from_lengths({11}), full, cache, nullptr);

  typename CausalLmT<S>::DecodeState state;
  Mat<S> part;
  int row = 0;
  for (int m : {4, 1, 6}) {
    lm.forward_append(x.middleRows(row, m), state, part);
    ASSERT_EQ(part.rows(), m);
    ASSERT_EQ(part.cols(), full.cols());
    EXPECT_LE((part - full.middleRows(row, m)).cwiseAbs().maxCoeff(), tol) << "rows " << row << ".." << row + m;
    row += m;
  }
  EXPECT_EQ(state.len, 11);
}

TEST(IncrementalDecode, AppendEqualsFullForwardDouble) { expect_append_equals_forward<double>(1e-10); }
TEST(IncrementalDecode, AppendEqualsFullForwardFloat) { expect_append_equals_forward<float>(1e-5); }

// One batched step over sequences of different lengths gives each row what appending it alone
// gives, and advances every state as that would.
template <typename S>
void expect_rows_equal_one_by_one(double tol) {
  Rng rng(13);
  const CausalLmT<S> lm("lm", lm_config(), rng);
  const int C = lm_config().dim;
  std::vector<typename CausalLmT<S>::DecodeState> batched(3), alone(3);
  Mat<S> logits;
  for (int b = 0; b < 3; ++b) {  // histories of 2, 5 and 9 positions
    const Mat<S> history = random_rows<S>(2 + b * 3 + (b == 2), C, rng);
    lm.forward_append(history, batched[static_cast<size_t>(b)], logits);
    lm.forward_append(history, alone[static_cast<size_t>(b)], logits);
  }
  for (int step = 0; step < 2; ++step) {
    const Mat<S> x = random_rows<S>(3, C, rng);
    std::vector<typename CausalLmT<S>::DecodeState*> states;
    for (auto& st : batched) states.push_back(&st);
    Mat<S> rows;
    lm.forward_append_rows(x, states, rows);
    ASSERT_EQ(rows.rows(), 3);
    for (int b = 0; b < 3; ++b) {
      Mat<S> one;
      lm.forward_append(x.row(b), alone[static_cast<size_t>(b)], one);
      EXPECT_LE((rows.row(b) - one.row(0)).cwiseAbs().maxCoeff(), tol) << "step " << step << " row " << b;
      EXPECT_EQ(batched[static_cast<size_t>(b)].len, alone[static_cast<size_t>(b)].len);
    }
  }
}

TEST(IncrementalDecode, BatchedRowsEqualOneByOneDouble) { expect_rows_equal_one_by_one<double>(1e-10); }
TEST(IncrementalDecode, BatchedRowsEqualOneByOneFloat) { expect_rows_equal_one_by_one<float>(1e-5); }

TEST(IncrementalDecode, BatchedRowsRejectBadInput) {
  Rng rng(3);
  const CausalLm lm("lm", lm_config(), rng);
  CausalLm::DecodeState a, b;
  models::MatF logits;
  std::vector<CausalLm::DecodeState*> states{&a, &b};
  EXPECT_THROW(lm.forward_append_rows(models::MatF::Zero(3, 16), states, logits), Error);  // 3 rows, 2 states
  EXPECT_THROW(lm.forward_append_rows(models::MatF::Zero(2, 15), states, logits), Error);  // wrong width
  models::MatF bad = models::MatF::Zero(2, 16);
  bad(1, 0) = std::numeric_limits<float>::infinity();
  EXPECT_THROW(lm.forward_append_rows(bad, states, logits), Error);
  lm.forward_append(models::MatF::Zero(20, 16), b, logits);  // b is full (max_len 20)
  EXPECT_THROW(lm.forward_append_rows(models::MatF::Zero(2, 16), states, logits), Error);
  EXPECT_EQ(a.len, 0);  // a refused step appends nothing
}

TEST(IncrementalDecode, AppendRejectsBadInput) {
  Rng rng(2);
  const CausalLm lm("lm", lm_config(), rng);
  CausalLm::DecodeState state;
  models::MatF logits;
  EXPECT_THROW(lm.forward_append(models::MatF::Zero(2, 15), state, logits), Error);  // wrong width
  models::MatF bad = models::MatF::Zero(1, 16);
  bad(0, 3) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(lm.forward_append(bad, state, logits), Error);
  lm.forward_append(models::MatF::Zero(19, 16), state, logits);
  EXPECT_THROW(lm.forward_append(models::MatF::Zero(2, 16), state, logits), Error);  // past max_len 20
  lm.forward_append(models::MatF::Zero(1, 16), state, logits);  // exactly max_len is fine
  EXPECT_EQ(state.len, 20);
}

// The cached step answers like the recomputing one for the calls a beam search makes (every
// prefix extends one of the last call's) and for prefixes it has not seen (rebuilt from the root).
TEST(IncrementalDecode, CachedStepEqualsRecompute) {
  Rng rng(5);
  const CausalLm lm("lm", lm_config(), rng);
  const models::MatF prefix = random_rows<float>(3, 16, rng);
  const StepFn full = prefix_step(lm, prefix), cached = cached_prefix_step(lm, prefix);
  const std::vector<std::vector<std::vector<int>>> calls = {
      {{}},
      {{7}, {9}, {4}},
      {{7, 5}, {7, 8}, {4, 4}},        // {9} dropped, {7} branches twice
      {{7, 5, 6}},
      {{12, 13, 14, 15}, {}},          // unseen prefixes: rebuilt
      {{12, 13, 14, 15, 16}, {7, 5, 6, 1}},  // one extends the last call, one does not
  };
  for (size_t c = 0; c < calls.size(); ++c) {
    models::MatF a, b;
    full(calls[c], a);
    cached(calls[c], b);
    ASSERT_EQ(a.rows(), b.rows()) << "call " << c;
    ASSERT_EQ(a.cols(), lm_config().vocab);
    ASSERT_EQ(a.cols(), b.cols());
    EXPECT_LE((a - b).cwiseAbs().maxCoeff(), 1e-5f) << "call " << c;
  }
}

// End to end: beam search (widths 1, 3, 5) and greedy decoding through the cached captioner give
// the hypotheses of the recomputing step, with log-probabilities equal to 1e-5.
TEST(IncrementalDecode, CaptionBeamsEqualRecompute) {
  Rng rng(8);
  const CausalLm lm("lm", lm_config(), rng);
  const Mapper mapper("map", mapper_config(), rng);
  for (int trial = 0; trial < 3; ++trial) {
    const models::MatF z = random_rows<float>(1, 6, rng);
    models::MatF prefix;
    typename Mapper::Cache mc;
    mapper.forward(z, prefix, mc);
    for (int width : {1, 3, 5}) {
      BeamOptions o;
      o.beam_width = width;
      o.max_length = 12;
      o.end_token = kEosToken;
      const auto want = beam_search(prefix_step(lm, prefix), o);
      const auto got = caption_beam(lm, mapper, z, o);
      ASSERT_EQ(got.size(), want.size()) << "trial " << trial << " width " << width;
      for (size_t i = 0; i < got.size(); ++i) {
        EXPECT_EQ(got[i].tokens, want[i].tokens) << "trial " << trial << " width " << width << " rank " << i;
        EXPECT_NEAR(got[i].log_prob, want[i].log_prob, 1e-5);
        EXPECT_EQ(got[i].finished, want[i].finished);
      }
    }
    const Hypothesis g = caption_greedy(lm, mapper, z, 12);
    const Hypothesis w = greedy_decode(prefix_step(lm, prefix), 12, kEosToken);
    EXPECT_EQ(g.tokens, w.tokens);
    EXPECT_NEAR(g.log_prob, w.log_prob, 1e-5);
  }
}

}  // namespace
}  // namespace clasp::caption
