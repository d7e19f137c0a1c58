#include "sim/render/footprint_raster.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace clasp::sim::render {
namespace {

bool in_convex(const ConvexPiece& p, double x, double y) {
  for (size_t k = 0; k < p.size(); ++k) {
    const Vec2 a = p[k], b = p[(k + 1) % p.size()];
    if ((b.x - a.x) * (y - a.y) - (b.y - a.y) * (x - a.x) < 0) return false;  // CCW: left of every edge
  }
  return true;
}

}  // namespace

FootprintRaster::FootprintRaster(Shape shape, double cell) : shape_(shape), cell_(cell) {
  CLASP_CHECK(cell > 1e-5 && cell < 0.005, "FootprintRaster: cell ", cell, " m out of range");
  double r = 0;
  for (const Vec2& p : outline(shape)) r = std::max({r, std::abs(p.x), std::abs(p.y)});
  half_ = r + 2 * cell;
  n_ = static_cast<int>(std::ceil(2 * half_ / cell));
  inv_cell_ = 1.0 / cell;
  occ_.assign(static_cast<size_t>(n_) * n_, 0);
  const auto& pieces = footprint(shape);
  const double da = cell * cell;
  double sx = 0, sy = 0;
  for (int iy = 0; iy < n_; ++iy) {
    const double y = -half_ + (iy + 0.5) * cell;
    for (int ix = 0; ix < n_; ++ix) {
      const double x = -half_ + (ix + 0.5) * cell;
      const bool in = std::any_of(pieces.begin(), pieces.end(),
                                  [&](const ConvexPiece& p) { return in_convex(p, x, y); });
      if (!in) continue;
      occ_[static_cast<size_t>(iy) * n_ + ix] = 1;
      area_ += da;
      sx += x * da;
      sy += y * da;
    }
  }
  CLASP_ASSERT(area_ > 0);
  centroid_ = {sx / area_, sy / area_};
  for (int iy = 0; iy < n_; ++iy)
    for (int ix = 0; ix < n_; ++ix) {
      if (!occ_[static_cast<size_t>(iy) * n_ + ix]) continue;
      const std::complex<double> z(-half_ + (ix + 0.5) * cell - centroid_.x,
                                   -half_ + (iy + 0.5) * cell - centroid_.y);
      std::complex<double> zn(1.0, 0.0);
      for (int n = 0; n < 6; ++n, zn *= z) moments_[n] += zn * da;
    }
}

const FootprintRaster& footprint_raster(Shape s) {
  static const std::array<FootprintRaster, 4> rasters{
      FootprintRaster(Shape::kMoon), FootprintRaster(Shape::kCube), FootprintRaster(Shape::kStar),
      FootprintRaster(Shape::kPentagon)};
  return rasters[static_cast<int>(s)];
}

}  // namespace clasp::sim::render
