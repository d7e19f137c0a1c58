#include "models/caption/beam_search.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/rng.h"

namespace clasp::caption {
namespace {

// A toy autoregressive model whose next-token distribution depends on the whole prefix: logits
// are drawn from an Rng seeded by a hash of the prefix, then log-softmaxed.
struct ToyModel {
  int vocab = 4;
  uint64_t seed = 1;
  double sharpness = 2.0;
  int calls = 0;

  std::vector<double> log_probs(const std::vector<int>& prefix) const {
    uint64_t h = seed;
    for (int t : prefix) h = h * 1000003ull + static_cast<uint64_t>(t + 1);
    Rng rng(h);
    std::vector<double> l(static_cast<size_t>(vocab));
    double mx = -1e300;
    for (auto& x : l) mx = std::max(mx, x = sharpness * rng.normal());
    double sum = 0;
    for (double x : l) sum += std::exp(x - mx);
    for (auto& x : l) x = x - mx - std::log(sum);
    return l;
  }
  StepFn step() {
    return [this](const std::vector<std::vector<int>>& prefixes, models::MatF& out) {
      ++calls;
      out.resize(static_cast<Eigen::Index>(prefixes.size()), vocab);
      for (size_t p = 0; p < prefixes.size(); ++p) {
        const auto l = log_probs(prefixes[p]);
        for (int v = 0; v < vocab; ++v) out(static_cast<Eigen::Index>(p), v) = static_cast<float>(l[v]);
      }
    };
  }
};

// Every sequence the search could return: ending in the end token at any length <= max_length,
// or exactly max_length long without it; scored in double from the model's float log-probs.
std::vector<Hypothesis> exhaustive(const ToyModel& m, int max_length, int end, double alpha) {
  std::vector<Hypothesis> all;
  std::vector<Hypothesis> frontier(1);
  for (int len = 1; len <= max_length; ++len) {
    std::vector<Hypothesis> next;
    for (const auto& h : frontier) {
      const auto l = m.log_probs(h.tokens);
      for (int v = 0; v < m.vocab; ++v) {
        Hypothesis c = h;
        c.tokens.push_back(v);
        c.log_prob += static_cast<double>(static_cast<float>(l[static_cast<size_t>(v)]));
        c.score = length_normalised(c.log_prob, len, alpha);
        c.finished = v == end;
        if (c.finished || len == max_length) all.push_back(c);
        if (!c.finished) next.push_back(c);
      }
    }
    frontier = std::move(next);
  }
  std::sort(all.begin(), all.end(), [](const Hypothesis& a, const Hypothesis& b) {
    return a.score != b.score ? a.score > b.score : a.tokens < b.tokens;
  });
  return all;
}

TEST(BeamSearch, WideBeamEqualsExhaustiveSearch) {
  for (double alpha : {0.0, 1.0, 0.7}) {
    for (uint64_t seed : {1u, 2u, 3u}) {
      ToyModel m;
      m.seed = seed;
      const auto ref = exhaustive(m, 4, 0, alpha);  // 3^3 + 3^4... sequences, all kept
      BeamOptions o;
      o.beam_width = 1000;
      o.max_length = 4;
      o.end_token = 0;
      o.length_penalty = alpha;
      o.n_best = static_cast<int>(ref.size());
      const auto got = beam_search(m.step(), o);
      ASSERT_EQ(got.size(), ref.size());
      for (size_t i = 0; i < ref.size(); ++i) {
        EXPECT_EQ(got[i].tokens, ref[i].tokens) << "rank " << i << " alpha " << alpha;
        EXPECT_NEAR(got[i].log_prob, ref[i].log_prob, 1e-9);
        EXPECT_NEAR(got[i].score, ref[i].score, 1e-9);
        EXPECT_EQ(got[i].finished, ref[i].finished);
      }
    }
  }
}

TEST(BeamSearch, ModestBeamFindsExhaustiveBestOnMostToys) {
  // Beam search is not exact, but with beam 5 over V = 5, length 5 it should match the
  // exhaustive optimum on nearly every toy, and never score above it.
  int exact = 0;
  const int trials = 40;
  for (int s = 0; s < trials; ++s) {
    ToyModel m;
    m.vocab = 5;
    m.seed = 100 + static_cast<uint64_t>(s);
    const auto ref = exhaustive(m, 5, 0, 1.0);
    BeamOptions o;
    o.beam_width = 5;
    o.max_length = 5;
    o.end_token = 0;
    const auto got = beam_search(m.step(), o);
    ASSERT_EQ(got.size(), 5u);
    EXPECT_LE(got[0].score, ref[0].score + 1e-9);
    for (size_t i = 1; i < got.size(); ++i) EXPECT_GE(got[i - 1].score, got[i].score);
    exact += got[0].tokens == ref[0].tokens;
  }
  EXPECT_GE(exact, trials * 3 / 4);
}

TEST(BeamSearch, BeamOfOneIsGreedy) {
  for (uint64_t seed : {5u, 6u, 7u, 8u}) {
    ToyModel m;
    m.vocab = 6;
    m.seed = seed;
    BeamOptions o;
    o.beam_width = 1;
    o.max_length = 6;
    o.end_token = 2;
    o.length_penalty = 0.0;
    const auto beam = beam_search(m.step(), o);
    const auto greedy = greedy_decode(m.step(), 6, 2);
    ASSERT_EQ(beam.size(), 1u);
    EXPECT_EQ(beam[0].tokens, greedy.tokens);
    EXPECT_NEAR(beam[0].log_prob, greedy.log_prob, 1e-9);
    EXPECT_EQ(beam[0].finished, greedy.finished);
  }
}

TEST(BeamSearch, BeatsGreedyOnATrap) {
  // Token 1 looks best first (p 0.6) but every continuation is flat; token 2 (p 0.4) is followed by
  // the end token with certainty. Raw log-prob: greedy "1 x end" <= log(0.6 * 1/3) < log(0.4).
  StepFn step = [](const std::vector<std::vector<int>>& prefixes, models::MatF& out) {
    out.resize(static_cast<Eigen::Index>(prefixes.size()), 3);
    const float ninf = -std::numeric_limits<float>::infinity();
    for (size_t p = 0; p < prefixes.size(); ++p) {
      const auto& x = prefixes[p];
      auto row = out.row(static_cast<Eigen::Index>(p));
      if (x.empty()) row << ninf, std::log(0.6f), std::log(0.4f);
      else if (x[0] == 2) row << 0.0f, ninf, ninf;
      else row.setConstant(std::log(1.0f / 3.0f));
    }
  };
  const auto greedy = greedy_decode(step, 3, 0);
  EXPECT_EQ(greedy.tokens.front(), 1);
  BeamOptions o;
  o.beam_width = 2;
  o.max_length = 3;
  o.end_token = 0;
  o.length_penalty = 0.0;
  const auto beam = beam_search(step, o);
  ASSERT_FALSE(beam.empty());
  EXPECT_EQ(beam[0].tokens, (std::vector<int>{2, 0}));
  EXPECT_TRUE(beam[0].finished);
  EXPECT_NEAR(beam[0].log_prob, std::log(0.4), 1e-6);
}

TEST(BeamSearch, NoEndTokenRunsToMaxLength) {
  ToyModel m;
  BeamOptions o;
  o.beam_width = 3;
  o.max_length = 5;
  o.end_token = -1;
  const auto got = beam_search(m.step(), o);
  ASSERT_EQ(got.size(), 3u);
  for (const auto& h : got) {
    EXPECT_EQ(h.tokens.size(), 5u);
    EXPECT_FALSE(h.finished);
  }
}

TEST(BeamSearch, RejectsBadOptionsAndBadModels) {
  ToyModel m;
  BeamOptions o;
  o.beam_width = 0;
  EXPECT_THROW(beam_search(m.step(), o), Error);
  o = {};
  o.max_length = 0;
  EXPECT_THROW(beam_search(m.step(), o), Error);
  o = {};
  o.end_token = 10;  // vocab is 4
  EXPECT_THROW(beam_search(m.step(), o), Error);
  StepFn wrong_rows = [](const std::vector<std::vector<int>>&, models::MatF& out) {
    out = models::MatF::Zero(7, 3);
  };
  EXPECT_THROW(beam_search(wrong_rows, BeamOptions{}), Error);
  StepFn nan = [](const std::vector<std::vector<int>>& p, models::MatF& out) {
    out = models::MatF::Constant(static_cast<Eigen::Index>(p.size()), 3,
                                 std::numeric_limits<float>::quiet_NaN());
  };
  EXPECT_THROW(beam_search(nan, BeamOptions{}), Error);
  EXPECT_THROW(greedy_decode(nan, 4, 0), Error);
}

}  // namespace
}  // namespace clasp::caption
