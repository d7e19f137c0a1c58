// Load and latency benchmarks of the clasp service over DDS on loopback, all in one process and one
// run so the figures compare side by side (the machine is shared and noisy):
//   BM_InProcessRetrieve   Service::retrieve without transport (text query, exact Flat index)
//   BM_RawRoundTrip        a DDS request/reply echo of the same message shapes (no service work)
//   BM_WireRetrieve        the full path: client -> daemon core -> client, with N concurrent
//                          clients (each its own participant), counting lost and mismatched replies
//                          (a reply whose hits differ from the in-process answer counts as mismatched)
// Index: CLASP_BENCH_N behaviours (default 100000) of width 64 (random unit-variance means), kind
// CLASP_BENCH_INDEX (default "Flat"; e.g. "HNSW32"), CLASP_BENCH_WORKERS worker threads (default
// 2); domain from $CLASP_DDS_DOMAIN (default 199). Run:
//   build-server/tests/bench/server_load --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include <algorithm>
#include <condition_variable>
#include <atomic>
#include <cstdlib>
#include <mutex>
#include <thread>

#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "RetrievalPubSubTypes.h"
#include "client/client.h"
#include "client/eval.h"
#include "common/rng.h"
#include "idl/endpoint.h"
#include "server/dds_server.h"
#include "server/index_store.h"
#include "server/service.h"
#include "server/standin.h"

namespace {

using namespace clasp;
namespace cw = clasp_wire;

constexpr uint32_t kF = 8, kD = 64, kK = 10;

int bench_domain() {
  const char* e = std::getenv("CLASP_DDS_DOMAIN");
  return e ? std::atoi(e) : 199;
}
std::string bench_index() {
  const char* e = std::getenv("CLASP_BENCH_INDEX");
  return e ? e : "Flat";
}
uint32_t bench_workers() {
  const char* e = std::getenv("CLASP_BENCH_WORKERS");
  return e ? static_cast<uint32_t>(std::atoi(e)) : 2;
}
size_t bench_n() {
  const char* e = std::getenv("CLASP_BENCH_N");
  return e ? static_cast<size_t>(std::atoll(e)) : 100000;
}

const char* kTexts[] = {"push the red moon to the top left corner", "move the blue cube next to the green star",
                        "slide the yellow pentagon down", "separate the red moon from the blue cube"};

// One daemon core shared by every benchmark.
struct World {
  server::StandinModel model{kF, kD};
  server::IndexStore store{bench_index(), kD, ""};
  std::unique_ptr<server::Service> service;
  std::unique_ptr<server::DdsServer> server;
  World(uint32_t workers) {
    Rng rng(3);
    for (size_t i = 0; i < bench_n(); ++i) {
      server::StoredEntry e;
      for (uint32_t d = 0; d < kD; ++d) {
        e.embedding.mean.push_back(static_cast<float>(rng.normal()));
        e.embedding.sigma.push_back(0.1f);
      }
      e.label = "family" + std::to_string(i % 7);
      store.add(e);
    }
    service = std::make_unique<server::Service>(model, store, server::ServiceOptions{});
    server::DdsServerOptions o;
    o.domain = bench_domain();
    o.workers = workers;
    o.queue_capacity = 1024;
    server = std::make_unique<server::DdsServer>(*service, o);
  }
};

World& world() {
  static World w(bench_workers());
  return w;
}

void add_percentiles(benchmark::State& state, std::vector<double>& us) {
  state.counters["p50_us"] = client::quantile(us, 0.5);
  state.counters["p99_us"] = client::quantile(us, 0.99);
}

void BM_InProcessRetrieve(benchmark::State& state) {
  World& w = world();
  api::RetrieveRequest q;
  q.k = kK;
  std::vector<double> us;
  size_t i = 0;
  for (auto _ : state) {
    q.text = kTexts[i++ % 4];
    const auto t0 = std::chrono::steady_clock::now();
    auto rep = w.service->retrieve(q);
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    benchmark::DoNotOptimize(rep);
  }
  add_percentiles(state, us);
  state.counters["index_n"] = static_cast<double>(w.store.size());
  state.counters["workers"] = bench_workers();
}
BENCHMARK(BM_InProcessRetrieve)->UseRealTime()->Unit(benchmark::kMicrosecond);

// A bare echo replier on its own topics: the transport's share of a round trip.
void BM_RawRoundTrip(benchmark::State& state) {
  namespace dds = eprosima::fastdds::dds;
  using Rep = wire::Replier<cw::RetrieveRequest, cw::RetrieveRequestPubSubType, cw::RetrieveReply,
                            cw::RetrieveReplyPubSubType>;
  using Req = wire::Requester<cw::RetrieveRequest, cw::RetrieveRequestPubSubType, cw::RetrieveReply,
                              cw::RetrieveReplyPubSubType>;
  auto sp = wire::create_participant(bench_domain(), "", "bench-echo-server");
  auto cp = wire::create_participant(bench_domain(), "", "bench-echo-client");
  auto* spub = sp->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  auto* ssub = sp->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  auto* cpub = cp->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  auto* csub = cp->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  std::unique_ptr<Rep> echo;
  std::mutex mu;
  std::condition_variable cv;
  uint64_t got = 0;
  // Reply with k hits like a real retrieval reply; written from a worker thread, like the daemon.
  server::WorkQueue<std::function<void()>> q(64);
  std::thread worker([&] {
    while (auto j = q.pop()) (*j)();
  });
  echo = std::make_unique<Rep>(sp.get(), spub, ssub, "rq/clasp_bench/EchoRequest", "rr/clasp_bench/EchoReply",
                               [&](std::unique_ptr<cw::RetrieveRequest> r, const wire::SampleIdentity& id) {
                                 std::shared_ptr<cw::RetrieveRequest> req(std::move(r));
                                 std::function<void()> job = [&, req, id] {
                                   cw::RetrieveReply rep;
                                   rep.header().request_id(req->header().request_id());
                                   std::vector<cw::Hit> hits(kK);
                                   for (auto& h : hits) h.label("family0");
                                   rep.hits(std::move(hits));
                                   echo->reply(rep, id);
                                 };
                                 q.try_push(job);
                               });
  Req req(cp.get(), cpub, csub, "rq/clasp_bench/EchoRequest", "rr/clasp_bench/EchoReply",
          [&](std::unique_ptr<cw::RetrieveReply> r, const wire::SampleIdentity&) {
            std::lock_guard l(mu);
            got = r->header().request_id();
            cv.notify_all();
          });
  while (req.matched_servers() < 1 || req.matched_repliers() < 1 || echo->matched_requesters() < 1)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  cw::RetrieveRequest msg;
  msg.text(kTexts[0]);
  msg.k(kK);
  msg.header().client_id("bench");
  std::vector<double> us;
  uint64_t id = 0;
  for (auto _ : state) {
    msg.header().request_id(++id);
    const auto t0 = std::chrono::steady_clock::now();
    req.send(msg);
    std::unique_lock l(mu);
    cv.wait(l, [&] { return got == id; });
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  add_percentiles(state, us);
  req.close();
  echo->close(100);
  q.close();
  worker.join();
}
BENCHMARK(BM_RawRoundTrip)->UseRealTime()->Unit(benchmark::kMicrosecond);

// N concurrent clients, each with its own participant, each sending retrievals back to back.
void wire_load(benchmark::State& state, World& w, int clients, uint64_t* busy_out) {
  std::vector<std::unique_ptr<client::Client>> cs;
  for (int i = 0; i < clients; ++i) {
    client::ClientOptions o;
    o.domain = w.server->domain();
    o.timeout_s = 30;
    cs.push_back(std::make_unique<client::Client>(o));
    cs.back()->wait_for_servers(1, 20);
  }
  // The expected answer of every text, computed in-process once.
  std::vector<std::vector<api::Hit>> expected;
  for (const char* t : kTexts) {
    api::RetrieveRequest q;
    q.text = t;
    q.k = kK;
    expected.push_back(w.service->retrieve(q).hits);
  }
  std::vector<double> all_us;
  uint64_t total = 0, lost = 0, mismatched = 0, busy = 0;
  for (auto _ : state) {
    const int per_client = static_cast<int>(state.range(1));
    std::vector<std::thread> threads;
    std::mutex mu;
    for (int c = 0; c < clients; ++c)
      threads.emplace_back([&, c] {
        std::vector<double> us;
        uint64_t l = 0, m = 0, b = 0;
        for (int i = 0; i < per_client; ++i) {
          api::RetrieveRequest q;
          const size_t which = static_cast<size_t>(c + i) % 4;
          q.text = kTexts[which];
          q.k = kK;
          const auto t0 = std::chrono::steady_clock::now();
          try {
            const auto rep = cs[static_cast<size_t>(c)]->retrieve(q);
            us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
            if (rep.info.status == api::Status::kBusy) ++b;
            else if (!rep.info.ok() || rep.hits != expected[which]) ++m;
          } catch (const Error&) {
            ++l;
          }
        }
        std::lock_guard lock(mu);
        all_us.insert(all_us.end(), us.begin(), us.end());
        lost += l;
        mismatched += m;
        busy += b;
        total += static_cast<uint64_t>(per_client);
      });
    for (auto& t : threads) t.join();
  }
  state.SetItemsProcessed(static_cast<int64_t>(total));
  add_percentiles(state, all_us);
  state.counters["requests"] = static_cast<double>(total);
  state.counters["lost"] = static_cast<double>(lost);
  state.counters["mismatched"] = static_cast<double>(mismatched);
  state.counters["busy"] = static_cast<double>(busy);
  if (busy_out) *busy_out = busy;
}

void BM_WireRetrieve(benchmark::State& state) { wire_load(state, world(), static_cast<int>(state.range(0)), nullptr); }
// (clients, requests per client per iteration)
BENCHMARK(BM_WireRetrieve)->Args({1, 500})->Args({4, 250})->Args({16, 100})->UseRealTime()->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
