#include "sim/episode.h"

#include <algorithm>

namespace clasp::sim {

std::string_view family_name(TaskFamily f) {
  switch (f) {
    case TaskFamily::kBlockToBlock: return "block2block";
    case TaskFamily::kBlockToAbsoluteLocation: return "block2absolutelocation";
    case TaskFamily::kBlockToRelativeLocation: return "block2relativelocation";
    case TaskFamily::kBlockToBlockRelativeLocation: return "block2block_relative_location";
    case TaskFamily::kSeparateBlocks: return "separate_blocks";
  }
  return "unknown";
}

std::string SemanticLabel::key() const {
  std::string k(family_name(family));
  auto block_id = [](int b) {
    return (b >= 0 && b < kNumBlocks) ? std::string(kBlocks[b].id) : std::string("none");
  };
  k += ':';
  k += block_id(block);
  if (target_block >= 0) {
    k += ':';
    k += block_id(target_block);
  }
  if (!location.empty()) {
    k += ':';
    k += location;
  }
  if (!avoid_blocks.empty()) {
    std::vector<int8_t> sorted = avoid_blocks;
    std::sort(sorted.begin(), sorted.end());
    k += ":from";
    for (int8_t b : sorted) {
      k += ':';
      k += block_id(b);
    }
  }
  return k;
}

}  // namespace clasp::sim
