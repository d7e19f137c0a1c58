// Language-Table's five evaluation task families: how a target is drawn for a layout, the live
// target the demonstrator steers to, and the success predicate (radii from Language-Table's task
// definitions, as the project's notes record them; all in metres from the pushed block's centre).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/rng.h"
#include "sim/episode.h"
#include "sim/state.h"

namespace clasp::sim {

// --- constants (LT rewards/*.py) ---------------------------------------------------------------
inline constexpr double kBlockToBlockDistance = 0.05;   // block2block success
inline constexpr double kBlockToBlockMinStart = 0.06;   // block2block start separation
inline constexpr double kAbsoluteRadius = 0.115;        // block2absolutelocation success
inline constexpr double kAbsoluteCenterRadius = 0.10;   // ... for "center"
inline constexpr double kRelativeRadius = 0.10;         // block2relativelocation success
inline constexpr double kRelativeNear = 0.15, kRelativeFar = 0.25;
inline constexpr double kBlockRelativeCardinal = 0.08;  // block2block_relative offset
inline constexpr double kBlockRelativeDiagonal = 0.04;  // per axis
inline constexpr double kBlockRelativeRadius = 0.04;
inline constexpr double kDraggedThreshold = 0.05;       // anchor may move at most this
inline constexpr double kSeparateJoined = 0.08;
inline constexpr double kSeparateOffset = 0.10;
inline constexpr double kSeparateRadius = 0.025;

/// The 9 absolute locations ("top_left", ...) and their board points.
struct AbsoluteLocation {
  std::string_view name;
  Vec2 point;
};
const std::vector<AbsoluteLocation>& absolute_locations();
/// The 8 directions ("up", "down", "left", "right", "up_left", "up_right", "down_left",
/// "down_right") as unit vectors in the board frame (up = -x, left = -y).
const std::vector<std::string_view>& direction_names();
Vec2 direction_vector(std::string_view name);  // unit length; throws on unknown names
/// block2block_relative offset for a direction: 0.08 m cardinal, (0.04, 0.04) m diagonal.
Vec2 block_relative_offset(std::string_view direction);

/// A sampled task on a concrete start layout.
class Task {
 public:
  /// Draws a task of `family` for the layout `start`, following LT's reset rules; nullopt is LT's
  /// FAILURE (no valid target, goal already satisfied), upon which the caller resamples the layout.
  static std::optional<Task> sample(TaskFamily family, const BoardState& start, Rng& rng);
  /// Builds a task from an explicit label (for tests and replays); throws on inconsistent labels.
  static Task from_label(const SemanticLabel& label, const BoardState& start);

  /// LT's success predicate on the current state.
  bool succeeded(const BoardState& s) const;
  /// Where the pushed block should go now (anchors and separate-blocks centroids move).
  Vec2 live_target(const BoardState& s) const;
  /// Blocks the demonstrator may touch on the way (the block2block anchor); all others are obstacles.
  bool is_obstacle(int block) const;

  const SemanticLabel& label() const { return label_; }
  int block() const { return label_.block; }
  const BoardState& start() const { return start_; }
  /// separate_blocks: the avoid set (the label only names it when it has <= 3 blocks).
  const std::vector<int>& avoid() const { return avoid_; }

 private:
  SemanticLabel label_;
  BoardState start_;
  Vec2 fixed_target_{};     // absolute / relative targets
  std::vector<int> avoid_;  // separate_blocks
};

/// Euclidean distance, metres.
double distance(Vec2 a, Vec2 b);
/// True when `p` lies in the workspace shrunk by kWorkspaceBuffer.
bool in_buffered_box(Vec2 p);

}  // namespace clasp::sim
