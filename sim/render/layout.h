// Seeded random board layouts for the renderer and encoder tests, benchmarks and the demo: the
// blocks placed without overlap in the buffered workspace (Language-Table's sampling box), with
// optional touching same-coloured pairs and blocks pushed off the board. Independent of the
// physics simulator, so the encoder is measured on layouts it was never tuned on.
#pragma once

#include "common/rng.h"
#include "sim/state.h"

namespace clasp::sim::render {

struct LayoutOptions {
  /// Probability, per colour, that its two blocks are placed touching (gap ~0.5-2 mm).
  double touching_probability = 0.0;
  /// Probability, per block, that it is moved off the board (onto the table or out of view).
  double off_board_probability = 0.0;
};

/// A random layout: yaws uniform in [0, 2*pi), effector at least a block away from every block.
/// Throws clasp::Error if no layout is found in a few thousand tries (never with these sizes).
BoardState random_layout(Rng& rng, const LayoutOptions& options = {});

/// Smallest separation (metres) between the footprints of blocks i and j along their pieces'
/// edge normals (> 0: apart by at least that much; <= 0: they overlap).
double footprint_gap(const BoardState& s, int i, int j);

}  // namespace clasp::sim::render
