#include "models/policy/rollout.h"

#include <algorithm>
#include <array>

#include "sim/state.h"
#include "sim/tasks.h"

namespace clasp::policy {

namespace {
models::MatF state_row(const sim::BoardState& s) {
  models::MatF row(1, sim::kStateDim);
  sim::state_vector(s, std::span<float>(row.data(), static_cast<size_t>(sim::kStateDim)));
  return row;
}
}  // namespace

void episode_pairs(const sim::Episode& e, models::MatF& states, models::MatF& actions) {
  const int T = e.num_steps();
  CLASP_CHECK(T >= 1 && static_cast<int>(e.states.size()) == T + 1, "episode ", e.id, ": ",
              e.states.size(), " states for ", T, " actions");
  states.resize(T, sim::kStateDim);
  actions.resize(T, kActionDim);
  for (int t = 0; t < T; ++t) {
    states.row(t) = state_row(e.states[static_cast<size_t>(t)]);
    actions(t, 0) = static_cast<float>(e.actions[static_cast<size_t>(t)].x / sim::kOracleMaxStep);
    actions(t, 1) = static_cast<float>(e.actions[static_cast<size_t>(t)].y / sim::kOracleMaxStep);
  }
  CLASP_CHECK(actions.allFinite(), "episode ", e.id, ": non-finite action");
}

Trajectory rollout_policy(sim::World& world, const Policy& policy, const models::MatF& z,
                          int steps) {
  CLASP_CHECK(steps >= 0, "rollout: negative step count");
  CLASP_CHECK(z.rows() == 1, "rollout: one embedding, got ", z.rows(), " rows");
  Trajectory tr;
  tr.states.push_back(world.state());
  typename Policy::Cache cache;
  models::MatF a;
  for (int t = 0; t < steps; ++t) {
    policy.forward(z, state_row(tr.states.back()), a, cache);
    const sim::Vec2 act{std::clamp(static_cast<double>(a(0, 0)), -1.0, 1.0) * sim::kOracleMaxStep,
                        std::clamp(static_cast<double>(a(0, 1)), -1.0, 1.0) * sim::kOracleMaxStep};
    world.step(act);
    tr.actions.push_back(act);
    tr.states.push_back(world.state());
  }
  return tr;
}

Trajectory rollout_random(sim::World& world, int steps, Rng& rng) {
  CLASP_CHECK(steps >= 0, "rollout: negative step count");
  Trajectory tr;
  tr.states.push_back(world.state());
  for (int t = 0; t < steps; ++t) {
    const sim::Vec2 act{rng.uniform(-1, 1) * sim::kOracleMaxStep,
                        rng.uniform(-1, 1) * sim::kOracleMaxStep};
    world.step(act);
    tr.actions.push_back(act);
    tr.states.push_back(world.state());
  }
  return tr;
}

bool useful_trajectory(const sim::BoardState& start, const sim::BoardState& end) {
  bool moved = false;
  for (int b = 0; b < sim::kNumBlocks; ++b) {
    const auto& p0 = start.blocks[static_cast<size_t>(b)].position;
    const auto& p1 = end.blocks[static_cast<size_t>(b)].position;
    if (sim::on_board(p0) && !sim::on_board(p1)) return false;
    moved = moved || sim::distance(p0, p1) >= kRearrangedDistance;
  }
  return moved;
}

}  // namespace clasp::policy
