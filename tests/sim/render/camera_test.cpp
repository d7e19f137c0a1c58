#include "sim/render/camera.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "common/rng.h"

namespace clasp::sim::render {
namespace {

TEST(CameraModel, MatchesLanguageTableWorkspaceCorners) {
  // docs: the far workspace corners (0.6, +-0.3048) land at u ~ 1 / 319, v = 180, the near ones
  // (0.15, +-0.3048) at u ~ 57 / 263, v ~ 25 (an independent pinhole calculation).
  const CameraModel cam(320, 180);
  const Pixel far_l = cam.project(0.6, -0.3048, 0), far_r = cam.project(0.6, 0.3048, 0);
  const Pixel near_l = cam.project(0.15, -0.3048, 0), near_r = cam.project(0.15, 0.3048, 0);
  EXPECT_NEAR(far_l.u, 1, 1.0);
  EXPECT_NEAR(far_r.u, 319, 1.0);
  EXPECT_NEAR(far_l.v, 180, 1.0);
  EXPECT_NEAR(near_l.u, 57, 1.5);
  EXPECT_NEAR(near_r.u, 263, 1.5);
  EXPECT_NEAR(near_l.v, 25, 1.5);
  // -y is on the left, -x (towards the robot) at the top.
  EXPECT_LT(cam.project(0.4, -0.1, 0).u, cam.project(0.4, 0.1, 0).u);
  EXPECT_LT(cam.project(0.2, 0.0, 0).v, cam.project(0.5, 0.0, 0).v);
}

TEST(CameraModel, OpticalAxisHitsTableNearX0387) {
  const CameraModel cam(320, 180);
  const Vec2 p = cam.unproject(160, 90, 0);
  EXPECT_NEAR(p.x, 0.387, 0.002);
  EXPECT_NEAR(p.y, 0.0, 1e-9);
}

TEST(CameraModel, ProjectUnprojectRoundTrip) {
  const CameraModel cam(320, 180);
  Rng rng(11);
  for (int k = 0; k < 500; ++k) {
    const double x = rng.uniform(0.1, 0.6), y = rng.uniform(-0.3, 0.3), h = rng.uniform(0, 0.1);
    const Pixel px = cam.project(x, y, h);
    const Vec2 back = cam.unproject(px.u, px.v, h);
    EXPECT_NEAR(back.x, x, 1e-9);
    EXPECT_NEAR(back.y, y, 1e-9);
    const double u = rng.uniform(0, 320), v = rng.uniform(0, 180);
    const Vec2 q = cam.unproject(u, v, h);
    const Pixel again = cam.project(q.x, q.y, h);
    EXPECT_NEAR(again.u, u, 1e-7);
    EXPECT_NEAR(again.v, v, 1e-7);
  }
}

TEST(CameraModel, IntrinsicsScaleWithWidth) {
  const CameraModel small(320, 180), big(640, 360);
  EXPECT_NEAR(small.fx(), 256.96, 1e-9);
  const Pixel a = small.project(0.4, 0.1, 0.02), b = big.project(0.4, 0.1, 0.02);
  EXPECT_NEAR(b.u, 2 * a.u, 1e-9);
  EXPECT_NEAR(b.v, 2 * a.v, 1e-9);
}

TEST(CameraModel, GlMatrixAgreesWithProject) {
  const CameraModel cam(320, 180);
  const auto m = cam.gl_clip_from_world();
  Rng rng(5);
  for (int k = 0; k < 100; ++k) {
    const double p[4] = {rng.uniform(0.1, 0.6), rng.uniform(-0.3, 0.3), rng.uniform(0, 0.05), 1};
    double clip[4] = {0, 0, 0, 0};
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) clip[r] += m[c * 4 + r] * p[c];
    const Pixel px = cam.project(p[0], p[1], p[2]);
    EXPECT_NEAR((clip[0] / clip[3] + 1) * 160, px.u, 1e-9);
    EXPECT_NEAR((clip[1] / clip[3] + 1) * 90, 180 - px.v, 1e-9);
    EXPECT_GT(clip[2] / clip[3], -1);
    EXPECT_LT(clip[2] / clip[3], 1);
    EXPECT_NEAR(clip[3], cam.depth(p[0], p[1], p[2]), 1e-12);
  }
}

TEST(CameraModel, RejectsBadInput) {
  EXPECT_THROW(CameraModel(0, 180), Error);
  EXPECT_THROW(CameraModel(320, 100000), Error);
  const CameraModel cam;
  EXPECT_THROW(cam.project(2.0, 0, 0.5), Error);    // behind the camera
  EXPECT_THROW(cam.unproject(160, 90, 0.6), Error);  // plane above the camera
  EXPECT_THROW(cam.gl_clip_from_world(0.0, 1.0), Error);
}

}  // namespace
}  // namespace clasp::sim::render
