// End to end: the real clasp-server binary as child processes on loopback, each test on a DDS
// domain of its own, talked to through the client library.
//
// Model: $CLASP_E2E_MODEL if set, else the shipped deploy/data/clasp-default.model. The in-process
// reference loads the same model through the same factory (server/engine_factory.h). The index is
// the real one (index/ Flat + DurableIndex).
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "client/client.h"
#include "common/rng.h"
#include "server/clasp_model_adapter.h"
#include "server/engine_factory.h"
#include "server/index_store.h"
#include "server/service.h"
#include "tests/e2e/daemon_process.h"
#include "tests/server/caption_order.h"
#include "tests/server/dds_domain.h"

namespace clasp {
namespace {

using testing::DaemonProcess;

std::string model_spec() {
  if (const char* e = std::getenv("CLASP_E2E_MODEL")) return e;
  return std::string(CLASP_SOURCE_DIR) + "/deploy/data/clasp-default.model";
}

std::unique_ptr<server::Model> load_model() {
  server::ServerConfig c;
  c.model = model_spec();
  return server::make_model(c);
}

// Per-step feature width of the model under test.
uint32_t feature_dim() {
  static const uint32_t f = load_model()->feature_dim();
  return f;
}

std::string server_binary() { return std::string(CLASP_BINARY_DIR) + "/server/clasp-server"; }

std::string temp_path(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("clasp-e2e-" + std::to_string(::getpid()) + "-" + name);
  return p.string();
}

std::unique_ptr<DaemonProcess> start_daemon(int domain, std::vector<std::string> extra, const std::string& name) {
  std::vector<std::string> args = {"--domain", std::to_string(domain), "--model", model_spec(), "--server-id", name,
                                   "--log-level", "warn"};
  args.insert(args.end(), extra.begin(), extra.end());
  auto d = std::make_unique<DaemonProcess>(server_binary(), args, temp_path(name + ".log"));
  const std::string ready = d->wait_ready();
  EXPECT_FALSE(ready.empty()) << "daemon " << name << " did not start; see " << temp_path(name + ".log");
  return d;
}

client::Client make_client(int domain, double timeout_s = 10) {
  client::ClientOptions o;
  o.domain = domain;
  o.timeout_s = timeout_s;
  return client::Client(o);
}

api::Trajectory random_trajectory(Rng& rng, uint32_t steps) {
  api::Trajectory t;
  t.steps = steps;
  const uint32_t f = feature_dim();
  t.feature_dim = f;
  for (uint32_t i = 0; i < steps * f; ++i) t.features.push_back(static_cast<float>(rng.normal()));
  for (uint32_t i = 0; i < steps * 2; ++i) t.actions.push_back(static_cast<float>(rng.normal(0, 0.01)));
  return t;
}

api::IngestRequest item(Rng& rng, int i, uint32_t shard = 0) {
  static const char* kInstr[] = {"push the red moon to the top left corner", "move the blue cube next to the green star",
                                 "slide the yellow pentagon down", "separate the red moon from the blue cube"};
  api::IngestRequest r;
  r.shard = shard;
  r.behaviour = random_trajectory(rng, 6 + static_cast<uint32_t>(i % 5));
  r.instruction = kInstr[i % 4];
  r.label = "family" + std::to_string(i % 4);
  return r;
}

class E2E : public ::testing::Test {
 protected:
  void TearDown() override { testing::shm_clean(); }
};

TEST_F(E2E, RoundTripsEqualInProcessAndBadInputIsAnsweredWhileServing) {
  const int domain = testing::unique_domain(10);
  auto daemon = start_daemon(domain, {}, "rt");
  auto c = make_client(domain);
  ASSERT_TRUE(c.wait_for_servers(1, 15));

  // The same model and index in-process.
  auto model = load_model();
  server::IndexStore store("Flat", model->embed_dim(), "");
  server::ServiceOptions so;
  so.default_score = "cosine";  // as deploy/clasp.json
  server::Service local(*model, store, so);

  Rng rng(11);
  for (int i = 0; i < 40; ++i) {
    const auto r = item(rng, i);
    const auto wire = c.ingest(r);
    ASSERT_TRUE(wire.info.ok()) << wire.info.message;
    EXPECT_TRUE(wire.durable);
    EXPECT_EQ(wire.id, local.ingest(r).id);
  }
  for (const char* text : {"push the red moon to the top left corner", "blue cube", "slide down", "zzz"}) {
    api::RetrieveRequest q;
    q.text = text;
    q.k = 7;
    const auto wire = c.retrieve(q);
    const auto mine = local.retrieve(q);
    ASSERT_TRUE(wire.info.ok()) << wire.info.message;
    ASSERT_EQ(wire.hits.size(), 7u);
    EXPECT_EQ(wire.hits, mine.hits) << text;
  }
  for (const char* score : {"cosine", "ip", "csd", "w2"}) {
    api::RetrieveRequest q;
    q.kind = api::QueryKind::kBehaviour;
    q.behaviour = random_trajectory(rng, 5);
    q.k = 5;
    q.score = score;
    EXPECT_EQ(c.retrieve(q).hits, local.retrieve(q).hits) << score;
  }
  // Caption: this daemon runs without heads; the reply says so and the daemon keeps serving.
  api::CaptionRequest cap;
  cap.behaviour = random_trajectory(rng, 4);
  const auto caption = c.caption(cap);
  EXPECT_EQ(caption.info.status, local.caption(cap).info.status);

  // Every kind of bad input gets an error reply.
  std::vector<std::pair<std::string, api::RetrieveRequest>> bad;
  api::RetrieveRequest q;
  q.k = 5;
  q.text = "";
  bad.emplace_back("empty text", q);
  q.text = std::string(4096, 'a');
  bad.emplace_back("oversize text", q);
  q.text = "ok";
  q.k = 0;
  bad.emplace_back("k = 0", q);
  q.k = 5000;
  bad.emplace_back("k too large", q);
  q.k = 5;
  q.kind = api::QueryKind::kBehaviour;
  q.behaviour = random_trajectory(rng, 3);
  q.behaviour.features[4] = std::nanf("");
  bad.emplace_back("NaN feature", q);
  q.behaviour = random_trajectory(rng, 3);
  q.behaviour.actions[0] = INFINITY;
  bad.emplace_back("Inf action", q);
  q.behaviour = random_trajectory(rng, 3);
  q.behaviour.feature_dim = feature_dim() + 1;
  bad.emplace_back("wrong feature width", q);
  q.kind = api::QueryKind::kEmbedding;
  q.embedding = {{1, 2}, {1, 1}};
  bad.emplace_back("wrong embedding width", q);
  for (const auto& [what, req] : bad) {
    const auto rep = c.retrieve(req);
    EXPECT_EQ(rep.info.status, api::Status::kInvalidArgument) << what << ": " << rep.info.message;
    EXPECT_FALSE(rep.info.message.empty()) << what;
  }
  api::CaptionRequest unknown;
  unknown.behaviour_id = 123456;
  const auto u = c.caption(unknown);
  EXPECT_NE(u.info.status, api::Status::kOk);
  api::IngestRequest bad_ingest = item(rng, 0);
  bad_ingest.behaviour.actions.pop_back();
  EXPECT_EQ(c.ingest(bad_ingest).info.status, api::Status::kInvalidArgument);

  EXPECT_TRUE(daemon->alive());
  api::RetrieveRequest good;
  good.text = "still serving?";
  good.k = 3;
  EXPECT_TRUE(c.retrieve(good).info.ok());
  const auto st = c.status();
  ASSERT_EQ(st.size(), 1u);
  EXPECT_EQ(st[0].status.index_size, 40u);
  EXPECT_EQ(daemon->terminate(), 0);  // graceful SIGTERM exit
}

// The product's caption path: a daemon serving heads whose "caption" section re-ranks in the
// aligned space (as the heads' default training config writes them) answers caption requests over DDS,
// by id and by trajectory, exactly as the same adapter in-process, best first by re-rank score.
TEST_F(E2E, ReRankedCaptionsOverDdsEqualInProcess) {
  const std::string spec = model_spec();
  const std::string file = temp_path("rerank.model");
  testing::write_caption_order_copy(spec, file, true, 0.0);
  const int domain = testing::unique_domain(40);
  std::vector<std::string> args = {"--domain", std::to_string(domain), "--model", file, "--captioner", file,
                                   "--server-id", "caption", "--log-level", "info"};
  DaemonProcess daemon(server_binary(), args, temp_path("caption.log"));
  ASSERT_FALSE(daemon.wait_ready().empty()) << "see " << temp_path("caption.log");
  auto c = make_client(domain);
  ASSERT_TRUE(c.wait_for_servers(1, 15));

  server::ClaspModelAdapter model(file, file);
  ASSERT_TRUE(model.reranks());
  server::IndexStore store("Flat", model.embed_dim(), "");
  server::ServiceOptions so;
  so.default_score = "cosine";  // as deploy/clasp.json
  server::Service local(model, store, so);
  Rng rng(31);
  for (int i = 0; i < 4; ++i) {
    const auto r = item(rng, i);
    const auto wire_ingest = c.ingest(r);
    ASSERT_TRUE(wire_ingest.info.ok()) << wire_ingest.info.message;
    ASSERT_EQ(local.ingest(r).id, wire_ingest.id);
    api::CaptionRequest q;
    q.behaviour_id = wire_ingest.id;
    q.beam = 5;
    q.n_best = 3;
    q.max_length = 24;
    const auto wire = c.caption(q);
    ASSERT_TRUE(wire.info.ok()) << wire.info.message;
    ASSERT_EQ(wire.captions.size(), 3u);
    EXPECT_EQ(wire.captions, local.caption(q).captions);
    q.behaviour_id = 0;
    q.behaviour = r.behaviour;  // by trajectory: the same embedding, the same captions
    EXPECT_EQ(c.caption(q).captions, wire.captions);
  }
  EXPECT_EQ(daemon.terminate(), 0);
  std::filesystem::remove(file);
  // The log says which order the captioner serves.
  std::ifstream log(temp_path("caption.log"));
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("re-ranked in the aligned space"), std::string::npos);
}

TEST_F(E2E, RestartLosesNothingAcknowledgedEvenAfterKill9DuringIngest) {
  const int domain = testing::unique_domain(20);
  const std::string dir = temp_path("durable-index");
  std::filesystem::remove_all(dir);
  std::set<uint64_t> acked;
  {
    auto daemon = start_daemon(domain, {"--index-dir", dir}, "durable1");
    auto c = make_client(domain, 3);
    ASSERT_TRUE(c.wait_for_servers(1, 15));
    std::atomic<bool> stop{false};
    std::mutex mu;
    std::thread ingester([&] {
      Rng rng(21);
      for (int i = 0; i < 2000 && !stop; ++i) {
        try {
          const auto rep = c.ingest(item(rng, i));
          if (rep.info.ok() && rep.durable) {
            std::lock_guard lock(mu);
            acked.insert(rep.id);
          }
        } catch (const Error&) {
          break;  // the daemon is gone
        }
      }
    });
    for (;;) {
      {
        std::lock_guard lock(mu);
        if (acked.size() >= 60) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    daemon->kill9();  // mid-ingest: requests are in flight
    stop = true;
    ingester.join();
  }
  testing::shm_clean();
  ASSERT_GE(acked.size(), 60u);
  {
    auto daemon = start_daemon(domain, {"--index-dir", dir}, "durable2");
    auto c = make_client(domain);
    ASSERT_TRUE(c.wait_for_servers(1, 15));
    const auto st = c.status();
    ASSERT_EQ(st.size(), 1u);
    EXPECT_GE(st[0].status.index_size, acked.size());
    api::RetrieveRequest q;
    q.text = "anything";
    q.k = static_cast<uint32_t>(std::min<uint64_t>(st[0].status.index_size, api::RequestLimits{}.max_k));
    const auto rep = c.retrieve(q);
    ASSERT_TRUE(rep.info.ok()) << rep.info.message;
    std::set<uint64_t> present;
    for (const auto& h : rep.hits) present.insert(h.id);
    for (uint64_t id : acked) EXPECT_TRUE(present.count(id)) << "acknowledged id " << id << " was lost";
    // New ids continue after the recovered ones, and a graceful restart keeps everything too.
    Rng rng(99);
    const auto more = c.ingest(item(rng, 0));
    ASSERT_TRUE(more.info.ok()) << more.info.message;
    EXPECT_GE(more.id, st[0].status.index_size);
    EXPECT_EQ(daemon->terminate(), 0);
    const uint64_t before = st[0].status.index_size + 1;
    auto again = start_daemon(domain, {"--index-dir", dir}, "durable3");
    auto c2 = make_client(domain);
    ASSERT_TRUE(c2.wait_for_servers(1, 15));
    EXPECT_EQ(c2.status()[0].status.index_size, before);
    EXPECT_EQ(again->terminate(), 0);
  }
  std::filesystem::remove_all(dir);
}

TEST_F(E2E, ShardedQueryEqualsUnsharded) {
  const int sharded = testing::unique_domain(30);
  const int single = testing::unique_domain(31);
  auto s0 = start_daemon(sharded, {"--shard", "0", "--num-shards", "3"}, "shard0");
  auto s1 = start_daemon(sharded, {"--shard", "1", "--num-shards", "3"}, "shard1");
  auto s2 = start_daemon(sharded, {"--shard", "2", "--num-shards", "3"}, "shard2");
  auto one = start_daemon(single, {}, "single");
  auto cs = make_client(sharded);
  auto c1 = make_client(single);
  ASSERT_TRUE(cs.wait_for_servers(3, 20));
  ASSERT_TRUE(c1.wait_for_servers(1, 20));
  Rng rng_a(5), rng_b(5);
  for (int i = 0; i < 60; ++i) {
    const auto a = cs.ingest(item(rng_a, i, static_cast<uint32_t>(i % 3)));
    const auto b = c1.ingest(item(rng_b, i, 0));
    ASSERT_TRUE(a.info.ok() && b.info.ok()) << a.info.message << b.info.message;
    EXPECT_EQ(a.id, b.id);  // round-robin over shards reproduces the unsharded numbering
    EXPECT_EQ(a.info.shard, static_cast<uint32_t>(i % 3));
  }
  const auto statuses = cs.status();
  ASSERT_EQ(statuses.size(), 3u);
  for (uint32_t s = 0; s < 3; ++s) {
    EXPECT_EQ(statuses[s].status.shard, s);
    EXPECT_EQ(statuses[s].status.index_size, 20u);
  }
  Rng rq(77);
  for (int t = 0; t < 6; ++t) {
    api::RetrieveRequest q;
    if (t % 2) {
      q.text = t == 1 ? "push the red moon to the top left corner" : "blue cube star";
    } else {
      q.kind = api::QueryKind::kBehaviour;
      q.behaviour = random_trajectory(rq, 5);
    }
    q.k = 10;
    const auto a = cs.retrieve(q);
    const auto b = c1.retrieve(q);
    ASSERT_TRUE(a.info.ok() && b.info.ok());
    EXPECT_TRUE(a.info.message.empty()) << a.info.message;  // all three shards answered
    EXPECT_EQ(a.hits, b.hits) << "query " << t;
  }
  EXPECT_EQ(s0->terminate(), 0);
  EXPECT_EQ(s1->terminate(), 0);
  EXPECT_EQ(s2->terminate(), 0);
  EXPECT_EQ(one->terminate(), 0);
}

}  // namespace
}  // namespace clasp
