#include "unstuck/arena_families.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>

#include "unstuck/error.hpp"
#include "unstuck/portable_math.hpp"
#include "unstuck/random.hpp"
#include "unstuck/reachability.hpp"

namespace unstuck {

std::string_view arena_family_name(ArenaFamily family) {
  switch (family) {
    case ArenaFamily::paper:
      return "paper";
    case ArenaFamily::box_canyon:
      return "box-canyon";
    case ArenaFamily::maze:
      return "maze";
    case ArenaFamily::clutter:
      return "clutter";
    case ArenaFamily::rooms:
      return "rooms";
    case ArenaFamily::sparse:
      return "sparse";
    case ArenaFamily::regrowth:
      return "regrowth";
    case ArenaFamily::decoys:
      return "decoys";
  }
  return "?";
}

std::string arena_family_choices() {
  std::string names;
  for (ArenaFamily f : kAllArenaFamilies)
    names += (names.empty() ? "" : ", ") + std::string(arena_family_name(f));
  return names;
}

std::optional<ArenaFamily> parse_arena_family(std::string_view name) {
  for (ArenaFamily f : kAllArenaFamilies) {
    if (arena_family_name(f) == name) return f;
  }
  return std::nullopt;
}

namespace {

// ---------------------------------------------------------------------------------------------
// Geometry the generators and the check share.

bool in_rect(const Rect& r, Vec2 p) {
  return p.x >= r.x0 && p.x <= r.x1 && p.y >= r.y0 && p.y <= r.y1;
}

double patch_radius(const Scenario& s, const PatchDef& p) {
  return s.food.radius_per_sqrt_size * std::sqrt(p.size);
}

// Whether segments s and t cross or touch (orientation tests on exact products' signs; a
// touching or collinear overlap counts, which only makes the spacing rules stricter).
bool segments_meet(const Segment& s, const Segment& t) {
  const auto side = [](Vec2 a, Vec2 b, Vec2 p) { return cross(b - a, p - a); };
  const double d1 = side(t.a, t.b, s.a), d2 = side(t.a, t.b, s.b);
  const double d3 = side(s.a, s.b, t.a), d4 = side(s.a, s.b, t.b);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  return (d1 == 0 && distance(t, s.a) == 0) || (d2 == 0 && distance(t, s.b) == 0) ||
         (d3 == 0 && distance(s, t.a) == 0) || (d4 == 0 && distance(s, t.b) == 0);
}

// Least distance between two segments: zero if they meet, else attained at an endpoint.
double segment_distance(const Segment& s, const Segment& t) {
  if (segments_meet(s, t)) return 0.0;
  return std::min({distance(t, s.a), distance(t, s.b), distance(s, t.a), distance(s, t.b)});
}

std::vector<Segment> rect_sides(const Rect& r) {
  return {{{r.x0, r.y0}, {r.x1, r.y0}},
          {{r.x1, r.y0}, {r.x1, r.y1}},
          {{r.x1, r.y1}, {r.x0, r.y1}},
          {{r.x0, r.y1}, {r.x0, r.y0}}};
}

// Least distance from a segment to a (filled) rectangle.
double rect_distance(const Rect& r, const Segment& s) {
  if (in_rect(r, s.a) || in_rect(r, s.b)) return 0.0;
  double d = std::numeric_limits<double>::infinity();
  for (const Segment& side : rect_sides(r)) d = std::min(d, segment_distance(side, s));
  return d;
}

double rect_distance(const Rect& r, Vec2 p) {
  const double dx = std::max({r.x0 - p.x, 0.0, p.x - r.x1});
  const double dy = std::max({r.y0 - p.y, 0.0, p.y - r.y1});
  return std::sqrt(dx * dx + dy * dy);
}

// ---------------------------------------------------------------------------------------------
// The draws: one xoshiro256** stream per (family, seed), used only through these functions, so
// that the arena is the same on every machine and standard library (no std::*_distribution).

class Draws {
 public:
  Draws(ArenaFamily family, std::uint64_t seed)
      : rng_(mix64(mix64(seed) ^ (0x4152454E41ull + static_cast<std::uint64_t>(family)))) {}

  double uniform(double lo, double hi) { return rng_.uniform(lo, hi); }
  /// Uniform in {0, ..., n − 1} (n >= 1): floor(n u) for a 53-bit u in [0, 1), exact for the
  /// small n used here.
  std::size_t below(std::size_t n) {
    const auto k = static_cast<std::size_t>(rng_.uniform01() * static_cast<double>(n));
    return std::min(k, n - 1);
  }
  bool chance(double p) { return rng_.uniform01() < p; }
  /// Fisher–Yates.
  template <class T>
  void shuffle(std::vector<T>& v) {
    for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[below(i)]);
  }
  /// A unit vector at a uniform angle in [lo, hi) [rad] from +x.
  Vec2 direction(double lo, double hi) {
    const SinCos sc = portable_sin_cos(uniform(lo, hi));
    return {sc.cos, sc.sin};
  }

 private:
  Rng rng_;
};

// Coordinates are kept on a 0.1 u grid so that the files read well; every spacing rule is
// checked on the rounded geometry.
double tenth(double v) {
  return std::round(v * 10.0) / 10.0;
}
Vec2 tenth(Vec2 p) {
  return {tenth(p.x), tenth(p.y)};
}
Segment tenth(const Segment& s) {
  return {tenth(s.a), tenth(s.b)};
}
Rect tenth(const Rect& r) {
  return {tenth(r.x0), tenth(r.y0), tenth(r.x1), tenth(r.y1)};
}

// A generator that cannot place what its rules ask for within its tries (see each family).
struct PlacementFailed {
  std::string what;
};

// What every generated arena starts from: the paper's arena size, patch count and sizes.
struct Frame {
  double w, h;  // arena [u]
  double r;     // body radius [u]
  double pr;    // largest patch radius [u]
  double gap;   // the least clearance between solids: 3 body radii, 1.5 body widths
  std::vector<PatchDef> patches;  // the paper's patches (their sizes are kept)
};

Frame frame_of(const Scenario& base) {
  Frame f{base.arena.width,       base.arena.height, base.body.radius, 0.0,
          3.0 * base.body.radius, base.arena.patches};
  for (const PatchDef& p : f.patches) f.pr = std::max(f.pr, patch_radius(base, p));
  return f;
}

// Whether a candidate barrier keeps `gap` from the walls and from every barrier placed.
bool clear_of_solids(const Frame& f, const Segment& s, const std::vector<Segment>& placed,
                     double gap) {
  for (Vec2 p : {s.a, s.b}) {
    if (p.x < gap || p.x > f.w - gap || p.y < gap || p.y > f.h - gap) return false;
  }
  for (const Segment& t : placed) {
    if (segment_distance(s, t) < gap) return false;
  }
  return true;
}

// Draws patch centres (sizes kept from the paper) uniformly in [margin, w − margin] ×
// [margin, h − margin], each at least `apart` from the others and `from_start` from the start
// region, with up to 1,000 tries per patch.
std::vector<PatchDef> draw_patches(const Frame& f, Draws& draws, const Rect& start, double margin,
                                   double apart, double from_start) {
  std::vector<PatchDef> patches;
  for (const PatchDef& paper : f.patches) {
    bool placed = false;
    for (int attempt = 0; attempt < 1000 && !placed; ++attempt) {
      const Vec2 c =
          tenth(Vec2{draws.uniform(margin, f.w - margin), draws.uniform(margin, f.h - margin)});
      if (rect_distance(start, c) < from_start) continue;
      placed = std::all_of(patches.begin(), patches.end(),
                           [&](const PatchDef& q) { return norm(q.center - c) >= apart; });
      if (placed) patches.push_back({c, paper.size});
    }
    if (!placed) throw PlacementFailed{"no room for patch " + std::to_string(patches.size())};
  }
  return patches;
}

// A uniform spanning tree of the cols × rows grid graph by Wilson's algorithm (loop-erased
// random walks; D. B. Wilson, "Generating random spanning trees more quickly than the cover
// time", STOC 1996). Returns, per cell (x + cols·y), whether its edge to the right and its edge
// downwards are in the tree.
struct GridTree {
  int cols = 0, rows = 0;
  std::vector<bool> right, down;
  int degree(int cell) const {
    const int x = cell % cols, y = cell / cols;
    return right[cell] + down[cell] + (x > 0 && right[cell - 1]) + (y > 0 && down[cell - cols]);
  }
};

GridTree spanning_tree(int cols, int rows, Draws& draws) {
  const int n = cols * rows;
  GridTree t{cols, rows, std::vector<bool>(n, false), std::vector<bool>(n, false)};
  std::vector<bool> in_tree(n, false);
  std::vector<int> next(n, -1);
  in_tree[draws.below(n)] = true;
  auto neighbour = [&](int cell) {
    const int x = cell % cols, y = cell / cols;
    int options[4], count = 0;
    if (x > 0) options[count++] = cell - 1;
    if (x + 1 < cols) options[count++] = cell + 1;
    if (y > 0) options[count++] = cell - cols;
    if (y + 1 < rows) options[count++] = cell + cols;
    return options[draws.below(static_cast<std::size_t>(count))];
  };
  for (int start = 0; start < n; ++start) {
    // Walk until the tree is hit, remembering only the last exit of each cell (the loop erasure).
    for (int at = start; !in_tree[at]; at = next[at]) next[at] = neighbour(at);
    for (int at = start; !in_tree[at]; at = next[at]) {
      in_tree[at] = true;
      const int a = std::min(at, next[at]), b = std::max(at, next[at]);
      if (b == a + 1)
        t.right[a] = true;
      else
        t.down[a] = true;
    }
  }
  return t;
}

// Tree distance (edges) from `from` to every cell.
std::vector<int> tree_distances(const GridTree& t, int from) {
  std::vector<int> dist(t.right.size(), -1);
  std::vector<int> queue = {from};
  dist[from] = 0;
  for (std::size_t k = 0; k < queue.size(); ++k) {
    const int c = queue[k], x = c % t.cols, y = c / t.cols;
    const int links[4][2] = {{x + 1 < t.cols && t.right[c], c + 1},
                             {x > 0 && t.right[c - 1], c - 1},
                             {y + 1 < t.rows && t.down[c], c + t.cols},
                             {y > 0 && t.down[c - t.cols], c - t.cols}};
    for (const auto& [open, to] : links) {
      if (open && dist[to] < 0) {
        dist[to] = dist[c] + 1;
        queue.push_back(to);
      }
    }
  }
  return dist;
}

// ---------------------------------------------------------------------------------------------
// box-canyon: three to five U-shaped traps, each with its closed end towards a patch and its
// mouth away from it, mostly on the way from the start region to that patch: chemotaxis heading for
// the patch runs into the U and presses into its closed end, where the pull of the food is normal
// to it (the local minimum of gradient following that potential-field planners know; Koren and
// Borenstein, "Potential field methods and their inherent limitations for mobile robot navigation",
// ICRA 1991).

ArenaDef box_canyon(const Frame& f, Draws& draws) {
  constexpr int kLayouts = 20, kTriesPerCanyon = 400;
  for (int layout = 0; layout < kLayouts; ++layout) {
    ArenaDef a;
    a.width = f.w;
    a.height = f.h;
    // A 22 u square start region 5 u from a random corner's walls.
    const std::size_t corner = draws.below(4);
    const double sx = corner & 1 ? f.w - 27 : 5, sy = corner & 2 ? f.h - 27 : 5;
    a.start_region = {sx, sy, sx + 22, sy + 22};
    const Vec2 s{sx + 11, sy + 11};
    // Patches 10 u from the walls, 18 u apart and 50 u from the start region's centre.
    try {
      a.patches = draw_patches(f, draws, {s.x, s.y, s.x, s.y}, 10.0, 18.0, 50.0);
    } catch (const PlacementFailed&) {
      continue;
    }
    const std::size_t canyons = 3 + draws.below(3);
    std::size_t placed = 0;
    for (std::size_t k = 0; k < canyons; ++k) {
      const Vec2 target = a.patches[k % a.patches.size()].center;
      for (int attempt = 0; attempt < kTriesPerCanyon; ++attempt) {
        // The first half of the tries on the way from the start to the patch, the rest (where
        // that way is crowded) anywhere.
        Vec2 c;
        if (attempt < kTriesPerCanyon / 2) {
          const Vec2 along = target - s;
          const Vec2 u0 = (1.0 / norm(along)) * along;
          c = s + draws.uniform(0.25, 0.8) * along + draws.uniform(-12, 12) * Vec2{-u0.y, u0.x};
        } else {
          c = {draws.uniform(15, f.w - 15), draws.uniform(15, f.h - 15)};
        }
        if (norm(target - c) < 15) continue;
        // The closed end faces the patch, tilted by up to ±0.4 rad.
        const Vec2 to = target - c;
        const Vec2 v = (1.0 / norm(to)) * to;
        const Vec2 tilt = draws.direction(-0.4, 0.4);
        const Vec2 u{v.x * tilt.x - v.y * tilt.y, v.x * tilt.y + v.y * tilt.x};
        const Vec2 n{-u.y, u.x};
        const double width = draws.uniform(12, 20), depth = draws.uniform(10, 20);
        const Vec2 bottom = c + (depth / 2) * u, mouth = c - (depth / 2) * u;
        const Vec2 bl = tenth(bottom + (width / 2) * n), br = tenth(bottom - (width / 2) * n);
        const Vec2 ml = tenth(mouth + (width / 2) * n), mr = tenth(mouth - (width / 2) * n);
        const Segment sides[3] = {{ml, bl}, {bl, br}, {br, mr}};
        bool ok = true;
        for (const Segment& side : sides) {
          ok = ok && clear_of_solids(f, side, a.barriers, f.gap) &&
               rect_distance(a.start_region, side) >= f.gap;
          for (const PatchDef& p : a.patches) ok = ok && distance(side, p.center) >= f.pr + f.gap;
        }
        // No patch inside the U (it would be food, not a trap).
        for (const PatchDef& p : a.patches) {
          const Vec2 d = p.center - c;
          ok = ok && !(std::abs(dot(d, u)) <= depth / 2 + f.pr &&
                       std::abs(dot(d, n)) <= width / 2 + f.pr);
        }
        if (!ok) continue;
        a.barriers.insert(a.barriers.end(), std::begin(sides), std::end(sides));
        ++placed;
        break;
      }
    }
    if (placed >= 3) return a;
  }
  throw PlacementFailed{"fewer than three canyons fit in each of 20 layouts"};
}

// ---------------------------------------------------------------------------------------------
// maze: a 5 × 5 grid of 20 u cells whose walls are the grid edges outside a uniform spanning
// tree (every cell reachable, by exactly one corridor); the food lies in dead ends (leaves of
// the tree other than the start cell), preferring those farthest along the corridors.

ArenaDef maze(const Frame& f, Draws& draws) {
  constexpr int kCells = 5, kTrees = 20;
  const double cw = f.w / kCells, ch = f.h / kCells;
  for (int attempt = 0; attempt < kTrees; ++attempt) {
    const GridTree tree = spanning_tree(kCells, kCells, draws);
    const int start = static_cast<int>(draws.below(kCells * kCells));
    const std::vector<int> dist = tree_distances(tree, start);
    std::vector<int> ends;
    for (int c = 0; c < kCells * kCells; ++c) {
      if (c != start && tree.degree(c) == 1) ends.push_back(c);
    }
    if (ends.size() < f.patches.size()) continue;
    // A random order, then the farthest first (a stable sort keeps the random order of ties).
    draws.shuffle(ends);
    std::stable_sort(ends.begin(), ends.end(), [&](int p, int q) { return dist[p] > dist[q]; });
    ArenaDef a;
    a.width = f.w;
    a.height = f.h;
    const int sx = start % kCells, sy = start / kCells;
    a.start_region = tenth(Rect{sx * cw + 1, sy * ch + 1, (sx + 1) * cw - 1, (sy + 1) * ch - 1});
    for (std::size_t i = 0; i < f.patches.size(); ++i) {
      const int c = ends[i], x = c % kCells, y = c / kCells;
      a.patches.push_back({tenth(Vec2{(x + 0.5) * cw, (y + 0.5) * ch}), f.patches[i].size});
    }
    for (int c = 0; c < kCells * kCells; ++c) {
      const int x = c % kCells, y = c / kCells;
      if (x + 1 < kCells && !tree.right[c])
        a.barriers.push_back(tenth(Segment{{(x + 1) * cw, y * ch}, {(x + 1) * cw, (y + 1) * ch}}));
      if (y + 1 < kCells && !tree.down[c])
        a.barriers.push_back(tenth(Segment{{x * cw, (y + 1) * ch}, {(x + 1) * cw, (y + 1) * ch}}));
    }
    return a;
  }
  throw PlacementFailed{"fewer dead ends than patches in each of 20 trees"};
}

// ---------------------------------------------------------------------------------------------
// clutter: 45 to 85 straight barriers asked for (as many kept as fit), 3 to 10 u long at random
// orientations, every two (and every barrier and wall) at least 2.75 body radii apart, so that
// the free space is one piece and every gap passes the body (and the check finds it open).

ArenaDef clutter(const Frame& f, Draws& draws) {
  constexpr int kLayouts = 20;
  const double kGap = 2.75 * f.r;  // closer than the other families' 3 r, to fit many
  for (int layout = 0; layout < kLayouts; ++layout) {
    ArenaDef a;
    a.width = f.w;
    a.height = f.h;
    const double sx = tenth(draws.uniform(5, f.w - 25)), sy = tenth(draws.uniform(5, f.h - 25));
    a.start_region = {sx, sy, sx + 20, sy + 20};
    try {
      a.patches = draw_patches(f, draws, a.start_region, 8.0, 15.0, 25.0);
    } catch (const PlacementFailed&) {
      continue;
    }
    const std::size_t wanted = 45 + draws.below(41);
    for (std::size_t attempt = 0; attempt < 200 * wanted && a.barriers.size() < wanted; ++attempt) {
      const Vec2 c{draws.uniform(0, f.w), draws.uniform(0, f.h)};
      const double half = draws.uniform(1.5, 5.0);
      const Vec2 d = draws.direction(0, std::numbers::pi);
      const Segment s = tenth(Segment{c - half * d, c + half * d});
      bool ok =
          clear_of_solids(f, s, a.barriers, kGap) && rect_distance(a.start_region, s) >= f.gap;
      for (const PatchDef& p : a.patches) ok = ok && distance(s, p.center) >= f.pr + f.gap;
      if (ok) a.barriers.push_back(s);
    }
    return a;
  }
  throw PlacementFailed{"no room for the patches in each of 20 layouts"};
}

// ---------------------------------------------------------------------------------------------
// rooms: a 3 × 3 to 4 × 4 grid of rooms of jittered sizes; the walls between neighbouring rooms
// have a doorway 2 to 3 body widths wide where a uniform spanning tree of the rooms joins them
// (so every room can be reached) and, a quarter of the time, elsewhere too (so that there are
// loops). The start region fills one room; each patch lies in a room of its own.

ArenaDef rooms(const Frame& f, Draws& draws) {
  const int cols = 3 + static_cast<int>(draws.below(2));
  const int rows = 3 + static_cast<int>(draws.below(2));
  auto lines = [&](int n, double extent) {
    std::vector<double> at(static_cast<std::size_t>(n) + 1);
    at.front() = 0;
    at.back() = extent;
    const double size = extent / n;
    for (int i = 1; i < n; ++i) at[i] = tenth(size * i + draws.uniform(-0.15, 0.15) * size);
    return at;
  };
  const std::vector<double> xs = lines(cols, f.w), ys = lines(rows, f.h);
  GridTree tree = spanning_tree(cols, rows, draws);
  const double jamb = f.r + 1;  // the least wall left between a doorway and a corner [u]
  ArenaDef a;
  a.width = f.w;
  a.height = f.h;
  // A wall from `from` to `to` (axis-aligned), with a doorway or not.
  auto wall = [&](Vec2 from, Vec2 to, bool door) {
    if (!door) {
      a.barriers.push_back({from, to});
      return;
    }
    const double length = norm(to - from);
    const Vec2 u = (1.0 / length) * (to - from);
    const double width = std::min(draws.uniform(4 * f.r, 6 * f.r), length - 2 * jamb);
    const double at = draws.uniform(jamb, length - jamb - width);
    a.barriers.push_back({from, tenth(from + at * u)});
    a.barriers.push_back({tenth(from + (at + width) * u), to});
  };
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      const int c = x + cols * y;
      if (x + 1 < cols)
        wall({xs[x + 1], ys[y]}, {xs[x + 1], ys[y + 1]}, tree.right[c] || draws.chance(0.25));
      if (y + 1 < rows)
        wall({xs[x], ys[y + 1]}, {xs[x + 1], ys[y + 1]}, tree.down[c] || draws.chance(0.25));
    }
  }
  std::vector<int> order(static_cast<std::size_t>(cols * rows));
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  draws.shuffle(order);
  auto room = [&](int c, double inset) {
    const int x = c % cols, y = c / cols;
    return Rect{xs[x] + inset, ys[y] + inset, xs[x + 1] - inset, ys[y + 1] - inset};
  };
  a.start_region = tenth(room(order[0], 1.0));
  const double inset = f.pr + 2 * f.r;
  for (std::size_t i = 0; i < f.patches.size(); ++i) {
    const Rect r = room(order[i + 1], inset);
    a.patches.push_back(
        {tenth(Vec2{draws.uniform(r.x0, r.x1), draws.uniform(r.y0, r.y1)}), f.patches[i].size});
  }
  return a;
}

// ---------------------------------------------------------------------------------------------
// The task families: food that separates "no reward lately" from "stuck or looping".

// Scatters up to `wanted` straight barriers `lo`–`hi` u long at uniform centres and angles,
// each kept when it keeps f.gap from the walls, the barriers kept and the start region, and
// f.gap beyond the rim of every patch (decoys too); 200 tries per barrier asked.
void scatter_barriers(const Frame& f, Draws& draws, ArenaDef& a, std::size_t wanted, double lo,
                      double hi, double patch_radius_max) {
  for (std::size_t attempt = 0; attempt < 200 * wanted && a.barriers.size() < wanted; ++attempt) {
    const Vec2 c{draws.uniform(0, a.width), draws.uniform(0, a.height)};
    const double half = draws.uniform(lo / 2, hi / 2);
    const Vec2 d = draws.direction(0, std::numbers::pi);
    const Segment s = tenth(Segment{c - half * d, c + half * d});
    Frame g = f;
    g.w = a.width;
    g.h = a.height;
    bool ok = clear_of_solids(g, s, a.barriers, f.gap) && rect_distance(a.start_region, s) >= f.gap;
    for (const PatchDef& p : a.patches)
      ok = ok && distance(s, p.center) >= patch_radius_max + f.gap;
    if (ok) a.barriers.push_back(s);
  }
}

// A `side` u square start region at a uniform place `inset` u or more from the walls.
Rect draw_start_region(Draws& draws, double w, double h, double side, double inset) {
  const double sx = tenth(draws.uniform(inset, w - inset - side));
  const double sy = tenth(draws.uniform(inset, h - inset - side));
  return {sx, sy, sx + side, sy + side};
}

// Patch centres uniform in [margin, w − margin] × [margin, h − margin], each `apart` from the
// patches placed and `from_start` from the start region, up to 1,000 tries each.
bool place_patch(Draws& draws, const ArenaDef& a, std::vector<PatchDef>& patches, double size,
                 bool decoy, double margin, double apart, double from_start) {
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const Vec2 c = tenth(Vec2{draws.uniform(margin, a.width - margin),
                              draws.uniform(margin, a.height - margin)});
    if (rect_distance(a.start_region, c) < from_start) continue;
    if (std::all_of(patches.begin(), patches.end(),
                    [&](const PatchDef& q) { return norm(q.center - c) >= apart; })) {
      patches.push_back({c, size, decoy});
      return true;
    }
  }
  return false;
}

// sparse: a 200 × 200 u arena (four times the paper's area), three patches of half the paper's
// size (signal 0.5, radius 2.1 u), every two at least 70 u apart and each 60 u from the start
// region: long approaches up a weak gradient, most longer than the clock's 20 s. Four to eight
// short barriers (8–20 u) so that there is something to be stuck on.
ArenaDef sparse(const Frame& f, Draws& draws) {
  constexpr int kLayouts = 20;
  for (int layout = 0; layout < kLayouts; ++layout) {
    ArenaDef a;
    a.width = 2 * f.w;
    a.height = 2 * f.h;
    a.start_region = draw_start_region(draws, a.width, a.height, 20, 10);
    bool ok = true;
    for (int k = 0; k < 3 && ok; ++k)
      ok = place_patch(draws, a, a.patches, 0.5 * f.patches.front().size, false, 15.0, 70.0, 60.0);
    if (!ok) continue;
    scatter_barriers(f, draws, a, 4 + draws.below(5), 8.0, 20.0, f.pr);
    return a;
  }
  throw PlacementFailed{"no room for three patches 70 u apart in each of 20 layouts"};
}

// regrowth: the paper's four patches, two of them a pair 12–20 u apart within 40 u of the start
// region, the other two at least 45 u from the pair and 18 u from each other; 10–20 short
// barriers (5–15 u). The food grows back (the family sets food.regrow_rate): an agent that
// shuttles between the pair is fed again and again and never looks for the other two.
ArenaDef regrowth(const Frame& f, Draws& draws) {
  constexpr int kLayouts = 20;
  for (int layout = 0; layout < kLayouts; ++layout) {
    ArenaDef a;
    a.width = f.w;
    a.height = f.h;
    a.start_region = draw_start_region(draws, f.w, f.h, 20, 5);
    const double size = f.patches.front().size;
    std::vector<PatchDef> pair;
    bool ok = false;
    for (int attempt = 0; attempt < 1000 && !ok; ++attempt) {
      pair.clear();
      if (!place_patch(draws, a, pair, size, false, 10.0, 0.0, 12.0)) break;
      if (rect_distance(a.start_region, pair[0].center) > 40) continue;
      const Vec2 second = tenth(pair[0].center + draws.uniform(12, 20) * draws.direction(0, 2 * std::numbers::pi));
      if (second.x < 10 || second.x > f.w - 10 || second.y < 10 || second.y > f.h - 10 ||
          rect_distance(a.start_region, second) < 12)
        continue;
      pair.push_back({second, size, false});
      ok = true;
    }
    if (!ok) continue;
    a.patches = pair;
    std::vector<PatchDef> far = pair;
    for (std::size_t k = 2; k < f.patches.size() && ok; ++k) {
      ok = false;
      for (int attempt = 0; attempt < 1000 && !ok; ++attempt) {
        const Vec2 c = tenth(Vec2{draws.uniform(10, f.w - 10), draws.uniform(10, f.h - 10)});
        if (rect_distance(a.start_region, c) < 25) continue;
        if (norm(c - pair[0].center) < 45 || norm(c - pair[1].center) < 45) continue;
        if (std::any_of(a.patches.begin() + 2, a.patches.end(),
                        [&](const PatchDef& q) { return norm(q.center - c) < 18; }))
          continue;
        a.patches.push_back({c, f.patches[k].size, false});
        ok = true;
      }
    }
    if (!ok) continue;
    scatter_barriers(f, draws, a, 10 + draws.below(11), 5.0, 15.0, f.pr);
    return a;
  }
  throw PlacementFailed{"no room for the pair and two far patches in each of 20 layouts"};
}

// decoys: the paper's four patches and three decoys of twice their size (signal 2, radius
// 4.2 u: each smells stronger than any patch) that hold no food, every two of the seven at
// least 15 u apart and each 25 u from the start region; the decoys 20 u or more from it, so
// that some lie on the way. 10–20 short barriers (5–15 u).
ArenaDef decoys(const Frame& f, Draws& draws) {
  constexpr int kLayouts = 20;
  double largest = 0;
  for (const PatchDef& p : f.patches) largest = std::max(largest, p.size);
  const double decoy_size = 2 * largest;  // radius sqrt(2) times the largest patch's
  for (int layout = 0; layout < kLayouts; ++layout) {
    ArenaDef a;
    a.width = f.w;
    a.height = f.h;
    a.start_region = draw_start_region(draws, f.w, f.h, 20, 5);
    bool ok = true;
    for (std::size_t k = 0; k < f.patches.size() && ok; ++k)
      ok = place_patch(draws, a, a.patches, f.patches[k].size, false, 10.0, 15.0, 25.0);
    for (int k = 0; k < 3 && ok; ++k)
      ok = place_patch(draws, a, a.patches, decoy_size, true, 12.0, 15.0, 20.0);
    if (!ok) continue;
    scatter_barriers(f, draws, a, 10 + draws.below(11), 5.0, 15.0, std::numbers::sqrt2 * f.pr);
    return a;
  }
  throw PlacementFailed{"no room for four patches and three decoys in each of 20 layouts"};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The check.

ArenaCheckFill arena_check_fill(const Scenario& s) {
  const double r = s.body.radius;
  // A fifth of the radius, coarsened if need be to at most 4 million cells.
  double cell = r / 5;
  if ((s.arena.width / cell) * (s.arena.height / cell) > 4e6)
    cell = std::sqrt(s.arena.width * s.arena.height / 4e6);
  return {cell, r + std::numbers::sqrt2 * cell};
}

std::vector<std::string> arena_problems(const Scenario& s) {
  std::vector<std::string> problems;
  std::optional<ForagerModel> model;
  try {
    model.emplace(s);
  } catch (const InvalidInput& e) {
    problems.push_back(std::string("it fails the scenario's validation: ") + e.what());
    return problems;
  }
  const ArenaDef& a = s.arena;
  const double r = s.body.radius;
  auto fmt = [](double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", v);
    return std::string(text);
  };

  for (std::size_t i = 0; i < a.barriers.size(); ++i) {
    for (Vec2 p : {a.barriers[i].a, a.barriers[i].b}) {
      if (p.x < 0 || p.x > a.width || p.y < 0 || p.y > a.height) {
        problems.push_back("arena.barriers[" + std::to_string(i) + "] leaves the walled arena (" +
                           fmt(p.x) + ", " + fmt(p.y) + ")");
        break;
      }
    }
  }
  for (std::size_t i = 0; i < a.patches.size(); ++i) {
    const double pr = patch_radius(s, a.patches[i]);
    double nearest = std::numeric_limits<double>::infinity();
    for (const Segment& solid : model->solids())
      nearest = std::min(nearest, distance(solid, a.patches[i].center));
    if (nearest - pr < r)
      problems.push_back("arena.patches[" + std::to_string(i) + "]: its rim is " +
                         fmt(nearest - pr) +
                         " u from a wall or barrier, less than the body radius");
  }

  // Free starts on a 16 x 16 grid of the start region.
  const Rect& sr = a.start_region;
  constexpr int kGrid = 16;
  std::vector<Vec2> free;
  for (int j = 0; j < kGrid; ++j) {
    for (int i = 0; i < kGrid; ++i) {
      const Vec2 p{sr.x0 + (sr.x1 - sr.x0) * (i + 0.5) / kGrid,
                   sr.y0 + (sr.y1 - sr.y0) * (j + 0.5) / kGrid};
      if (model->is_free(p, r)) free.push_back(p);
    }
  }
  if (free.size() * 4 < kGrid * kGrid)
    problems.push_back("arena.start_region: " + std::to_string(free.size()) + " of " +
                       std::to_string(kGrid * kGrid) +
                       " grid points are free starts, fewer than a quarter");

  // Every start should reach every patch. The free grid points nearest the region's corners and
  // its centre (the first in grid order among equals) stand for the starts; a patch they all
  // reach is reached from the whole region too. With no free point, the region itself is filled.
  const ArenaCheckFill fill = arena_check_fill(s);
  std::vector<Disc> targets;
  for (const PatchDef& p : a.patches) targets.push_back({p.center, patch_radius(s, p)});
  const Vec2 anchors[5] = {{sr.x0, sr.y0},
                           {sr.x1, sr.y0},
                           {sr.x0, sr.y1},
                           {sr.x1, sr.y1},
                           {(sr.x0 + sr.x1) / 2, (sr.y0 + sr.y1) / 2}};
  std::vector<Rect> starts;
  for (Vec2 anchor : anchors) {
    if (free.empty()) break;
    Vec2 best = free.front();
    for (Vec2 p : free) {
      if (norm(p - anchor) < norm(best - anchor)) best = p;
    }
    const Rect at{best.x, best.y, best.x, best.y};
    if (std::find(starts.begin(), starts.end(), at) == starts.end()) starts.push_back(at);
  }
  if (starts.empty()) starts.push_back(sr);
  std::vector<std::string> unreached(targets.size());  // per patch: the starts that miss it
  for (const Rect& from : starts) {
    const ReachArena arena{a.width, a.height, a.barriers, from, fill.radius};
    const Reachability out = reachable_targets(arena, targets, fill.cell);
    const std::string label = from == sr ? std::string("the start region")
                                         : "(" + fmt(from.x0) + ", " + fmt(from.y0) + ")";
    if (!out.start_free) {
      problems.push_back(label + ": no room for the body (flood fill)");
      continue;
    }
    for (std::size_t t = 0; t < targets.size(); ++t) {
      if (!out.reachable[t]) unreached[t] += (unreached[t].empty() ? "" : ", ") + label;
    }
  }
  for (std::size_t t = 0; t < targets.size(); ++t) {
    if (!unreached[t].empty())
      problems.push_back("arena.patches[" + std::to_string(t) +
                         "] cannot be reached by the body from " + unreached[t]);
  }
  return problems;
}

Scenario generate_arena(ArenaFamily family, std::uint64_t seed) {
  return generate_arena(family, seed, paper_scenario());
}

Scenario generate_arena(ArenaFamily family, std::uint64_t seed, const Scenario& base) {
  const std::string what =
      "arena family " + std::string(arena_family_name(family)) + ", seed " + std::to_string(seed);
  Scenario s = base;
  if (family != ArenaFamily::paper) {
    const Frame f = frame_of(s);
    Draws draws(family, seed);
    try {
      switch (family) {
        case ArenaFamily::box_canyon:
          s.arena = box_canyon(f, draws);
          break;
        case ArenaFamily::maze:
          s.arena = maze(f, draws);
          break;
        case ArenaFamily::clutter:
          s.arena = clutter(f, draws);
          break;
        case ArenaFamily::rooms:
          s.arena = rooms(f, draws);
          break;
        case ArenaFamily::sparse:
          s.arena = sparse(f, draws);
          break;
        case ArenaFamily::regrowth:
          s.arena = regrowth(f, draws);
          // A patch grows back from nothing in 50 s (in 2.5 s it is there again to be eaten).
          s.food.regrow_rate = kRegrowthFamilyRate;
          break;
        case ArenaFamily::decoys:
          s.arena = decoys(f, draws);
          break;
        case ArenaFamily::paper:
          break;
      }
    } catch (const PlacementFailed& e) {
      throw ArenaCheckFailed(what + ": the generator could not place the arena (" + e.what +
                             "), a bug in the generator");
    }
  }
  const std::vector<std::string> problems = arena_problems(s);
  if (!problems.empty()) {
    std::string text;
    for (const std::string& p : problems) text += (text.empty() ? "" : "; ") + p;
    throw ArenaCheckFailed(what +
                           ": the generated arena fails its own check (a bug in the "
                           "generator): " +
                           text);
  }
  return s;
}

}  // namespace unstuck
