// index/scoring: every Score's reduction to a dot product over stored rows gives the reference
// score, and the Monte Carlo re-scoring ranks candidates by the reference match probability.
#include "index/scoring.h"

#include <gtest/gtest.h>

#include "tests/index/test_data.h"

namespace clasp::index {
namespace {

TEST(Scoring, PlannedKeysGiveTheReferenceScoreForEveryScore) {
  const size_t d = 20;  // padded to 32: the padding must not leak into any score
  const auto items = testing::make_items(12, d, 3);
  const auto queries = testing::make_items(3, d, 4);
  VectorStore store(d);
  for (const Item& it : items) store.append(it);
  ASSERT_EQ(store.padded_dim(), 32u);
  for (Score s : {Score::kInnerProduct, Score::kCosine, Score::kExpectedSqDist, Score::kWasserstein2}) {
    for (const Item& qi : queries) {
      QueryPlan plan = QueryPlan::make(s, store.padded_dim());
      std::vector<float> qm(store.padded_dim(), 9.0f), qs(store.padded_dim(), 9.0f);  // overwritten
      plan.fill(qi.view(), store.padded_dim(), qm.data(), qs.data());
      for (size_t j = d; j < store.padded_dim(); ++j) ASSERT_EQ(qm[j], 0.0f);
      for (size_t r = 0; r < store.size(); ++r) {
        double dot = 0;
        for (size_t j = 0; j < store.padded_dim(); ++j) dot += double(qm[j]) * store.mean(r)[j];
        if (plan.with_sigma)
          for (size_t j = 0; j < store.padded_dim(); ++j) dot += double(qs[j]) * store.sigma(r)[j];
        const float got = plan.score_of(plan.key_of(static_cast<float>(dot), store, r));
        const double want = score_reference(s, qi.view(), items[r].view(), items[r].id);
        EXPECT_NEAR(got, want, 1e-5 * (1 + std::abs(want))) << score_name(s) << " row " << r;
      }
    }
  }
}

TEST(Scoring, PlanShapesFollowTheScore) {
  EXPECT_EQ(QueryPlan::make(Score::kInnerProduct, 16).key, QueryPlan::Key::kPlain);
  EXPECT_EQ(QueryPlan::make(Score::kCosine, 16).key, QueryPlan::Key::kInvNorm);
  EXPECT_EQ(QueryPlan::make(Score::kExpectedSqDist, 16).key, QueryPlan::Key::kBiased);
  EXPECT_EQ(QueryPlan::make(Score::kMatchProb, 16).key, QueryPlan::Key::kBiased);  // csd pre-ranking
  EXPECT_FALSE(QueryPlan::make(Score::kExpectedSqDist, 16).with_sigma);
  EXPECT_TRUE(QueryPlan::make(Score::kWasserstein2, 16).with_sigma);
  VectorStore store(4);
  store.append(testing::make_items(1, 4, 1)[0]);
  EXPECT_EQ(QueryPlan::make(Score::kInnerProduct, 16).row_constants(store), nullptr);
  EXPECT_EQ(QueryPlan::make(Score::kCosine, 16).row_constants(store), store.inv_norms());
  EXPECT_EQ(QueryPlan::make(Score::kWasserstein2, 16).row_constants(store), store.biases());
  // A zero query under cosine scores 0 rather than dividing by zero.
  QueryPlan p = QueryPlan::make(Score::kCosine, 16);
  std::vector<float> zero(4, 0.0f), out(16);
  p.fill({zero, {}}, 16, out.data(), nullptr);
  EXPECT_EQ(p.key_mul, 0.0f);
}

TEST(Scoring, RescoreMatchProbRanksByTheReferenceAndKeepsK) {
  const size_t d = 8;
  auto items = testing::make_items(10, d, 5);
  items[7] = items[2];  // the same Gaussian under two ids: equal means, different sample streams
  items[7].id = 7;
  VectorStore store(d);
  for (const Item& it : items) store.append(it);
  const Item q = testing::make_items(1, d, 6)[0];
  MatchProbParams mc;
  mc.samples = 5;
  mc.scale = 2.0f;
  mc.shift = 2.0f;
  const std::vector<uint32_t> rows{9, 0, 2, 7, 4, 5};
  const auto hits = rescore_match_prob(store, q.view(), rows, 4, mc);
  ASSERT_EQ(hits.size(), 4u);
  std::vector<Hit> want;
  for (uint32_t r : rows)
    want.push_back({items[r].id, static_cast<float>(score_reference(Score::kMatchProb, q.view(), items[r].view(),
                                                                    items[r].id, mc))});
  std::sort(want.begin(), want.end(), [](const Hit& a, const Hit& b) {
    return a.score != b.score ? a.score > b.score : a.id < b.id;
  });
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(hits[i].id, want[i].id) << i;
    EXPECT_NEAR(hits[i].score, want[i].score, 1e-6);
  }
  EXPECT_EQ(rescore_match_prob(store, q.view(), rows, 100, mc).size(), rows.size());
  EXPECT_TRUE(rescore_match_prob(store, q.view(), {}, 3, mc).empty());
}

}  // namespace
}  // namespace clasp::index
