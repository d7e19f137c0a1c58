#include "sim/demonstrator.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "sim/world.h"

namespace clasp::sim {
namespace {

Vec2 sub(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
Vec2 mul(Vec2 a, double s) { return {a.x * s, a.y * s}; }
double norm(Vec2 a) { return std::hypot(a.x, a.y); }
Vec2 rotate(Vec2 a, double t) {
  const double c = std::cos(t), s = std::sin(t);
  return {c * a.x - s * a.y, s * a.x + c * a.y};
}
Vec2 unit(Vec2 a, Vec2 fallback = {1, 0}) {
  const double n = norm(a);
  return n > 1e-9 ? mul(a, 1.0 / n) : fallback;
}
Vec2 cap(Vec2 a, double max_len) {
  const double n = norm(a);
  return n > max_len ? mul(a, max_len / n) : a;
}

// LT's slow-down near the target: the step limit is scaled by 0.2 .. 0.6 below 0.02 .. 0.10 m.
double slowdown(double dist) {
  if (dist < 0.02) return 0.2;
  if (dist < 0.04) return 0.3;
  if (dist < 0.06) return 0.4;
  if (dist < 0.08) return 0.5;
  if (dist < 0.10) return 0.6;
  return 1.0;
}

// Blocks may be pushed 4 cm past the three non-robot sides, like LT's RRT area.
constexpr PlanArea kBlockArea{kWorkspaceXMin, kWorkspaceXMax + 0.04, kWorkspaceYMin - 0.04,
                              kWorkspaceYMax + 0.04, 0.01};
// Where the demonstrator aims absolute-location pushes: the corner targets clamped into this box
// are 0.06-0.09 m from the true target, inside every success radius (>= 0.10 m).
constexpr PlanArea kAbsoluteAim{0.19, 0.56, -0.245, 0.245, 0.0};
constexpr PlanArea kEffectorArea{kWorkspaceXMin, kWorkspaceXMax, kWorkspaceYMin, kWorkspaceYMax, 0.01};

}  // namespace

Demonstrator::Demonstrator(Task task, DemonstratorConfig config)
    : task_(std::move(task)), config_(config) {
  CLASP_CHECK(config_.max_step > 0 && config_.max_step <= kMaxActionPerAxis, "demonstrator max_step out of range");
  CLASP_CHECK(config_.grid >= 0.002, "demonstrator grid too fine");
}

Vec2 Demonstrator::block_direction(const BoardState& s, Vec2 goal) const {
  const int a = task_.block();
  const Vec2 p = s.blocks[a].position;
  std::vector<Disc> obstacles;
  for (int j = 0; j < kNumBlocks; ++j)
    if (task_.is_obstacle(j) && on_board(s.blocks[j].position))
      obstacles.push_back({s.blocks[j].position, config_.block_clearance});
  const auto free = shrink_to_free(obstacles, p, goal);
  Vec2 sub_goal = goal;
  if (!segment_clear(p, goal, free)) {
    PlanArea area = kBlockArea;
    area.resolution = config_.grid;
    if (auto path = plan_path(p, goal, obstacles, area)) sub_goal = farthest_visible(p, *path, free);
  }
  return unit(sub(sub_goal, p));
}

Vec2 Demonstrator::effector_waypoint(const BoardState& s, Vec2 from, Vec2 to) const {
  std::vector<Disc> obstacles;
  for (int j = 0; j < kNumBlocks; ++j)
    if (on_board(s.blocks[j].position)) obstacles.push_back({s.blocks[j].position, config_.effector_clearance});
  const auto free = shrink_to_free(obstacles, from, to);
  if (segment_clear(from, to, free)) return to;
  PlanArea area = kEffectorArea;
  area.resolution = config_.grid;
  if (auto path = plan_path(from, to, obstacles, area)) return farthest_visible(from, *path, free);
  return to;
}

double Demonstrator::choose_rotation(const BoardState& s, Vec2 block, Vec2 d) const {
  static constexpr double kTurns[] = {0.0, 0.5, -0.5, 0.9, -0.9, 1.3, -1.3};  // rad, smallest first
  for (double t : kTurns) {
    const Vec2 pre = sub(block, mul(rotate(d, t), config_.pre_block));
    if (norm(sub(clip_to_workspace(pre), pre)) > 1e-9) continue;  // unreachable behind the block
    bool free = true;
    for (int j = 0; j < kNumBlocks && free; ++j)
      if (j != task_.block()) free = norm(sub(s.blocks[j].position, pre)) >= config_.pre_block_free;
    if (free) return t;
  }
  return 0.0;
}

Vec2 Demonstrator::act(const BoardState& s) {
  const Vec2 block = s.blocks[task_.block()].position;
  Vec2 goal = task_.live_target(s);
  if (task_.label().family == TaskFamily::kBlockToAbsoluteLocation) {
    // The absolute targets sit on the board edge, where the effector (clipped to the workspace)
    // cannot get behind a block. Aim 6-9 cm inside instead: still within the 0.10/0.115 m radius.
    goal.x = std::clamp(goal.x, kAbsoluteAim.x_min, kAbsoluteAim.x_max);
    goal.y = std::clamp(goal.y, kAbsoluteAim.y_min, kAbsoluteAim.y_max);
  }
  const Vec2 path_dir = block_direction(s, goal);
  if (!pushing_) rotation_ = choose_rotation(s, block, path_dir);
  const Vec2 d = rotate(path_dir, rotation_);
  const Vec2 ee = s.effector_target;  // the oracle steers its own setpoint, as LT's does
  const Vec2 pre = clip_to_workspace(sub(block, mul(d, config_.pre_block)));

  if (pushing_) {
    // Drifted off the block's line (block slid sideways or the path turned): approach again.
    const Vec2 to_block = sub(block, s.effector);
    const double cosang = (to_block.x * d.x + to_block.y * d.y) / std::max(1e-9, norm(to_block));
    if (cosang < std::cos(config_.realign_angle) || norm(to_block) > config_.pre_block + 0.02) pushing_ = false;
  }
  if (!pushing_ && norm(sub(ee, pre)) < config_.reach && norm(sub(s.effector, pre)) < 2 * config_.reach)
    pushing_ = true;

  if (pushing_) {
    const Vec2 push = sub(block, mul(d, config_.push_offset));
    return cap(sub(push, ee), config_.max_step * slowdown(norm(sub(goal, block))));
  }
  const Vec2 way = effector_waypoint(s, ee, pre);
  return cap(sub(way, ee), config_.approach_step);
}

bool run_demonstration(World& world, const Task& task, int max_steps, int extra_steps,
                       std::vector<BoardState>& states, std::vector<Vec2>& actions,
                       DemonstratorConfig config) {
  CLASP_CHECK(max_steps >= 1 && extra_steps >= 0, "run_demonstration: bad step counts");
  Demonstrator demo(task, config);
  BoardState s = world.state();
  states.push_back(s);
  int idle_left = -1;  // counts down the idle steps after success
  for (int t = 0; t < max_steps; ++t) {
    if (idle_left < 0 && task.succeeded(s)) idle_left = extra_steps;
    if (idle_left == 0) break;
    Vec2 a{0, 0};
    if (idle_left > 0) {
      --idle_left;
    } else {
      a = demo.act(s);
    }
    world.step(a);
    s = world.state();
    actions.push_back(a);
    states.push_back(s);
  }
  return task.succeeded(s);
}

}  // namespace clasp::sim
