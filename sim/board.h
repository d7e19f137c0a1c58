// The Language-Table board, in its own metres and frame: x points away from the robot (image top
// is -x, "up"/"top" in instructions), y runs across (-y is "left"). Facts and sources are in
// docs/simulator.md. Everything that needs the board's geometry (physics, renderer, frame
// encoder, tasks, oracle) reads it from here.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

namespace clasp::sim {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

// --- workspace ---------------------------------------------------------------------------------
inline constexpr double kWorkspaceXMin = 0.15;
inline constexpr double kWorkspaceXMax = 0.60;
inline constexpr double kWorkspaceYMin = -0.3048;
inline constexpr double kWorkspaceYMax = 0.3048;
/// Blocks, the effector start and relative targets are sampled inside the workspace shrunk by this.
inline constexpr double kWorkspaceBuffer = 0.08;
/// The visible board: 0.4572 x 0.6096 m centred at x = 0.35.
inline constexpr double kBoardXMin = 0.35 - 0.4572 / 2;
inline constexpr double kBoardXMax = 0.35 + 0.4572 / 2;
inline constexpr double kBoardYMin = -0.3048;
inline constexpr double kBoardYMax = 0.3048;

// --- effector and control ----------------------------------------------------------------------
inline constexpr double kEffectorRadius = 0.0127;  // 1-inch cylinder seen from above
inline constexpr double kMaxActionPerAxis = 0.1;   // |dx|, |dy| <= 0.1 m per step
inline constexpr double kControlHz = 10.0;
/// The oracle never moves more than this per step; encoders normalise actions by it.
inline constexpr double kOracleMaxStep = 0.035;

// --- blocks ------------------------------------------------------------------------------------
enum class Color : uint8_t { kRed, kBlue, kGreen, kYellow };
enum class Shape : uint8_t { kMoon, kCube, kStar, kPentagon };

inline constexpr int kNumBlocks = 8;
inline constexpr double kBlockMass = 0.01;       // kg
inline constexpr double kBlockFriction = 0.5;    // block-table and block-block
inline constexpr double kBlockHeight = 0.0381;   // for the renderer's side faces

struct BlockSpec {
  Color color;
  Shape shape;
  std::string_view name;  // "red moon": the words instructions use
  std::string_view id;    // "red_moon": for labels and files
};

/// Language-Table's BLOCK_8 set, in its canonical order; block index i always means kBlocks[i].
inline constexpr std::array<BlockSpec, kNumBlocks> kBlocks{{
    {Color::kRed, Shape::kMoon, "red moon", "red_moon"},
    {Color::kRed, Shape::kPentagon, "red pentagon", "red_pentagon"},
    {Color::kBlue, Shape::kMoon, "blue moon", "blue_moon"},
    {Color::kBlue, Shape::kCube, "blue cube", "blue_cube"},
    {Color::kGreen, Shape::kCube, "green cube", "green_cube"},
    {Color::kGreen, Shape::kStar, "green star", "green_star"},
    {Color::kYellow, Shape::kStar, "yellow star", "yellow_star"},
    {Color::kYellow, Shape::kPentagon, "yellow pentagon", "yellow_pentagon"},
}};

/// Language-Table's RGB for each colour, in [0, 1].
struct Rgb {
  float r, g, b;
};
Rgb color_rgb(Color c);
std::string_view color_name(Color c);
std::string_view shape_name(Shape s);

/// Rotational symmetry order of a footprint (cube 4, pentagon and star 5, moon 1): yaw is only
/// defined modulo 2*pi/order, so features encode cos/sin(order * yaw).
int symmetry_order(Shape s);

/// A footprint as convex polygons (each <= 8 vertices, counter-clockwise) in the block's local
/// frame at yaw 0, metres. Box2D needs convex pieces; the renderer fills the same pieces.
using ConvexPiece = std::vector<Vec2>;
const std::vector<ConvexPiece>& footprint(Shape s);
/// The footprint's outline as one (possibly concave) counter-clockwise polygon.
const std::vector<Vec2>& outline(Shape s);

}  // namespace clasp::sim
