// Planar geometry for the arena: vectors, segments, and swept-disc collision.
// Coordinates are screen-like: x to the right, y downward, as the paper's figures are drawn.
#pragma once

#include <cmath>
#include <span>

namespace unstuck {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
  friend constexpr Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
  friend constexpr Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
  friend constexpr Vec2 operator*(double k, Vec2 a) { return {k * a.x, k * a.y}; }
  friend constexpr bool operator==(Vec2, Vec2) = default;
};

constexpr double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
constexpr double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
inline double norm(Vec2 a) { return std::sqrt(dot(a, a)); }

/// A line segment from a to b [length units].
struct Segment {
  Vec2 a;
  Vec2 b;
  friend constexpr bool operator==(const Segment&, const Segment&) = default;
};

/// Closest point of segment s to p.
Vec2 closest_point(const Segment& s, Vec2 p);

/// Euclidean distance from p to segment s.
double distance(const Segment& s, Vec2 p);

/// Moves a disc of radius r from `from` by `displacement` among solid segments, stopping at the
/// first contact and sliding along the contact surface for the rest of the motion (up to a few
/// contacts per call). The disc never ends closer than r to any segment if it started at least
/// r away, whatever the displacement (continuous collision: no tunnelling). Returns the final
/// centre; *contacts receives how many contacts were resolved.
Vec2 move_disc(Vec2 from, Vec2 displacement, double r, std::span<const Segment> solids,
               int* contacts = nullptr);

}  // namespace unstuck
