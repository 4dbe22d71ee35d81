// Arena families: for every family and 200 seeds, the generated arena keeps the paper's agent and
// food, has its walls closed, no patch on a barrier, a start region with free space and every
// patch reachable (checked here with the flood fill at the body's own radius, apart from the
// generator's stricter check); the same seed gives the same file, byte for byte, and other seeds
// other files; each family has the shape it promises; the check finds what it should; and
// experiments on generated arenas give the same results at 1, 4 and 8 lanes.
#include "unstuck/arena_families.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "scenario_toml.hpp"
#include "unstuck/error.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/reachability.hpp"

namespace unstuck {

// Test names and messages show a family by its name.
void PrintTo(ArenaFamily f, std::ostream* os) {
  *os << arena_family_name(f);
}

namespace {

constexpr int kSeeds = 200;

double patch_radius(const Scenario& s, const PatchDef& p) {
  return s.food.radius_per_sqrt_size * std::sqrt(p.size);
}

bool in_start(const Scenario& s, Vec2 p) {
  const Rect& r = s.arena.start_region;
  return p.x >= r.x0 && p.x <= r.x1 && p.y >= r.y0 && p.y <= r.y1;
}

// Least distance between two segments (zero where they cross), by the test's own arithmetic.
double segment_gap(const Segment& s, const Segment& t) {
  auto side = [](Vec2 a, Vec2 b, Vec2 p) { return cross(b - a, p - a); };
  const double d1 = side(t.a, t.b, s.a), d2 = side(t.a, t.b, s.b);
  const double d3 = side(s.a, s.b, t.a), d4 = side(s.a, s.b, t.b);
  if (d1 * d2 <= 0 && d3 * d4 <= 0) return 0.0;
  return std::min({distance(t, s.a), distance(t, s.b), distance(s, t.a), distance(s, t.b)});
}

std::string label(ArenaFamily f, std::uint64_t seed) {
  return std::string(arena_family_name(f)) + " seed " + std::to_string(seed);
}

// The segments (walls and barriers) the collision code sees: the lane step takes them in
// rounds up to the lane count, as listed segments up to 64, and all of them past that.
std::size_t solids(const Scenario& s) {
  return s.arena.barriers.size() + 4;
}

// The food of a family: the trap families keep the paper's arena size, patches and food rules
// (only the arena differs); the task families change them as docs/arenas.md says.
void expect_family_food(ArenaFamily family, const Scenario& s) {
  const Scenario paper = paper_scenario();
  Scenario rest = s;
  rest.arena = paper.arena;
  rest.food.regrow_rate = paper.food.regrow_rate;
  EXPECT_EQ(rest, paper) << "only the arena (and the regrowth family's regrow rate) differs";
  EXPECT_EQ(s.food.regrow_rate, family == ArenaFamily::regrowth ? kRegrowthFamilyRate : 0.0);
  const ArenaDef& a = s.arena;
  const double side = family == ArenaFamily::sparse ? 200.0 : 100.0;
  EXPECT_EQ(a.width, side);
  EXPECT_EQ(a.height, side);
  std::vector<PatchDef> food, decoys;
  for (const PatchDef& p : a.patches) (p.decoy ? decoys : food).push_back(p);
  EXPECT_EQ(decoys.size(), family == ArenaFamily::decoys ? 3u : 0u);
  for (const PatchDef& d : decoys) EXPECT_EQ(d.size, 2.0);
  ASSERT_EQ(food.size(), family == ArenaFamily::sparse ? 3u : paper.arena.patches.size());
  for (std::size_t i = 0; i < food.size(); ++i)
    EXPECT_EQ(food[i].size, family == ArenaFamily::sparse ? 0.5 : paper.arena.patches[i].size);
}

// sparse: every two patches at least 70 u apart, each 60 u from the start region.
void expect_sparse(const Scenario& s) {
  const auto& p = s.arena.patches;
  const Rect& sr = s.arena.start_region;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) EXPECT_GE(norm(p[i].center - p[j].center), 70.0);
    const double dx = std::max({sr.x0 - p[i].center.x, 0.0, p[i].center.x - sr.x1});
    const double dy = std::max({sr.y0 - p[i].center.y, 0.0, p[i].center.y - sr.y1});
    EXPECT_GE(std::hypot(dx, dy), 60.0 - 1e-9);
  }
  EXPECT_GE(s.arena.barriers.size(), 1u);
  EXPECT_LE(s.arena.barriers.size(), 8u);
}

// regrowth: a pair 12-20 u apart, the other two 45 u from both of the pair.
void expect_regrowth(const Scenario& s) {
  const auto& p = s.arena.patches;
  ASSERT_EQ(p.size(), 4u);
  const double pair = norm(p[0].center - p[1].center);
  EXPECT_GE(pair, 12.0 - 0.15);
  EXPECT_LE(pair, 20.0 + 0.15);
  for (std::size_t k = 2; k < 4; ++k) {
    EXPECT_GE(norm(p[k].center - p[0].center), 45.0);
    EXPECT_GE(norm(p[k].center - p[1].center), 45.0);
  }
  EXPECT_GE(norm(p[2].center - p[3].center), 18.0);
}

// decoys: seven scented patches every two 15 u apart.
void expect_decoys(const Scenario& s) {
  const auto& p = s.arena.patches;
  ASSERT_EQ(p.size(), 7u);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(p[i].decoy, i >= 4);
    for (std::size_t j = 0; j < i; ++j) EXPECT_GE(norm(p[i].center - p[j].center), 15.0);
  }
}

// What every arena of every family must be.
void expect_fit_for_trials(const Scenario& s, ArenaFamily family = ArenaFamily::paper) {
  expect_family_food(family, s);
  const ArenaDef& a = s.arena;

  const double r = s.body.radius;
  ASSERT_NO_THROW(ForagerModel{s});
  const ForagerModel model(s);
  // Walls closed: the four walls are the model's first solids and every barrier lies within.
  ASSERT_GE(model.solids().size(), 4u);
  EXPECT_EQ(model.solids()[0], (Segment{{0, 0}, {a.width, 0}}));
  EXPECT_EQ(model.solids()[2], (Segment{{a.width, a.height}, {0, a.height}}));
  for (const Segment& b : a.barriers) {
    for (Vec2 p : {b.a, b.b})
      EXPECT_TRUE(p.x >= 0 && p.x <= a.width && p.y >= 0 && p.y <= a.height) << p.x << ", " << p.y;
  }
  // No patch on a barrier: each rim a body radius clear of every solid.
  for (const PatchDef& p : a.patches) {
    for (const Segment& solid : model.solids())
      EXPECT_GE(distance(solid, p.center), patch_radius(s, p) + r);
  }
  // Every patch reachable by the body from the start region: the fill at the body's own radius
  // and the default cell (the generator's check fills at a larger radius, from single starts).
  const Reachability reach = patch_reachability(s);
  EXPECT_TRUE(reach.start_free);
  for (std::size_t i = 0; i < reach.reachable.size(); ++i)
    EXPECT_TRUE(reach.reachable[i]) << "patch " << i;
  // Free starts: trials start inside the start region, clear of every solid and patch.
  for (std::uint64_t k = 0; k < 8; ++k) {
    const ForagerState st = model.make_state(mix64(k));
    EXPECT_TRUE(in_start(s, st.position));
    EXPECT_TRUE(model.is_free(st.position, r));
  }
  // Coordinates on a tenth of a unit, so that the files read well.
  auto on_grid = [](double v) { return std::abs(v * 10 - std::round(v * 10)) < 1e-9; };
  for (const Segment& b : a.barriers)
    EXPECT_TRUE(on_grid(b.a.x) && on_grid(b.a.y) && on_grid(b.b.x) && on_grid(b.b.y));
  for (const PatchDef& p : a.patches) EXPECT_TRUE(on_grid(p.center.x) && on_grid(p.center.y));
}

// box-canyon: Us whose closed end faces a patch.
void expect_box_canyons(const Scenario& s) {
  const auto& b = s.arena.barriers;
  ASSERT_EQ(b.size() % 3, 0u);
  EXPECT_GE(b.size(), 9u) << "at least three canyons";
  EXPECT_LE(b.size(), 15u);
  for (std::size_t k = 0; k < b.size() / 3; ++k) {
    const Segment &arm1 = b[3 * k], &bottom = b[3 * k + 1], &arm2 = b[3 * k + 2];
    // Three sides joined at the bottom's corners, the arms about parallel.
    EXPECT_EQ(arm1.b, bottom.a);
    EXPECT_EQ(bottom.b, arm2.a);
    const Vec2 d1 = arm1.b - arm1.a, d2 = arm2.a - arm2.b;
    EXPECT_GT(dot(d1, d2) / (norm(d1) * norm(d2)), 0.999);
    // Inside 12 to 20 u wide (three to five body widths), 10 to 20 u deep.
    EXPECT_GE(norm(bottom.b - bottom.a), 11.8);
    EXPECT_LE(norm(bottom.b - bottom.a), 20.2);
    EXPECT_GE(norm(d1), 9.8);
    EXPECT_LE(norm(d1), 20.2);
    // The closed end faces canyon k's patch (k mod 4), within the 0.4 rad tilt.
    const Vec2 mouth = 0.5 * (arm1.a + arm2.b), closed = 0.5 * (bottom.a + bottom.b);
    const Vec2 centre = 0.5 * (mouth + closed);
    const Vec2 axis = closed - mouth;
    const Vec2 to_patch = s.arena.patches[k % s.arena.patches.size()].center - centre;
    const double cosine = dot(axis, to_patch) / (norm(axis) * norm(to_patch));
    EXPECT_GE(cosine, std::cos(0.4) - 0.01) << "canyon " << k;
    // No patch inside a canyon.
    for (const PatchDef& p : s.arena.patches) {
      const Vec2 u = (1.0 / norm(axis)) * axis, n{-u.y, u.x};
      const Vec2 d = p.center - centre;
      EXPECT_FALSE(std::abs(dot(d, u)) < norm(axis) / 2 &&
                   std::abs(dot(d, n)) < norm(bottom.b - bottom.a) / 2);
    }
  }
}

// maze: walls on the grid edges off a spanning tree, food in dead ends.
void expect_maze(const Scenario& s) {
  // A 5 x 5 grid of 20 u cells: 40 inner edges, 24 of them in a spanning tree, 16 walls.
  ASSERT_EQ(s.arena.barriers.size(), 16u);
  // walls[cell][side]: 0 left, 1 right, 2 top, 3 bottom.
  bool walls[25][4] = {};
  for (int c = 0; c < 25; ++c) {
    walls[c][0] = c % 5 == 0;
    walls[c][1] = c % 5 == 4;
    walls[c][2] = c / 5 == 0;
    walls[c][3] = c / 5 == 4;
  }
  for (const Segment& b : s.arena.barriers) {
    const bool vertical = b.a.x == b.b.x;
    ASSERT_TRUE(vertical || b.a.y == b.b.y);
    EXPECT_DOUBLE_EQ(norm(b.b - b.a), 20.0);
    for (double v : {b.a.x, b.a.y, b.b.x, b.b.y}) EXPECT_EQ(std::fmod(v, 20.0), 0.0);
    const int x = static_cast<int>(std::min(b.a.x, b.b.x) / 20);
    const int y = static_cast<int>(std::min(b.a.y, b.b.y) / 20);
    if (vertical) {
      ASSERT_TRUE(x >= 1 && x <= 4);
      walls[x - 1 + 5 * y][1] = walls[x + 5 * y][0] = true;
    } else {
      ASSERT_TRUE(y >= 1 && y <= 4);
      walls[x + 5 * (y - 1)][3] = walls[x + 5 * y][2] = true;
    }
  }
  // 16 walls on distinct edges leave 24 open edges joining 25 cells: a tree exactly when every
  // cell is connected (flood over the open edges).
  std::vector<int> seen(25, 0), stack = {0};
  seen[0] = 1;
  while (!stack.empty()) {
    const int c = stack.back();
    stack.pop_back();
    const int next[4] = {c - 1, c + 1, c - 5, c + 5};
    for (int side = 0; side < 4; ++side) {
      if (!walls[c][side] && !seen[next[side]]) {
        seen[next[side]] = 1;
        stack.push_back(next[side]);
      }
    }
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), 25);
  // Each patch at the centre of a dead end (three walls), none in the start cell, one a cell.
  std::set<int> cells;
  for (const PatchDef& p : s.arena.patches) {
    const int x = static_cast<int>(p.center.x / 20), y = static_cast<int>(p.center.y / 20);
    EXPECT_EQ(p.center, (Vec2{x * 20 + 10.0, y * 20 + 10.0}));
    const int c = x + 5 * y;
    EXPECT_EQ(walls[c][0] + walls[c][1] + walls[c][2] + walls[c][3], 3) << "cell " << c;
    EXPECT_FALSE(in_start(s, p.center));
    cells.insert(c);
  }
  EXPECT_EQ(cells.size(), s.arena.patches.size());
}

// clutter: many short barriers with gaps the body passes.
void expect_clutter(const Scenario& s) {
  const auto& b = s.arena.barriers;
  const double r = s.body.radius, gap = 2.75 * r, pr = patch_radius(s, s.arena.patches[0]);
  EXPECT_GE(b.size(), 40u);
  EXPECT_LE(b.size(), 85u);
  for (std::size_t i = 0; i < b.size(); ++i) {
    EXPECT_GE(norm(b[i].b - b[i].a), 2.8);
    EXPECT_LE(norm(b[i].b - b[i].a), 10.2);
    for (Vec2 p : {b[i].a, b[i].b}) {
      EXPECT_GE(std::min({p.x, p.y, s.arena.width - p.x, s.arena.height - p.y}), gap - 1e-9);
    }
    for (std::size_t j = 0; j < i; ++j) EXPECT_GE(segment_gap(b[i], b[j]), gap - 1e-9);
    for (const PatchDef& p : s.arena.patches) EXPECT_GE(distance(b[i], p.center), pr + 3 * r);
    for (Vec2 corner : {Vec2{s.arena.start_region.x0, s.arena.start_region.y0},
                        Vec2{s.arena.start_region.x1, s.arena.start_region.y1}})
      EXPECT_FALSE(in_start(s, b[i].a) || in_start(s, b[i].b) || distance(b[i], corner) < 3 * r);
  }
}

// rooms: joined by doorways two to three body widths wide.
void expect_rooms(const Scenario& s) {
  const double w = s.arena.width, h = s.arena.height, body = 2 * s.body.radius;
  // The walls by line: x of the vertical ones, y of the horizontal ones; [from, to] along it.
  std::map<double, std::vector<std::pair<double, double>>> vertical, horizontal;
  for (const Segment& b : s.arena.barriers) {
    if (b.a.x == b.b.x)
      vertical[b.a.x].push_back(std::minmax(b.a.y, b.b.y));
    else if (b.a.y == b.b.y)
      horizontal[b.a.y].push_back(std::minmax(b.a.x, b.b.x));
    else
      ADD_FAILURE() << "a wall that is not axis-aligned";
  }
  ASSERT_TRUE(vertical.size() == 2 || vertical.size() == 3);
  ASSERT_TRUE(horizontal.size() == 2 || horizontal.size() == 3);
  // Each line runs from wall to wall; the gaps along it are the doorways.
  std::map<double, std::vector<std::pair<double, double>>> doors_v, doors_h;
  auto doorways = [&](auto& lines, double extent, auto& doors) {
    for (auto& [at, parts] : lines) {
      std::sort(parts.begin(), parts.end());
      EXPECT_EQ(parts.front().first, 0.0);
      EXPECT_EQ(parts.back().second, extent);
      for (std::size_t k = 1; k < parts.size(); ++k) {
        const double gap = parts[k].first - parts[k - 1].second;
        EXPECT_GE(gap, 0.0);
        if (gap > 0) {
          EXPECT_GE(gap, 2 * body - 0.1) << "doorway at " << at;
          EXPECT_LE(gap, 3 * body + 0.1) << "doorway at " << at;
          doors[at].push_back({parts[k - 1].second, parts[k].first});
        }
      }
    }
  };
  doorways(vertical, h, doors_v);
  doorways(horizontal, w, doors_h);
  std::vector<double> xs = {0}, ys = {0};
  for (const auto& [x, parts] : vertical) xs.push_back(x);
  for (const auto& [y, parts] : horizontal) ys.push_back(y);
  xs.push_back(w);
  ys.push_back(h);
  const int cols = static_cast<int>(xs.size()) - 1, rows = static_cast<int>(ys.size()) - 1;
  for (int i = 0; i < cols; ++i) EXPECT_GE(xs[i + 1] - xs[i], 17.0);
  for (int j = 0; j < rows; ++j) EXPECT_GE(ys[j + 1] - ys[j], 17.0);
  // Whether the wall between two neighbouring rooms has a doorway.
  auto door = [](const auto& doors, double at, double lo, double hi) {
    const auto it = doors.find(at);
    if (it == doors.end()) return false;
    for (const auto& [a, b] : it->second) {
      if (a >= lo && b <= hi) return true;
    }
    return false;
  };
  // Every room can be reached from every other through the doorways.
  std::vector<int> seen(static_cast<std::size_t>(cols * rows), 0), stack = {0};
  seen[0] = 1;
  while (!stack.empty()) {
    const int c = stack.back(), x = c % cols, y = c / cols;
    stack.pop_back();
    auto visit = [&](int to) {
      if (!seen[to]) {
        seen[to] = 1;
        stack.push_back(to);
      }
    };
    if (x + 1 < cols && door(doors_v, xs[x + 1], ys[y], ys[y + 1])) visit(c + 1);
    if (x > 0 && door(doors_v, xs[x], ys[y], ys[y + 1])) visit(c - 1);
    if (y + 1 < rows && door(doors_h, ys[y + 1], xs[x], xs[x + 1])) visit(c + cols);
    if (y > 0 && door(doors_h, ys[y], xs[x], xs[x + 1])) visit(c - cols);
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), cols * rows);
  // Each patch in a room of its own, not the start's, clear of the room's walls.
  auto room_of = [&](Vec2 p) {
    int x = 0, y = 0;
    while (p.x > xs[x + 1]) ++x;
    while (p.y > ys[y + 1]) ++y;
    return x + cols * y;
  };
  const Rect& sr = s.arena.start_region;
  const int start_room = room_of({(sr.x0 + sr.x1) / 2, (sr.y0 + sr.y1) / 2});
  EXPECT_EQ(room_of({sr.x0, sr.y0}), start_room);
  EXPECT_EQ(room_of({sr.x1, sr.y1}), start_room);
  std::set<int> rooms;
  for (const PatchDef& p : s.arena.patches) {
    const int c = room_of(p.center);
    EXPECT_NE(c, start_room);
    rooms.insert(c);
    const double pr = patch_radius(s, p);
    const int x = c % cols, y = c / cols;
    EXPECT_GE(std::min({p.center.x - xs[x], xs[x + 1] - p.center.x, p.center.y - ys[y],
                        ys[y + 1] - p.center.y}),
              pr + body - 0.1);
  }
  EXPECT_EQ(rooms.size(), s.arena.patches.size());
}

TEST(ArenaFamilies, NamesRoundTrip) {
  for (ArenaFamily f : kAllArenaFamilies) EXPECT_EQ(parse_arena_family(arena_family_name(f)), f);
  EXPECT_EQ(arena_family_name(ArenaFamily::box_canyon), "box-canyon");
  EXPECT_FALSE(parse_arena_family("box_canyon"));
  EXPECT_FALSE(parse_arena_family(""));
  EXPECT_FALSE(parse_arena_family("Maze"));
}

// One family per test (ctest runs each test in a process of its own, so each family's 200
// arenas are generated once): every arena fit for trials and of the family's shape, the same
// bytes again for the same seed, other bytes for other seeds.
class EveryFamily : public ::testing::TestWithParam<ArenaFamily> {};

TEST_P(EveryFamily, SeedsGiveArenasFitForTrialsTheSameForTheSameSeed) {
  const ArenaFamily family = GetParam();
  std::vector<std::string> files;
  std::size_t fewest = SIZE_MAX, most = 0;
  // The paper family ignores the seed: 20 of them show that.
  const int seeds = family == ArenaFamily::paper ? 20 : kSeeds;
  for (int seed = 0; seed < seeds; ++seed) {
    const auto k = static_cast<std::uint64_t>(seed);
    SCOPED_TRACE(label(family, k));
    const Scenario s = generate_arena(family, k);
    expect_fit_for_trials(s, family);
    switch (family) {
      case ArenaFamily::paper:
        EXPECT_EQ(s, paper_scenario());
        break;
      case ArenaFamily::box_canyon:
        expect_box_canyons(s);
        break;
      case ArenaFamily::maze:
        expect_maze(s);
        break;
      case ArenaFamily::clutter:
        expect_clutter(s);
        break;
      case ArenaFamily::rooms:
        expect_rooms(s);
        break;
      case ArenaFamily::sparse:
        expect_sparse(s);
        break;
      case ArenaFamily::regrowth:
        expect_regrowth(s);
        break;
      case ArenaFamily::decoys:
        expect_decoys(s);
        break;
    }
    fewest = std::min(fewest, solids(s));
    most = std::max(most, solids(s));
    files.push_back(scenario_to_toml(s));
    // The file reads back as the very same scenario.
    EXPECT_EQ(scenario_from_toml(files.back(), "generated"), s);
    if (HasFailure()) return;
  }
  // Every fourth seed again, after all the others and in another order: the same bytes.
  for (int seed = seeds - 4; seed >= 0; seed -= 4) {
    EXPECT_EQ(scenario_to_toml(generate_arena(family, static_cast<std::uint64_t>(seed))),
              files[static_cast<std::size_t>(seed)])
        << "seed " << seed;
  }
  // Other seeds, other files (the paper family ignores the seed).
  const std::set<std::string> distinct(files.begin(), files.end());
  EXPECT_EQ(distinct.size(), family == ArenaFamily::paper ? 1u : files.size());
  EXPECT_EQ(scenario_to_toml(generate_arena(family, ~std::uint64_t{0})) == files[0],
            family == ArenaFamily::paper);
  // The lane step's three ways with segments all occur: rounds (at most 8 segments: the paper),
  // lists (more), every segment (past 64: clutter).
  if (family == ArenaFamily::paper) {
    EXPECT_LE(most, 8u);
  } else if (family == ArenaFamily::sparse) {
    EXPECT_LE(most, 12u);  // the walls and at most eight barriers: rounds and lists
  } else {
    EXPECT_GT(fewest, 8u);
  }
  if (family == ArenaFamily::clutter) {
    EXPECT_LE(fewest, 64u);
    EXPECT_GT(most, 64u);
  }
}

INSTANTIATE_TEST_SUITE_P(ArenaFamilies, EveryFamily, ::testing::ValuesIn(kAllArenaFamilies),
                         [](const ::testing::TestParamInfo<ArenaFamily>& info) {
                           std::string name(arena_family_name(info.param));
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

// ---------------------------------------------------------------------------------------------
// The check itself.

Scenario paper_with(std::vector<Segment> extra) {
  Scenario s = paper_scenario();
  s.arena.barriers.insert(s.arena.barriers.end(), extra.begin(), extra.end());
  return s;
}

bool mentions(const std::vector<std::string>& problems, const std::string& text) {
  return std::any_of(problems.begin(), problems.end(),
                     [&](const std::string& p) { return p.find(text) != std::string::npos; });
}

TEST(ArenaCheck, ThePaperArenaHasNoProblems) {
  EXPECT_EQ(arena_problems(paper_scenario()), std::vector<std::string>{});
}

TEST(ArenaCheck, ASealedPatchIsFound) {
  // A closed square around patch 2 at (20, 84).
  const auto problems = arena_problems(paper_with(
      {{{10, 74}, {30, 74}}, {{30, 74}, {30, 94}}, {{30, 94}, {10, 94}}, {{10, 94}, {10, 74}}}));
  EXPECT_TRUE(mentions(problems, "arena.patches[2] cannot be reached by the body from ("));
  EXPECT_FALSE(mentions(problems, "arena.patches[3]"));
  ASSERT_EQ(problems.size(), 1u);
}

TEST(ArenaCheck, ADoorwayMustBeWiderThanTheBody) {
  // Patch 3 at (40, 86) inside a box whose west side has a doorway of width d.
  auto boxed = [](double d) {
    return paper_with({{{32, 76}, {50, 76}},
                       {{50, 76}, {50, 96}},
                       {{50, 96}, {32, 96}},
                       {{32, 96}, {32, 86 + d / 2}},
                       {{32, 86 - d / 2}, {32, 76}}});
  };
  const double r = paper_scenario().body.radius;
  const ArenaCheckFill fill = arena_check_fill(paper_scenario());
  EXPECT_EQ(fill.cell, r / 5);
  EXPECT_DOUBLE_EQ(fill.radius, r + std::numbers::sqrt2 * fill.cell);
  // Narrower than the body: sealed. Wider than the check's radius: open.
  EXPECT_TRUE(
      mentions(arena_problems(boxed(2 * r - 0.1)), "arena.patches[3] cannot be reached by"));
  EXPECT_EQ(arena_problems(boxed(2 * fill.radius + 0.1)), std::vector<std::string>{});
}

TEST(ArenaCheck, APatchOnOrBesideABarrierIsFound) {
  // Patch 0 at (30, 22), radius 3: a barrier 4 u from its centre leaves its rim 1 u clear.
  const auto problems = arena_problems(paper_with({{{34, 10}, {34, 30}}}));
  ASSERT_EQ(problems.size(), 1u) << problems.front();
  EXPECT_TRUE(mentions(problems, "arena.patches[0]: its rim is 1 u from a wall or barrier"));
  // Through it: the scenario's own validation refuses it.
  EXPECT_TRUE(mentions(arena_problems(paper_with({{{30, 10}, {30, 30}}})),
                       "fails the scenario's validation: arena.patches[0]"));
}

TEST(ArenaCheck, ABarrierOutsideTheWallsIsFound) {
  EXPECT_TRUE(mentions(arena_problems(paper_with({{{50, 50}, {50, 120}}})),
                       "arena.barriers[3] leaves the walled arena"));
}

TEST(ArenaCheck, AStartRegionWithLittleFreeSpaceIsFound) {
  // Barriers every 3 u across the start region leave no point two body radii from all of them,
  // but the region's top row.
  std::vector<Segment> bars;
  for (double y = 8; y <= 30; y += 3) bars.push_back({{40, y}, {77, y}});
  const auto problems = arena_problems(paper_with(bars));
  EXPECT_TRUE(mentions(problems, "arena.start_region:")) << problems.size();
}

TEST(ArenaCheck, EveryStartMustReachEveryPatch) {
  // A wall from the top wall down to B1 through the start region at x = 60: the starts west of
  // it reach the upper patches (0, 1) only, those east of it (through the chamber) the lower
  // ones (2, 3) only, though a fill from the whole region would reach all four.
  const auto problems = arena_problems(paper_with({{{60, 0}, {60, 60}}}));
  ASSERT_EQ(problems.size(), 4u);
  for (int p : {0, 1}) {
    const std::string& text = problems[static_cast<std::size_t>(p)];
    EXPECT_EQ(
        text.find("arena.patches[" + std::to_string(p) + "] cannot be reached by the body from (7"),
        0u)
        << text;
    EXPECT_EQ(text.find("(4"), std::string::npos) << text;
  }
  for (int p : {2, 3}) {
    const std::string& text = problems[static_cast<std::size_t>(p)];
    EXPECT_EQ(
        text.find("arena.patches[" + std::to_string(p) + "] cannot be reached by the body from (4"),
        0u)
        << text;
    EXPECT_EQ(text.find("(7"), std::string::npos) << text;
  }
}

TEST(ArenaCheck, AStartRegionWhoseFreeStartsMissTheGridIsFilledWhole) {
  // Bars across the start region leave free starts only for y in [17, 17.3], between the grid's
  // rows (16.7 and 18.3): ForagerModel's random draws find them, the grid does not, and the
  // fill starts from the whole region. Patch 3 is sealed in a box.
  const auto problems = arena_problems(paper_with({{{36, 5}, {81, 5}},
                                                   {{36, 13}, {81, 13}},
                                                   {{36, 21.3}, {81, 21.3}},
                                                   {{36, 29.3}, {81, 29.3}},
                                                   {{32, 78}, {48, 78}},
                                                   {{48, 78}, {48, 94}},
                                                   {{48, 94}, {32, 94}},
                                                   {{32, 94}, {32, 78}}}));
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0],
            "arena.start_region: 0 of 256 grid points are free starts, fewer than a quarter");
  EXPECT_EQ(problems[1], "arena.patches[3] cannot be reached by the body from the start region");
}

TEST(ArenaCheck, AGeneratorWhoseArenaFailsItsCheckNamesFamilyAndSeed) {
  // A body three times the paper's: the rooms' doorways (widened to 2 to 3 of its widths, then
  // cut to fit the walls) no longer let it through. A bug of the generator's, not bad input.
  Scenario big = paper_scenario();
  big.body.radius = 6;
  int failures = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    try {
      (void)generate_arena(ArenaFamily::rooms, seed, big);
    } catch (const ArenaCheckFailed& e) {
      ++failures;
      const std::string what = e.what();
      EXPECT_NE(what.find("arena family rooms, seed " + std::to_string(seed) + ":"),
                std::string::npos)
          << what;
      EXPECT_NE(what.find("a bug in the generator"), std::string::npos) << what;
    }
  }
  EXPECT_GT(failures, 0);
  // A generator that fails is never retried with another seed: the same seed fails again alike.
  std::string first, second;
  for (std::string* out : {&first, &second}) {
    try {
      (void)generate_arena(ArenaFamily::rooms, 0, big);
    } catch (const ArenaCheckFailed& e) {
      *out = e.what();
    }
  }
  EXPECT_EQ(first, second);
  // A base with the paper's body is the paper's families.
  EXPECT_EQ(generate_arena(ArenaFamily::maze, 9, paper_scenario()),
            generate_arena(ArenaFamily::maze, 9));
  // The paper family of a base is the base.
  EXPECT_EQ(generate_arena(ArenaFamily::paper, 9, paper_scenario()), paper_scenario());
}

// ---------------------------------------------------------------------------------------------
// Experiments on generated arenas: the same results one trial at a time and in lanes of 4 and 8
// (the widest the CPU has; ForagerBatchTest checks every width's native and portable code on
// generated arenas bit for bit).

TEST(ArenaFamilies, LanesGiveTheSameResultsOnGeneratedArenas) {
  // A clutter arena past the 64 segments the lanes list one by one (the first seed with one), a
  // maze, rooms and canyons.
  std::vector<Scenario> arenas;
  for (std::uint64_t seed = 0; arenas.empty(); ++seed) {
    ASSERT_LT(seed, 50u) << "no clutter arena with more than 64 segments";
    Scenario s = generate_arena(ArenaFamily::clutter, seed);
    if (solids(s) > 64) arenas.push_back(std::move(s));
  }
  arenas.push_back(generate_arena(ArenaFamily::maze, 1));
  arenas.push_back(generate_arena(ArenaFamily::rooms, 2));
  arenas.push_back(generate_arena(ArenaFamily::box_canyon, 3));
  // The task families: decoys, food that grows back, a 200 u arena.
  arenas.push_back(generate_arena(ArenaFamily::sparse, 1));
  arenas.push_back(generate_arena(ArenaFamily::regrowth, 2));
  arenas.push_back(generate_arena(ArenaFamily::decoys, 3));
  for (const Scenario* s : {&arenas[0], &arenas[1], &arenas[2], &arenas[3], &arenas[4],
                            &arenas[5], &arenas[6]}) {
    const ForagerModel model(*s);
    ExperimentConfig config;
    config.trials = 8;
    config.seed = 5;
    config.max_steps = 25000;
    config.threads = 1;
    std::vector<std::vector<TrialResult>> runs;
    for (int lanes : {1, 4, 8}) {
      config.lanes = lanes;
      std::vector<TrialResult> all;
      for (const ConditionResult& c : run_experiment(model, config).conditions)
        all.insert(all.end(), c.runs.begin(), c.runs.end());
      runs.push_back(all);
    }
    EXPECT_EQ(runs[1], runs[0]) << solids(*s) << " segments, 4 lanes";
    EXPECT_EQ(runs[2], runs[0]) << solids(*s) << " segments, 8 lanes";
  }
}

}  // namespace
}  // namespace unstuck
