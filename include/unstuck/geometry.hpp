// Planar geometry for the arena: vectors, segments, and swept-disc collision.
// Coordinates are screen-like: x to the right, y downward, as the paper's figures are drawn.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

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

/// Solid segments with what move_disc needs computed once: each segment's direction, length,
/// unit normal and a padded bounding box. Its move_disc gives bit for bit the result of the free
/// move_disc over the same segments in the same order; it is faster because it skips the
/// segments that the move cannot come near (a conservative bounding-box test, with a margin far
/// larger than any rounding error, so a skipped segment is one the full test would have found
/// no contact with and no overlap against).
class PreparedSolids {
 public:
  PreparedSolids() = default;
  explicit PreparedSolids(std::span<const Segment> segments);
  /// With a broad-phase grid for moves whose reach (the disc's radius plus |dx| + |dy| of the
  /// move, plus the box test's margin) is at most `reach`: square cells over the segments'
  /// boxes, each with the set of segments whose padded box comes within `reach` of the cell, so
  /// that such a move from inside the grid tests only its cell's segments (cells()). A longer
  /// move, or one from outside the grid, tests every segment. Either way the same segments meet
  /// the move's box: the grid changes no result.
  PreparedSolids(std::span<const Segment> segments, double reach);

  Vec2 move_disc(Vec2 from, Vec2 displacement, double r, int* contacts = nullptr) const;

  /// A segment and its precomputed quantities (exactly those move_disc would compute).
  struct Item {
    Segment s;
    Vec2 e;              ///< b − a
    double len2 = 0.0;   ///< dot(e, e)
    double len = 0.0;    ///< sqrt(len2)
    Vec2 u;              ///< e / len (zero if len == 0)
    Vec2 n;              ///< (−u.y, u.x)
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  ///< bounding box, padded
  };
  std::span<const Item> items() const { return items_; }

  /// Words of a cell's segment set (bit i % 64 of word i / 64: segment i); 0 without a grid.
  std::size_t cell_words() const { return words_; }
  /// The segment set of the cell holding (x, y), for a move of reach `reach` from there, or
  /// null where the grid does not serve it (no grid, a longer reach, (x, y) outside the grid or
  /// not a number): then every segment is a candidate.
  const std::uint64_t* cell(double x, double y, double reach) const {
    if (!(reach <= reach_)) return nullptr;
    const double fx = (x - x0_) * inverse_cell_, fy = (y - y0_) * inverse_cell_;
    if (!(fx >= 0.0 && fy >= 0.0 && fx < columns_ && fy < rows_)) return nullptr;
    const std::size_t c = static_cast<std::size_t>(fy) * static_cast<std::size_t>(columns_) +
                          static_cast<std::size_t>(fx);
    return cells_.data() + c * words_;
  }

 private:
  std::vector<Item> items_;
  // The grid: cell (i, j) is [x0_ + i / inverse_cell_, x0_ + (i + 1) / inverse_cell_) by the
  // same in y, for i < columns_, j < rows_; cells_ holds words_ words per cell, row by row.
  double x0_ = 0.0, y0_ = 0.0, inverse_cell_ = 0.0, reach_ = -1.0;
  double columns_ = 0.0, rows_ = 0.0;
  std::size_t words_ = 0;
  std::vector<std::uint64_t> cells_;
};

}  // namespace unstuck
