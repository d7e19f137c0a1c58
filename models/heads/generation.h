// Behaviour generation's two decisions that need the CLASP model or the prior: drawing a command
// z ~ p(z | s_0) from the prior, and asking the behaviour encoder whether a behaviour so far
// matches its command (a stop rule's second opinion).
#pragma once

#include "common/rng.h"
#include "models/clasp_model.h"
#include "models/heads/heads.h"
#include "models/policy/rollout.h"
#include "sim/state.h"

namespace clasp::heads {
/// A command for the policy from the prior at start state `start`: z = f^-1(g; s_0),
/// g ~ N(0, T^2 I), scaled to unit length when `normalise`, redrawn under `rule`
/// (PriorDrawConfig: up to rule.resample draws, the first passing its checks, else the last).
/// Writes the number of draws and the last draw's length before normalising when given.
models::MatF draw_prior_command(const Heads& heads, const sim::BoardState& start, Rng& rng,
                                double temperature, bool normalise, const PriorDrawConfig& rule,
                                int* draws = nullptr, double* raw_norm = nullptr);

/// The CLASP encoder's second opinion on a stop (done.align, beyond the paper): true when the
/// behaviour so far, embedded by the model's behaviour encoder, has a cosine of at least
/// `threshold` with the command z (1, D) it follows; an empty behaviour never passes. The encoder
/// was trained to align whole demonstrations, which end at the goal, with their commands, and it
/// reads held-out label combinations far better than the done head does (Table I).
/// cos(z_b, z): the behaviour encoder's embedding of trajectory `tr` (its state vectors and
/// actions, metres) against the command z (1, D); 0 when either is zero. The model must read
/// true-state features.
double command_cosine(const models::ClaspModel& model, const policy::Trajectory& tr, const models::MatF& z);

bool aligned_with_command(const models::ClaspModel& model, const policy::Trajectory& so_far,
                          const models::MatF& z, double threshold);

}  // namespace clasp::heads
