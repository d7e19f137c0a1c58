// The DDS layer in-process: a DdsServer and Clients in one process on a domain of this run's own.
#include "server/dds_server.h"

#include <array>
#include <atomic>
#include <thread>

#include <gtest/gtest.h>

#include "client/client.h"
#include "idl/endpoint.h"
#include "tests/server/dds_domain.h"
#include "tests/server/test_engine.h"
#include "tests/support/engine_doubles.h"

namespace clasp::server {
namespace {

using testing::make_trajectory;
using testing::ExactLogStore;
using testing::TestModel;

client::ClientOptions client_options(int domain) {
  client::ClientOptions o;
  o.domain = domain;
  o.timeout_s = 10;
  return o;
}

// One daemon on a domain of this run's own: a test model (with an optional per-call delay), an
// in-memory store, the service and its DDS server (`workers` 0 = the server's default).
struct Daemon {
  explicit Daemon(int salt, int delay_ms = 0, uint32_t workers = 0, uint32_t queue_capacity = 0)
      : domain(clasp::testing::unique_domain(salt)), model(4, 4, delay_ms), store(4, ""), service(model, store, {}) {
    DdsServerOptions o;
    o.domain = domain;
    if (workers) o.workers = workers;
    if (queue_capacity) o.queue_capacity = queue_capacity;
    server = std::make_unique<DdsServer>(service, o);
  }
  int domain;
  TestModel model;
  ExactLogStore store;
  Service service;
  std::unique_ptr<DdsServer> server;
};

// A client that has matched the daemon both ways (a first request answered, G3) before the test.
void warm_up(client::Client& c) {
  ASSERT_TRUE(c.wait_for_servers(1, 10));
  api::RetrieveRequest warm;
  warm.text = "warm-up";
  ASSERT_TRUE(c.retrieve(warm).info.ok());
}

TEST(DdsServer, RoundTripsEqualInProcessResults) {
  Daemon d(0);
  const int domain = d.domain;
  client::Client c(client_options(domain));
  ASSERT_TRUE(c.wait_for_servers(1, 10));
  for (int i = 0; i < 12; ++i) {
    api::IngestRequest r;
    r.behaviour = make_trajectory(3, 4, 0.1f * static_cast<float>(i));
    r.label = "l" + std::to_string(i);
    auto rep = c.ingest(r);
    ASSERT_TRUE(rep.info.ok()) << rep.info.message;
    EXPECT_EQ(rep.id, static_cast<uint64_t>(i));
    EXPECT_TRUE(rep.durable);
  }
  api::RetrieveRequest q;
  q.text = "push the blue cube left";
  q.k = 4;
  const auto wire = c.retrieve(q);
  const auto local = d.service.retrieve(q);
  ASSERT_TRUE(wire.info.ok()) << wire.info.message;
  EXPECT_EQ(wire.hits, local.hits);
  EXPECT_EQ(wire.hits.size(), 4u);
  api::CaptionRequest cap;
  cap.behaviour_id = 3;
  EXPECT_EQ(c.caption(cap).captions, d.service.caption(cap).captions);
  const auto st = c.status();
  ASSERT_EQ(st.size(), 1u);
  EXPECT_EQ(st[0].status.index_size, 12u);
  EXPECT_EQ(st[0].status.workers, 2u);
  EXPECT_GE(st[0].status.served, 14u);
}

// Replies travel on the client's reply lane (idl/endpoint.h): a client alone on its lane receives
// no other client's replies; one sharing a lane receives (and drops) them.
TEST(DdsServer, ClientsReceiveOnlyTheRepliesOfTheirLane) {
  Daemon d(4);
  const int domain = d.domain;
  // Client ids: a and a2 share lane 0, b is on another lane.
  std::vector<std::string> lane0;
  std::string b;
  for (int i = 0; lane0.size() < 2 || b.empty(); ++i) {
    const std::string id = "lane-test-" + std::to_string(i);
    if (wire::reply_lane(id, api::kReplyLanes) == 0) lane0.push_back(id);
    else if (b.empty()) b = id;
  }
  const std::string a = lane0[0], a2 = lane0[1];
  auto opts = [&](const std::string& id) {
    auto co = client_options(domain);
    co.client_id = id;
    return co;
  };
  client::Client ca(opts(a)), ca2(opts(a2)), cb(opts(b));
  // A client-side match does not mean the daemon's writer has matched the client's reader: a reply
  // sent before that is lost to a2. Warm each client up (its own call answered), let the warm-ups'
  // cross-deliveries settle, then count from there.
  for (auto* c : {&ca2, &cb, &ca}) ASSERT_NO_FATAL_FAILURE(warm_up(*c));
  auto foreign = [&] {
    return std::array<uint64_t, 3>{ca.foreign_replies(), ca2.foreign_replies(), cb.foreign_replies()};
  };
  auto base = foreign();
  for (int quiet = 0, i = 0; quiet < 10 && i < 200; ++i) {  // 200 ms without a change, at most 4 s
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const auto now = foreign();
    quiet = now == base ? quiet + 1 : 0;
    base = now;
  }
  auto delta = [&](int who) { return foreign()[who] - base[who]; };
  api::RetrieveRequest q;
  q.kind = api::QueryKind::kText;
  q.text = "push the blue cube left";
  constexpr uint64_t kCalls = 10;
  for (uint64_t i = 0; i < kCalls; ++i) ASSERT_TRUE(ca.retrieve(q).info.ok());
  for (int i = 0; i < 100 && delta(1) < kCalls; ++i)  // delivery to a2 is asynchronous
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(delta(1), kCalls);
  EXPECT_EQ(delta(2), 0u);
  EXPECT_EQ(delta(0), 0u);
  // b's own calls are answered on its lane and reach neither a nor a2.
  for (uint64_t i = 0; i < kCalls; ++i) ASSERT_TRUE(cb.retrieve(q).info.ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(delta(0), 0u);
  EXPECT_EQ(delta(1), kCalls);
}

// A client with another lane count finds the daemon but none of its replies: a clear error.
TEST(DdsServer, ClientWithAnotherLaneCountGetsAClearError) {
  Daemon d(5);
  const int domain = d.domain;
  auto co = client_options(domain);
  co.reply_lanes = 1;
  co.discovery_timeout_s = 2;
  client::Client c(co);
  api::RetrieveRequest q;
  q.text = "push the blue cube left";
  try {
    c.retrieve(q);
    ADD_FAILURE() << "a client on a lane no daemon writes to was answered";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("reply_lanes"), std::string::npos) << e.what();
  }
}

TEST(DdsServer, BadRequestsGetErrorRepliesAndServingContinues) {
  Daemon d(1);
  const int domain = d.domain;
  client::Client c(client_options(domain));
  api::RetrieveRequest q;
  q.text = "";
  EXPECT_EQ(c.retrieve(q).info.status, api::Status::kInvalidArgument);
  q.text = "fine";
  q.k = 0;
  EXPECT_EQ(c.retrieve(q).info.status, api::Status::kInvalidArgument);
  api::IngestRequest in;
  in.behaviour = make_trajectory(2, 9, 0.f);
  auto bad = c.ingest(in);
  EXPECT_EQ(bad.info.status, api::Status::kInvalidArgument);
  EXPECT_NE(bad.info.message.find("width"), std::string::npos) << bad.info.message;
  api::CaptionRequest cap;
  cap.behaviour_id = 77;
  EXPECT_EQ(c.caption(cap).info.status, api::Status::kNotFound);
  q.k = 3;
  EXPECT_TRUE(c.retrieve(q).info.ok());
}

TEST(DdsServer, OverloadIsAnsweredBusyNeverDropped) {
  Daemon d(2, 40, 1, 2);
  const int domain = d.domain;
  client::Client c(client_options(domain));
  ASSERT_NO_FATAL_FAILURE(warm_up(c));
  constexpr int kThreads = 16;
  std::atomic<int> ok{0}, busy{0}, other{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      api::RetrieveRequest q;
      q.text = "query " + std::to_string(t);
      q.k = 1;
      try {
        const auto rep = c.retrieve(q);
        if (rep.info.ok()) ok++;
        else if (rep.info.status == api::Status::kBusy) busy++;
        else other++;
      } catch (const Error& e) {  // a lost reply fails the test instead of aborting the binary
        ADD_FAILURE() << "request not answered: " << e.what();
        other++;
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(ok + busy, kThreads);
  EXPECT_EQ(other.load(), 0);
  EXPECT_GT(busy.load(), 0);
  EXPECT_GE(ok.load(), 1);
  // The daemon counts at least the busy replies the clients saw (a G3 resend can add one more).
  EXPECT_GE(d.server->status().rejected_busy, static_cast<uint64_t>(busy.load()));
}

TEST(DdsServer, StopAnswersQueuedWorkThenLeavesTheDomain) {
  Daemon d(3, 20, 1);
  const int domain = d.domain;
  client::Client c(client_options(domain));
  ASSERT_NO_FATAL_FAILURE(warm_up(c));
  std::atomic<int> answered{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      api::RetrieveRequest q;
      q.text = "x";
      q.k = 1;
      try {
        const auto rep = c.retrieve(q);
        if (rep.info.ok() || rep.info.status == api::Status::kBusy) answered++;
      } catch (const Error& e) {
        ADD_FAILURE() << "request not answered: " << e.what();
      }
    });
  // Stop once all four are inside the daemon (queued or being served), not before.
  for (int i = 0; i < 500; ++i) {
    const auto st = d.server->status();
    if (st.served + st.queue_depth >= 1 + 3) break;  // warm-up + >= 3 taken; the 4th is in a worker
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  d.server->stop();
  for (auto& t : threads) t.join();
  EXPECT_EQ(answered.load(), 4);  // every request got an answer, none timed out
  d.server.reset();
  client::ClientOptions quick = client_options(domain);
  quick.discovery_timeout_s = 0.5;
  client::Client late(quick);
  api::RetrieveRequest q;
  q.text = "x";
  EXPECT_THROW(late.retrieve(q), Error);  // no daemon any more: a clear transport error
}

}  // namespace
}  // namespace clasp::server
