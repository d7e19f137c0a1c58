// sim/planner: grid A* among discs, with start/goal shrinking, segment visibility and shortcutting.
#include "sim/planner.h"

#include <cmath>

#include <gtest/gtest.h>

#include "common/error.h"

namespace clasp::sim {
namespace {

double dist(Vec2 a, Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

double length(Vec2 start, const std::vector<Vec2>& path) {
  double l = 0;
  for (const Vec2& p : path) l += dist(start, p), start = p;
  return l;
}

const PlanArea kArea{0.0, 1.0, -0.5, 0.5, 0.01};

TEST(Planner, FreeSpaceGivesTheStraightLineEndingExactlyAtTheGoal) {
  const Vec2 start{0.1, 0.0}, goal{0.805, 0.003};  // goal off the grid: snapped, then exact
  const auto path = plan_path(start, goal, {}, kArea);
  ASSERT_TRUE(path);
  ASSERT_FALSE(path->empty());
  EXPECT_EQ(path->back().x, goal.x);
  EXPECT_EQ(path->back().y, goal.y);
  EXPECT_NEAR(length(start, *path), dist(start, goal), 0.02);
  const auto same = plan_path(start, start, {}, kArea);
  ASSERT_TRUE(same);
  ASSERT_EQ(same->size(), 1u);  // start == goal: just the goal
}

TEST(Planner, PathGoesAroundADiscAndStaysOutOfIt) {
  const Vec2 start{0.2, 0.0}, goal{0.8, 0.0};
  const std::vector<Disc> obstacles{{{0.5, 0.0}, 0.15}};
  const auto path = plan_path(start, goal, obstacles, kArea);
  ASSERT_TRUE(path);
  for (const Vec2& p : *path) EXPECT_GE(dist(p, obstacles[0].centre), 0.15) << p.x << "," << p.y;
  const double l = length(start, *path);
  // Longer than the blocked straight line, shorter than half the circle plus the approaches.
  EXPECT_GT(l, 0.6 + 0.02);
  EXPECT_LT(l, 0.3 + std::numbers::pi * 0.15 + 0.05);
}

TEST(Planner, AWallAcrossTheAreaMeansNoPath) {
  const PlanArea narrow{0.0, 1.0, 0.0, 0.1, 0.01};
  const std::vector<Disc> wall{{{0.5, 0.05}, 0.2}};
  EXPECT_FALSE(plan_path({0.1, 0.05}, {0.9, 0.05}, wall, narrow));
}

TEST(Planner, StartInsideAnObstacleCanStillLeave) {
  const std::vector<Disc> obstacles{{{0.3, 0.0}, 0.1}};
  const Vec2 start{0.32, 0.0}, goal{0.9, 0.0};  // start 2 cm from the centre of a 10 cm disc
  const auto shrunk = shrink_to_free(obstacles, start, goal);
  ASSERT_EQ(shrunk.size(), 1u);
  EXPECT_NEAR(shrunk[0].radius, 0.02 - 0.002, 1e-12);
  EXPECT_TRUE(plan_path(start, goal, obstacles, kArea));
  // A disc far from both keeps its radius; one centred on the start shrinks to zero.
  EXPECT_EQ(shrink_to_free({{{0.6, 0.3}, 0.05}}, start, goal)[0].radius, 0.05);
  EXPECT_EQ(shrink_to_free({{start, 0.05}}, start, goal)[0].radius, 0.0);
}

TEST(Planner, SegmentClearAndFarthestVisible) {
  const std::vector<Disc> obstacles{{{0.5, 0.0}, 0.1}};
  EXPECT_FALSE(segment_clear({0.2, 0.0}, {0.8, 0.0}, obstacles));
  EXPECT_TRUE(segment_clear({0.2, 0.2}, {0.8, 0.2}, obstacles));
  EXPECT_TRUE(segment_clear({0.2, 0.0}, {0.35, 0.0}, obstacles));  // stops short of the disc
  EXPECT_TRUE(segment_clear({0.2, 0.0}, {0.8, 0.0}, {{{0.5, 0.0}, 0.0}}));  // zero radius: no obstacle
  const std::vector<Vec2> path{{0.3, 0.15}, {0.5, 0.15}, {0.7, 0.1}, {0.8, 0.0}};
  const Vec2 from{0.2, 0.0};
  const Vec2 v = farthest_visible(from, path, obstacles);
  EXPECT_EQ(v.x, 0.5);  // (0.7, 0.1) and the goal are hidden by the disc
  EXPECT_EQ(v.y, 0.15);
  EXPECT_EQ(farthest_visible(from, path, {}).x, 0.8);
  const std::vector<Vec2> hidden{{0.8, 0.0}};
  EXPECT_EQ(farthest_visible(from, hidden, obstacles).x, 0.8);  // at least the first one
}

TEST(Planner, BadAreasAreRefused) {
  EXPECT_THROW(plan_path({0, 0}, {1, 0}, {}, PlanArea{0.0, 1.0, 0.0, 1.0, 0.0}), Error);
  EXPECT_THROW(plan_path({0, 0}, {1, 0}, {}, PlanArea{1.0, 0.0, 0.0, 1.0, 0.01}), Error);
  EXPECT_THROW(plan_path({0, 0}, {1, 0}, {}, PlanArea{0.0, 100.0, 0.0, 100.0, 0.01}), Error);  // grid too large
}

}  // namespace
}  // namespace clasp::sim
