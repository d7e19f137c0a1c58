// Running behaviours in the simulator: the policy in closed loop from an embedding z, random
// exploration (the paper's baseline), and the "useful trajectory" judgement of Table III (blocks
// rearranged, none pushed off the board).
#pragma once

#include <functional>
#include <vector>

#include "models/policy/done_head.h"
#include "models/policy/policy.h"
#include "sim/episode.h"
#include "sim/world.h"

namespace clasp::policy {

/// Normalised training pairs from a demonstration: states (T, kStateDim) from sim::state_vector
/// of states[0..T-1], actions (T, 2) divided by sim::kOracleMaxStep.
void episode_pairs(const sim::Episode& episode, models::MatF& states, models::MatF& actions);

/// Labels for the done head: (T, 1), 1 at every step at or after the first state in which the
/// episode's task predicate holds (sim::Task::from_label on its start state; this includes the
/// idle steps the demonstrator records after success), else 0.
models::MatF episode_done_labels(const sim::Episode& episode);

struct Trajectory {
  std::vector<sim::BoardState> states;  // T+1
  std::vector<sim::Vec2> actions;       // T, metres
  int stopped_at = -1;                  // the step at which the stop rule ended it; -1: never
};

/// When a closed-loop behaviour ends before its step budget. A step "fires" when the done head
/// says p(done | z, s_0, s_t) >= threshold (or, for the diagnostic `oracle`, when it holds for
/// s_t). A firing step holds still (zero action) when `hold`, else acts as usual; the behaviour
/// ends at the `patience`-th firing step in a row (patience 1: at the first), without acting. A
/// step that does not fire resets the count. No head and no oracle: the whole budget.
struct StopRule {
  const DoneHead* head = nullptr;
  double threshold = 0.5;
  int patience = 2;
  bool hold = true;
  std::function<bool(const sim::BoardState&)> oracle;  // replaces the head when set
  // > 0 and neither head nor oracle set: a step fires when the policy's own normalised action is
  // shorter than this (the demonstrations idle after success; measured weaker than the head).
  double still_action = 0;
  // When set, a step the head (or oracle) fires on only counts if this also holds for the
  // behaviour so far (its states, start first, and actions): a second opinion that is called on
  // firing steps only (caption::alignment_check: the CLASP encoder's reading of the behaviour).
  std::function<bool(const Trajectory& so_far)> confirm;
  // The behaviour's start state s_0 the head reads, when a rollout resumes a behaviour midway
  // (default: the world's state when the rollout begins).
  const sim::BoardState* start = nullptr;
  /// The rule `head`'s config asks for (DoneHeadConfig threshold, patience, hold).
  static StopRule from_head(const DoneHead& head);
};

/// Runs pi(z, s_t) for up to `steps` control steps from the world's current state (s_0); z is
/// (1, Dz). Each normalised action is clipped to [-1, 1] per axis, then scaled by
/// sim::kOracleMaxStep. `stop` may end it earlier (bad threshold / patience -> clasp::Error).
Trajectory rollout_policy(sim::World& world, const Policy& policy, const models::MatF& z,
                          int steps, const StopRule& stop = {});
/// How close the policy would bring the effector to a block if the blocks stayed where they are:
/// runs pi(z, s_t) for `steps` steps from `start` on the effector alone (the target moves by each
/// clipped action and is clipped to the workspace, the kinematic effector follows it; blocks
/// never move) and returns the smallest effector-to-block-centre distance (m) over the start and
/// the imagined steps, over the blocks on the board. A cheap, physics-free "will this behaviour
/// touch anything" check for prior samples (caption::PriorDrawConfig::reach_steps); the policy
/// sees imagined states, so it is only meaningful until the first contact. steps < 0 -> Error.
double imagined_reach(const Policy& policy, const models::MatF& z, const sim::BoardState& start,
                      int steps);

/// Random exploration: i.i.d. actions uniform in [-kOracleMaxStep, kOracleMaxStep]^2.
Trajectory rollout_random(sim::World& world, int steps, Rng& rng);

/// Minimum displacement (m) of some block for a trajectory to count as a rearrangement.
inline constexpr double kRearrangedDistance = 0.03;
/// Table III's "useful": some block moved by >= kRearrangedDistance and every block that started
/// on the board ends on it.
bool useful_trajectory(const sim::BoardState& start, const sim::BoardState& end);

}  // namespace clasp::policy
