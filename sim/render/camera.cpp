#include "sim/render/camera.h"

#include <cmath>
#include <numbers>

#include "common/error.h"

namespace clasp::sim::render {
namespace {

using V3 = std::array<double, 3>;

double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// PyBullet's getQuaternionFromEuler(roll, pitch, yaw) as a matrix: R = Rz(yaw) Ry(pitch) Rx(roll).
V3 rotate_euler(double roll, double pitch, double yaw, const V3& p) {
  const double cr = std::cos(roll), sr = std::sin(roll);
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const V3 a{p[0], cr * p[1] - sr * p[2], sr * p[1] + cr * p[2]};  // Rx
  const V3 b{cp * a[0] + sp * a[2], a[1], -sp * a[0] + cp * a[2]};  // Ry
  return {cy * b[0] - sy * b[1], sy * b[0] + cy * b[1], b[2]};       // Rz
}

constexpr double kPi = std::numbers::pi;
constexpr double kFocalPerWidth = 0.803;  // Language-Table: fx = fy = 0.803 * 320

}  // namespace

CameraModel::CameraModel(int width, int height) : width_(width), height_(height) {
  CLASP_CHECK(width >= 16 && height >= 16 && width <= 8192 && height <= 8192,
              "CameraModel: image size ", width, "x", height, " outside [16, 8192]");
  f_ = kFocalPerWidth * width;
  cx_ = 0.5 * width;
  cy_ = 0.5 * height;
  eye_ = {0.75, 0.0, 0.5};
  // The camera frame is OpenCV's (x right, y down, z forward); PyBullet's rotation maps it to the
  // board frame, where it gives look = (-0.588, 0, -0.809) and right = (0, 1, 0).
  const double roll = kPi / 5, pitch = kPi, yaw = -kPi / 2;
  right_ = rotate_euler(roll, pitch, yaw, {1, 0, 0});
  down_ = rotate_euler(roll, pitch, yaw, {0, 1, 0});
  look_ = rotate_euler(roll, pitch, yaw, {0, 0, 1});
}

double CameraModel::depth(double x, double y, double z) const {
  return dot({x - eye_[0], y - eye_[1], z - eye_[2]}, look_);
}

Pixel CameraModel::project(double x, double y, double z) const {
  const V3 d{x - eye_[0], y - eye_[1], z - eye_[2]};
  const double zc = dot(d, look_);
  CLASP_CHECK(zc > 1e-6, "CameraModel::project: point (", x, ", ", y, ", ", z,
              ") is behind the camera");
  return {f_ * dot(d, right_) / zc + cx_, f_ * dot(d, down_) / zc + cy_};
}

Vec2 CameraModel::unproject(double u, double v, double h) const {
  const double a = (u - cx_) / f_, b = (v - cy_) / f_;
  const V3 ray{a * right_[0] + b * down_[0] + look_[0], a * right_[1] + b * down_[1] + look_[1],
               a * right_[2] + b * down_[2] + look_[2]};
  CLASP_CHECK(ray[2] < -1e-9 && h < eye_[2], "CameraModel::unproject: pixel (", u, ", ", v,
              ") does not see the plane z = ", h);
  const double t = (h - eye_[2]) / ray[2];
  return {eye_[0] + t * ray[0], eye_[1] + t * ray[1]};
}

std::array<double, 16> CameraModel::gl_clip_from_world(double near_m, double far_m) const {
  CLASP_CHECK(near_m > 0 && far_m > near_m, "gl_clip_from_world: need 0 < near < far");
  // Camera-from-world rows (x right, y down, z forward), then the projection onto window
  // coordinates x_w = u, y_w = height - v with w = depth:
  //   clip_x = (2f/W) xc + (2cx/W - 1) zc,  clip_y = -(2f/H) yc + (1 - 2cy/H) zc.
  const double W = width_, H = height_;
  const double a = (far_m + near_m) / (far_m - near_m), b = -2 * far_m * near_m / (far_m - near_m);
  auto row = [&](const V3& axis) {
    return std::array<double, 4>{axis[0], axis[1], axis[2], -dot(axis, eye_)};
  };
  const auto rx = row(right_), ry = row(down_), rz = row(look_);
  std::array<std::array<double, 4>, 4> m{};
  for (int c = 0; c < 4; ++c) {
    m[0][c] = (2 * f_ / W) * rx[c] + (2 * cx_ / W - 1) * rz[c];
    m[1][c] = -(2 * f_ / H) * ry[c] + (1 - 2 * cy_ / H) * rz[c];
    m[2][c] = a * rz[c] + (c == 3 ? b : 0.0);
    m[3][c] = rz[c];
  }
  std::array<double, 16> out{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out[c * 4 + r] = m[r][c];  // column-major
  return out;
}

}  // namespace clasp::sim::render
