#include "sim/planner.h"

#include <algorithm>
#include <cmath>
#include <queue>

#include "common/error.h"

namespace clasp::sim {
namespace {

constexpr double kShrinkMargin = 0.002;

double seg_point_distance(Vec2 a, Vec2 b, Vec2 p) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(a.x + t * dx - p.x, a.y + t * dy - p.y);
}

}  // namespace

std::vector<Disc> shrink_to_free(const std::vector<Disc>& obstacles, Vec2 start, Vec2 goal) {
  std::vector<Disc> out = obstacles;
  for (auto& d : out) {
    const double ds = std::hypot(start.x - d.centre.x, start.y - d.centre.y);
    const double dg = std::hypot(goal.x - d.centre.x, goal.y - d.centre.y);
    d.radius = std::max(0.0, std::min({d.radius, ds - kShrinkMargin, dg - kShrinkMargin}));
  }
  return out;
}

bool segment_clear(Vec2 a, Vec2 b, const std::vector<Disc>& obstacles) {
  for (const auto& d : obstacles)
    if (d.radius > 0 && seg_point_distance(a, b, d.centre) < d.radius) return false;
  return true;
}

Vec2 farthest_visible(Vec2 from, const std::vector<Vec2>& path, const std::vector<Disc>& obstacles) {
  CLASP_ASSERT(!path.empty());
  for (size_t i = path.size(); i-- > 1;)
    if (segment_clear(from, path[i], obstacles)) return path[i];
  return path.front();
}

std::optional<std::vector<Vec2>> plan_path(Vec2 start, Vec2 goal, const std::vector<Disc>& obstacles_in,
                                           const PlanArea& area) {
  CLASP_CHECK(area.resolution > 0 && area.x_max > area.x_min && area.y_max > area.y_min,
              "plan_path: bad area");
  const std::vector<Disc> obstacles = shrink_to_free(obstacles_in, start, goal);
  const int nx = static_cast<int>(std::ceil((area.x_max - area.x_min) / area.resolution)) + 1;
  const int ny = static_cast<int>(std::ceil((area.y_max - area.y_min) / area.resolution)) + 1;
  CLASP_CHECK(static_cast<int64_t>(nx) * ny <= 4'000'000, "plan_path: grid too large");
  auto cell_of = [&](Vec2 p) {
    const int ix = std::clamp(static_cast<int>(std::lround((p.x - area.x_min) / area.resolution)), 0, nx - 1);
    const int iy = std::clamp(static_cast<int>(std::lround((p.y - area.y_min) / area.resolution)), 0, ny - 1);
    return iy * nx + ix;
  };
  auto point_of = [&](int c) {
    return Vec2{area.x_min + (c % nx) * area.resolution, area.y_min + (c / nx) * area.resolution};
  };
  const int n = nx * ny;
  std::vector<uint8_t> blocked(n, 0);
  for (const auto& d : obstacles) {
    if (d.radius <= 0) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor((d.centre.x - d.radius - area.x_min) / area.resolution)));
    const int x1 = std::min(nx - 1, static_cast<int>(std::ceil((d.centre.x + d.radius - area.x_min) / area.resolution)));
    const int y0 = std::max(0, static_cast<int>(std::floor((d.centre.y - d.radius - area.y_min) / area.resolution)));
    const int y1 = std::min(ny - 1, static_cast<int>(std::ceil((d.centre.y + d.radius - area.y_min) / area.resolution)));
    for (int iy = y0; iy <= y1; ++iy)
      for (int ix = x0; ix <= x1; ++ix) {
        const Vec2 p = point_of(iy * nx + ix);
        if (std::hypot(p.x - d.centre.x, p.y - d.centre.y) < d.radius) blocked[iy * nx + ix] = 1;
      }
  }
  const int s = cell_of(start), g = cell_of(goal);
  blocked[s] = 0;
  blocked[g] = 0;
  std::vector<double> cost(n, INFINITY);
  std::vector<int> parent(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const int gx = g % nx, gy = g / nx;
  auto h = [&](int c) {  // octile distance, in cells
    const int dx = std::abs(c % nx - gx), dy = std::abs(c / nx - gy);
    return std::max(dx, dy) + (std::sqrt(2.0) - 1.0) * std::min(dx, dy);
  };
  cost[s] = 0;
  open.push({h(s), s});
  while (!open.empty()) {
    const auto [f, c] = open.top();
    open.pop();
    if (c == g) break;
    if (f > cost[c] + h(c) + 1e-9) continue;  // stale entry
    const int cx = c % nx, cy = c / nx;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (!dx && !dy) continue;
        const int x = cx + dx, y = cy + dy;
        if (x < 0 || y < 0 || x >= nx || y >= ny) continue;
        const int m = y * nx + x;
        if (blocked[m]) continue;
        const double nc = cost[c] + ((dx && dy) ? std::sqrt(2.0) : 1.0);
        if (nc < cost[m]) {
          cost[m] = nc;
          parent[m] = c;
          open.push({nc + h(m), m});
        }
      }
  }
  if (!std::isfinite(cost[g])) return std::nullopt;
  std::vector<Vec2> path;
  for (int c = g; c != s; c = parent[c]) path.push_back(point_of(c));
  std::reverse(path.begin(), path.end());
  if (path.empty()) path.push_back(goal);
  path.back() = goal;
  return path;
}

}  // namespace clasp::sim
