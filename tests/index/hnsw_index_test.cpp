#include "index/hnsw_index.h"

#include <gtest/gtest.h>

#include <set>

#include "index/flat_index.h"
#include "tests/index/test_data.h"

namespace clasp::index {
namespace {

using testing::make_items;
using testing::views;

double recall_at(const Index& approx, const Index& exact, const std::vector<GaussianView>& queries, size_t k,
                 const SearchParams& p) {
  const auto a = approx.search(queries, k, p);
  const auto e = exact.search(queries, k, p);
  size_t hit = 0, total = 0;
  for (size_t j = 0; j < queries.size(); ++j) {
    std::set<uint64_t> truth;
    for (const Hit& h : e[j]) truth.insert(h.id);
    for (const Hit& h : a[j]) hit += truth.count(h.id);
    total += e[j].size();
  }
  return double(hit) / double(total);
}

// The stated setting: low-rank (embedding-like) data, N = 20000, d = 64, HNSW16, efC = 100,
// ef = 64 (ef = 128 for csd, whose per-item sigma term the mean-L2 graph does not see); recall@10
// against the exact index must reach 0.95 for each score served.
TEST(HnswIndex, RecallAt10AgainstExactOnLowRankData) {
  const size_t n = 20000, d = 64;
  const auto items = make_items(n, d, 101, 16);
  const auto queries = make_items(200, d, 202, 16, 1000000);
  HnswParams hp;
  hp.M = 16;
  hp.ef_construction = 100;
  hp.ef_search = 64;
  HnswIndex hnsw(d, hp);
  hnsw.add_batch(items);
  FlatIndex flat(d);
  flat.add_batch(items);
  ASSERT_EQ(hnsw.size(), n);
  const auto qv = views(queries);
  for (Score s : {Score::kInnerProduct, Score::kCosine, Score::kExpectedSqDist, Score::kWasserstein2}) {
    SearchParams p;
    p.score = s;
    if (s == Score::kExpectedSqDist) p.ef_search = 128;
    const double r = recall_at(hnsw, flat, qv, 10, p);
    EXPECT_GE(r, 0.95) << score_name(s);
    RecordProperty(std::string("recall10_") + score_name(s), std::to_string(r));
  }
  // A larger beam cannot be worse on average: recall grows with ef.
  SearchParams lo, hi;
  lo.ef_search = 10;
  hi.ef_search = 200;
  EXPECT_LE(recall_at(hnsw, flat, qv, 10, lo), recall_at(hnsw, flat, qv, 10, hi) + 1e-9);
  // Scores reported by the graph index are the exact scores of the returned items.
  const auto a = hnsw.search_one(qv[0], 10);
  for (const Hit& h : a)
    EXPECT_NEAR(h.score, score_reference(Score::kInnerProduct, qv[0], items[h.id].view(), h.id), 1e-4);
}

TEST(HnswIndex, SingleAddsRemovalAndFilter) {
  const size_t d = 24;
  const auto items = make_items(1500, d, 5, 6);
  HnswIndex hnsw(d, HnswParams{8, 64, 64, 1});
  for (const Item& it : items) hnsw.add(it);  // the serial path
  FlatIndex flat(d);
  flat.add_batch(items);
  const auto queries = make_items(50, d, 6, 6, 99999);
  const auto qv = views(queries);
  EXPECT_GE(recall_at(hnsw, flat, qv, 10, {}), 0.95);
  for (uint64_t id = 0; id < 1500; id += 3) {
    EXPECT_TRUE(hnsw.remove(id));
    EXPECT_TRUE(flat.remove(id));
  }
  EXPECT_FALSE(hnsw.remove(0));
  EXPECT_EQ(hnsw.size(), 1000u);
  EXPECT_FALSE(hnsw.get(3));
  SearchParams p;
  p.modality = Modality::kText;
  const auto res = hnsw.search(qv, 10, p);
  for (const auto& hits : res) {
    EXPECT_EQ(hits.size(), 10u);
    for (const Hit& h : hits) {
      EXPECT_NE(h.id % 3, 0u) << "removed item returned";
      EXPECT_EQ(h.id % 2, 1u) << "filter ignored";
    }
  }
  EXPECT_GE(recall_at(hnsw, flat, qv, 10, p), 0.9);
  // Re-adding a removed id is a new row.
  hnsw.add(items[3]);
  EXPECT_EQ(hnsw.search_one(items[3].view(), 1).front().id, 3u);
}

}  // namespace
}  // namespace clasp::index
