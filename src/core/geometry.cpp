#include "unstuck/geometry.hpp"

#include <algorithm>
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

struct Contact {
  double t = std::numeric_limits<double>::infinity();  // fraction of the displacement
  Vec2 normal;                                          // unit, pointing from segment to disc
};

// Earliest fraction t in [0, 1] of displacement d at which a disc of radius r centred at p
// touches segment s while moving towards it. Keeps the earlier of `best` and the new contact.
void sweep_against(const Segment& s, Vec2 p, Vec2 d, double r, Contact& best) {
  // Already touching or (by rounding) slightly inside: block only the inward component.
  const Vec2 q = closest_point(s, p);
  const Vec2 away = p - q;
  const double dist = norm(away);
  if (dist <= r) {
    if (dist == 0.0) return;  // degenerate; the final overlap check handles it
    const Vec2 n = (1.0 / dist) * away;
    if (dot(d, n) < 0.0 && 0.0 < best.t) best = {0.0, n};
    return;
  }
  // The two flat sides of the capsule around s.
  const Vec2 e = s.b - s.a;
  const double len = norm(e);
  if (len > 0.0) {
    const Vec2 u = (1.0 / len) * e;
    const Vec2 n{-u.y, u.x};
    const double h0 = dot(p - s.a, n);
    const double hd = dot(d, n);
    const double side = h0 >= 0.0 ? 1.0 : -1.0;
    if (std::abs(h0) >= r && hd * side < 0.0) {
      const double t = (std::abs(h0) - r) / std::abs(hd);
      if (t <= 1.0 && t < best.t) {
        const double along = dot(p + t * d - s.a, u);
        if (along >= 0.0 && along <= len) best = {t, side * n};
      }
    }
  }
  // The two rounded ends.
  for (const Vec2 c : {s.a, s.b}) {
    const Vec2 m = p - c;
    const double a = dot(d, d);
    const double b = dot(m, d);
    if (a == 0.0 || b >= 0.0) continue;
    const double disc = b * b - a * (dot(m, m) - r * r);
    if (disc < 0.0) continue;
    const double t = (-b - std::sqrt(disc)) / a;
    if (t >= 0.0 && t <= 1.0 && t < best.t) {
      const Vec2 at = m + t * d;
      best = {t, (1.0 / norm(at)) * at};
    }
  }
}

}  // namespace

Vec2 move_disc(Vec2 from, Vec2 displacement, double r, std::span<const Segment> solids,
               int* contacts) {
  // A contact leaves this much clearance, so rounding never carries the disc inside.
  const double skin = 1e-9 * (1.0 + r);
  Vec2 p = from;
  Vec2 rest = displacement;
  int n_contacts = 0;
  for (int iteration = 0; iteration < 4; ++iteration) {
    Contact hit;
    for (const Segment& s : solids) sweep_against(s, p, rest, r, hit);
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
  for (const Segment& s : solids) {
    if (distance(s, p) < r && distance(s, p) < distance(s, from)) return from;
  }
  return p;
}

}  // namespace unstuck
