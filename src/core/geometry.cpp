#include "unstuck/geometry.hpp"

#include <algorithm>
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

// closest_point() and distance() on a prepared segment: the same operations in the same order.
Vec2 closest_point(const Item& s, Vec2 p) {
  if (s.len2 == 0.0) return s.s.a;
  const double t = std::clamp(dot(p - s.s.a, s.e) / s.len2, 0.0, 1.0);
  return s.s.a + t * s.e;
}
double distance(const Item& s, Vec2 p) { return norm(p - closest_point(s, p)); }

struct Contact {
  double t = std::numeric_limits<double>::infinity();  // fraction of the displacement
  Vec2 normal;                                          // unit, pointing from segment to disc
};

// Earliest fraction t in [0, 1] of displacement d at which a disc of radius r centred at p
// touches segment s while moving towards it. Keeps the earlier of `best` and the new contact.
// Whether p is certainly more than r from segment s, because its distance |h0| to the
// segment's line already exceeds r by more than any rounding error (the distance to the
// segment is at least that to its line). Lets the touching test and the final overlap check
// skip a division and a square root without changing their outcome. The rounding errors of h0
// and of the distance are a few ulps of |p| + |a| (below 1e-15 (|p| + |a|)); the margin is
// 1e-12 (1 + r + |p| + |a|), a thousand times more, yet below the skin a contact leaves
// (1e-9 (1 + r)) at arena magnitudes, so a disc resting against a segment skips both.
bool clearly_beyond(const Item& s, Vec2 p, double r) {
  if (!(s.len > 0.0)) return false;
  const double h0 = dot(p - s.s.a, s.n);
  const double margin =
      1e-12 * (1.0 + r + std::abs(p.x) + std::abs(p.y) + std::abs(s.s.a.x) + std::abs(s.s.a.y));
  return std::abs(h0) > r + margin;
}

void sweep_against(const Item& s, Vec2 p, Vec2 d, double r, Contact& best) {
  // Already touching or (by rounding) slightly inside: block only the inward component.
  const bool far = clearly_beyond(s, p, r);
  const Vec2 q = far ? Vec2{} : closest_point(s, p);
  const Vec2 away = p - q;
  const double dist = far ? r : norm(away);
  if (!far && dist <= r) {
    if (dist == 0.0) return;  // degenerate; the final overlap check handles it
    const Vec2 n = (1.0 / dist) * away;
    if (dot(d, n) < 0.0 && 0.0 < best.t) best = {0.0, n};
    return;
  }
  // The two flat sides of the capsule around s.
  const double len = s.len;
  if (len > 0.0) {
    const Vec2 u = s.u;
    const Vec2 n = s.n;
    const double h0 = dot(p - s.s.a, n);
    const double hd = dot(d, n);
    const double side = h0 >= 0.0 ? 1.0 : -1.0;
    if (std::abs(h0) >= r && hd * side < 0.0) {
      const double t = (std::abs(h0) - r) / std::abs(hd);
      if (t <= 1.0 && t < best.t) {
        const double along = dot(p + t * d - s.s.a, u);
        if (along >= 0.0 && along <= len) best = {t, side * n};
      }
    }
  }
  // The two rounded ends.
  const double a = dot(d, d);
  if (a == 0.0) return;
  for (const Vec2 c : {s.s.a, s.s.b}) {
    const Vec2 m = p - c;
    const double b = dot(m, d);
    if (b >= 0.0) continue;
    const double disc = b * b - a * (dot(m, m) - r * r);
    if (disc < 0.0) continue;
    const double t = (-b - std::sqrt(disc)) / a;
    if (t >= 0.0 && t <= 1.0 && t < best.t) {
      const Vec2 at = m + t * d;
      best = {t, (1.0 / norm(at)) * at};
    }
  }
}

// The move, over the segments item(0) .. item(n − 1). With `prune`, a segment whose padded box
// lies outside the box the whole move can reach (from ± (|d.x| + |d.y| + r + slack)) is skipped:
// the path (at most |d| long, plus a few skins) never comes within r of it, so it would add no
// contact and fail no overlap check, and the segments kept are visited in their original order,
// so ties between contacts break as before. NaN coordinates make every comparison false:
// nothing is skipped, as in the unpruned move.
template <class ItemAt>
Vec2 move_impl(Vec2 from, Vec2 displacement, double r, std::size_t n, ItemAt item, bool prune,
               int* contacts) {
  // A contact leaves this much clearance, so rounding never carries the disc inside.
  const double skin = 1e-9 * (1.0 + r);
  // The segments to visit: all of them, or (pruning, when there are few enough to list) those
  // the move can reach.
  constexpr std::size_t kMaxListed = 64;
  std::uint32_t listed[kMaxListed];
  std::size_t n_listed = 0;
  const bool use_list = prune && n <= kMaxListed;
  if (use_list) {
    const double span = std::abs(displacement.x) + std::abs(displacement.y);
    const double reach =
        span + r + 1e-6 * (1.0 + r + span + std::abs(from.x) + std::abs(from.y));
    const double bx0 = from.x - reach, bx1 = from.x + reach;
    const double by0 = from.y - reach, by1 = from.y + reach;
    for (std::size_t i = 0; i < n; ++i) {
      const Item& s = item(i);
      if (!(s.x0 > bx1 || s.x1 < bx0 || s.y0 > by1 || s.y1 < by0))
        listed[n_listed++] = static_cast<std::uint32_t>(i);
    }
  }
  const std::size_t visits = use_list ? n_listed : n;
  const auto visit = [&](std::size_t k) -> const Item& {
    return item(use_list ? listed[k] : k);
  };
  Vec2 p = from;
  Vec2 rest = displacement;
  int n_contacts = 0;
  for (int iteration = 0; iteration < 4; ++iteration) {
    Contact hit;
    for (std::size_t k = 0; k < visits; ++k) sweep_against(visit(k), p, rest, r, hit);
    if (!(hit.t <= 1.0)) {
      p = p + rest;
      rest = {};
      break;
    }
    ++n_contacts;
    p = p + hit.t * rest + skin * hit.normal;
    rest = (1.0 - hit.t) * rest;
    const double inward = dot(rest, hit.normal);
    if (inward < 0.0) rest = rest - inward * hit.normal;  // slide along the surface
    if (dot(rest, rest) == 0.0) break;
  }
  if (contacts != nullptr) *contacts = n_contacts;
  // Last line of defence: a move that would end overlapping a segment is not taken.
  for (std::size_t k = 0; k < visits; ++k) {
    const Item& s = visit(k);
    if (clearly_beyond(s, p, r)) continue;  // then distance(s, p) > r
    const double to_end = distance(s, p);
    if (to_end < r && to_end < distance(s, from)) return from;
  }
  return p;
}

}  // namespace

Vec2 move_disc(Vec2 from, Vec2 displacement, double r, std::span<const Segment> solids,
               int* contacts) {
  Item scratch;
  const auto item = [&](std::size_t i) -> const Item& {
    scratch = prepare(solids[i]);
    return scratch;
  };
  return move_impl(from, displacement, r, solids.size(), item, false, contacts);
}

PreparedSolids::PreparedSolids(std::span<const Segment> segments) {
  items_.reserve(segments.size());
  for (const Segment& s : segments) items_.push_back(prepare(s));
}

Vec2 PreparedSolids::move_disc(Vec2 from, Vec2 displacement, double r, int* contacts) const {
  const Item* items = items_.data();
  const auto item = [items](std::size_t i) -> const Item& { return items[i]; };
  return move_impl(from, displacement, r, items_.size(), item, true, contacts);
}

}  // namespace unstuck
