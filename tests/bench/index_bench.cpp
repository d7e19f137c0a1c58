// Google Benchmark suite for clasp_index (never run by ctest):
//   ./build-index/tests/bench/index_bench --benchmark_min_time=0.2
// N = 100k x 256 low-rank items (20k for the graph); counters report queries/s, GB/s and GFLOP/s.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

#include "index/durable_index.h"
#include "index/flat_index.h"
#include "index/hnsw_index.h"
#include "index/kernels.h"
#include "tests/bench/index_data.h"

using namespace clasp::index;

namespace {

constexpr size_t kN = 100000, kD = 256, kGraphN = 20000;

struct Fixture {
  std::vector<Item> queries;
  std::vector<GaussianView> qv;
  FlatIndex flat{kD};
  std::unique_ptr<HnswIndex> hnsw;
  Fixture() {
    bench::DataGen gen(kD, true, 7);
    for (size_t at = 0; at < kN; at += 25000) flat.add_batch(gen.items(25000, at));
    queries = bench::DataGen(kD, true, 99).items(1024, 1ull << 40);
    for (const auto& q : queries) qv.push_back(q.view());
  }
  HnswIndex& graph() {
    if (!hnsw) {
      HnswParams p;
      p.M = 16;
      p.ef_construction = 200;
      hnsw = std::make_unique<HnswIndex>(kD, p);
      std::vector<Item> items;  // the first 20k items: a 100k build takes minutes on 2 shared cores
      const auto ids = flat.ids();
      for (size_t i = 0; i < kGraphN; ++i) items.push_back(*flat.get(ids[i]));
      hnsw->add_batch(items);
    }
    return *hnsw;
  }
};

Fixture& fx() {
  static Fixture f;
  return f;
}

// Args: score (0 ip, 2 csd, 3 w2), batch size.
void BM_FlatSearch(benchmark::State& st) {
  auto& f = fx();
  SearchParams p;
  p.score = static_cast<Score>(st.range(0));
  const size_t b = st.range(1);
  const size_t width = p.score == Score::kWasserstein2 ? 2 * kD : kD;
  size_t j = 0;
  for (auto _ : st) {
    auto r = f.flat.search(std::span(f.qv.data() + (j % (f.qv.size() - b + 1)), b), 10, p);
    benchmark::DoNotOptimize(r);
    j += b;
  }
  const double q = double(st.iterations()) * b;
  st.counters["q/s"] = benchmark::Counter(q, benchmark::Counter::kIsRate);
  st.counters["GFLOP/s"] = benchmark::Counter(q * 2.0 * kN * width / 1e9, benchmark::Counter::kIsRate);
  st.counters["GB/s"] = benchmark::Counter(double(st.iterations()) * 4.0 * kN * width / 1e9, benchmark::Counter::kIsRate);
  st.SetLabel(score_name(p.score));
}
BENCHMARK(BM_FlatSearch)
    ->ArgsProduct({{0, 2, 3}, {1, 4, 16, 64, 256}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_HnswSearch(benchmark::State& st) {
  auto& h = fx().graph();
  SearchParams p;
  p.ef_search = st.range(0);
  p.threads = 1;
  size_t j = 0;
  for (auto _ : st) {
    auto r = h.search_one(fx().qv[j++ % fx().qv.size()], 10, p);
    benchmark::DoNotOptimize(r);
  }
  st.counters["q/s"] = benchmark::Counter(double(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_HnswSearch)->Arg(32)->Arg(64)->Arg(128)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_KernelDots1(benchmark::State& st) {
  const auto& s = fx().flat.store();
  std::vector<float> out(s.size());
  AlignedFloats q(kD, 0.01f);
  for (auto _ : st) {
    clasp::index::kernels::dots_1(q.data(), s.means(), s.size(), s.stride(), kD, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  st.counters["GB/s"] = benchmark::Counter(double(st.iterations()) * 4.0 * s.size() * kD / 1e9,
                                           benchmark::Counter::kIsRate);
}
BENCHMARK(BM_KernelDots1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DurableAdd(benchmark::State& st) {
  const auto dir = std::filesystem::temp_directory_path() / "clasp_index_bench_wal";
  std::filesystem::remove_all(dir);
  auto d = DurableIndex::open(dir.string(), "Flat", kD);
  const auto items = bench::DataGen(kD, true, 3).items(4096, 0);
  size_t i = 0;
  for (auto _ : st) {
    if (i == items.size()) break;
    d->add(items[i++]);
  }
  st.counters["adds/s"] = benchmark::Counter(double(i), benchmark::Counter::kIsRate);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_DurableAdd)->Iterations(500)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
