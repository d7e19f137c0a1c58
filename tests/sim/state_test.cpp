// sim/state: the state hash, the workspace normalisation and the per-step state vector layout.
#include "sim/state.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "common/error.h"

namespace clasp::sim {
namespace {

BoardState sample_state() {
  BoardState s;
  for (int i = 0; i < kNumBlocks; ++i) s.blocks[i] = {{0.3 + 0.02 * i, -0.1 + 0.025 * i}, 0.1 * i};
  s.effector = {0.4, 0.05};
  s.effector_target = {0.41, 0.06};
  return s;
}

TEST(State, HashSeesEveryBitOfEveryField) {
  const BoardState s = sample_state();
  EXPECT_EQ(state_hash(s), state_hash(sample_state()));
  BoardState t = s;
  t.blocks[7].yaw = std::nextafter(t.blocks[7].yaw, 1.0);
  EXPECT_NE(state_hash(t), state_hash(s));
  t = s;
  t.effector_target.y += 1e-12;
  EXPECT_NE(state_hash(t), state_hash(s));
  t = s;
  std::swap(t.blocks[0], t.blocks[1]);  // order matters
  EXPECT_NE(state_hash(t), state_hash(s));
}

TEST(State, WorkspaceCornersNormaliseToPlusMinusOne) {
  const Vec2 lo = normalise_position({kWorkspaceXMin, kWorkspaceYMin});
  const Vec2 hi = normalise_position({kWorkspaceXMax, kWorkspaceYMax});
  EXPECT_NEAR(lo.x, -1.0, 1e-12);
  EXPECT_NEAR(lo.y, -1.0, 1e-12);
  EXPECT_NEAR(hi.x, 1.0, 1e-12);
  EXPECT_NEAR(hi.y, 1.0, 1e-12);
  const Vec2 c = normalise_position({0.375, 0.0});  // the workspace centre
  EXPECT_NEAR(c.x, 0.0, 1e-12);
  EXPECT_NEAR(c.y, 0.0, 1e-12);
  for (Vec2 p : {Vec2{0.2, 0.1}, Vec2{0.59, -0.3}, Vec2{1.0, 2.0}}) {
    const Vec2 back = denormalise_position(normalise_position(p));
    EXPECT_NEAR(back.x, p.x, 1e-12);
    EXPECT_NEAR(back.y, p.y, 1e-12);
  }
}

TEST(State, OnBoardIncludesTheEdges) {
  EXPECT_TRUE(on_board({kBoardXMin, kBoardYMin}));
  EXPECT_TRUE(on_board({kBoardXMax, kBoardYMax}));
  EXPECT_TRUE(on_board({0.35, 0.0}));
  EXPECT_FALSE(on_board({kBoardXMin - 1e-9, 0.0}));
  EXPECT_FALSE(on_board({0.35, kBoardYMax + 1e-9}));
}

TEST(State, VectorLayoutPerBlockThenEffector) {
  ASSERT_EQ(kStateDim, 42);
  BoardState s = sample_state();
  s.blocks[3].yaw = std::numbers::pi / 8;  // blue cube: order 4, so cos/sin of pi/2
  s.blocks[0].yaw = std::numbers::pi / 3;  // red moon: order 1
  s.blocks[5].position = {kBoardXMax + 0.05, 0.0};  // pushed off the board
  std::vector<float> v(kStateDim);
  state_vector(s, v);
  const Vec2 n3 = normalise_position(s.blocks[3].position);
  EXPECT_FLOAT_EQ(v[3 * 5 + 0], static_cast<float>(n3.x));
  EXPECT_FLOAT_EQ(v[3 * 5 + 1], static_cast<float>(n3.y));
  EXPECT_NEAR(v[3 * 5 + 2], 0.0f, 1e-6);
  EXPECT_NEAR(v[3 * 5 + 3], 1.0f, 1e-6);
  EXPECT_EQ(v[3 * 5 + 4], 1.0f);
  EXPECT_NEAR(v[0 * 5 + 2], 0.5f, 1e-6);
  EXPECT_NEAR(v[0 * 5 + 3], std::sqrt(3.0f) / 2, 1e-6);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(v[5 * 5 + k], 0.0f) << k;  // invisible: all zero
  const Vec2 e = normalise_position(s.effector);
  EXPECT_FLOAT_EQ(v[40], static_cast<float>(e.x));
  EXPECT_FLOAT_EQ(v[41], static_cast<float>(e.y));
}

TEST(State, ExplicitVisibilityOverridesThePoseAndSizesAreChecked) {
  const BoardState s = sample_state();
  std::array<bool, kNumBlocks> visible{};
  visible.fill(true);
  visible[2] = false;
  std::vector<float> a(kStateDim), b(kStateDim);
  state_vector(s.blocks, visible, s.effector, a);
  state_vector(s, b);
  for (int i = 0; i < kStateDim; ++i) {
    if (i / 5 == 2 && i < 40) EXPECT_EQ(a[i], 0.0f) << i;
    else EXPECT_EQ(a[i], b[i]) << i;
  }
  std::vector<float> small(kStateDim - 1);
  EXPECT_THROW(state_vector(s, small), Error);
}

}  // namespace
}  // namespace clasp::sim
