#include "sim/board.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/error.h"
#include "sim/state.h"

namespace clasp::sim {
namespace {

double polygon_area(const std::vector<Vec2>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec2& u = p[i];
    const Vec2& v = p[(i + 1) % p.size()];
    a += u.x * v.y - v.x * u.y;
  }
  return 0.5 * a;
}

bool is_convex_ccw(const std::vector<Vec2>& p) {
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec2& a = p[i];
    const Vec2& b = p[(i + 1) % p.size()];
    const Vec2& c = p[(i + 2) % p.size()];
    if ((b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x) < -1e-12) return false;
  }
  return true;
}

TEST(Board, FootprintPiecesAreConvexSmallAndTileTheOutline) {
  for (Shape s : {Shape::kMoon, Shape::kCube, Shape::kStar, Shape::kPentagon}) {
    double pieces_area = 0;
    for (const auto& piece : footprint(s)) {
      EXPECT_LE(piece.size(), 8u) << shape_name(s);  // Box2D's b2_maxPolygonVertices
      EXPECT_TRUE(is_convex_ccw(piece)) << shape_name(s);
      pieces_area += polygon_area(piece);
    }
    const double outline_area = polygon_area(outline(s));
    EXPECT_GT(outline_area, 0) << shape_name(s);
    EXPECT_NEAR(pieces_area, outline_area, 0.03 * outline_area) << shape_name(s);
  }
}

TEST(Board, FootprintExtentsMatchLanguageTable) {
  auto extent = [](Shape s) {
    double x0 = 1, x1 = -1, y0 = 1, y1 = -1;
    for (const auto& v : outline(s)) {
      x0 = std::min(x0, v.x), x1 = std::max(x1, v.x);
      y0 = std::min(y0, v.y), y1 = std::max(y1, v.y);
    }
    return Vec2{x1 - x0, y1 - y0};
  };
  EXPECT_NEAR(extent(Shape::kCube).x, 0.0397, 1e-4);
  EXPECT_NEAR(extent(Shape::kMoon).x, 0.0525, 2e-3);
  EXPECT_NEAR(extent(Shape::kMoon).y, 0.0257, 2e-3);
  EXPECT_NEAR(extent(Shape::kStar).x, 0.0444, 2e-3);
  EXPECT_NEAR(extent(Shape::kPentagon).x, 0.0444, 2e-3);
}

TEST(Board, Block8HasEveryColourAndShapeTwice) {
  int colours[4] = {}, shapes[4] = {};
  for (const auto& b : kBlocks) {
    ++colours[static_cast<int>(b.color)];
    ++shapes[static_cast<int>(b.shape)];
  }
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(colours[i], 2);
    EXPECT_EQ(shapes[i], 2);
  }
}

TEST(State, VectorNormalisesAndHidesOffBoardBlocks) {
  BoardState s;
  for (int i = 0; i < kNumBlocks; ++i) s.blocks[i].position = {0.3, -0.2 + 0.05 * i};
  s.blocks[3].position = {0.9, 0.0};  // pushed off the board
  s.effector = {kWorkspaceXMax, kWorkspaceYMin};
  std::vector<float> v(kStateDim);
  state_vector(s, v);
  EXPECT_FLOAT_EQ(v[3 * kPerBlockDim + 4], 0.0f);
  EXPECT_FLOAT_EQ(v[0 * kPerBlockDim + 4], 1.0f);
  EXPECT_FLOAT_EQ(v[kStateDim - 2], 1.0f);
  EXPECT_FLOAT_EQ(v[kStateDim - 1], -1.0f);
  const Vec2 back = denormalise_position({v[0], v[1]});
  EXPECT_NEAR(back.x, 0.3, 1e-6);
  EXPECT_NEAR(back.y, -0.2, 1e-6);
  std::vector<float> wrong(kStateDim - 1);
  EXPECT_THROW(state_vector(s, wrong), Error);
}

TEST(State, HashSeesEveryBit) {
  BoardState a;
  BoardState b = a;
  EXPECT_EQ(state_hash(a), state_hash(b));
  b.blocks[7].yaw = std::nextafter(0.0, 1.0);
  EXPECT_NE(state_hash(a), state_hash(b));
}

}  // namespace
}  // namespace clasp::sim
