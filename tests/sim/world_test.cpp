#include "sim/world.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/error.h"
#include "sim/tasks.h"

namespace clasp::sim {
namespace {

// A fixed action script that sweeps the effector through the board so blocks get hit.
std::vector<Vec2> script() {
  std::vector<Vec2> a;
  for (int t = 0; t < 120; ++t) a.push_back({0.03 * std::cos(t * 0.07), 0.03 * std::sin(t * 0.05 + 1.0)});
  return a;
}

uint64_t run(uint64_t seed, EffectorMode mode = EffectorMode::kKinematic) {
  WorldConfig cfg;
  cfg.effector = mode;
  World w(cfg);
  Rng rng(seed);
  w.reset(rng);
  for (const auto& a : script()) w.step(a);
  return state_hash(w.state());
}

TEST(World, SameSeedSameActionsSameHash) {
  EXPECT_EQ(run(3), run(3));
  EXPECT_EQ(run(3, EffectorMode::kMotor), run(3, EffectorMode::kMotor));
  EXPECT_NE(run(3), run(4));
}

TEST(World, ResetFollowsPlacementRules) {
  World w;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    Rng rng(seed);
    w.reset(rng);
    const BoardState s = w.state();
    EXPECT_TRUE(in_buffered_box(s.effector));
    for (int i = 0; i < kNumBlocks; ++i) {
      // The 1-substep settle may nudge a block by far less than a millimetre.
      const Vec2 p = s.blocks[i].position;
      EXPECT_GT(p.x, kWorkspaceXMin + kWorkspaceBuffer - 1e-3);
      EXPECT_LT(p.x, kWorkspaceXMax - kWorkspaceBuffer + 1e-3);
      EXPECT_LT(std::abs(p.y), kWorkspaceYMax - kWorkspaceBuffer + 1e-3);
      EXPECT_GT(distance(p, s.effector), 0.06 - 1e-3);
      for (int j = 0; j < i; ++j) EXPECT_GT(distance(p, s.blocks[j].position), 0.0175 - 1e-3);
    }
  }
}

TEST(World, ActionsAreClippedAndAccumulateOnTheTarget) {
  World w;
  Rng rng(1);
  w.reset(rng);
  const Vec2 t0 = w.state().effector_target;
  w.step({0.5, -0.5});  // clipped to +-0.1 per axis
  const Vec2 t1 = w.state().effector_target;
  EXPECT_NEAR(t1.x, std::min(t0.x + 0.1, kWorkspaceXMax), 1e-12);
  EXPECT_NEAR(t1.y, std::max(t0.y - 0.1, kWorkspaceYMin), 1e-12);
  for (int k = 0; k < 20; ++k) w.step({0.1, 0.1});  // pinned at the workspace corner
  const BoardState s = w.state();
  EXPECT_DOUBLE_EQ(s.effector_target.x, kWorkspaceXMax);
  EXPECT_DOUBLE_EQ(s.effector_target.y, kWorkspaceYMax);
  EXPECT_NEAR(s.effector.x, kWorkspaceXMax, 1e-3);  // the kinematic disc lands on its target
  EXPECT_NEAR(s.effector.y, kWorkspaceYMax, 1e-3);
}

TEST(World, NonFiniteInputIsRejected) {
  World w;
  Rng rng(1);
  w.reset(rng);
  EXPECT_THROW(w.step({std::nan(""), 0.0}), Error);
  EXPECT_THROW(w.step({0.0, INFINITY}), Error);
  BoardState s = w.state();
  s.blocks[2].yaw = std::nan("");
  EXPECT_THROW(w.set_state(s), Error);
  WorldConfig bad;
  bad.substeps = 0;
  EXPECT_THROW(World{bad}, Error);
}

// A block far from the others, pushed by the effector along +x: it moves, and it stops (table
// friction) once the effector stops.
BoardState lone_block_state() {
  BoardState s;
  for (int i = 0, k = 0; i < kNumBlocks; ++i)
    if (i != 3) s.blocks[i].position = {0.2, -0.28 + 0.08 * k++};
  s.blocks[3].position = {0.40, 0.0};  // blue cube in the middle, yaw 0
  s.effector = s.effector_target = {0.33, 0.0};
  return s;
}

TEST(World, PushedBlockMovesAndStopsWhenReleased) {
  for (EffectorMode mode : {EffectorMode::kKinematic, EffectorMode::kMotor}) {
    WorldConfig cfg;
    cfg.effector = mode;
    World w(cfg);
    w.set_state(lone_block_state());
    for (int t = 0; t < 8; ++t) w.step({0.02, 0.0});  // effector travels 0.16 m
    const Vec2 pushed = w.state().blocks[3].position;
    EXPECT_GT(pushed.x, 0.45) << "mode " << int(mode);
    EXPECT_NEAR(pushed.y, 0.0, 0.02);
    w.step({-0.05, 0.0});  // back off, then wait
    const Vec2 after = w.state().blocks[3].position;
    for (int t = 0; t < 5; ++t) w.step({0.0, 0.0});
    EXPECT_NEAR(w.state().blocks[3].position.x, after.x, 0.01) << "block kept sliding";
  }
}

TEST(World, UntouchedBlocksStayPut) {
  World w;
  const BoardState s0 = lone_block_state();
  w.set_state(s0);
  for (int t = 0; t < 10; ++t) w.step({0.0, 0.0});
  const BoardState s = w.state();
  for (int i = 0; i < kNumBlocks; ++i) EXPECT_LT(distance(s.blocks[i].position, s0.blocks[i].position), 1e-6);
}

}  // namespace
}  // namespace clasp::sim
