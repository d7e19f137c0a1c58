// One demonstration: what was asked (label, instruction, every phrasing), what was done (actions,
// effector path, true states, encoded per-step features, optional frames) and whether it worked.
// Datasets are files of episodes in a versioned format (see episode_io.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/board.h"
#include "sim/state.h"

namespace clasp::sim {

enum class TaskFamily : uint8_t {
  kBlockToBlock,
  kBlockToAbsoluteLocation,
  kBlockToRelativeLocation,
  kBlockToBlockRelativeLocation,
  kSeparateBlocks,
};
inline constexpr int kNumTaskFamilies = 5;
std::string_view family_name(TaskFamily f);  // "block2block", ...

/// What a behaviour means, independent of wording. Two episodes with equal labels are
/// semantically the same request; retrieval counts a "semantic" hit on label equality.
struct SemanticLabel {
  TaskFamily family = TaskFamily::kBlockToBlock;
  int8_t block = -1;         // pushed block (kBlocks index)
  int8_t target_block = -1;  // anchor block (block2block, block2block-relative); -1 if none
  std::string location;      // absolute location ("top_left") or direction ("up_left", "far"/"near"
                             // encoded as e.g. "left/near"); empty if none
  std::vector<int8_t> avoid_blocks;  // separate-blocks: the blocks to move away from

  /// A label from its fields (block indices into kBlocks; -1 / "" for none).
  static SemanticLabel make(TaskFamily family, int block, int target_block = -1, std::string location = "") {
    SemanticLabel l;
    l.family = family;
    l.block = static_cast<int8_t>(block);
    l.target_block = static_cast<int8_t>(target_block);
    l.location = std::move(location);
    return l;
  }

  /// Canonical text key, e.g. "block2block:red_moon:blue_cube"; equal keys <=> equal labels.
  std::string key() const;
  bool operator==(const SemanticLabel& o) const { return key() == o.key(); }
};

struct Episode {
  uint64_t id = 0;    // unique within a dataset
  uint64_t seed = 0;  // reproduces the episode: same seed, same layout, same trajectory
  SemanticLabel label;
  std::string instruction;             // the sampled phrasing
  std::vector<std::string> phrasings;  // every phrasing of `label` (includes `instruction`)
  bool success = false;

  // Per step t = 0..T-1: the state before the action, the action taken.
  std::vector<BoardState> states;   // T+1 states (the last is after the final action)
  std::vector<Vec2> actions;        // T deltas, metres
  std::vector<float> features;      // (T+1) x feature_dim, row-major: frame-encoder output
  int feature_dim = 0;              // kStateDim when features come from the frame encoder
  std::vector<std::vector<uint8_t>> frames;  // optional encoded frames (PNG), T+1 of them

  int num_steps() const { return static_cast<int>(actions.size()); }
};

}  // namespace clasp::sim
