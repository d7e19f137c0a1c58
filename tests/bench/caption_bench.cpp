// Auxiliary heads at the default aux sizes (LM dim 64 x 2 layers, mapper K = 10 x 2 layers,
// RealNVP 4 couplings x 128, policy 6 x 128), embeddings of width 64, vocabulary 52.
//   ./build/tests/bench/caption_bench --benchmark_min_time=0.5
// Compare beam widths as ratios measured in the same run (the machine is shared).
// BM_CaptionServed: the shipped file's captioner as the daemon runs it (beam order vs re-ranked).
// The allocator is set as the daemon sets it (common/heap.h); `--default-heap` leaves glibc's
// defaults, to measure what that setting saves.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <vector>

#include "common/heap.h"

#include "experiments/caption_eval.h"
#include "experiments/generation_eval.h"
#include "experiments/imitation_eval.h"
#include "models/heads/heads.h"
#include "models/caption/captioner.h"
#include "sim/state.h"

namespace {

using namespace clasp;

heads::Heads& heads() {
  static heads::Heads h = heads::Heads::create(heads::HeadsConfig::from_json({}), 52, 64);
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

// What the daemon serves on the shipped file (deploy/data/clasp-default.model, its own text
// encoder): n-best 3 of beam width arg 1, in the beam's order (arg 0 = 0), re-ranked in the aligned
// space (arg 0 = 1: caption_nbest embeds every caption of the beam with the text encoder), or
// re-ranked with instructions of the grammar first (arg 0 = 2: the shipped heads' order,
// one parse per caption). Beam 64 is Table II's width. Skipped
// without the file.
void BM_CaptionServed(benchmark::State& state) {
  static const std::string path = std::string(CLASP_SOURCE_DIR) + "/deploy/data/clasp-default.model";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("no deploy/data/clasp-default.model");
    return;
  }
  static const models::ClaspModel model = models::ClaspModel::load(path);
  static const heads::Heads shipped = heads::Heads::load(path);
  const caption::TextEmbedFn embed = experiments::text_embedder(model);
  caption::BeamOptions o;
  o.beam_width = static_cast<int>(state.range(1));
  o.n_best = 3;
  o.max_length = 24;
  const caption::CaptionRerank rerank{state.range(0) >= 1, 0.0, state.range(0) == 2};
  const caption::CaptionParsesFn parses = caption::grammar_parser(model.tokenizer());
  models::MatF z = embedding(5);
  z /= z.norm();  // a unit-length embedding, as the encoder's means
  for (auto _ : state)
    benchmark::DoNotOptimize(caption::caption_nbest(shipped.lm, shipped.mapper, z, o, rerank, embed, parses));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CaptionServed)
    ->Args({0, 5})
    ->Args({1, 5})
    ->Args({2, 5})
    ->Args({2, 16})
    ->Args({2, 64})
    ->Unit(benchmark::kMillisecond);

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

int main(int argc, char** argv) {
  std::vector<char*> args;
  bool default_heap = false;
  for (int i = 0; i < argc; ++i) {
    if (std::string(argv[i]) == "--default-heap") default_heap = true;
    else args.push_back(argv[i]);
  }
  if (!default_heap) clasp::keep_freed_memory_for_reuse();
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
