#include "index/flat_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/error.h"
#include "common/rng.h"
#include "index/eval.h"
#include "tests/index/test_data.h"

namespace clasp::index {
namespace {

using testing::make_items;
using testing::views;

// Naive double-precision top-k (ties by id), the reference for every score.
std::vector<std::pair<double, uint64_t>> naive_topk(const std::vector<Item>& items, const GaussianView& q,
                                                    size_t k, const SearchParams& p) {
  std::vector<std::pair<double, uint64_t>> all;
  for (const Item& it : items) {
    if (p.modality && it.modality != *p.modality) continue;
    all.emplace_back(score_reference(p.score, q, it.view(), it.id, p.mc), it.id);
  }
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  if (all.size() > k) all.resize(k);
  return all;
}

// Checks hits against the reference: the same number of hits, each hit's reported score equal to
// its reference score, and rank by rank the same reference score (so only exact ties may swap ids).
void expect_matches(const std::vector<Item>& items, const GaussianView& q, size_t k, const SearchParams& p,
                    const std::vector<Hit>& hits, double tol) {
  const auto ref = naive_topk(items, q, k, p);
  ASSERT_EQ(hits.size(), ref.size());
  for (size_t r = 0; r < hits.size(); ++r) {
    const Item& it = items[hits[r].id];  // ids are row numbers in these tests
    const double s = score_reference(p.score, q, it.view(), it.id, p.mc);
    EXPECT_NEAR(hits[r].score, s, tol) << score_name(p.score) << " rank " << r;
    EXPECT_NEAR(s, ref[r].first, tol) << score_name(p.score) << " rank " << r << " id " << hits[r].id
                                      << " vs reference id " << ref[r].second;
  }
}

TEST(FlatIndex, ExactForEveryScoreAndBatchSize) {
  for (size_t d : {7, 32, 70}) {
    const auto items = make_items(700, d, 11 + d);
    const auto queries = make_items(70, d, 99 + d, 0, 1000);
    FlatIndex index(d);
    index.add_batch(items);
    ASSERT_EQ(index.size(), items.size());
    for (Score s : {Score::kInnerProduct, Score::kCosine, Score::kExpectedSqDist, Score::kWasserstein2}) {
      for (size_t b : {1, 5, 16, 33, 70}) {
        for (bool filtered : {false, true}) {  // with a modality filter: every other row only
          SearchParams p;
          p.score = s;
          if (filtered) p.modality = Modality::kText;
          const auto qv = views(queries);
          const auto res = index.search(std::span(qv.data(), b), 10, p);
          ASSERT_EQ(res.size(), b);
          for (size_t j = 0; j < b; ++j) expect_matches(items, qv[j], 10, p, res[j], 2e-4);
        }
      }
    }
  }
}

TEST(FlatIndex, MatchProbabilityOverAllItemsMatchesReference) {
  const size_t d = 16;
  const auto items = make_items(120, d, 5);
  const auto queries = make_items(3, d, 6, 0, 500);
  FlatIndex index(d);
  index.add_batch(items);
  SearchParams p;
  p.score = Score::kMatchProb;
  p.mc_candidates = 0;  // score every item: exact against the reference
  p.mc.scale = 2.0f;
  p.mc.shift = 2.0f;
  for (const auto& q : views(queries)) expect_matches(items, q, 5, p, index.search_one(q, 5, p), 1e-5);
}

// Bound on |score(stored item) - score(original item)| for a query: each coded element is off by
// at most e_k (fp16: |x_k| 2^-11; int8: max|x| / 254), the dot by sum |q_k| e_k (int8: plus the
// query's int16 rounding); csd and w2 take
// 2x the dot, cosine divides by |q||x|. Plus float rounding.
double codec_bound(Storage st, const GaussianView& q, const Item& x, Score s) {
  auto dot_err = [&](std::span<const float> qv, const std::vector<float>& xv) {
    float mx = 0;
    for (float v : xv) mx = std::max(mx, std::fabs(v));
    float qmax = 0;  // the int8 kernel also rounds the query to int16 (step max|q| / 32767)
    for (float v : qv) qmax = std::max(qmax, std::fabs(v));
    double e = 0;
    for (size_t k = 0; k < xv.size(); ++k)
      e += st == Storage::kF16 ? std::fabs(qv[k]) * std::fabs(xv[k]) * 0x1p-11
                               : std::fabs(qv[k]) * mx / 254.0 + 1.01 * std::fabs(xv[k]) * qmax / 65534.0;
    return e;
  };
  double b = dot_err(q.mean, x.mean);
  if (s == Score::kCosine) {
    double qq = 0, xx = 0;
    for (size_t k = 0; k < x.mean.size(); ++k) qq += double(q.mean[k]) * q.mean[k], xx += double(x.mean[k]) * x.mean[k];
    b /= std::sqrt(qq * xx);
  }
  if (s == Score::kExpectedSqDist) b *= 2;
  if (s == Score::kWasserstein2) b = 2 * (b + dot_err(q.sigma, x.sigma));
  return b + 2e-4;
}

// Quantised rows: every reported score is within the codec bound of the exact score of that item,
// and rank by rank the exact score of the hit is within twice the largest bound of the reference
// top-k (only near-ties may swap).
TEST(FlatIndex, QuantisedStorageWithinCodecErrorOfReference) {
  for (Storage st : {Storage::kF16, Storage::kI8}) {
    for (size_t d : {7, 32, 70}) {
      const auto items = make_items(700, d, 11 + d, d > 8 ? 8 : 0);
      const auto queries = make_items(40, d, 99 + d, d > 8 ? 8 : 0, 1000);
      FlatIndex index(d, st);
      index.add_batch(items);
      for (Score s : {Score::kInnerProduct, Score::kCosine, Score::kExpectedSqDist, Score::kWasserstein2}) {
        for (size_t b : {1, 5, 33}) {
          SearchParams p;
          p.score = s;
          const auto qv = views(queries);
          const auto res = index.search(std::span(qv.data(), b), 10, p);
          for (size_t j = 0; j < b; ++j) {
            const auto ref = naive_topk(items, qv[j], 10, p);
            ASSERT_EQ(res[j].size(), ref.size());
            double worst = 0;
            for (const Item& it : items) worst = std::max(worst, codec_bound(st, qv[j], it, s));
            for (size_t r = 0; r < ref.size(); ++r) {
              const Item& it = items[res[j][r].id];
              const double exact = score_reference(s, qv[j], it.view(), it.id, p.mc);
              EXPECT_NEAR(res[j][r].score, exact, codec_bound(st, qv[j], it, s))
                  << storage_name(st) << " " << score_name(s) << " d=" << d << " b=" << b << " rank " << r;
              EXPECT_NEAR(exact, ref[r].first, 2 * worst) << storage_name(st) << " " << score_name(s) << " rank " << r;
            }
          }
        }
      }
    }
  }
}

// On seeded low-rank data (like learned embeddings) the quantised top-10 is the fp32 top-10: recall
// against fp32 and the retrieval R@k of noisy copies of stored items stay where fp32 has them.
TEST(FlatIndex, QuantisedStorageKeepsRecallAndRk) {
  const size_t n = 4000, d = 64;
  const auto items = make_items(n, d, 5, 16);
  std::vector<Item> queries = make_items(200, d, 6, 16, 1u << 20);
  Rng rng(8);
  for (size_t j = 0; j < queries.size(); ++j) {  // query j is a noisy copy of item 17 j
    const Item& t = items[17 * j];
    for (size_t k = 0; k < d; ++k) queries[j].mean[k] = t.mean[k] + static_cast<float>(0.1 * rng.normal());
    queries[j].meta.label = t.meta.label;
  }
  FlatIndex exact(d);
  exact.add_batch(items);
  std::vector<EvalQuery> eq;
  for (size_t j = 0; j < queries.size(); ++j) eq.push_back({queries[j].view(), 17 * j, queries[j].meta.label});
  SearchParams p;
  p.score = Score::kExpectedSqDist;
  p.threads = 1;  // hundreds of small searches: one thread each is faster on a shared machine
  const auto qv = views(queries);
  const auto truth = exact.search(qv, 10, p);
  const EvalResult base = evaluate(exact, eq, {1, 5, 10}, p);
  for (Storage st : {Storage::kF16, Storage::kI8}) {
    FlatIndex q(d, st);
    q.add_batch(items);
    const auto got = q.search(qv, 10, p);
    size_t hit = 0;
    for (size_t j = 0; j < qv.size(); ++j)
      for (const Hit& h : got[j])
        hit += std::count_if(truth[j].begin(), truth[j].end(), [&](const Hit& t) { return t.id == h.id; });
    const double recall = double(hit) / (10.0 * qv.size());
    EXPECT_GE(recall, st == Storage::kF16 ? 0.995 : 0.97) << storage_name(st);
    const EvalResult r = evaluate(q, eq, {1, 5, 10}, p);
    for (size_t i = 0; i < 3; ++i) {
      EXPECT_NEAR(r.recall_strict[i], base.recall_strict[i], 0.011) << storage_name(st) << " R@" << r.ks[i];
      EXPECT_NEAR(r.recall_semantic[i], base.recall_semantic[i], 0.011) << storage_name(st) << " R@" << r.ks[i];
    }
    EXPECT_GT(base.recall_strict[2], 0.5);  // the task is neither hopeless nor trivial
    EXPECT_LT(base.recall_strict[0], 0.95);
  }
}

TEST(FlatIndex, QuantisedStorageAddRemoveGetAndMatchProb) {
  const size_t d = 24;
  const auto items = make_items(60, d, 8);
  for (Storage st : {Storage::kF16, Storage::kI8}) {
    FlatIndex index(d, st);
    EXPECT_EQ(index.description(), std::string("Flat,") + storage_name(st));
    for (const Item& it : items) index.add(it);
    EXPECT_TRUE(index.remove(3));
    EXPECT_TRUE(index.remove(59));
    EXPECT_EQ(index.size(), 58u);
    const auto got = index.get(10);  // decoded: within the codec error of what was added
    ASSERT_TRUE(got.has_value());
    for (size_t k = 0; k < d; ++k) {
      EXPECT_NEAR(got->mean[k], items[10].mean[k], st == Storage::kF16 ? 1e-3 : 1.0 / 254);
      EXPECT_NEAR(got->sigma[k], items[10].sigma[k], st == Storage::kF16 ? 2e-4 : 0.3 / 254);
    }
    EXPECT_EQ(index.get(58)->meta, items[58].meta);  // moved into row 3 by the removal
    for (const Hit& h : index.search_one(items[3].view(), 58)) EXPECT_NE(h.id, 3u);
    SearchParams p;
    p.score = Score::kMatchProb;
    const auto hits = index.search_one(items[5].view(), 3, p);
    ASSERT_EQ(hits.size(), 3u);
    EXPECT_EQ(hits[0].id, 5u);  // an item matches itself best
  }
}

// Threads take blocks dynamically; exact ties are still broken by row (= insertion order here), so
// results never depend on the schedule: 5000 identical items, the query is one of them.
TEST(FlatIndex, TiesAreBrokenByRowWhateverTheSchedule) {
  const size_t d = 16;
  Item base = make_items(1, d, 3).front();
  std::vector<Item> items(5000, base);
  for (size_t i = 0; i < items.size(); ++i) items[i].id = 100000 - i;  // row i holds id 100000 - i
  for (Storage st : {Storage::kF32, Storage::kI8}) {
    FlatIndex index(d, st);
    index.add_batch(items);
    for (int threads : {1, 2, 3})
      for (size_t b : {1, 3, 40}) {
        SearchParams p;
        p.threads = threads;
        std::vector<GaussianView> qs(b, base.view());
        for (const auto& hits : index.search(qs, 10, p))
          for (size_t r = 0; r < 10; ++r) ASSERT_EQ(hits[r].id, 100000 - r) << threads << " threads, b=" << b;
      }
  }
}

// fp16 rows cannot hold |x| > 65504 (it would become an infinity and poison every score): such an
// item is refused with the field named, a batch containing one adds nothing; int8 stores it.
TEST(FlatIndex, Fp16RefusesValuesOutsideItsRange) {
  auto items = make_items(4, 8, 2);
  items[2].mean[3] = 1e5f;
  FlatIndex f16(8, Storage::kF16);
  try {
    f16.add(items[2]);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(std::string(e.what()).find("mean[3]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(f16.add_batch(items), Error);
  EXPECT_EQ(f16.size(), 0u);
  f16.add(items[0]);
  FlatIndex i8(8, Storage::kI8);
  i8.add_batch(items);
  EXPECT_EQ(i8.size(), 4u);
  EXPECT_NEAR(i8.get(2)->mean[3], 1e5f, 1e5f / 254);
}

TEST(FlatIndex, ModalityFilterAndSmallIndex) {
  const auto items = make_items(9, 16, 3);
  FlatIndex index(16);
  index.add_batch(items);
  SearchParams p;
  p.modality = Modality::kText;
  const auto hits = index.search_one(items[0].view(), 100, p);
  EXPECT_EQ(hits.size(), 4u);  // odd ids are text
  for (const Hit& h : hits) EXPECT_EQ(h.id % 2, 1u);
  expect_matches(items, items[0].view(), 100, p, hits, 1e-4);
}

TEST(FlatIndex, AddRemoveGet) {
  const auto items = make_items(50, 24, 8);
  FlatIndex index(24);
  for (const Item& it : items) index.add(it);
  EXPECT_TRUE(index.remove(3));
  EXPECT_FALSE(index.remove(3));
  EXPECT_TRUE(index.remove(49));  // the last row
  EXPECT_EQ(index.size(), 48u);
  EXPECT_FALSE(index.get(3).has_value());
  const auto got = index.get(10);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->mean, items[10].mean);
  EXPECT_EQ(got->sigma, items[10].sigma);
  EXPECT_EQ(got->meta, items[10].meta);
  // The removed item is never returned; its own query now finds something else first.
  const auto hits = index.search_one(items[3].view(), 48);
  EXPECT_EQ(hits.size(), 48u);
  for (const Hit& h : hits) EXPECT_NE(h.id, 3u);
  std::vector<Item> rest;
  for (const Item& it : items)
    if (it.id != 3 && it.id != 49) rest.push_back(it);
  // expect_matches indexes items by id, so compare through the full list with removed ones filtered.
  const auto ref = naive_topk(rest, items[3].view(), 48, {});
  for (size_t r = 0; r < hits.size(); ++r) EXPECT_NEAR(hits[r].score, ref[r].first, 1e-4);
  index.add(items[3]);
  EXPECT_EQ(index.search_one(items[3].view(), 1).front().id, 3u);
}

TEST(FlatIndex, RefusesBadInput) {
  FlatIndex index(8);
  Item it = make_items(1, 8, 1).front();
  index.add(it);
  EXPECT_THROW(index.add(it), Error);  // duplicate id
  Item wrong = it;
  wrong.id = 7;
  wrong.mean.resize(9);
  EXPECT_THROW(index.add(wrong), Error);
  Item nan = it;
  nan.id = 8;
  nan.mean[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(index.add(nan), Error);
  Item inf = it;
  inf.id = 9;
  inf.sigma[0] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(index.add(inf), Error);
  Item neg = it;
  neg.id = 10;
  neg.sigma[0] = -0.1f;
  EXPECT_THROW(index.add(neg), Error);
  EXPECT_EQ(index.size(), 1u);
  std::vector<Item> batch = make_items(3, 8, 2, 0, 100);
  batch.push_back(batch[1]);  // a repeat within the batch: refused before anything is added
  EXPECT_THROW(index.add_batch(batch), Error);
  EXPECT_EQ(index.size(), 1u);
  std::vector<float> q(7, 0.1f);
  EXPECT_THROW(index.search_one({q, {}}, 1), Error);
  std::vector<float> qn(8, 0.1f);
  qn[0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(index.search_one({qn, {}}, 1), Error);
  std::vector<float> ok(8, 0.1f);
  EXPECT_THROW(index.search_one({ok, {}}, 0), Error);
  EXPECT_THROW(FlatIndex(0), Error);
  try {
    index.add(wrong);
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(std::string(e.what()).find("dimension"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace clasp::index
