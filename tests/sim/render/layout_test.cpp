#include "sim/render/layout.h"

#include <cmath>

#include <gtest/gtest.h>

#include "common/error.h"

namespace clasp::sim::render {
namespace {

TEST(Layout, BlocksInBufferedBoxWithoutOverlap) {
  for (uint64_t seed = 0; seed < 50; ++seed) {
    Rng rng(seed);
    const BoardState s = random_layout(rng);
    for (int i = 0; i < kNumBlocks; ++i) {
      const Vec2 p = s.blocks[i].position;
      EXPECT_GE(p.x, kWorkspaceXMin + kWorkspaceBuffer);
      EXPECT_LE(p.x, kWorkspaceXMax - kWorkspaceBuffer);
      EXPECT_GE(p.y, kWorkspaceYMin + kWorkspaceBuffer);
      EXPECT_LE(p.y, kWorkspaceYMax - kWorkspaceBuffer);
      for (int j = 0; j < i; ++j) EXPECT_GT(footprint_gap(s, i, j), 0.0) << seed << ": " << i << "," << j;
    }
  }
}

TEST(Layout, SameSeedSameLayout) {
  Rng a(9), b(9), c(10);
  EXPECT_EQ(state_hash(random_layout(a)), state_hash(random_layout(b)));
  Rng d(9);
  EXPECT_NE(state_hash(random_layout(d)), state_hash(random_layout(c)));
}

TEST(Layout, TouchingPairsAreCloseButApart) {
  int touching = 0;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    Rng rng(seed);
    const BoardState s = random_layout(rng, {1.0, 0.0});
    for (int i = 1; i < kNumBlocks; i += 2) {
      const double gap = footprint_gap(s, i, i - 1);
      EXPECT_GT(gap, 0.0);
      touching += gap < 0.003;
    }
  }
  EXPECT_GE(touching, 60);  // of 80 pairs; SAT gaps are lower bounds, so most read < 3 mm
}

TEST(Layout, OffBoardBlocksAreOffTheBoard) {
  int off = 0;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    Rng rng(seed);
    const BoardState s = random_layout(rng, {0.0, 0.5});
    for (const auto& b : s.blocks) off += !on_board(b.position);
  }
  EXPECT_GT(off, 40);
  EXPECT_LT(off, 120);
}

TEST(Layout, FootprintGapDetectsOverlap) {
  BoardState s;
  s.blocks[3].position = {0.3, 0.0};    // blue cube
  s.blocks[4].position = {0.32, 0.0};   // green cube, overlapping by 2 cm
  EXPECT_LT(footprint_gap(s, 3, 4), 0.0);
  s.blocks[4].position = {0.35, 0.0};   // 1 cm apart (cubes are 3.97 cm)
  EXPECT_NEAR(footprint_gap(s, 3, 4), 0.0103, 1e-6);
  EXPECT_THROW(footprint_gap(s, 3, 3), Error);
}

}  // namespace
}  // namespace clasp::sim::render
