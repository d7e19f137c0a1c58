#include "sim/render/layout.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "common/error.h"

namespace clasp::sim::render {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kMinGap = 0.001;  // metres between placed blocks

std::vector<Vec2> posed(const ConvexPiece& piece, const BlockPose& pose) {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  std::vector<Vec2> out;
  out.reserve(piece.size());
  for (const Vec2& p : piece)
    out.push_back({pose.position.x + c * p.x - s * p.y, pose.position.y + s * p.x + c * p.y});
  return out;
}

// Separating-axis gap of two convex polygons: the largest projected gap over all edge normals
// (a lower bound on their distance when positive, negative when they overlap).
double convex_gap(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double best = -std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < 2; ++pass) {
    const auto& p = pass == 0 ? a : b;
    const auto& q = pass == 0 ? b : a;
    for (size_t k = 0; k < p.size(); ++k) {
      const Vec2 e0 = p[k], e1 = p[(k + 1) % p.size()];
      double nx = e1.y - e0.y, ny = e0.x - e1.x;
      const double len = std::hypot(nx, ny);
      if (len < 1e-12) continue;
      nx /= len;
      ny /= len;
      double pmax = -1e30, qmin = 1e30;
      for (const Vec2& v : p) pmax = std::max(pmax, nx * v.x + ny * v.y);
      for (const Vec2& v : q) qmin = std::min(qmin, nx * v.x + ny * v.y);
      best = std::max(best, qmin - pmax);
    }
  }
  return best;
}

double bounding_radius(Shape s) {
  double r = 0;
  for (const Vec2& p : outline(s)) r = std::max(r, std::hypot(p.x, p.y));
  return r;
}

double distance(Vec2 a, Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

}  // namespace

double footprint_gap(const BoardState& s, int i, int j) {
  CLASP_CHECK(i >= 0 && i < kNumBlocks && j >= 0 && j < kNumBlocks && i != j,
              "footprint_gap: bad block indices ", i, ", ", j);
  double gap = std::numeric_limits<double>::infinity();
  for (const auto& pa : footprint(kBlocks[i].shape))
    for (const auto& pb : footprint(kBlocks[j].shape))
      gap = std::min(gap, convex_gap(posed(pa, s.blocks[i]), posed(pb, s.blocks[j])));
  return gap;
}

BoardState random_layout(Rng& rng, const LayoutOptions& options) {
  const double x0 = kWorkspaceXMin + kWorkspaceBuffer, x1 = kWorkspaceXMax - kWorkspaceBuffer;
  const double y0 = kWorkspaceYMin + kWorkspaceBuffer, y1 = kWorkspaceYMax - kWorkspaceBuffer;
  BoardState s;
  for (int attempt = 0; attempt < 2000; ++attempt) {
    s.effector = {rng.uniform(x0, x1), rng.uniform(y0, y1)};
    s.effector_target = s.effector;
    bool ok = true;
    for (int i = 0; i < kNumBlocks && ok; ++i) {
      // Blocks come in colour pairs (2k, 2k+1) in kBlocks; the second of a pair may be placed
      // touching the first.
      const bool touch = (i % 2 == 1) && rng.bernoulli(options.touching_probability);
      bool placed = false;
      for (int tries = 0; tries < 200 && !placed; ++tries) {
        BlockPose& b = s.blocks[i];
        b.yaw = rng.uniform(0.0, 2 * kPi);
        if (touch) {
          // Walk in from far away along a random direction until just before contact.
          const double dir = rng.uniform(0.0, 2 * kPi);
          const Vec2 c = s.blocks[i - 1].position;
          double lo = 0.0, hi = bounding_radius(kBlocks[i].shape) +
                                bounding_radius(kBlocks[i - 1].shape) + 0.01;
          const double target_gap = rng.uniform(0.0005, 0.002);
          for (int it = 0; it < 40; ++it) {
            const double mid = 0.5 * (lo + hi);
            b.position = {c.x + mid * std::cos(dir), c.y + mid * std::sin(dir)};
            (footprint_gap(s, i, i - 1) > target_gap ? hi : lo) = mid;
          }
          b.position = {c.x + hi * std::cos(dir), c.y + hi * std::sin(dir)};
          if (b.position.x < x0 || b.position.x > x1 || b.position.y < y0 || b.position.y > y1)
            continue;
        } else {
          b.position = {rng.uniform(x0, x1), rng.uniform(y0, y1)};
        }
        placed = distance(b.position, s.effector) >
                 bounding_radius(kBlocks[i].shape) + kEffectorRadius + kMinGap;
        for (int j = 0; j < i && placed; ++j)
          if (!(touch && j == i - 1)) placed = footprint_gap(s, i, j) > kMinGap;
      }
      ok = placed;
    }
    if (!ok) continue;
    for (int i = 0; i < kNumBlocks; ++i) {
      if (!rng.bernoulli(options.off_board_probability)) continue;
      // Off the board: beyond its top edge on the visible table, or far out of view.
      if (rng.bernoulli(0.5))
        s.blocks[i].position = {kBoardXMin - rng.uniform(0.03, 0.05), rng.uniform(-0.2, 0.2)};
      else
        s.blocks[i].position = {5.0 + i, 5.0};
    }
    return s;
  }
  throw Error(ErrorCode::kInternal, "random_layout: no valid layout in 2000 attempts");
}

}  // namespace clasp::sim::render
