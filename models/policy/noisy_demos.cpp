#include "models/policy/noisy_demos.h"

#include <algorithm>

#include "common/error.h"
#include "common/rng.h"
#include "sim/demonstrator.h"
#include "sim/generate.h"
#include "sim/state.h"

namespace clasp::policy {

std::vector<NoisyDemo> noisy_demonstrations(const NoisyDemoConfig& c) {
  CLASP_CHECK(c.noise >= 0 && c.max_steps >= 1 && c.extra_steps >= 0,
              "noisy demonstrations: noise must be >= 0, max_steps >= 1, extra_steps >= 0 (got ",
              c.noise, ", ", c.max_steps, ", ", c.extra_steps, ")");
  sim::GenerateConfig gc;
  gc.split = c.split;
  gc.seed = c.seed;
  sim::World world(gc.world);
  std::vector<NoisyDemo> out;
  out.reserve(c.episodes);
  std::vector<float> row(static_cast<size_t>(sim::kStateDim));
  for (uint64_t i = 0; i < c.episodes; ++i) {
    sim::Episode e;
    const sim::Task task = sim::setup_episode(gc, i, world, e);
    sim::Demonstrator demo(task, gc.demonstrator);
    // A stream apart from setup_episode's (which uses Rng::stream(seed, i) for the layout).
    Rng noise = Rng::stream(c.seed ^ 0xDA27ull, i);
    std::vector<sim::BoardState> states;
    std::vector<sim::Vec2> labels;
    std::vector<float> done;  // the task held at this or an earlier step (the done head's label)
    sim::BoardState s = world.state();
    int idle_left = -1;
    for (int t = 0; t < c.max_steps; ++t) {
      if (idle_left < 0 && task.succeeded(s)) idle_left = c.extra_steps;
      if (idle_left == 0) break;
      sim::Vec2 clean{0, 0};
      if (idle_left > 0) {
        --idle_left;
      } else {
        clean = demo.act(s);
      }
      states.push_back(s);
      labels.push_back(clean);
      done.push_back(idle_left >= 0 ? 1.0f : 0.0f);
      const double sd = c.noise * sim::kOracleMaxStep;
      world.step({clean.x + sd * noise.normal(), clean.y + sd * noise.normal()});
      s = world.state();
    }
    NoisyDemo d;
    d.instruction = e.instruction;
    d.success = task.succeeded(s);
    const auto T = static_cast<Eigen::Index>(states.size());
    d.states.resize(T, sim::kStateDim);
    d.actions.resize(T, 2);
    d.done.resize(T, 1);
    for (Eigen::Index k = 0; k < T; ++k) {
      sim::state_vector(states[static_cast<size_t>(k)], row);
      for (int j = 0; j < sim::kStateDim; ++j) d.states(k, j) = row[static_cast<size_t>(j)];
      d.actions(k, 0) = static_cast<float>(labels[static_cast<size_t>(k)].x / sim::kOracleMaxStep);
      d.actions(k, 1) = static_cast<float>(labels[static_cast<size_t>(k)].y / sim::kOracleMaxStep);
      d.done(k, 0) = done[static_cast<size_t>(k)];
    }
    if (T > 0) out.push_back(std::move(d));
  }
  return out;
}

}  // namespace clasp::policy
