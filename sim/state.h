// A plain snapshot of the board (what physics produces, what the renderer draws and what the
// frame encoder tries to recover) and the canonical per-step state vector the models consume.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "sim/board.h"

namespace clasp::sim {

struct BlockPose {
  Vec2 position;     // metres, board frame
  double yaw = 0.0;  // radians
};

struct BoardState {
  std::array<BlockPose, kNumBlocks> blocks{};  // indexed like kBlocks
  Vec2 effector;                               // measured effector centre
  Vec2 effector_target;                        // commanded setpoint (what actions move)
};

/// 64-bit hash of the exact bit patterns of a state: equal hashes mean identical simulations.
uint64_t state_hash(const BoardState& s);

/// The per-step state vector, width kStateDim, shared by the true state and the frame encoder:
/// for each block (kBlocks order) [x, y, cos(k*yaw), sin(k*yaw), visible] with x, y mapped from
/// the workspace to [-1, 1] and k the block's symmetry order; then the effector's [x, y] likewise.
/// A block is visible when its centre lies on the board (blocks pushed off it read 0 everywhere).
inline constexpr int kPerBlockDim = 5;
inline constexpr int kStateDim = kNumBlocks * kPerBlockDim + 2;
void state_vector(const BoardState& s, std::span<float> out);

/// The state vector from poses whose visibility is known otherwise (the frame encoder's
/// estimates): invisible blocks read 0 everywhere, whatever their pose says.
void state_vector(std::span<const BlockPose, kNumBlocks> blocks,
                  std::span<const bool, kNumBlocks> visible, Vec2 effector, std::span<float> out);

/// Maps between board metres and the normalised [-1, 1] coordinates of the state vector.
Vec2 normalise_position(Vec2 p);
Vec2 denormalise_position(Vec2 n);

/// True when a point lies on the visible board.
bool on_board(Vec2 p);

}  // namespace clasp::sim
