#include <benchmark/benchmark.h>

#include <cmath>

#include "sim/demonstrator.h"
#include "sim/generate.h"
#include "sim/instructions.h"
#include "sim/planner.h"
#include "sim/render_features.h"
#include "sim/world.h"

namespace clasp::sim {
namespace {

// Control steps (0.1 s, 10 substeps) while the demonstrator pushes blocks around: the physics
// cost with contacts, not an idle board. Reset cost is excluded.
void BM_PhysicsStep(benchmark::State& state) {
  WorldConfig cfg;
  cfg.effector = state.range(0) == 0 ? EffectorMode::kKinematic : EffectorMode::kMotor;
  cfg.substeps = static_cast<int>(state.range(1));
  World world(cfg);
  Rng rng(1);
  world.reset(rng);
  int t = 0;
  for (auto _ : state) {
    // A sweeping script that keeps hitting blocks.
    const Vec2 a{0.03 * std::cos(t * 0.07), 0.03 * std::sin(t * 0.05 + 1.0)};
    world.step(a);
    if (++t == 200) {
      state.PauseTiming();
      world.reset(rng);
      t = 0;
      state.ResumeTiming();
    }
  }
  state.counters["control_steps/s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
  state.counters["substeps/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * cfg.substeps, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PhysicsStep)->ArgNames({"motor", "substeps"})->Args({0, 10})->Args({1, 10})->Args({0, 24});

// One whole demonstration episode (reset, task, oracle with A*, physics, true-state features).
void BM_EpisodeTrueState(benchmark::State& state) {
  GenerateConfig cfg;
  cfg.seed = 3;
  World world;
  auto features = make_true_state_features();
  uint64_t i = 0;
  int64_t steps = 0;
  for (auto _ : state) {
    const Episode e = generate_episode(cfg, i++, world, *features);
    steps += e.num_steps();
    benchmark::DoNotOptimize(e.states.data());
  }
  state.counters["episodes/s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
  state.counters["steps/episode"] = static_cast<double>(steps) / state.iterations();
}
BENCHMARK(BM_EpisodeTrueState)->Unit(benchmark::kMillisecond);

// The same with every state rendered at 320x180 and encoded back by the frame encoder (no PNGs),
// then with PNG frames stored too.
void BM_EpisodeRendered(benchmark::State& state) {
  if (!have_renderer()) {
    state.SkipWithError("built without clasp_render");
    return;
  }
  GenerateConfig cfg;
  cfg.seed = 3;
  cfg.frames = state.range(0) != 0;
  World world;
  auto features = make_rendered_features();
  uint64_t i = 0;
  int64_t steps = 0;
  for (auto _ : state) {
    const Episode e = generate_episode(cfg, i++, world, *features);
    steps += e.num_steps() + 1;
    benchmark::DoNotOptimize(e.features.data());
  }
  state.counters["episodes/s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EpisodeRendered)->ArgName("png")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// One oracle decision on a board with A* replanning (block path blocked by a neighbour).
void BM_PlanPath(benchmark::State& state) {
  std::vector<Disc> obstacles;
  for (int i = 0; i < 7; ++i) obstacles.push_back({{0.25 + 0.04 * i, -0.1 + 0.03 * (i % 3)}, 0.045});
  const PlanArea area{kWorkspaceXMin, kWorkspaceXMax + 0.04, kWorkspaceYMin - 0.04, kWorkspaceYMax + 0.04, 0.01};
  for (auto _ : state) {
    auto p = plan_path({0.2, -0.2}, {0.5, 0.1}, obstacles, area);
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_PlanPath)->Unit(benchmark::kMicrosecond);

void BM_ParseInstruction(benchmark::State& state) {
  (void)parse_instruction("warm up");
  for (auto _ : state) {
    auto l = parse_instruction("Slightly push the yellow pentagon up and then to the left.");
    benchmark::DoNotOptimize(l);
  }
}
BENCHMARK(BM_ParseInstruction);

}  // namespace
}  // namespace clasp::sim

BENCHMARK_MAIN();
