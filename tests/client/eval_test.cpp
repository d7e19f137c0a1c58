// Batch retrieval evaluation (client/eval.h): quantiles, R@k over an in-process daemon on
// loopback, and the JSON and table it reports.
#include "client/eval.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "tests/support/loopback_daemon.h"

namespace clasp::client {
namespace {

TEST(Eval, QuantileNearestRank) {
  EXPECT_EQ(quantile({}, 0.5), 0.0);
  EXPECT_EQ(quantile({3, 1, 2}, 0.0), 1.0);
  EXPECT_EQ(quantile({3, 1, 2}, 0.5), 2.0);
  EXPECT_EQ(quantile({3, 1, 2}, 0.99), 3.0);
}

TEST(Eval, RecallAtKCountsTheFirstHitWithTheWantedLabel) {
  server::testing::LoopbackDaemon d(63);
  std::vector<std::string> labels;
  for (int i = 0; i < 8; ++i) {
    api::IngestRequest r;
    r.behaviour = server::testing::make_trajectory(2, 4, 0.3f * static_cast<float>(i) - 1.f);
    r.label = "l" + std::to_string(i);
    ASSERT_TRUE(d.service.ingest(r).info.ok());
  }
  const std::vector<std::string> texts = {"push the red moon", "slide the cube", "zz"};
  // Wanted: each text's own rank-0 and rank-2 labels, and one that is never indexed.
  std::vector<EvalQuery> queries;
  for (const auto& t : texts) {
    api::RetrieveRequest q;
    q.text = t;
    q.k = 3;
    const auto hits = d.service.retrieve(q).hits;
    queries.push_back({t, hits[0].label});
    queries.push_back({t, hits[2].label});
  }
  queries.push_back({"push", "absent"});
  Client c(d.client_options());
  ASSERT_TRUE(c.wait_for_servers(1, 10));
  const EvalResult r = evaluate(c, queries, {3, 1, 3});
  EXPECT_EQ(r.ks, (std::vector<uint32_t>{1, 3}));  // sorted, deduplicated
  EXPECT_EQ(r.queries, 7u);
  EXPECT_EQ(r.errors, 0u);
  ASSERT_EQ(r.recall.size(), 2u);
  EXPECT_DOUBLE_EQ(r.recall[0], 3.0 / 7);
  EXPECT_DOUBLE_EQ(r.recall[1], 6.0 / 7);
  EXPECT_GE(r.p99_ms, r.p50_ms);
  EXPECT_THROW(evaluate(c, queries, {}), Error);

  const auto j = to_json(r);
  EXPECT_EQ(j["queries"], 7);
  EXPECT_DOUBLE_EQ(j["recall"]["R@3"].get<double>(), 6.0 / 7);
  const std::string table = to_table(r);
  EXPECT_NE(table.find("R@1"), std::string::npos);
  EXPECT_NE(table.find("queries"), std::string::npos);
}

TEST(Eval, ErrorRepliesCountAsMisses) {
  server::testing::LoopbackDaemon d(64);
  Client c(d.client_options());
  ASSERT_TRUE(c.wait_for_servers(1, 10));
  const EvalResult r = evaluate(c, {{" ", "l0"}}, {1});  // blank text: an error reply
  EXPECT_EQ(r.queries, 1u);
  EXPECT_EQ(r.errors, 1u);
  EXPECT_EQ(r.recall[0], 0.0);
}

}  // namespace
}  // namespace clasp::client
