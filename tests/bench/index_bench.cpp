// Google Benchmark suite for clasp_index (never run by ctest):
//   ./build-index/tests/bench/index_bench --benchmark_min_time=0.2
// N = 100k x 256 low-rank items (20k for the graph), stored as fp32, fp16 and int8; counters report
// queries/s, GB/s and GFLOP/s.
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
  FlatIndex flat16{kD, Storage::kF16}, flat8{kD, Storage::kI8};  // the same items, coded rows
  std::unique_ptr<HnswIndex> hnsw;
  Fixture() {
    bench::DataGen gen(kD, true, 7);
    for (size_t at = 0; at < kN; at += 25000) {
      const auto items = gen.items(25000, at);
      flat.add_batch(items);
      flat16.add_batch(items);
      flat8.add_batch(items);
    }
    queries = bench::DataGen(kD, true, 99).items(1024, 1ull << 40);
    for (const auto& q : queries) qv.push_back(q.view());
  }
  const FlatIndex& by_storage(int64_t s) const { return s == 0 ? flat : s == 1 ? flat16 : flat8; }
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

// Args: storage (0 fp32, 1 fp16, 2 int8), score (0 ip, 2 csd), batch size. GB/s counts the bytes
// of the coded mean matrix that one query streams.
void BM_FlatStorage(benchmark::State& st) {
  auto& f = fx();
  const FlatIndex& index = f.by_storage(st.range(0));
  SearchParams p;
  p.score = static_cast<Score>(st.range(1));
  const size_t b = st.range(2);
  size_t j = 0;
  for (auto _ : st) {
    auto r = index.search(std::span(f.qv.data() + (j % (f.qv.size() - b + 1)), b), 10, p);
    benchmark::DoNotOptimize(r);
    j += b;
  }
  const double q = double(st.iterations()) * b;
  st.counters["q/s"] = benchmark::Counter(q, benchmark::Counter::kIsRate);
  st.counters["GB/s"] = benchmark::Counter(double(st.iterations()) * index.store().size() * index.store().row_bytes() / 1e9,
                                           benchmark::Counter::kIsRate);
  st.counters["bytes/item"] = double(index.store().bytes_per_item());
  st.SetLabel(index.description() + " " + score_name(p.score));
}
BENCHMARK(BM_FlatStorage)
    ->ArgsProduct({{0, 1, 2}, {0, 2}, {1, 64}})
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

// The coded single-query kernels alone (1 thread): arg 1 = fp16, 2 = int8.
void BM_KernelDots1Coded(benchmark::State& st) {
  const auto& s = fx().by_storage(st.range(0)).store();
  std::vector<float> out(s.size());
  AlignedFloats q(s.padded_dim(), 0.01f);
  for (auto _ : st) {
    if (s.storage() == Storage::kF16)
      kernels::dots_1_f16(q.data(), reinterpret_cast<const uint16_t*>(s.mean_codes()), s.size(), s.stride(), kD,
                          out.data());
    else
      kernels::dots_1_i8(q.data(), reinterpret_cast<const int8_t*>(s.mean_codes()), s.mean_scales(), s.size(),
                         s.stride(), kD, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  st.counters["GB/s"] = benchmark::Counter(double(st.iterations()) * s.size() * s.row_bytes() / 1e9,
                                           benchmark::Counter::kIsRate);
  st.SetLabel(storage_name(s.storage()));
}
BENCHMARK(BM_KernelDots1Coded)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The streaming multi-query kernel (16 queries) alone on one L2-resident block of 240 rows, 1
// thread: its compute rate without memory traffic. Arg: width.
void BM_KernelDotsMulti(benchmark::State& st) {
  const size_t width = st.range(0), n = 240, b = 16;
  AlignedFloats rows(n * width, 0.01f), q(b * width, 0.02f), out(n * b);
  for (auto _ : st) {
    kernels::dots_multi(q.data(), b, width, rows.data(), n, width, width, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  st.counters["GFLOP/s"] = benchmark::Counter(double(st.iterations()) * 2.0 * n * width * b / 1e9,
                                              benchmark::Counter::kIsRate);
}
BENCHMARK(BM_KernelDotsMulti)->Arg(256)->Arg(512)->Unit(benchmark::kMicrosecond);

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
