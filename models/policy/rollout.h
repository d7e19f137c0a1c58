// Running behaviours in the simulator: the policy in closed loop from an embedding z, random
// exploration (the paper's baseline), and the "useful trajectory" judgement of Table III (blocks
// rearranged, none pushed off the board).
#pragma once

#include <vector>

#include "models/policy/policy.h"
#include "sim/episode.h"
#include "sim/world.h"

namespace clasp::policy {

/// Normalised training pairs from a demonstration: states (T, kStateDim) from sim::state_vector
/// of states[0..T-1], actions (T, 2) divided by sim::kOracleMaxStep.
void episode_pairs(const sim::Episode& episode, models::MatF& states, models::MatF& actions);

struct Trajectory {
  std::vector<sim::BoardState> states;  // T+1
  std::vector<sim::Vec2> actions;       // T, metres
};

/// Runs pi(z, s_t) for `steps` control steps from the world's current state; z is (1, Dz). Each
/// normalised action is clipped to [-1, 1] per axis, then scaled by sim::kOracleMaxStep.
Trajectory rollout_policy(sim::World& world, const Policy& policy, const models::MatF& z,
                          int steps);
/// Random exploration: i.i.d. actions uniform in [-kOracleMaxStep, kOracleMaxStep]^2.
Trajectory rollout_random(sim::World& world, int steps, Rng& rng);

/// Minimum displacement (m) of some block for a trajectory to count as a rearrangement.
inline constexpr double kRearrangedDistance = 0.03;
/// Table III's "useful": some block moved by >= kRearrangedDistance and every block that started
/// on the board ends on it.
bool useful_trajectory(const sim::BoardState& start, const sim::BoardState& end);

}  // namespace clasp::policy
