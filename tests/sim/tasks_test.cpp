#include "sim/tasks.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "sim/board.h"
#include "sim/world.h"
#include "tests/sim/spread_layout.h"

namespace clasp::sim {
namespace {

BoardState spread() { return testing::spread_layout(); }

TEST(Tasks, BlockToBlock) {
  const BoardState s0 = spread();
  const Task t = Task::from_label(SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 5), s0);
  EXPECT_FALSE(t.succeeded(s0));
  BoardState s = s0;
  s.blocks[0].position = {s0.blocks[5].position.x + 0.049, s0.blocks[5].position.y};
  EXPECT_TRUE(t.succeeded(s));
  s.blocks[0].position.x += 0.002;  // 0.051 > 0.05
  EXPECT_FALSE(t.succeeded(s));
  EXPECT_FALSE(t.is_obstacle(5));
  EXPECT_TRUE(t.is_obstacle(4));
}

TEST(Tasks, BlockToAbsoluteLocation) {
  const BoardState s0 = spread();
  const Task corner = Task::from_label(SemanticLabel::make(TaskFamily::kBlockToAbsoluteLocation, 2, -1, "top_left"), s0);
  BoardState s = s0;
  s.blocks[2].position = {0.125 + 0.08, -0.3048 + 0.08};  // 0.113 from (0.125, -0.3048)
  EXPECT_TRUE(corner.succeeded(s));
  s.blocks[2].position = {0.125 + 0.083, -0.3048 + 0.083};  // 0.117
  EXPECT_FALSE(corner.succeeded(s));
  const Task centre = Task::from_label(SemanticLabel::make(TaskFamily::kBlockToAbsoluteLocation, 2, -1, "center"), s0);
  s.blocks[2].position = {0.35 + 0.105, 0.0};  // inside 0.115 but outside center's 0.10
  EXPECT_FALSE(centre.succeeded(s));
  s.blocks[2].position = {0.35 + 0.095, 0.0};
  EXPECT_TRUE(centre.succeeded(s));
  EXPECT_THROW(Task::from_label(SemanticLabel::make(TaskFamily::kBlockToAbsoluteLocation, 2, -1, "nowhere"), s0), Error);
}

// LT's discs around the edge targets reach past the board; a block there has left the board (the
// state vector reads it as gone), so it is at no target: episode 196 of the seed-2002 unseen split
// ended so, 2 mm past the edge, 0.100 m from center_left.
TEST(Tasks, APushedBlockPastTheBoardsEdgeIsAtNoTarget) {
  const BoardState s0 = spread();
  const Task side = Task::from_label(SemanticLabel::make(TaskFamily::kBlockToAbsoluteLocation, 6, -1, "center_left"), s0);
  BoardState s = s0;
  s.blocks[6].position = {0.250, kBoardYMin + 0.002};  // 0.100 from (0.35, -0.3048), on the board
  EXPECT_TRUE(side.succeeded(s));
  s.blocks[6].position = {0.250, kBoardYMin - 0.002};  // 0.100 from it, past the edge
  EXPECT_FALSE(side.succeeded(s));
}

TEST(Tasks, BlockToRelativeLocation) {
  const BoardState s0 = spread();
  const Vec2 a = s0.blocks[3].position;
  const Task far = Task::from_label(SemanticLabel::make(TaskFamily::kBlockToRelativeLocation, 3, -1, "down/far"), s0);
  EXPECT_NEAR(far.live_target(s0).x, a.x + 0.25, 1e-12);
  BoardState s = s0;
  s.blocks[3].position = {a.x + 0.25 - 0.095, a.y};
  EXPECT_TRUE(far.succeeded(s));
  s.blocks[3].position = {a.x + 0.25 - 0.105, a.y};
  EXPECT_FALSE(far.succeeded(s));
  const Task diag = Task::from_label(SemanticLabel::make(TaskFamily::kBlockToRelativeLocation, 3, -1, "up_left/near"), s0);
  const Vec2 g = diag.live_target(s0);
  EXPECT_NEAR(distance(g, a), 0.15, 1e-12);  // diagonals are unit-normalised
  EXPECT_LT(g.x, a.x);  // up = -x
  EXPECT_LT(g.y, a.y);  // left = -y
  EXPECT_THROW(Task::from_label(SemanticLabel::make(TaskFamily::kBlockToRelativeLocation, 3, -1, "up"), s0), Error);
}

TEST(Tasks, BlockToBlockRelativeLocation) {
  const BoardState s0 = spread();
  const Vec2 b = s0.blocks[6].position;
  const Task t = Task::from_label(SemanticLabel::make(TaskFamily::kBlockToBlockRelativeLocation, 1, 6, "left"), s0);
  BoardState s = s0;
  s.blocks[1].position = {b.x, b.y - 0.08};  // exactly at the offset
  EXPECT_TRUE(t.succeeded(s));
  s.blocks[1].position = {b.x, b.y + 0.005};  // 0.045 from the nearest point (0.5x): too close
  EXPECT_FALSE(t.succeeded(s));
  s.blocks[1].position = {b.x, b.y - 0.088 - 0.045};  // past the farthest point (1.1x)
  EXPECT_FALSE(t.succeeded(s));
  s.blocks[1].position = {b.x, b.y + 0.08};  // wrong side
  EXPECT_FALSE(t.succeeded(s));
  // Right place relative to B, but B was dragged 0.06 m > 0.05 m.
  s.blocks[6].position = {b.x + 0.06, b.y};
  s.blocks[1].position = {b.x + 0.06, b.y - 0.08};
  EXPECT_FALSE(t.succeeded(s));
  const Task d = Task::from_label(SemanticLabel::make(TaskFamily::kBlockToBlockRelativeLocation, 1, 6, "down_right"), s0);
  s = s0;
  s.blocks[1].position = {b.x + 0.04, b.y + 0.04};
  EXPECT_TRUE(d.succeeded(s));
}

TEST(Tasks, SeparateBlocks) {
  BoardState s0 = spread();
  // Red moon (0) and blue moon (2) 0.05 m apart: joined (< 0.08); every other pair is > 0.08.
  s0.blocks[0].position = {0.40, 0.0};
  s0.blocks[2].position = {0.45, 0.0};
  Rng rng(1);
  auto t = Task::sample(TaskFamily::kSeparateBlocks, s0, rng);
  ASSERT_TRUE(t.has_value());
  EXPECT_TRUE(t->label().block == 0 || t->label().block == 2);
  const int a = t->label().block, other = a == 0 ? 2 : 0;
  ASSERT_EQ(t->avoid(), std::vector<int>{other});
  EXPECT_EQ(t->label().avoid_blocks, std::vector<int8_t>{static_cast<int8_t>(other)});
  EXPECT_FALSE(t->succeeded(s0));
  const Vec2 target = t->live_target(s0);
  EXPECT_NEAR(distance(target, s0.blocks[other].position), 0.10, 1e-12);
  // The target sits 0.10 m from the avoid block along the line through the pushed block.
  const Vec2 o = s0.blocks[other].position, p = s0.blocks[a].position;
  const Vec2 dir{(p.x - o.x) / distance(p, o), (p.y - o.y) / distance(p, o)};
  BoardState s = s0;
  s.blocks[a].position = {o.x + 0.08 * dir.x, o.y + 0.08 * dir.y};  // 0.02 short
  EXPECT_TRUE(t->succeeded(s));
  s.blocks[a].position = {o.x + 0.13 * dir.x, o.y + 0.13 * dir.y};  // 0.03 too far
  EXPECT_FALSE(t->succeeded(s));
  // No joined pair anywhere: LT's FAILURE.
  EXPECT_FALSE(Task::sample(TaskFamily::kSeparateBlocks, spread(), rng).has_value());
}

TEST(Tasks, SampledTasksAreValidForTheirLayout) {
  World w;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    Rng rng(seed);
    w.reset(rng);
    const BoardState s = w.state();
    for (int f = 0; f < kNumTaskFamilies; ++f) {
      auto t = Task::sample(static_cast<TaskFamily>(f), s, rng);
      if (!t) continue;
      EXPECT_FALSE(t->succeeded(s)) << t->label().key();
      if (t->label().family == TaskFamily::kBlockToBlock) {
        EXPECT_GE(distance(s.blocks[t->block()].position, s.blocks[t->label().target_block].position), 0.06);
      }
      if (t->label().family == TaskFamily::kBlockToRelativeLocation ||
          t->label().family == TaskFamily::kBlockToBlockRelativeLocation) {
        EXPECT_TRUE(in_buffered_box(t->live_target(s))) << t->label().key();
      }
    }
  }
}

}  // namespace
}  // namespace clasp::sim
