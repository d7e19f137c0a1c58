#include "sim/state.h"

#include <cmath>
#include <cstring>

#include "common/error.h"

namespace clasp::sim {
namespace {

uint64_t mix(uint64_t h, double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  h ^= bits + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
  return h * 0xFF51AFD7ED558CCDull;
}

constexpr double kCx = 0.5 * (kWorkspaceXMin + kWorkspaceXMax);
constexpr double kCy = 0.5 * (kWorkspaceYMin + kWorkspaceYMax);
constexpr double kHx = 0.5 * (kWorkspaceXMax - kWorkspaceXMin);
constexpr double kHy = 0.5 * (kWorkspaceYMax - kWorkspaceYMin);

}  // namespace

uint64_t state_hash(const BoardState& s) {
  uint64_t h = 0xCBF29CE484222325ull;
  for (const auto& b : s.blocks) {
    h = mix(h, b.position.x);
    h = mix(h, b.position.y);
    h = mix(h, b.yaw);
  }
  h = mix(h, s.effector.x);
  h = mix(h, s.effector.y);
  h = mix(h, s.effector_target.x);
  h = mix(h, s.effector_target.y);
  return h;
}

Vec2 normalise_position(Vec2 p) { return {(p.x - kCx) / kHx, (p.y - kCy) / kHy}; }
Vec2 denormalise_position(Vec2 n) { return {kCx + n.x * kHx, kCy + n.y * kHy}; }

bool on_board(Vec2 p) {
  return p.x >= kBoardXMin && p.x <= kBoardXMax && p.y >= kBoardYMin && p.y <= kBoardYMax;
}

void state_vector(std::span<const BlockPose, kNumBlocks> blocks,
                  std::span<const bool, kNumBlocks> visible, Vec2 effector, std::span<float> out) {
  CLASP_CHECK(out.size() == static_cast<size_t>(kStateDim), "state_vector needs ", kStateDim,
              " floats, got ", out.size());
  for (int i = 0; i < kNumBlocks; ++i) {
    const auto& b = blocks[i];
    float* o = out.data() + i * kPerBlockDim;
    if (!visible[i]) {
      for (int k = 0; k < kPerBlockDim; ++k) o[k] = 0.0f;
      continue;
    }
    const Vec2 n = normalise_position(b.position);
    const double k = symmetry_order(kBlocks[i].shape);
    o[0] = static_cast<float>(n.x);
    o[1] = static_cast<float>(n.y);
    o[2] = static_cast<float>(std::cos(k * b.yaw));
    o[3] = static_cast<float>(std::sin(k * b.yaw));
    o[4] = 1.0f;
  }
  const Vec2 e = normalise_position(effector);
  out[kNumBlocks * kPerBlockDim] = static_cast<float>(e.x);
  out[kNumBlocks * kPerBlockDim + 1] = static_cast<float>(e.y);
}

void state_vector(const BoardState& s, std::span<float> out) {
  std::array<bool, kNumBlocks> visible{};
  for (int i = 0; i < kNumBlocks; ++i) visible[i] = on_board(s.blocks[i].position);
  state_vector(s.blocks, visible, s.effector, out);
}

}  // namespace clasp::sim
