// A block footprint as a fine occupancy raster in the block's local frame, with its area, centroid
// and central complex moments: the frame encoder's model of each shape. Point tests are one table
// lookup, so pose fitting can afford hundreds of evaluations per blob.
#pragma once

#include <array>
#include <complex>
#include <vector>

#include "sim/board.h"

namespace clasp::sim::render {

class FootprintRaster {
 public:
  /// Rasterises footprint(shape) at `cell` metres per cell (cell centres tested against the pieces).
  explicit FootprintRaster(Shape shape, double cell = 0.0002);

  /// True when the local-frame point (metres) lies inside the footprint.
  bool contains(double lx, double ly) const {
    const int ix = static_cast<int>((lx + half_) * inv_cell_);
    const int iy = static_cast<int>((ly + half_) * inv_cell_);
    if (lx + half_ < 0 || ly + half_ < 0 || ix >= n_ || iy >= n_) return false;
    return occ_[static_cast<size_t>(iy) * n_ + ix] != 0;
  }
  /// True when the board-frame point lies inside the footprint of a block posed at (x, y, yaw),
  /// given cos/sin of the yaw.
  bool contains_posed(double px, double py, double x, double y, double c, double s) const {
    const double dx = px - x, dy = py - y;
    return contains(c * dx + s * dy, -s * dx + c * dy);
  }

  Shape shape() const { return shape_; }
  double area() const { return area_; }          // m^2
  Vec2 centroid() const { return centroid_; }    // local frame, metres
  /// Central complex moment sum (z - centroid)^n dA at yaw 0, n = 0..5 (m^(n+2)).
  std::complex<double> moment(int n) const { return moments_[n]; }

 private:
  Shape shape_;
  double cell_, inv_cell_, half_;
  int n_;
  std::vector<uint8_t> occ_;
  double area_ = 0;
  Vec2 centroid_;
  std::array<std::complex<double>, 6> moments_{};
};

/// The rasters of the four shapes (built once, thread-safe).
const FootprintRaster& footprint_raster(Shape s);

}  // namespace clasp::sim::render
