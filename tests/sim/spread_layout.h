// Test helper: a start layout with the blocks spread along y at x = 0.3, 0.085 m apart (none
// joined), the effector out of the way.
#pragma once

#include "sim/board.h"
#include "sim/state.h"

namespace clasp::sim::testing {

inline BoardState spread_layout() {
  BoardState s;
  for (int i = 0; i < kNumBlocks; ++i) s.blocks[i].position = {0.30, -0.2975 + 0.085 * i};
  s.effector = s.effector_target = {0.5, 0.0};
  return s;
}

}  // namespace clasp::sim::testing
