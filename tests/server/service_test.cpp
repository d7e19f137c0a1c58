#include "server/service.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "tests/server/test_engine.h"
#include "tests/support/engine_doubles.h"

namespace clasp::server {
namespace {

using testing::make_trajectory;
using testing::ExactLogStore;
using testing::HashingModel;
using testing::TestModel;

struct Fixture : ::testing::Test {
  TestModel model;
  ExactLogStore store{4, ""};
  Service service{model, store, ServiceOptions{}};

  uint64_t ingest(float value, const std::string& label) {
    api::IngestRequest r;
    r.behaviour = make_trajectory(3, 4, value);
    r.label = label;
    r.instruction = "do " + label;
    auto rep = service.ingest(r);
    EXPECT_TRUE(rep.info.ok()) << rep.info.message;
    EXPECT_TRUE(rep.durable);
    return rep.id;
  }
};

TEST_F(Fixture, IngestThenRetrieveByBehaviourFindsItFirst) {
  const uint64_t a = ingest(0.1f, "a");
  const uint64_t b = ingest(0.9f, "b");
  const uint64_t c = ingest(-0.7f, "c");
  EXPECT_EQ(a, 0u);
  EXPECT_EQ(b, 1u);
  EXPECT_EQ(c, 2u);
  api::RetrieveRequest q;
  q.kind = api::QueryKind::kBehaviour;
  q.behaviour = make_trajectory(5, 4, 0.9f);
  q.k = 2;
  q.score = "w2";
  auto rep = service.retrieve(q);
  ASSERT_TRUE(rep.info.ok()) << rep.info.message;
  ASSERT_EQ(rep.hits.size(), 2u);
  EXPECT_EQ(rep.hits[0].id, b);
  EXPECT_EQ(rep.hits[0].label, "b");
  EXPECT_EQ(rep.hits[0].instruction, "do b");
  EXPECT_GE(rep.hits[0].score, rep.hits[1].score);
  // Label filter keeps only matching entries.
  q.label_prefix = "c";
  rep = service.retrieve(q);
  ASSERT_TRUE(rep.info.ok());
  ASSERT_EQ(rep.hits.size(), 1u);
  EXPECT_EQ(rep.hits[0].id, c);
}

TEST_F(Fixture, TextAndEmbeddingQueriesAgree) {
  for (int i = 0; i < 10; ++i) ingest(0.1f * static_cast<float>(i) - 0.5f, "l" + std::to_string(i));
  api::RetrieveRequest t;
  t.text = "push the red moon to the top left corner";
  t.k = 5;
  auto by_text = service.retrieve(t);
  ASSERT_TRUE(by_text.info.ok()) << by_text.info.message;
  api::RetrieveRequest e;
  e.kind = api::QueryKind::kEmbedding;
  e.embedding = model.encode_text(t.text);
  e.k = 5;
  auto by_emb = service.retrieve(e);
  ASSERT_TRUE(by_emb.info.ok());
  EXPECT_EQ(by_text.hits, by_emb.hits);
  EXPECT_EQ(by_text.hits.size(), 5u);
}

TEST_F(Fixture, FramesAreEncodedLikeFeatures) {
  api::IngestRequest r;
  r.behaviour.steps = 2;
  r.behaviour.actions.assign(4, 0.f);
  r.behaviour.frames = {{10, 20, 30}, {40, 50, 60}};
  auto rep = service.ingest(r);
  ASSERT_TRUE(rep.info.ok()) << rep.info.message;
  auto got = store.get(rep.id);
  ASSERT_TRUE(got);
  EXPECT_NEAR(got->embedding.mean[0], (20.0 / 255 + 50.0 / 255) / 2, 1e-5);
}

TEST_F(Fixture, BadInputBecomesErrorReplies) {
  ingest(0.2f, "x");
  auto expect_status = [](const api::ReplyInfo& i, api::Status s) {
    EXPECT_EQ(i.status, s) << i.message;
    EXPECT_FALSE(i.message.empty());
  };
  api::RetrieveRequest q;
  q.text = "";
  expect_status(service.retrieve(q).info, api::Status::kInvalidArgument);
  q.text = std::string(5000, 'x');
  expect_status(service.retrieve(q).info, api::Status::kInvalidArgument);
  q.text = "ok";
  q.k = 0;
  expect_status(service.retrieve(q).info, api::Status::kInvalidArgument);
  q.k = 100000;
  expect_status(service.retrieve(q).info, api::Status::kInvalidArgument);
  q.k = 3;
  q.score = "bogus";
  expect_status(service.retrieve(q).info, api::Status::kInvalidArgument);
  q.score = "";
  q.kind = api::QueryKind::kBehaviour;
  q.behaviour = make_trajectory(3, 7, 0.f);  // wrong width
  expect_status(service.retrieve(q).info, api::Status::kInvalidArgument);
  q.behaviour = make_trajectory(3, 4, 0.f);
  q.behaviour.features[2] = std::numeric_limits<float>::infinity();
  expect_status(service.retrieve(q).info, api::Status::kInvalidArgument);

  api::IngestRequest in;
  in.behaviour = make_trajectory(3, 4, std::nanf(""));
  expect_status(service.ingest(in).info, api::Status::kInvalidArgument);
  in.behaviour = make_trajectory(3, 4, 0.f);
  in.shard = 1;  // not ours
  expect_status(service.ingest(in).info, api::Status::kInvalidArgument);
  EXPECT_EQ(store.size(), 1u);  // nothing bad was added

  api::CaptionRequest c;
  c.behaviour_id = 42;  // unknown
  expect_status(service.caption(c).info, api::Status::kNotFound);
  c.behaviour_id = 0;
  c.beam = 99;
  expect_status(service.caption(c).info, api::Status::kInvalidArgument);
}

TEST_F(Fixture, CaptionByIdAndByBehaviour) {
  const uint64_t id = ingest(0.5f, "x");
  api::CaptionRequest c;
  c.behaviour_id = id;
  c.beam = 4;
  c.n_best = 2;
  auto by_id = service.caption(c);
  ASSERT_TRUE(by_id.info.ok()) << by_id.info.message;
  ASSERT_EQ(by_id.captions.size(), 2u);
  EXPECT_GT(by_id.captions[0].log_prob, by_id.captions[1].log_prob);
  c.behaviour = make_trajectory(3, 4, 0.5f);
  auto by_traj = service.caption(c);
  ASSERT_TRUE(by_traj.info.ok());
  EXPECT_EQ(by_id.captions, by_traj.captions);  // same embedding, same captions
}

TEST(Service, AModelWithoutCaptionerAnswersUnsupported) {
  HashingModel model(4, 8);
  ExactLogStore store(8, "");
  Service service(model, store, {});
  api::CaptionRequest c;
  c.behaviour = make_trajectory(2, 4, 0.f);
  EXPECT_EQ(service.caption(c).info.status, api::Status::kUnsupported);
}

TEST(Service, ShardIdsAreGlobal) {
  TestModel model;
  ExactLogStore store(4, "");
  ServiceOptions o;
  o.shard = 2;
  o.num_shards = 3;
  Service service(model, store, o);
  api::IngestRequest r;
  r.shard = 2;
  r.behaviour = make_trajectory(2, 4, 0.f);
  EXPECT_EQ(service.ingest(r).id, 2u);
  EXPECT_EQ(service.ingest(r).id, 5u);
  api::CaptionRequest c;
  c.behaviour_id = 5;
  EXPECT_TRUE(service.caption(c).info.ok());
  c.behaviour_id = 4;  // another shard's id
  EXPECT_EQ(service.caption(c).info.status, api::Status::kNotFound);
  ServiceOptions bad;
  bad.shard = 3;
  bad.num_shards = 3;
  EXPECT_THROW(Service(model, store, bad), Error);
}

TEST(Service, StatusReportsSizesAndVersions) {
  TestModel model;
  ExactLogStore store(4, "");
  Service service(model, store, {});
  api::IngestRequest r;
  r.behaviour = make_trajectory(2, 4, 0.f);
  service.ingest(r);
  const auto s = service.status();
  EXPECT_EQ(s.index_size, 1u);
  EXPECT_EQ(s.model_version, "test-model");
  EXPECT_EQ(s.embed_dim, 4u);
  EXPECT_EQ(s.feature_dim, 4u);
}

}  // namespace
}  // namespace clasp::server
