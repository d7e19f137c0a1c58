#include "sim/render/footprint_raster.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "common/error.h"

namespace clasp::sim::render {
namespace {

constexpr Shape kShapes[] = {Shape::kMoon, Shape::kCube, Shape::kStar, Shape::kPentagon};

// Shoelace area and centroid of the (possibly concave) outline: an independent reference.
void polygon_stats(const std::vector<Vec2>& p, double& area, Vec2& centroid) {
  double a = 0, cx = 0, cy = 0;
  for (size_t k = 0; k < p.size(); ++k) {
    const Vec2 u = p[k], v = p[(k + 1) % p.size()];
    const double cr = u.x * v.y - v.x * u.y;
    a += cr;
    cx += (u.x + v.x) * cr;
    cy += (u.y + v.y) * cr;
  }
  area = 0.5 * a;
  centroid = {cx / (3 * a), cy / (3 * a)};
}

TEST(FootprintRaster, AreaAndCentroidMatchThePolygon) {
  for (Shape s : kShapes) {
    const FootprintRaster& r = footprint_raster(s);
    double area;
    Vec2 c;
    // The moon's pieces replace its concave arc by chords, so compare with the pieces' union area.
    double pieces = 0;
    for (const auto& piece : footprint(s)) {
      double a;
      Vec2 pc;
      polygon_stats(piece, a, pc);
      pieces += a;
    }
    polygon_stats(outline(s), area, c);
    EXPECT_NEAR(r.area(), pieces, 0.01 * pieces) << shape_name(s);
    EXPECT_NEAR(r.area(), area, 0.02 * area) << shape_name(s);
    EXPECT_NEAR(r.centroid().x, c.x, 3e-4) << shape_name(s);
    EXPECT_NEAR(r.centroid().y, c.y, 3e-4) << shape_name(s);
  }
}

TEST(FootprintRaster, ContainsMatchesShape) {
  const FootprintRaster& cube = footprint_raster(Shape::kCube);
  EXPECT_TRUE(cube.contains(0, 0));
  EXPECT_TRUE(cube.contains(0.019, 0.0));
  EXPECT_FALSE(cube.contains(0.021, 0.0));
  EXPECT_FALSE(cube.contains(0.0195, 0.0195));  // chamfered corner
  EXPECT_FALSE(cube.contains(1.0, -1.0));
  EXPECT_FALSE(cube.contains(-1.0, 0.0));
  // The moon opens towards +y: (0, -10 mm) is in its body, (0, +12 mm) in the notch.
  const FootprintRaster& moon = footprint_raster(Shape::kMoon);
  EXPECT_TRUE(moon.contains(0.0, -0.010));
  EXPECT_FALSE(moon.contains(0.0, 0.012));
  // Posed: a cube turned by 45 deg covers (0.025, 0) from its centre only because of its diagonal.
  const double c = std::cos(std::numbers::pi / 4), s = std::sin(std::numbers::pi / 4);
  EXPECT_TRUE(cube.contains_posed(0.325, 0.0, 0.3, 0.0, c, s));
  EXPECT_FALSE(cube.contains_posed(0.325, 0.0, 0.3, 0.0, 1.0, 0.0));
}

TEST(FootprintRaster, SymmetricShapesHaveTheirMomentAndNotLower) {
  // A shape with k-fold symmetry has zero central moments of orders 1..k-1 and a non-zero one
  // of order k: that is what the encoder's yaw estimate relies on.
  for (Shape s : {Shape::kCube, Shape::kStar, Shape::kPentagon}) {
    const FootprintRaster& r = footprint_raster(s);
    const int k = symmetry_order(s);
    // Order n has units m^(n+2): compare with area^(1 + n/2).
    auto scale = [&](int n) { return r.area() * std::pow(std::sqrt(r.area()), n); };
    for (int n = 1; n < k; ++n)
      EXPECT_LT(std::abs(r.moment(n)), 2e-3 * scale(n)) << shape_name(s) << " n=" << n;
    EXPECT_GT(std::abs(r.moment(k)), 5e-3 * scale(k)) << shape_name(s);
  }
  const FootprintRaster& moon = footprint_raster(Shape::kMoon);
  const double scale2 = moon.area() * moon.area(), scale3 = scale2 * std::sqrt(moon.area());
  EXPECT_GT(std::abs(moon.moment(2)), 0.05 * scale2);
  EXPECT_GT(std::abs(moon.moment(3)), 0.005 * scale3);
  EXPECT_NEAR(moon.moment(0).real(), moon.area(), 1e-12);
}

TEST(FootprintRaster, RejectsBadCell) {
  EXPECT_THROW(FootprintRaster(Shape::kCube, 0.0), Error);
  EXPECT_THROW(FootprintRaster(Shape::kCube, 0.1), Error);
}

}  // namespace
}  // namespace clasp::sim::render
