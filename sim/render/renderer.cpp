#include "sim/render/renderer.h"

#include <cmath>
#include <cstdlib>
#include <mutex>
#include <numbers>
#include <vector>

#define GL_GLEXT_PROTOTYPES 1  // libOSMesa exports every gl* entry point itself: no loader
#include <GL/osmesa.h>
#include <GL/gl.h>

#include <opencv2/imgproc.hpp>

#include "common/error.h"

namespace clasp::sim::render {
namespace {

constexpr int kEffectorSegments = 32;
constexpr double kBoardZ = 0.0;

// Interleaved vertex: position (metres, board frame) and colour (RGB in [0, 1]).
struct Vertex {
  float x, y, z, r, g, b;
};

void push_triangle(std::vector<Vertex>& out, Vec2 a, Vec2 b, Vec2 c, double z, Rgb col) {
  for (const Vec2& p : {a, b, c})
    out.push_back({static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(z), col.r,
                   col.g, col.b});
}

// An upright quad over the edge a -> b, from the table to height h.
void push_wall(std::vector<Vertex>& out, Vec2 a, Vec2 b, double h, Rgb col) {
  const auto v = [&](Vec2 p, double z) {
    return Vertex{static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(z),
                  col.r, col.g, col.b};
  };
  out.push_back(v(a, 0));
  out.push_back(v(b, 0));
  out.push_back(v(b, h));
  out.push_back(v(a, 0));
  out.push_back(v(b, h));
  out.push_back(v(a, h));
}

// Side faces are darker the more they turn away from the camera side (+x, towards the lens), so
// edges between faces stay visible; the factor stays below the encoder's top-face threshold.
Rgb side_colour(Rgb top, Vec2 outward_normal) {
  const double len = std::hypot(outward_normal.x, outward_normal.y);
  const double facing = len > 0 ? (0.8 * outward_normal.x + 0.6 * outward_normal.y) / len : 0.0;
  const float s = kSideShadeMin + (kSideShadeMax - kSideShadeMin) * static_cast<float>(0.5 + 0.5 * facing);
  return {top.r * s, top.g * s, top.b * s};
}

Vec2 transform(const BlockPose& pose, Vec2 p) {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  return {pose.position.x + c * p.x - s * p.y, pose.position.y + s * p.x + c * p.y};
}

bool finite(Vec2 p) { return std::isfinite(p.x) && std::isfinite(p.y); }

}  // namespace

struct Renderer::Impl {
  OSMesaContext ctx = nullptr;
  std::vector<uint8_t> rgba;      // OSMesa's colour buffer, H x W x 4
  std::vector<Vertex> vertices;   // rebuilt every frame, capacity kept
  std::array<double, 16> clip_from_world{};
  // Precomputed effector cylinder in its own frame (unit circle).
  std::vector<Vec2> circle;
};

Renderer::Renderer(RenderConfig config)
    : config_(config), camera_(config.width, config.height), impl_(std::make_unique<Impl>()) {
  // llvmpipe reads LP_NUM_THREADS when the first context is created; rasterising in the calling
  // thread is the fastest setting when each process or thread runs its own renderer.
  // Once per process, before any context exists: setenv must not race Mesa's getenv in threads
  // that build their own renderers.
  static std::once_flag env_once;
  std::call_once(env_once, [] { setenv("LP_NUM_THREADS", "0", /*overwrite=*/0); });
  impl_->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  CLASP_CHECK_CODE(impl_->ctx != nullptr, ErrorCode::kInternal,
                   "Renderer: OSMesaCreateContextExt failed");
  impl_->rgba.resize(static_cast<size_t>(config.width) * config.height * 4);
  impl_->clip_from_world = camera_.gl_clip_from_world();
  for (int k = 0; k < kEffectorSegments; ++k) {
    const double a = 2 * std::numbers::pi * k / kEffectorSegments;
    impl_->circle.push_back({std::cos(a), std::sin(a)});
  }
  impl_->vertices.reserve(4096);
}

Renderer::~Renderer() {
  if (impl_ && impl_->ctx) OSMesaDestroyContext(impl_->ctx);
}

void Renderer::render(const BoardState& state, cv::Mat& bgr) {
  for (const auto& b : state.blocks)
    CLASP_CHECK(finite(b.position) && std::isfinite(b.yaw), "Renderer: non-finite block pose");
  CLASP_CHECK(finite(state.effector), "Renderer: non-finite effector position");

  const int W = config_.width, H = config_.height;
  Impl& m = *impl_;
  if (OSMesaGetCurrentContext() != m.ctx) {
    CLASP_CHECK_CODE(OSMesaMakeCurrent(m.ctx, m.rgba.data(), GL_UNSIGNED_BYTE, W, H),
                     ErrorCode::kInternal, "Renderer: OSMesaMakeCurrent failed");
    OSMesaPixelStore(OSMESA_Y_UP, 0);  // buffer row 0 = image top, as in cv::Mat
    glViewport(0, 0, W, H);
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixd(m.clip_from_world.data());
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    glDisable(GL_LIGHTING);
    glDisable(GL_DITHER);
    glShadeModel(GL_FLAT);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_COLOR_ARRAY);
  }

  // --- geometry (metres, board frame) ---------------------------------------------------------
  auto& v = m.vertices;
  v.clear();
  const Vec2 b00{kBoardXMin, kBoardYMin}, b01{kBoardXMin, kBoardYMax}, b11{kBoardXMax, kBoardYMax},
      b10{kBoardXMax, kBoardYMin};
  push_triangle(v, b00, b10, b11, kBoardZ, kBoardRgb);
  push_triangle(v, b00, b11, b01, kBoardZ, kBoardRgb);

  const double h = kBlockHeight;
  for (int i = 0; i < kNumBlocks; ++i) {
    const BlockPose& pose = state.blocks[i];
    const Shape shape = kBlocks[i].shape;
    const Rgb top = color_rgb(kBlocks[i].color);
    for (const ConvexPiece& piece : footprint(shape)) {
      const Vec2 p0 = transform(pose, piece[0]);
      for (size_t k = 1; k + 1 < piece.size(); ++k)
        push_triangle(v, p0, transform(pose, piece[k]), transform(pose, piece[k + 1]), h, top);
    }
    const auto& ring = outline(shape);  // counter-clockwise
    for (size_t k = 0; k < ring.size(); ++k) {
      const Vec2 a = transform(pose, ring[k]), b = transform(pose, ring[(k + 1) % ring.size()]);
      push_wall(v, a, b, h, side_colour(top, {b.y - a.y, a.x - b.x}));
    }
  }

  const double r = kEffectorRadius, eh = kEffectorDrawHeight;
  const Vec2 e = state.effector;
  for (int k = 0; k < kEffectorSegments; ++k) {
    const Vec2 ca = m.circle[k], cb = m.circle[(k + 1) % kEffectorSegments];
    const Vec2 a{e.x + r * ca.x, e.y + r * ca.y}, b{e.x + r * cb.x, e.y + r * cb.y};
    push_triangle(v, e, a, b, eh, kEffectorTopRgb);
    const Vec2 mid{0.5 * (ca.x + cb.x), 0.5 * (ca.y + cb.y)};
    Rgb side = side_colour(kEffectorSideRgb, mid);
    const float lift = 1.0f / kSideShadeMax;  // the effector's side colour is already dark
    side = {side.r * lift, side.g * lift, side.b * lift};
    push_wall(v, a, b, eh, side);
  }

  // --- draw -----------------------------------------------------------------------------------
  glClearColor(kTableRgb.r, kTableRgb.g, kTableRgb.b, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glVertexPointer(3, GL_FLOAT, sizeof(Vertex), &v[0].x);
  glColorPointer(3, GL_FLOAT, sizeof(Vertex), &v[0].r);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(v.size()));
  glFinish();

  bgr.create(H, W, CV_8UC3);
  const cv::Mat rgba(H, W, CV_8UC4, m.rgba.data());
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
}

}  // namespace clasp::sim::render
