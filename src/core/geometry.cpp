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
template <int W>
struct LaneVectors;
#include "lanes/ops.inl"
#include "lanes/motion.inl"
#undef UNSTUCK_LANES_ISA

Vec2 move(std::span<const Item> items, bool prune, Vec2 from, Vec2 displacement, double r,
          int* contacts) {
  const Pt<1> p{from.x, from.y}, d{displacement.x, displacement.y};
  // With `prune`, a segment whose padded box lies outside the box the whole move can reach is
  // skipped: the path never comes within r of it, so it would add no contact and fail no
  // overlap check, and the segments kept are visited in their original order.
  std::int64_t listed[kMaxListed];
  const bool use_list = prune && items.size() <= kMaxListed;
  if (use_list) list_segments<1>(items, p, d, r, listed);
  std::int64_t count = 0;
  const Pt<1> to = move_discs_listed<1>(items, use_list ? listed : nullptr, p, d, r, -1, &count);
  if (contacts != nullptr) *contacts = static_cast<int>(count);
  return {to.x, to.y};
}
}  // namespace geometry_scalar

Vec2 move_disc(Vec2 from, Vec2 displacement, double r, std::span<const Segment> solids,
               int* contacts) {
  std::vector<Item> items;
  items.reserve(solids.size());
  for (const Segment& s : solids) items.push_back(prepare(s));
  return geometry_scalar::move(items, false, from, displacement, r, contacts);
}

PreparedSolids::PreparedSolids(std::span<const Segment> segments) {
  items_.reserve(segments.size());
  for (const Segment& s : segments) items_.push_back(prepare(s));
}

Vec2 PreparedSolids::move_disc(Vec2 from, Vec2 displacement, double r, int* contacts) const {
  return geometry_scalar::move(items_, true, from, displacement, r, contacts);
}

}  // namespace unstuck
