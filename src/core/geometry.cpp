#include "unstuck/geometry.hpp"

#include "unstuck/ctrnn.hpp"
#include "unstuck/portable_math.hpp"
#include "unstuck/random.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <initializer_list>
#include <cstdint>
#include <limits>

namespace unstuck {

Vec2 closest_point(const Segment& s, Vec2 p) {
  const Vec2 e = s.b - s.a;
  const double len2 = dot(e, e);
  if (len2 == 0.0) return s.a;
  const double t = std::clamp(dot(p - s.a, e) / len2, 0.0, 1.0);
  return s.a + t * e;
}

double distance(const Segment& s, Vec2 p) { return norm(p - closest_point(s, p)); }

namespace {

using Item = PreparedSolids::Item;

Item prepare(const Segment& s) {
  Item it;
  it.s = s;
  it.e = s.b - s.a;
  it.len2 = dot(it.e, it.e);
  it.len = norm(it.e);
  if (it.len > 0.0) {
    it.u = (1.0 / it.len) * it.e;
    it.n = Vec2{-it.u.y, it.u.x};
  }
  // Padded bounding box: the pad (with the move's own, see move_impl) dwarfs every rounding
  // error of the contact arithmetic at these magnitudes.
  const double pad = 1e-6 * (1.0 + std::max({std::abs(s.a.x), std::abs(s.a.y), std::abs(s.b.x),
                                              std::abs(s.b.y)}));
  it.x0 = std::min(s.a.x, s.b.x) - pad;
  it.x1 = std::max(s.a.x, s.b.x) + pad;
  it.y0 = std::min(s.a.y, s.b.y) - pad;
  it.y1 = std::max(s.a.y, s.b.y) + pad;
  return it;
}

}  // namespace

// The width-1 instance of the collision every lane width runs (lanes/motion.inl).
namespace geometry_scalar {
#define UNSTUCK_LANES_ISA 0
#include "lanes/isa_begin.inl"
template <int W>
struct LaneVectors;
#include "lanes/ops.inl"
#include "lanes/motion.inl"
#include "lanes/isa_end.inl"

Vec2 move(const PreparedSolids& solids, bool prune, Vec2 from, Vec2 displacement, double r,
          int* contacts) {
  const Pt<1> p{from.x, from.y}, d{displacement.x, displacement.y};
  // With `prune`, a segment whose padded box lies outside the box the whole move can reach is
  // skipped: the path never comes within r of it, so it would add no contact and fail no
  // overlap check, and the segments kept are visited in their original order.
  Listed<1> listed;
  if (prune)
    list_segments<1>(solids, p, d, r, -1, listed);
  else
    listed.all = true;
  std::int64_t count = 0;
  const Pt<1> to = move_discs_listed<1>(solids.items(), listed, p, d, r, -1, &count);
  if (contacts != nullptr) *contacts = static_cast<int>(count);
  return {to.x, to.y};
}
}  // namespace geometry_scalar

Vec2 move_disc(Vec2 from, Vec2 displacement, double r, std::span<const Segment> solids,
               int* contacts) {
  return geometry_scalar::move(PreparedSolids(solids), false, from, displacement, r, contacts);
}

PreparedSolids::PreparedSolids(std::span<const Segment> segments) {
  items_.reserve(segments.size());
  for (const Segment& s : segments) items_.push_back(prepare(s));
}

PreparedSolids::PreparedSolids(std::span<const Segment> segments, double reach)
    : PreparedSolids(segments) {
  // No grid for a reach that is not a positive number, for so many segments that the cells' sets
  // would be large, or for a few: with at most kMinSegments a scan of every box costs less than
  // the lanes' cell lookups (the paper arena's 7: 42 against 80 instructions an agent-step in 4
  // lanes, bench/profile.sh).
  constexpr std::size_t kMinSegments = 8, kMaxSegments = 4096;
  constexpr double kMaxSide = 64;  // cells a side at most
  if (items_.size() <= kMinSegments || !(reach > 0.0) || !std::isfinite(reach) ||
      items_.size() > kMaxSegments)
    return;
  double bx0 = HUGE_VAL, by0 = HUGE_VAL, bx1 = -HUGE_VAL, by1 = -HUGE_VAL;
  for (const Item& it : items_) {
    bx0 = std::min(bx0, it.x0);
    by0 = std::min(by0, it.y0);
    bx1 = std::max(bx1, it.x1);
    by1 = std::max(by1, it.y1);
  }
  // Cells of side `reach` (a move's box then meets its cell and the neighbours' edges only),
  // larger where that would make more than kMaxSide a side.
  const double side = std::max(reach, std::max(bx1 - bx0, by1 - by0) / kMaxSide);
  if (!std::isfinite(side)) return;
  columns_ = std::clamp(std::ceil((bx1 - bx0) / side), 1.0, kMaxSide);
  rows_ = std::clamp(std::ceil((by1 - by0) / side), 1.0, kMaxSide);
  x0_ = bx0;
  y0_ = by0;
  inverse_cell_ = 1.0 / side;
  words_ = (items_.size() + 63) / 64;
  const auto columns = static_cast<std::size_t>(columns_), rows = static_cast<std::size_t>(rows_);
  cells_.assign(columns * rows * words_, 0);
  // A cell's set: the segments whose padded box meets the cell grown by the reach and by a
  // slack far above the rounding of cell()'s index and of these edges.
  const double grow =
      reach + 1e-9 * (1.0 + side + std::max({std::abs(bx0), std::abs(bx1), std::abs(by0),
                                              std::abs(by1)}));
  for (std::size_t j = 0; j < rows; ++j) {
    const double cy0 = y0_ + static_cast<double>(j) * side - grow;
    const double cy1 = y0_ + static_cast<double>(j + 1) * side + grow;
    for (std::size_t i = 0; i < columns; ++i) {
      const double cx0 = x0_ + static_cast<double>(i) * side - grow;
      const double cx1 = x0_ + static_cast<double>(i + 1) * side + grow;
      std::uint64_t* set = cells_.data() + (j * columns + i) * words_;
      for (std::size_t k = 0; k < items_.size(); ++k) {
        const Item& it = items_[k];
        if (!(it.x0 > cx1 || it.x1 < cx0 || it.y0 > cy1 || it.y1 < cy0))
          set[k / 64] |= std::uint64_t{1} << (k % 64);
      }
    }
  }
  reach_ = reach;
}

Vec2 PreparedSolids::move_disc(Vec2 from, Vec2 displacement, double r, int* contacts) const {
  return geometry_scalar::move(*this, true, from, displacement, r, contacts);
}

}  // namespace unstuck
