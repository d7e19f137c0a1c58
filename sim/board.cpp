#include "sim/board.h"

#include <cmath>
#include <numbers>

namespace clasp::sim {
namespace {

constexpr double kPi = std::numbers::pi;

std::vector<Vec2> regular_polygon(int n, double radius, double phase, Vec2 centre = {}) {
  std::vector<Vec2> v;
  for (int k = 0; k < n; ++k) {
    const double a = phase + 2 * kPi * k / n;
    v.push_back({centre.x + radius * std::cos(a), centre.y + radius * std::sin(a)});
  }
  return v;
}

// Cube: a 39.7 mm square with 2.5 mm chamfered corners (the real one is rounded ~3.5 mm).
std::vector<Vec2> cube_outline() {
  const double h = 0.0397 / 2, c = 0.0025;
  return {{h, -h + c}, {h, h - c}, {h - c, h}, {-h + c, h},
          {-h, h - c}, {-h, -h + c}, {-h + c, -h}, {h - c, -h}};
}

// Pentagon: near-regular, circumradius 23.6 mm, apex on +y.
std::vector<Vec2> pentagon_outline() { return regular_polygon(5, 0.0236, kPi / 2); }

// Star: five tips at 22.5 mm and inner vertices at 11.5 mm about (0, -1 mm), one tip on +y;
// matches the measured tips (0, +20.4), (+-22.2, +5.6), (+-13.3, -20.4) mm within ~1 mm.
constexpr double kStarOuter = 0.0225, kStarInner = 0.0115;
constexpr Vec2 kStarCentre{0.0, -0.001};
std::vector<Vec2> star_outline() {
  std::vector<Vec2> v;
  for (int k = 0; k < 10; ++k) {
    const double r = (k % 2 == 0) ? kStarOuter : kStarInner;
    const double a = kPi / 2 + kPi * k / 5;
    v.push_back({kStarCentre.x + r * std::cos(a), kStarCentre.y + r * std::sin(a)});
  }
  return v;
}

// Moon: a crescent opening towards +y, 52.5 x 25 mm. Convex arc: circle centre (0, 13.39 mm),
// radius 26.29 mm (through the horns (+-26.2, 12) and (0, -12.9)); concave arc: circle centre
// (0, 105.9 mm), radius 97.5 mm (through the horns and (0, 8.4)).
constexpr double kMoonOuterCy = 0.01339, kMoonOuterR = 0.02629;
constexpr double kMoonInnerCy = 0.1059, kMoonInnerR = 0.0975;
constexpr double kMoonHornX = 0.0262;
constexpr int kMoonStrips = 6;
double moon_outer_y(double x) { return kMoonOuterCy - std::sqrt(kMoonOuterR * kMoonOuterR - x * x); }
double moon_inner_y(double x) { return kMoonInnerCy - std::sqrt(kMoonInnerR * kMoonInnerR - x * x); }

std::vector<Vec2> moon_outline() {
  std::vector<Vec2> v;
  const int n = 4 * kMoonStrips;
  for (int i = 0; i <= n; ++i) {  // convex (lower) arc, left to right
    const double x = -kMoonHornX + 2 * kMoonHornX * i / n;
    v.push_back({x, moon_outer_y(x)});
  }
  for (int i = n - 1; i >= 1; --i) {  // concave (upper) arc, right to left
    const double x = -kMoonHornX + 2 * kMoonHornX * i / n;
    v.push_back({x, moon_inner_y(x)});
  }
  return v;
}

std::vector<ConvexPiece> moon_pieces() {
  // Vertical strips between the arcs; each has two points on each arc, so it is convex.
  std::vector<ConvexPiece> pieces;
  for (int s = 0; s < kMoonStrips; ++s) {
    const double x0 = -kMoonHornX + 2 * kMoonHornX * s / kMoonStrips;
    const double x1 = -kMoonHornX + 2 * kMoonHornX * (s + 1) / kMoonStrips;
    const double xm = 0.5 * (x0 + x1);
    // The concave arc is replaced by its chord (sagitta ~0.1 mm) to keep the strip convex.
    ConvexPiece p{{x0, moon_outer_y(x0)}, {xm, moon_outer_y(xm)}, {x1, moon_outer_y(x1)},
                  {x1, moon_inner_y(x1)}, {x0, moon_inner_y(x0)}};
    pieces.push_back(std::move(p));
  }
  return pieces;
}

std::vector<ConvexPiece> star_pieces() {
  // The inner pentagon plus one triangle per tip.
  const auto o = star_outline();
  std::vector<ConvexPiece> pieces;
  ConvexPiece core;
  for (int k = 1; k < 10; k += 2) core.push_back(o[k]);
  pieces.push_back(core);
  for (int k = 0; k < 10; k += 2) pieces.push_back({o[(k + 9) % 10], o[k], o[k + 1]});
  return pieces;
}

}  // namespace

Rgb color_rgb(Color c) {
  switch (c) {
    case Color::kRed: return {1.0f, 0.4f, 0.4f};
    case Color::kBlue: return {0.4f, 0.4f, 1.0f};
    case Color::kGreen: return {0.4f, 1.0f, 0.4f};
    case Color::kYellow: return {1.0f, 1.0f, 0.4f};
  }
  return {1, 1, 1};
}

std::string_view color_name(Color c) {
  switch (c) {
    case Color::kRed: return "red";
    case Color::kBlue: return "blue";
    case Color::kGreen: return "green";
    case Color::kYellow: return "yellow";
  }
  return "?";
}

std::string_view shape_name(Shape s) {
  switch (s) {
    case Shape::kMoon: return "moon";
    case Shape::kCube: return "cube";
    case Shape::kStar: return "star";
    case Shape::kPentagon: return "pentagon";
  }
  return "?";
}

int symmetry_order(Shape s) {
  switch (s) {
    case Shape::kMoon: return 1;
    case Shape::kCube: return 4;
    case Shape::kStar:
    case Shape::kPentagon: return 5;
  }
  return 1;
}

const std::vector<Vec2>& outline(Shape s) {
  static const std::array<std::vector<Vec2>, 4> outlines{moon_outline(), cube_outline(),
                                                         star_outline(), pentagon_outline()};
  return outlines[static_cast<int>(s)];
}

const std::vector<ConvexPiece>& footprint(Shape s) {
  static const std::array<std::vector<ConvexPiece>, 4> pieces{
      moon_pieces(), std::vector<ConvexPiece>{cube_outline()}, star_pieces(),
      std::vector<ConvexPiece>{pentagon_outline()}};
  return pieces[static_cast<int>(s)];
}

}  // namespace clasp::sim
