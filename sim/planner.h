// Grid A* among disc obstacles, used by the demonstrator for the pushed block's path and for the
// effector's path around blocks. Discs that contain the start or goal are shrunk to just exclude
// them, so a body already touching an obstacle can still leave it.
#pragma once

#include <optional>
#include <vector>

#include "sim/board.h"

namespace clasp::sim {

struct Disc {
  Vec2 centre;
  double radius = 0.0;  // metres
};

struct PlanArea {
  double x_min, x_max, y_min, y_max;  // metres
  double resolution = 0.01;           // grid cell, metres
};

/// A* on an 8-connected grid from `start` to `goal`. Returns waypoints (start excluded, goal last)
/// or nullopt when no path exists. Cost: ~area/resolution^2 cells, ~0.1 ms for the board at 1 cm.
std::optional<std::vector<Vec2>> plan_path(Vec2 start, Vec2 goal, const std::vector<Disc>& obstacles,
                                           const PlanArea& area);

/// True when the segment a-b stays out of every disc (after the start/goal shrinking above).
bool segment_clear(Vec2 a, Vec2 b, const std::vector<Disc>& obstacles);

/// Shrinks each disc so that neither `start` nor `goal` lies inside it (margin 2 mm).
std::vector<Disc> shrink_to_free(const std::vector<Disc>& obstacles, Vec2 start, Vec2 goal);

/// The farthest waypoint of `path` visible from `from` along a clear straight segment (at least
/// the first one).
Vec2 farthest_visible(Vec2 from, const std::vector<Vec2>& path, const std::vector<Disc>& obstacles);

}  // namespace clasp::sim
