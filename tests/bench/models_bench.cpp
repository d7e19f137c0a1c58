// Training-step throughput of the CLASP objective (forward + backward + AdamW) at the default
// config's sizes, reported as GFLOP/s of the matrix products (counted analytically below), next
// to a plain Eigen GEMM of similar shape, so the two can be compared side by side as a ratio.
// The second argument is train.text_negatives: that many near-miss texts per episode join the text
// side (extra text-encoder rows and CLIP columns), so /1/0 against /1/2 is the option's cost.
//   ./build/tests/bench/models_bench --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include <Eigen/Core>

#include "models/nets/clasp_net.h"
#include "models/optim/adamw.h"

namespace {
using namespace clasp::models;

constexpr int kBatch = 64, kSteps = 26, kTokens = 12, kFeat = 44, kD = 64, kFfn = 128,
              kLayers = 2, kEmbed = 64, kHidden = 128;

ClaspNetConfig bench_config() {
  ClaspNetConfig c;
  c.text.vocab = 60;
  c.text.transformer = {kD, kLayers, 2, kFfn, 0.1};
  c.behaviour.in_dim = kFeat;
  c.behaviour.transformer = {kD, kLayers, 2, kFfn, 0.1};
  GaussianHeadConfig h;
  h.hidden = kHidden;
  h.embed_dim = kEmbed;
  c.text.head = c.behaviour.head = h;
  return c;
}

// Multiply-add FLOPs (2 per MAC) of one forward pass; backward does two products per forward one.
double forward_flops(int negatives) {
  auto tf = [](double rows, double T, double B) {
    const double per_layer = 2 * rows * kD * 3 * kD + 2 * rows * kD * kD +
                             2 * rows * kD * kFfn * 2 + 2 * 2 * B * T * T * kD;
    return kLayers * per_layer;
  };
  auto head = [](double B) { return 2 * B * (kD * kHidden + kHidden * kHidden + kHidden * 2 * kEmbed); };
  const double texts = kBatch * (1.0 + negatives);
  const double beh_rows = kBatch * (kSteps + 1.0), txt_rows = texts * kTokens;
  const double input_mlp = 2.0 * kBatch * kSteps * (kFeat * kD + kD * kD);
  const double clip = 2.0 * texts * kBatch * kEmbed;
  return tf(beh_rows, kSteps + 1, kBatch) + tf(txt_rows, kTokens, texts) + input_mlp +
         head(kBatch) + head(texts) + clip;
}

void BM_ClaspTrainStep(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const int negatives = static_cast<int>(state.range(1));
  Eigen::setNbThreads(threads);
  clasp::Rng rng(1);
  ClaspNetT<float> net(bench_config(), rng);
  ClaspBatch<float> b;
  std::vector<int> lengths;
  auto random_text = [&] {
    std::vector<int> t(kTokens);
    for (auto& x : t) x = 4 + static_cast<int>(rng.below(56));
    return t;
  };
  for (int i = 0; i < kBatch; ++i) {
    b.tokens.push_back(random_text());
    for (int k = 0; k < negatives; ++k) b.negative_tokens.push_back(random_text());
    lengths.push_back(kSteps);
  }
  b.layout = SeqLayout::from_lengths(lengths);
  b.steps = MatF::Random(b.layout.rows(), kFeat);
  ParamList<float> params;
  net.collect(params);
  AdamW opt;
  uint64_t seed = 0;
  for (auto _ : state) {
    zero_grads(params);
    benchmark::DoNotOptimize(net.compute(b, ++seed, true, true));
    opt.step(params, 1e-4);
  }
  const double flops = 3.0 * forward_flops(negatives);  // forward + 2x for backward
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["episodes/s"] =
      benchmark::Counter(kBatch, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ClaspTrainStep)
    ->Args({1, 0})
    ->Args({1, 2})
    ->Args({2, 0})
    ->Args({2, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The dominant product of a step: (B*T, d) x (d, 3d), the qkv projection.
void BM_GemmQkvShape(benchmark::State& state) {
  Eigen::setNbThreads(static_cast<int>(state.range(0)));
  const int rows = kBatch * (kSteps + 1);
  MatF x = MatF::Random(rows, kD), w = MatF::Random(kD, 3 * kD), y(rows, 3 * kD);
  for (auto _ : state) {
    y.noalias() = x * w;
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * rows * kD * 3 * kD * 1e-9,
                                                 benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_GemmQkvShape)->Arg(1)->Arg(2)->UseRealTime();

// A large square GEMM: the machine's Eigen ceiling (notes: ~117 GFLOP/s 1 thread, ~216 on 2).
void BM_GemmLarge(benchmark::State& state) {
  Eigen::setNbThreads(static_cast<int>(state.range(0)));
  const int n = 1024;
  MatF a = MatF::Random(n, n), b = MatF::Random(n, n), c(n, n);
  for (auto _ : state) {
    c.noalias() = a * b;
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["GFLOP/s"] =
      benchmark::Counter(2.0 * n * n * n * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_GemmLarge)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
