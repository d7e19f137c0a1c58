// Load and latency benchmarks of the clasp service over DDS on loopback, all in one process and one
// run so the figures compare side by side (the machine is shared and noisy):
//   BM_InProcessEncodeText  the model's text encoder alone (Model::encode_text: one OpenMP thread)
//   BM_InProcessEncodeTextOmpDefault   the same on models::ClaspModel with OpenMP's default threads
//   BM_InProcessRetrieve    Service::retrieve without transport (text query: encode + search)
//   BM_RawRoundTrip         a DDS request/reply echo of the same message shapes (no service work)
//   BM_WireRetrieve         the full path: client -> daemon core -> client, for N concurrent
//                           clients (each its own participant), counting lost and mismatched
//                           replies (hits that differ from the in-process answer)
//   BM_InProcessCaption / BM_WireCaption   beam-5 captions (with CLASP_BENCH_CAPTIONER)
//   BM_CaptionDecode        the beam search alone, recomputing every prefix vs key/value-cached
// Environment: CLASP_BENCH_MODEL a CLASPMDL file (e.g. deploy/data/clasp-default.model; default:
// the hashing test double of tests/support/engine_doubles.h, ~0 cost), CLASP_BENCH_CAPTIONER its
// captioning heads,
// CLASP_BENCH_N behaviours (default 100000, random unit-variance means of the model's width),
// CLASP_BENCH_INDEX (default "Flat"; e.g. "HNSW32"), CLASP_BENCH_WORKERS the daemon's worker
// threads (default 2), CLASP_BENCH_LANES its reply lanes (default 8; 1 = one shared reply writer,
// every client receiving every reply); domain from $CLASP_DDS_DOMAIN (default 199).
// One daemon configuration per process: Fast DDS never reuses a participant number within a
// process, and daemons rebuilt in one process were not reliably rediscovered by clients that had
// seen the old one. tests/bench/server_load.sh runs the workers x lanes table (docs/service.md).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <condition_variable>
#include <atomic>
#include <cstdlib>
#include <mutex>
#include <span>
#include <thread>

#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "RetrievalPubSubTypes.h"
#include "client/client.h"
#include "client/eval.h"
#include "common/rng.h"
#include "idl/endpoint.h"
#include "server/config.h"
#include "server/dds_server.h"
#include "models/heads/heads.h"
#include "models/caption/captioner.h"
#include "models/clasp_model.h"
#include "server/engine_factory.h"
#include "server/index_store.h"
#include "server/service.h"
#include "tests/support/engine_doubles.h"
#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

using namespace clasp;
namespace cw = clasp_wire;
// The trained heads bundle (its LM, mapper and config) of models/.
using HeadsBundle = heads::Heads;

constexpr uint32_t kK = 10;

const char* env_or(const char* name, const char* fallback) {
  const char* e = std::getenv(name);
  return e && *e ? e : fallback;
}
int bench_domain() { return std::atoi(env_or("CLASP_DDS_DOMAIN", "199")); }
size_t bench_n() { return static_cast<size_t>(std::atoll(env_or("CLASP_BENCH_N", "100000"))); }
uint32_t env_count(const char* env, uint32_t fallback) {
  const char* e = std::getenv(env);
  return e && *e ? static_cast<uint32_t>(std::atoi(e)) : fallback;
}

const char* kTexts[] = {"push the red moon to the top left corner", "move the blue cube next to the green star",
                        "slide the yellow pentagon down", "separate the red moon from the blue cube"};

std::unique_ptr<server::Model> bench_model() {
  server::ServerConfig c;
  c.model = env_or("CLASP_BENCH_MODEL", "");
  if (c.model.empty()) return std::make_unique<server::testing::HashingModel>(8, 64);
  c.captioner = env_or("CLASP_BENCH_CAPTIONER", "");
  return server::make_model(c);
}

// One daemon (core and DDS layer) shared by every benchmark, and a pool of clients.
struct World {
  std::unique_ptr<server::Model> model = bench_model();
  server::IndexStore store{env_or("CLASP_BENCH_INDEX", "Flat"), model->embed_dim(), ""};
  std::unique_ptr<server::Service> service;
  std::unique_ptr<server::DdsServer> server;
  const uint32_t workers = env_count("CLASP_BENCH_WORKERS", 2), lanes = env_count("CLASP_BENCH_LANES", api::kReplyLanes);
  std::vector<std::unique_ptr<client::Client>> pool;  // see clients()
  uint64_t caption_id = 0;  // a stored behaviour whose mean is a real text embedding (see below)
  World() {
    const uint32_t d = model->embed_dim();
    Rng rng(3);
    for (size_t i = 0; i < bench_n(); ++i) {
      server::StoredEntry e;
      for (uint32_t j = 0; j < d; ++j) {
        e.embedding.mean.push_back(static_cast<float>(rng.normal()));
        e.embedding.sigma.push_back(0.1f);
      }
      e.label = "family" + std::to_string(i % 7);
      store.add(e);
    }
    // Captions decode from a behaviour's mean; random means are off the model's manifold and decode
    // to arbitrary lengths, so caption an entry holding the embedding of a real instruction.
    server::StoredEntry e;
    e.embedding = model->encode_text(kTexts[0]);
    e.label = "caption-probe";
    caption_id = store.add(e);
    service = std::make_unique<server::Service>(*model, store, server::ServiceOptions{});
  }
  server::DdsServer& serve() {
    if (!server) {
      server::DdsServerOptions o;
      o.domain = bench_domain();
      o.workers = workers;
      o.queue_capacity = 1024;
      o.reply_lanes = lanes;
      server = std::make_unique<server::DdsServer>(*service, o);
    }
    return *server;
  }
};

World& world() {
  static World w;
  return w;
}

// Clients and daemon go before Fast DDS's own singletons are destroyed at exit (they were created
// after the World, so static destruction would run them first).
void shutdown_world() {
  World& w = world();
  w.pool.clear();
  w.server.reset();
}

void add_percentiles(benchmark::State& state, std::vector<double>& us, const std::string& prefix = "") {
  state.counters[prefix + "p50_us"] = client::quantile(us, 0.5);
  state.counters[prefix + "p99_us"] = client::quantile(us, 0.99);
}

double since_us(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
}

void BM_InProcessEncodeText(benchmark::State& state) {
  World& w = world();
  std::vector<double> us;
  size_t i = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto e = w.model->encode_text(kTexts[i++ % 4]);
    us.push_back(since_us(t0));
    benchmark::DoNotOptimize(e);
  }
  add_percentiles(state, us);
}
BENCHMARK(BM_InProcessEncodeText)->UseRealTime()->Unit(benchmark::kMicrosecond)->MinTime(0.5);

// The same encoder called on models::ClaspModel directly, with OpenMP's default thread count:
// what the daemon did before its adapter ran a request's model work on one thread.
void BM_InProcessEncodeTextOmpDefault(benchmark::State& state) {
  const std::string path = env_or("CLASP_BENCH_MODEL", "");
  if (path.empty()) return state.SkipWithError("no CLASP_BENCH_MODEL");
  static const models::ClaspModel model = models::ClaspModel::load(path);
  std::vector<double> us;
  size_t i = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto e = model.encode_text(kTexts[i++ % 4]);
    us.push_back(since_us(t0));
    benchmark::DoNotOptimize(e);
  }
  add_percentiles(state, us);
}
BENCHMARK(BM_InProcessEncodeTextOmpDefault)->UseRealTime()->Unit(benchmark::kMicrosecond)->MinTime(0.5);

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
    us.push_back(since_us(t0));
    benchmark::DoNotOptimize(rep);
  }
  add_percentiles(state, us);
  state.counters["index_n"] = static_cast<double>(w.store.size());
}
BENCHMARK(BM_InProcessRetrieve)->UseRealTime()->Unit(benchmark::kMicrosecond)->MinTime(1);

// A bare echo replier on its own topics: the transport's share of a round trip. Args: the echo's
// worker first spins for spin_us microseconds (as long as a search takes: do threads that slept
// that long wake up slower?), or reads scan_mb MB of memory (as much as a Flat search of 100k x 64
// streams: does the reply path then run with cold caches?). `rest` = round trip - the worker's own
// time, as for BM_WireRetrieve.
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
  uint64_t got = 0, got_service_us = 0;
  std::vector<uint64_t> scan(static_cast<size_t>(state.range(1)) << 17, 1);  // scan_mb MB (xor: vectorises)
  // Reply with k hits like a real retrieval reply; written from a worker thread, like the daemon.
  server::WorkQueue<std::function<void()>> q(64);
  std::thread worker([&] {
    while (auto j = q.pop()) (*j)();
  });
  echo = std::make_unique<Rep>(sp.get(), std::span<dds::Publisher* const>(&spub, 1), ssub, "rq/clasp_bench/EchoRequest", "rr/clasp_bench/EchoReply",
                               [&](std::unique_ptr<cw::RetrieveRequest> r, const wire::SampleIdentity& id) {
                                 std::shared_ptr<cw::RetrieveRequest> req(std::move(r));
                                 std::function<void()> job = [&, req, id] {
                                   const auto t0 = std::chrono::steady_clock::now();
                                   const auto spin_until = t0 + std::chrono::microseconds(state.range(0));
                                   while (std::chrono::steady_clock::now() < spin_until) {
                                   }
                                   uint64_t acc = 0;
                                   for (const uint64_t v : scan) acc ^= v;
                                   benchmark::DoNotOptimize(acc);
                                   cw::RetrieveReply rep;
                                   rep.header().request_id(req->header().request_id());
                                   rep.header().service_us(static_cast<uint64_t>(since_us(t0)));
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
            got_service_us = r->header().service_us();
            cv.notify_all();
          });
  while (req.matched_servers() < 1 || req.matched_repliers() < 1 || echo->matched_requesters() < 1)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  cw::RetrieveRequest msg;
  msg.text(kTexts[0]);
  msg.k(kK);
  msg.header().client_id("bench");
  std::vector<double> us, rest;
  uint64_t id = 0;
  for (auto _ : state) {
    msg.header().request_id(++id);
    const auto t0 = std::chrono::steady_clock::now();
    req.send(msg);
    std::unique_lock l(mu);
    cv.wait(l, [&] { return got == id; });
    us.push_back(since_us(t0));
    rest.push_back(us.back() - static_cast<double>(got_service_us));
  }
  add_percentiles(state, us);
  add_percentiles(state, rest, "rest_");
  req.close();
  echo->close(100);
  q.close();
  worker.join();
}
BENCHMARK(BM_RawRoundTrip)
    ->ArgNames({"spin_us", "scan_mb"})
    ->Args({0, 0})
    ->Args({1000, 0})
    ->Args({0, 25})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(1);

// Clients are pooled and reused (participants are a process's scarce resource, see the top).
// Named bench-<i>-client: lanes follow from the names like those of real ids (several clients may
// share a lane: see the foreign counter).
std::vector<client::Client*> clients(World& w, int n) {
  w.serve();
  auto& pool = w.pool;
  while (pool.size() < static_cast<size_t>(n)) {
    client::ClientOptions o;
    o.domain = w.server->domain();
    o.timeout_s = 30;
    o.reply_lanes = w.lanes;
    o.client_id = "bench-" + std::to_string(pool.size()) + "-client";
    pool.push_back(std::make_unique<client::Client>(o));
  }
  std::vector<client::Client*> out;
  for (int i = 0; i < n; ++i) out.push_back(pool[static_cast<size_t>(i)].get());
  for (auto* c : out)
    CLASP_CHECK_CODE(c->wait_for_servers(1, 20), ErrorCode::kIo, "bench client ", c->client_id(), " found no daemon");
  return out;
}

// W workers, N concurrent clients, each sending retrievals back to back. Besides the round trip,
// records the daemon's own service time (info.service_us) and the rest (round trip - service:
// transport, queueing and conversion) per request.
void BM_WireRetrieve(benchmark::State& state) {
  World& w = world();
  const int n_clients = static_cast<int>(state.range(0)), per_client = static_cast<int>(state.range(1));
  const auto cs = clients(w, n_clients);
  std::vector<uint64_t> foreign0;
  for (auto* c : cs) foreign0.push_back(c->foreign_replies());
  // The expected answer of every text, computed in-process once.
  std::vector<std::vector<api::Hit>> expected;
  for (const char* t : kTexts) {
    api::RetrieveRequest q;
    q.text = t;
    q.k = kK;
    expected.push_back(w.service->retrieve(q).hits);
  }
  std::vector<double> all_us, service_us, rest_us;
  uint64_t total = 0, lost = 0, mismatched = 0, busy = 0;
  for (auto _ : state) {
    std::vector<std::thread> threads;
    std::mutex mu;
    for (int c = 0; c < n_clients; ++c)
      threads.emplace_back([&, c] {
        std::vector<double> us, svc, rest;
        uint64_t l = 0, m = 0, b = 0;
        for (int i = 0; i < per_client; ++i) {
          api::RetrieveRequest q;
          const size_t which = static_cast<size_t>(c + i) % 4;
          q.text = kTexts[which];
          q.k = kK;
          const auto t0 = std::chrono::steady_clock::now();
          try {
            const auto rep = cs[static_cast<size_t>(c)]->retrieve(q);
            const double rtt = since_us(t0);
            us.push_back(rtt);
            svc.push_back(static_cast<double>(rep.info.service_us));
            rest.push_back(rtt - static_cast<double>(rep.info.service_us));
            if (rep.info.status == api::Status::kBusy) ++b;
            else if (!rep.info.ok() || rep.hits != expected[which]) ++m;
          } catch (const Error&) {
            ++l;
          }
        }
        std::lock_guard lock(mu);
        all_us.insert(all_us.end(), us.begin(), us.end());
        service_us.insert(service_us.end(), svc.begin(), svc.end());
        rest_us.insert(rest_us.end(), rest.begin(), rest.end());
        lost += l;
        mismatched += m;
        busy += b;
        total += static_cast<uint64_t>(per_client);
      });
    for (auto& t : threads) t.join();
  }
  state.SetItemsProcessed(static_cast<int64_t>(total));
  add_percentiles(state, all_us);
  add_percentiles(state, service_us, "service_");
  add_percentiles(state, rest_us, "rest_");
  uint64_t foreign = 0;
  for (size_t i = 0; i < cs.size(); ++i) foreign += cs[i]->foreign_replies() - foreign0[i];
  state.counters["requests"] = static_cast<double>(total);
  state.counters["lost"] = static_cast<double>(lost);
  state.counters["mismatched"] = static_cast<double>(mismatched);
  state.counters["busy"] = static_cast<double>(busy);
  state.counters["foreign"] = static_cast<double>(foreign);
  state.counters["workers"] = w.workers;
  state.counters["lanes"] = w.lanes;
}
// (clients, requests per client per iteration); workers and lanes are reported as counters.
void wire_args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"clients", "per_client"});
  for (const auto& [n, per] : std::vector<std::pair<int, int>>{{1, 500}, {4, 250}, {8, 125}}) b->Args({n, per});
}
BENCHMARK(BM_WireRetrieve)->Apply(wire_args)->UseRealTime()->Unit(benchmark::kMillisecond)->Iterations(2);

api::CaptionRequest caption_request(const World& w) {
  api::CaptionRequest q;
  q.behaviour_id = w.caption_id;
  q.beam = 5;
  q.n_best = 3;  // as `clasp caption ID --beam 5 --n-best 3` (max_length: the API default, 24)
  return q;
}

void BM_InProcessCaption(benchmark::State& state) {
  World& w = world();
  if (!w.model->can_caption()) return state.SkipWithError("no CLASP_BENCH_CAPTIONER");
  const auto q = caption_request(w);
  std::vector<double> us;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto rep = w.service->caption(q);
    us.push_back(since_us(t0));
    if (!rep.info.ok()) return state.SkipWithError(rep.info.message.c_str());
    benchmark::DoNotOptimize(rep);
  }
  add_percentiles(state, us);
}
BENCHMARK(BM_InProcessCaption)->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(1);

// Beam 5 over the captioning heads alone: arg 0 recomputes the whole prefix at every step
// (prefix_step), arg 1 decodes with the key/value cache (cached_prefix_step, what caption_beam
// uses). Same embedding and options as the service's caption request.
void BM_CaptionDecode(benchmark::State& state) {
  const std::string path = env_or("CLASP_BENCH_CAPTIONER", "");
  if (path.empty()) return state.SkipWithError("no CLASP_BENCH_CAPTIONER");
  static const HeadsBundle heads = HeadsBundle::load(path);
  World& w = world();
  const auto e = w.model->encode_text(kTexts[0]);
  models::MatF z(1, static_cast<Eigen::Index>(e.mean.size()));
  for (size_t i = 0; i < e.mean.size(); ++i) z(0, static_cast<Eigen::Index>(i)) = e.mean[i];
  models::MatF prefix;
  typename caption::Mapper::Cache mc;
  heads.mapper.forward(z, prefix, mc);
  caption::BeamOptions o;
  o.beam_width = 5;
  o.n_best = 3;
  o.max_length = std::min(24, heads.config.lm.max_len - heads.config.mapper.prefix_len);
  o.end_token = caption::kEosToken;
  const bool cached = state.range(0) == 1;
  std::vector<double> us;
#ifdef _OPENMP
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);  // as the daemon's adapter runs it
#endif
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto hyps = caption::beam_search(cached ? caption::cached_prefix_step(heads.lm, prefix)
                                            : caption::prefix_step(heads.lm, prefix), o);
    us.push_back(since_us(t0));
    benchmark::DoNotOptimize(hyps);
  }
#ifdef _OPENMP
  omp_set_num_threads(threads);
#endif
  add_percentiles(state, us);
}
BENCHMARK(BM_CaptionDecode)->ArgName("cached")->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(1);

void BM_WireCaption(benchmark::State& state) {
  World& w = world();
  if (!w.model->can_caption()) return state.SkipWithError("no CLASP_BENCH_CAPTIONER");
  auto* c = clients(w, 1).front();
  const auto q = caption_request(w);
  const auto want = w.service->caption(q).captions;
  std::vector<double> us;
  uint64_t mismatched = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto rep = c->caption(q);
    us.push_back(since_us(t0));
    if (!rep.info.ok() || rep.captions != want) ++mismatched;
  }
  add_percentiles(state, us);
  state.counters["mismatched"] = static_cast<double>(mismatched);
}
BENCHMARK(BM_WireCaption)->UseRealTime()->Unit(benchmark::kMillisecond)->Iterations(200);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  shutdown_world();
  return 0;
}
