#include "sim/tasks.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace clasp::sim {
namespace {

constexpr int kTaskTries = 100;  // LT's per-reset target attempts
constexpr double kInvSqrt2 = 0.70710678118654752440;

Vec2 add(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
Vec2 scale(Vec2 a, double s) { return {a.x * s, a.y * s}; }

int random_block(Rng& rng) { return static_cast<int>(rng.below(kNumBlocks)); }

// separate_blocks: blocks within kSeparateJoined of block i (LT "joined").
std::vector<int> joined_neighbours(const BoardState& s, int i) {
  std::vector<int> out;
  for (int j = 0; j < kNumBlocks; ++j)
    if (j != i && distance(s.blocks[i].position, s.blocks[j].position) < kSeparateJoined)
      out.push_back(j);
  return out;
}

Vec2 centroid(const BoardState& s, const std::vector<int>& blocks) {
  Vec2 c{};
  for (int b : blocks) c = add(c, s.blocks[b].position);
  return scale(c, 1.0 / static_cast<double>(blocks.size()));
}

void set_separate_label(SemanticLabel& label, const std::vector<int>& avoid) {
  // The words can name up to 3 blocks; larger sets are "the group" or "the rest of the blocks".
  label.avoid_blocks.clear();
  label.location.clear();
  if (avoid.size() <= 3) {
    for (int b : avoid) label.avoid_blocks.push_back(static_cast<int8_t>(b));
    std::sort(label.avoid_blocks.begin(), label.avoid_blocks.end());
  } else {
    label.location = avoid.size() == kNumBlocks - 1 ? "rest" : "group";
  }
}

}  // namespace

double distance(Vec2 a, Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

bool in_buffered_box(Vec2 p) {
  return p.x >= kWorkspaceXMin + kWorkspaceBuffer && p.x <= kWorkspaceXMax - kWorkspaceBuffer &&
         p.y >= kWorkspaceYMin + kWorkspaceBuffer && p.y <= kWorkspaceYMax - kWorkspaceBuffer;
}

const std::vector<AbsoluteLocation>& absolute_locations() {
  // LT block2absolutelocation: x shifted by -0.025 from the workspace's min / centre / max.
  static const std::vector<AbsoluteLocation> locs{
      {"top", {0.125, 0.0}},        {"top_left", {0.125, -0.3048}},   {"top_right", {0.125, 0.3048}},
      {"center", {0.35, 0.0}},      {"center_left", {0.35, -0.3048}}, {"center_right", {0.35, 0.3048}},
      {"bottom", {0.575, 0.0}},     {"bottom_left", {0.575, -0.3048}},
      {"bottom_right", {0.575, 0.3048}}};
  return locs;
}

const std::vector<std::string_view>& direction_names() {
  static const std::vector<std::string_view> names{"up",      "down",     "left",      "right",
                                                   "up_left", "up_right", "down_left", "down_right"};
  return names;
}

Vec2 direction_vector(std::string_view name) {
  if (name == "up") return {-1, 0};
  if (name == "down") return {1, 0};
  if (name == "left") return {0, -1};
  if (name == "right") return {0, 1};
  if (name == "up_left") return {-kInvSqrt2, -kInvSqrt2};
  if (name == "up_right") return {-kInvSqrt2, kInvSqrt2};
  if (name == "down_left") return {kInvSqrt2, -kInvSqrt2};
  if (name == "down_right") return {kInvSqrt2, kInvSqrt2};
  CLASP_CHECK(false, "unknown direction '", name, "'");
  return {};
}

Vec2 block_relative_offset(std::string_view direction) {
  const Vec2 d = direction_vector(direction);
  if (d.x == 0 || d.y == 0) return scale(d, kBlockRelativeCardinal);
  return {d.x > 0 ? kBlockRelativeDiagonal : -kBlockRelativeDiagonal,
          d.y > 0 ? kBlockRelativeDiagonal : -kBlockRelativeDiagonal};
}

Task Task::from_label(const SemanticLabel& label, const BoardState& start) {
  CLASP_CHECK(label.block >= 0 && label.block < kNumBlocks, "task label has no valid pushed block");
  Task t;
  t.label_ = label;
  t.start_ = start;
  const Vec2 a = start.blocks[label.block].position;
  switch (label.family) {
    case TaskFamily::kBlockToBlock:
    case TaskFamily::kBlockToBlockRelativeLocation:
      CLASP_CHECK(label.target_block >= 0 && label.target_block < kNumBlocks &&
                      label.target_block != label.block,
                  "task label ", label.key(), " needs a distinct target block");
      if (label.family == TaskFamily::kBlockToBlockRelativeLocation)
        (void)block_relative_offset(label.location);  // validates the direction
      break;
    case TaskFamily::kBlockToAbsoluteLocation: {
      bool found = false;
      for (const auto& l : absolute_locations())
        if (l.name == label.location) {
          t.fixed_target_ = l.point;
          found = true;
        }
      CLASP_CHECK(found, "unknown absolute location '", label.location, "'");
      break;
    }
    case TaskFamily::kBlockToRelativeLocation: {
      const auto slash = label.location.find('/');
      CLASP_CHECK(slash != std::string::npos, "relative location '", label.location,
                  "' must be <direction>/<near|far>");
      const std::string dir = label.location.substr(0, slash), mag = label.location.substr(slash + 1);
      CLASP_CHECK(mag == "near" || mag == "far", "relative magnitude must be near or far, got '", mag, "'");
      t.fixed_target_ = add(a, scale(direction_vector(dir), mag == "near" ? kRelativeNear : kRelativeFar));
      break;
    }
    case TaskFamily::kSeparateBlocks:
      t.avoid_ = joined_neighbours(start, label.block);
      CLASP_CHECK(!t.avoid_.empty(), "separate_blocks: block ", kBlocks[label.block].name,
                  " has no joined neighbours");
      set_separate_label(t.label_, t.avoid_);
      break;
  }
  return t;
}

std::optional<Task> Task::sample(TaskFamily family, const BoardState& start, Rng& rng) {
  SemanticLabel label;
  label.family = family;
  for (int attempt = 0; attempt < kTaskTries; ++attempt) {
    switch (family) {
      case TaskFamily::kBlockToBlock: {
        const int a = random_block(rng), b = random_block(rng);
        if (a == b) continue;
        if (distance(start.blocks[a].position, start.blocks[b].position) < kBlockToBlockMinStart) continue;
        label.block = static_cast<int8_t>(a);
        label.target_block = static_cast<int8_t>(b);
        Task t = from_label(label, start);
        if (t.succeeded(start)) continue;
        return t;
      }
      case TaskFamily::kBlockToAbsoluteLocation: {
        label.block = static_cast<int8_t>(random_block(rng));
        label.location = std::string(absolute_locations()[rng.below(absolute_locations().size())].name);
        Task t = from_label(label, start);
        if (t.succeeded(start)) continue;  // LT: reset fails if the goal already holds
        return t;
      }
      case TaskFamily::kBlockToRelativeLocation: {
        label.block = static_cast<int8_t>(random_block(rng));
        const auto dir = direction_names()[rng.below(direction_names().size())];
        label.location = std::string(dir) + (rng.bernoulli(0.5) ? "/near" : "/far");
        Task t = from_label(label, start);
        if (!in_buffered_box(t.fixed_target_)) continue;
        return t;
      }
      case TaskFamily::kBlockToBlockRelativeLocation: {
        const int a = random_block(rng), b = random_block(rng);
        if (a == b) continue;
        label.block = static_cast<int8_t>(a);
        label.target_block = static_cast<int8_t>(b);
        label.location = std::string(direction_names()[rng.below(direction_names().size())]);
        const Vec2 goal = add(start.blocks[b].position, block_relative_offset(label.location));
        if (!in_buffered_box(goal)) continue;
        Task t = from_label(label, start);
        if (t.succeeded(start)) continue;
        return t;
      }
      case TaskFamily::kSeparateBlocks: {
        // LT: the block with the smallest mean distance to its joined neighbours.
        int best = -1;
        double best_mean = 1e9;
        for (int i = 0; i < kNumBlocks; ++i) {
          const auto nb = joined_neighbours(start, i);
          if (nb.empty()) continue;
          double mean = 0;
          for (int j : nb) mean += distance(start.blocks[i].position, start.blocks[j].position);
          mean /= static_cast<double>(nb.size());
          if (mean < best_mean) {
            best_mean = mean;
            best = i;
          }
        }
        if (best < 0) return std::nullopt;
        label.block = static_cast<int8_t>(best);
        Task t = from_label(label, start);
        if (!in_buffered_box(t.live_target(start))) return std::nullopt;
        if (t.succeeded(start)) return std::nullopt;
        return t;
      }
    }
  }
  return std::nullopt;
}

Vec2 Task::live_target(const BoardState& s) const {
  const Vec2 a = s.blocks[label_.block].position;
  switch (label_.family) {
    case TaskFamily::kBlockToBlock: return s.blocks[label_.target_block].position;
    case TaskFamily::kBlockToAbsoluteLocation:
    case TaskFamily::kBlockToRelativeLocation: return fixed_target_;
    case TaskFamily::kBlockToBlockRelativeLocation:
      return add(s.blocks[label_.target_block].position, block_relative_offset(label_.location));
    case TaskFamily::kSeparateBlocks: {
      const Vec2 c = centroid(s, avoid_);
      Vec2 d{a.x - c.x, a.y - c.y};
      const double n = std::hypot(d.x, d.y);
      d = n > 1e-9 ? scale(d, 1.0 / n) : Vec2{1.0, 0.0};
      return add(c, scale(d, kSeparateOffset));
    }
  }
  return fixed_target_;
}

bool Task::succeeded(const BoardState& s) const {
  const Vec2 a = s.blocks[label_.block].position;
  // Beyond LT: a block past the board's edge has left the board (the state vector reads it as
  // gone), so it is at no target, although LT's discs around the edge targets reach past it.
  if (!on_board(a)) return false;
  switch (label_.family) {
    case TaskFamily::kBlockToBlock:
      return distance(a, s.blocks[label_.target_block].position) < kBlockToBlockDistance;
    case TaskFamily::kBlockToAbsoluteLocation:
      return distance(a, fixed_target_) <
             (label_.location == "center" ? kAbsoluteCenterRadius : kAbsoluteRadius);
    case TaskFamily::kBlockToRelativeLocation: return distance(a, fixed_target_) < kRelativeRadius;
    case TaskFamily::kBlockToBlockRelativeLocation: {
      const Vec2 b = s.blocks[label_.target_block].position;
      if (distance(b, start_.blocks[label_.target_block].position) > kDraggedThreshold) return false;
      const Vec2 off = block_relative_offset(label_.location);
      for (int k = 0; k < 10; ++k) {  // 10 points from 0.5x to 1.1x of the offset
        const double f = 0.5 + 0.6 * k / 9.0;
        if (distance(a, add(b, scale(off, f))) < kBlockRelativeRadius) return true;
      }
      return false;
    }
    case TaskFamily::kSeparateBlocks: return distance(a, live_target(s)) < kSeparateRadius;
  }
  return false;
}

bool Task::is_obstacle(int block) const {
  if (block == label_.block) return false;
  if (label_.family == TaskFamily::kBlockToBlock && block == label_.target_block) return false;
  return true;
}

}  // namespace clasp::sim
