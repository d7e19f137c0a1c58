// Auxiliary heads at the default aux sizes (LM dim 64 x 2 layers, mapper K = 10 x 2 layers,
// RealNVP 4 couplings x 128, policy 6 x 128), embeddings of width 64, vocabulary 52.
//   ./build-caption/tests/bench/caption_bench --benchmark_min_time=0.5
// Compare beam widths as ratios measured in the same run (the machine is shared).
#include <benchmark/benchmark.h>

#include "models/caption/aux_heads.h"
#include "models/caption/captioner.h"
#include "sim/state.h"

namespace {

using namespace clasp;

caption::AuxHeads& heads() {
  static caption::AuxHeads h = caption::AuxHeads::create(caption::AuxConfig::from_json({}), 52, 64);
  return h;
}

models::MatF embedding(uint64_t seed) {
  Rng rng(seed);
  models::MatF z(1, 64);
  for (int d = 0; d < 64; ++d) z(0, d) = static_cast<float>(rng.normal() / 8.0);
  return z;
}

void BM_CaptionBeam(benchmark::State& state) {
  auto& h = heads();
  caption::BeamOptions o;
  o.beam_width = static_cast<int>(state.range(0));
  o.max_length = 16;
  const models::MatF z = embedding(1);
  for (auto _ : state) benchmark::DoNotOptimize(caption::caption_beam(h.lm, h.mapper, z, o));
  state.SetItemsProcessed(state.iterations());  // captions
}
BENCHMARK(BM_CaptionBeam)->Arg(1)->Arg(5)->Unit(benchmark::kMillisecond);

void BM_CaptionGreedy(benchmark::State& state) {
  auto& h = heads();
  const models::MatF z = embedding(2);
  for (auto _ : state) benchmark::DoNotOptimize(caption::caption_greedy(h.lm, h.mapper, z, 16));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CaptionGreedy)->Unit(benchmark::kMillisecond);

void BM_CaptionLossStep(benchmark::State& state) {
  auto& h = heads();
  const int B = 32;
  models::MatF z(B, 64);
  for (int b = 0; b < B; ++b) z.row(b) = embedding(10 + static_cast<uint64_t>(b));
  std::vector<std::vector<int>> caps(B, std::vector<int>{4, 5, 6, 7, 8, 9, 10, 11, 12, 13});
  for (auto _ : state)
    benchmark::DoNotOptimize(caption::caption_loss<float>(h.lm, h.mapper, z, caps, nullptr));
  state.SetItemsProcessed(state.iterations() * B);  // captions per second (forward + backward)
}
BENCHMARK(BM_CaptionLossStep)->Unit(benchmark::kMillisecond);

void BM_PriorSample(benchmark::State& state) {
  auto& h = heads();
  const models::MatF cond = models::MatF::Constant(256, sim::kStateDim, 0.1f);
  Rng rng(3);
  for (auto _ : state) benchmark::DoNotOptimize(h.prior.sample(cond, rng));
  state.SetItemsProcessed(state.iterations() * 256);
}
BENCHMARK(BM_PriorSample)->Unit(benchmark::kMillisecond);

void BM_PolicyStep(benchmark::State& state) {
  auto& h = heads();
  const models::MatF z = embedding(4), s = models::MatF::Constant(1, sim::kStateDim, 0.1f);
  models::MatF a;
  typename policy::Policy::Cache c;
  for (auto _ : state) {
    h.policy.forward(z, s, a, c);
    benchmark::DoNotOptimize(a.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PolicyStep)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
