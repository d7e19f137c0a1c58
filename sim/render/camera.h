// Language-Table's camera as a pinhole model, shared by the renderer (which builds its GL matrix
// from it) and the frame encoder (which maps pixels back to the table through it), so that both
// agree to the last bit on where a point of the board lands in the image.
//
// Pixel convention: continuous coordinates, pixel (col i, row j) covers [i, i+1) x [j, j+1), so its
// centre is (i + 0.5, j + 0.5); u grows to the right (board +y), v grows downwards (board +x).
#pragma once

#include <array>

#include "sim/board.h"

namespace clasp::sim::render {

/// A pixel position in continuous image coordinates (see the file comment).
struct Pixel {
  double u = 0.0;  // column, pixels
  double v = 0.0;  // row, pixels
};

/// Language-Table's camera: at (0.75, 0, 0.5) m, PyBullet Euler (pi/5, pi, -pi/2) (looking back
/// towards the robot), fx = fy = 0.803 * width, cx = width / 2, cy = height / 2.
class CameraModel {
 public:
  /// The camera for an image of width x height pixels (intrinsics scale with the width).
  explicit CameraModel(int width = 320, int height = 180);

  int width() const { return width_; }
  int height() const { return height_; }
  double fx() const { return f_; }

  /// Projects the board-frame point (x, y, z) (metres) to the image. z must be below the camera.
  Pixel project(double x, double y, double z) const;
  /// The point of the horizontal plane z = h (metres) seen at pixel (u, v).
  Vec2 unproject(double u, double v, double h) const;
  /// Depth of a board-frame point along the optical axis (metres); > 0 in front of the camera.
  double depth(double x, double y, double z) const;

  /// Column-major 4x4 clip-from-world matrix for OpenGL with the given near/far planes (metres),
  /// matching project(): window x = u, window y = height - v (OSMesa with Y_UP = 0 then stores row
  /// v at buffer row v).
  std::array<double, 16> gl_clip_from_world(double near_m = 0.01, double far_m = 10.0) const;

 private:
  int width_;
  int height_;
  double f_, cx_, cy_;          // intrinsics, pixels
  std::array<double, 3> eye_;   // camera centre, metres
  std::array<double, 3> right_, down_, look_;  // camera axes in the board frame (unit vectors)
};

}  // namespace clasp::sim::render
