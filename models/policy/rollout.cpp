#include "models/policy/rollout.h"

#include <algorithm>
#include <array>
#include <limits>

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

models::MatF episode_done_labels(const sim::Episode& e) {
  CLASP_CHECK(e.num_steps() >= 1 && static_cast<int>(e.states.size()) == e.num_steps() + 1,
              "episode ", e.id, ": ", e.states.size(), " states for ", e.num_steps(), " actions");
  const sim::Task task = sim::Task::from_label(e.label, e.states.front());
  models::MatF done(e.num_steps(), 1);
  bool reached = false;
  for (int t = 0; t < e.num_steps(); ++t) {
    reached = reached || task.succeeded(e.states[static_cast<size_t>(t)]);
    done(t, 0) = reached ? 1.0f : 0.0f;
  }
  return done;
}

StopRule StopRule::from_head(const DoneHead& head) {
  StopRule r;
  r.head = &head;
  r.threshold = head.config().threshold;
  r.patience = head.config().patience;
  r.hold = head.config().hold;
  return r;
}

Trajectory rollout_policy(sim::World& world, const Policy& policy, const models::MatF& z,
                          int steps, const StopRule& stop) {
  CLASP_CHECK(steps >= 0, "rollout: negative step count");
  CLASP_CHECK(z.rows() == 1, "rollout: one embedding, got ", z.rows(), " rows");
  CLASP_CHECK(stop.threshold > 0 && stop.threshold < 1 && stop.patience >= 1,
              "rollout: stop threshold must be in (0, 1) and patience >= 1 (got ", stop.threshold,
              ", ", stop.patience, ")");
  Trajectory tr;
  tr.states.push_back(world.state());
  const models::MatF s0 = state_row(stop.start ? *stop.start : tr.states.front());
  typename Policy::Cache cache;
  models::MatF a;
  int firing = 0;
  for (int t = 0; t < steps; ++t) {
    const models::MatF st = state_row(tr.states.back());
    policy.forward(z, st, a, cache);
    const bool fires = (stop.oracle         ? stop.oracle(tr.states.back())
                        : stop.head         ? stop.head->probability(z, s0, st) >= stop.threshold
                        : stop.still_action > 0 ? a.norm() < stop.still_action
                                                : false) &&
                       (!stop.confirm || stop.confirm(tr));
    firing = fires ? firing + 1 : 0;
    if (firing >= stop.patience) {
      tr.stopped_at = t;
      break;
    }
    auto scaled = [](float v) {
      return std::clamp(static_cast<double>(v), -1.0, 1.0) * sim::kOracleMaxStep;
    };
    const sim::Vec2 act = fires && stop.hold ? sim::Vec2{0, 0}
                                             : sim::Vec2{scaled(a(0, 0)), scaled(a(0, 1))};
    world.step(act);
    tr.actions.push_back(act);
    tr.states.push_back(world.state());
  }
  return tr;
}

double imagined_reach(const Policy& policy, const models::MatF& z, const sim::BoardState& start,
                      int steps) {
  CLASP_CHECK(steps >= 0, "imagined reach: negative step count");
  CLASP_CHECK(z.rows() == 1, "imagined reach: one embedding, got ", z.rows(), " rows");
  sim::BoardState s = start;
  auto nearest = [&](const sim::BoardState& b) {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& block : b.blocks)
      if (sim::on_board(block.position)) d = std::min(d, sim::distance(block.position, b.effector));
    return d;
  };
  double best = nearest(s);
  typename Policy::Cache cache;
  models::MatF a;
  for (int t = 0; t < steps; ++t) {
    policy.forward(z, state_row(s), a, cache);
    auto step = [](float v) {
      return std::clamp(static_cast<double>(v), -1.0, 1.0) * sim::kOracleMaxStep;
    };
    s.effector_target = {std::clamp(s.effector_target.x + step(a(0, 0)), sim::kWorkspaceXMin,
                                    sim::kWorkspaceXMax),
                         std::clamp(s.effector_target.y + step(a(0, 1)), sim::kWorkspaceYMin,
                                    sim::kWorkspaceYMax)};
    s.effector = s.effector_target;
    best = std::min(best, nearest(s));
  }
  return best;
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
