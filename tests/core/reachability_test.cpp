// Reachability of patches by flood fill: properties on synthetic arenas (an open box, a sealed
// patch, a doorway just wider and just narrower than the body), and the one-sided guarantee
// against the simulation itself: a patch that a simulated trial eats is never called unreachable.
#include "unstuck/reachability.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "condition_names.hpp"
#include "robust_scenarios.hpp"
#include "unstuck/error.hpp"
#include "unstuck/random.hpp"
#include "unstuck/trial.hpp"

namespace unstuck {
namespace {

bool reachable(double w, double h, const std::vector<Segment>& barriers, Rect start, double r,
               Disc target, double cell = 0.0) {
  const ReachArena arena{w, h, barriers, start, r};
  const Reachability out = reachable_targets(arena, std::span<const Disc>(&target, 1), cell);
  EXPECT_TRUE(out.start_free);
  return out.reachable.at(0);
}

TEST(Reachability, EveryPatchOfAnOpenBoxIsReachable) {
  Rng rng(101);
  for (int k = 0; k < 100; ++k) {
    const double w = rng.uniform(10, 200), h = rng.uniform(10, 200);
    const double r = rng.uniform(0.5, 0.2 * std::min(w, h));
    const double pr = rng.uniform(0.1, 3);
    // Anywhere in the arena, even in a corner the body cannot get into.
    const Disc patch{{rng.uniform(pr, w - pr), rng.uniform(pr, h - pr)}, pr};
    const double x = rng.uniform(r, w - r), y = rng.uniform(r, h - r);
    const double cell = k % 3 == 0 ? std::max(rng.uniform(0.05, 1.0) * r, 0.1) : 0.0;
    EXPECT_TRUE(reachable(w, h, {}, {x, y, x, y}, r, patch, cell))
        << "arena " << w << " x " << h << ", radius " << r << ", cell " << cell;
  }
}

TEST(Reachability, APatchSealedOffIsUnreachable) {
  Rng rng(202);
  for (int k = 0; k < 100; ++k) {
    const double w = rng.uniform(20, 100), h = rng.uniform(20, 100);
    const double r = rng.uniform(0.5, 0.08 * std::min(w, h));
    const double cell = k % 2 == 0 ? rng.uniform(0.1, 0.6) * r : 0.0;
    // A barrier from wall to wall (even a thin line seals, the body cannot squeeze past).
    const double y = rng.uniform(0.4 * h, 0.6 * h);
    const std::vector<Segment> wall = {{{0, y}, {w, y}}};
    const Disc below{{rng.uniform(1, w - 1), rng.uniform(y + 1.5, h - 0.5)}, 0.5};
    const Rect above{r, r, w - r, y - r};
    EXPECT_FALSE(reachable(w, h, wall, above, r, below, cell))
        << "arena " << w << " x " << h << ", radius " << r << ", wall at y " << y;
    // A closed square around a patch in the middle, off every wall.
    const double cx = w / 2, cy = h / 2, half = std::min(w, h) / 8;
    const std::vector<Segment> box = {{{cx - half, cy - half}, {cx + half, cy - half}},
                                      {{cx + half, cy - half}, {cx + half, cy + half}},
                                      {{cx + half, cy + half}, {cx - half, cy + half}},
                                      {{cx - half, cy + half}, {cx - half, cy - half}}};
    const Disc inside{{cx, cy}, 0.5 * half};
    EXPECT_FALSE(reachable(w, h, box, {r, r, r, r}, r, inside, cell));
    // The same square with one side gone (2 half > 2 r): reachable.
    const std::vector<Segment> open(box.begin(), box.begin() + 3);
    EXPECT_TRUE(reachable(w, h, open, {r, r, r, r}, r, inside, cell));
  }
}

// A barrier across a 40 x 40 arena at y = 20 with a gap [g0, g0 + width]: the start above,
// the patch below.
bool through_doorway(double r, double g0, double width, double cell) {
  const std::vector<Segment> barrier = {{{0, 20}, {g0, 20}}, {{g0 + width, 20}, {40, 20}}};
  return reachable(40, 40, barrier, {5, 4, 35, 12}, r, {{20, 36}, 1.0}, cell);
}

TEST(Reachability, ADoorwayJustWiderThanTheBodyIsOpen) {
  Rng rng(303);
  for (int k = 0; k < 200; ++k) {
    const double r = rng.uniform(0.5, 3);
    // Any cell: the fill never closes what the body can pass (a gap of 1.001 diameters).
    const double cell = k % 2 == 0 ? rng.uniform(0.1, 1.5) * r : 0.0;
    const double g0 = rng.uniform(8, 24);
    EXPECT_TRUE(through_doorway(r, g0, 2 * r * 1.001, cell))
        << "radius " << r << ", gap at " << g0 << ", cell " << cell;
  }
}

TEST(Reachability, ADoorwayNarrowerThanTheBodyByTheGridsSlackIsClosed) {
  Rng rng(404);
  for (int k = 0; k < 200; ++k) {
    const double r = rng.uniform(0.5, 3);
    const double cell = k % 2 == 0 ? rng.uniform(0.1, 0.3) * r : 0.0;
    const double c = cell > 0 ? cell : r / 10;  // the default
    const double g0 = rng.uniform(8, 24);
    // The documented bound: narrower than 2r - 2 sqrt(2) cell is always closed.
    const double width = 2 * r - 2 * std::sqrt(2.0) * c - 1e-6 * (1 + r);
    EXPECT_FALSE(through_doorway(r, g0, width, cell))
        << "radius " << r << ", gap " << width << " at " << g0 << ", cell " << c;
  }
  // At the default cell (0.2 u for a radius of 2) a gap of 3.4 u is closed, one of 4 open.
  EXPECT_FALSE(through_doorway(2.0, 15.0, 3.4, 0.0));
  EXPECT_TRUE(through_doorway(2.0, 15.0, 4.0, 0.0));
}

TEST(Reachability, PaperArenaHasEveryPatchReachableAndTheWalledTestArenaNone) {
  const Reachability paper = patch_reachability(paper_scenario());
  EXPECT_TRUE(paper.start_free);
  EXPECT_EQ(paper.reachable, std::vector<bool>(paper_scenario().arena.patches.size(), true));
  EXPECT_DOUBLE_EQ(paper.cell, paper_scenario().body.radius / 10);
  EXPECT_EQ(patch_reachability(testing::robust_scenario(true)).reachable, std::vector<bool>{false});
  EXPECT_EQ(patch_reachability(testing::robust_scenario(false)).reachable, std::vector<bool>{true});
}

TEST(Reachability, TheGridStaysBoundedAndBadArgumentsAreRefused) {
  // A tiny body in a huge arena: the cell grows so that the grid stays at 4 million cells.
  const ReachArena huge{10000, 10000, {}, {1, 1, 2, 2}, 0.01};
  const Disc far{{9000, 9000}, 1};
  const Reachability out = reachable_targets(huge, std::span<const Disc>(&far, 1));
  EXPECT_LE(out.columns * out.rows, 4'000'000u);
  EXPECT_TRUE(out.reachable[0]);
  const Disc d{{5, 5}, 1};
  EXPECT_THROW(reachable_targets({10, 10, {}, {1, 1, 2, 2}, 0.0}, std::span<const Disc>(&d, 1)),
               InvalidInput);
  EXPECT_THROW(
      reachable_targets({10, 10, {}, {1, 1, 2, 2}, 1.0}, std::span<const Disc>(&d, 1), 1e-6),
      InvalidInput);
}

// The guarantee against the dynamics: random arenas with random barriers, trials of the
// `random` condition; whatever patch a trial eats, the fill must call reachable.
TEST(Reachability, APatchASimulatedTrialEatsIsNeverCalledUnreachable) {
  Rng rng(505);
  int eaten = 0, unreachable = 0;
  for (int k = 0; k < 120; ++k) {
    Scenario s = testing::robust_scenario();
    s.arena.width = rng.uniform(30, 80);
    s.arena.height = rng.uniform(30, 80);
    s.body.radius = rng.uniform(0.5, 2.5);
    s.arena.start_region = {0, 0, s.arena.width, s.arena.height};
    s.arena.patches.clear();
    for (int p = 0; p < 3; ++p)
      s.arena.patches.push_back(
          {{rng.uniform(4, s.arena.width - 4), rng.uniform(4, s.arena.height - 4)}, 1.0});
    // A wall across with a doorway from half to twice the body's diameter, and random segments.
    const double y = rng.uniform(0.3, 0.7) * s.arena.height;
    const double gap = rng.uniform(1.0, 4.0) * s.body.radius;
    const double g0 = rng.uniform(0, s.arena.width - gap);
    for (const Segment& b : {Segment{{0, y}, {g0, y}}, Segment{{g0 + gap, y}, {s.arena.width, y}}})
      s.arena.barriers.push_back(b);
    for (int b = 0; b < 3; ++b) {
      const Vec2 a{rng.uniform(0, s.arena.width), rng.uniform(0, s.arena.height)};
      const Vec2 e{a.x + rng.uniform(-30, 30), a.y + rng.uniform(-30, 30)};
      s.arena.barriers.push_back({a, e});
    }
    // Patches are refused where they overlap a barrier: drop those.
    std::erase_if(s.arena.patches, [&](const PatchDef& p) {
      for (const Segment& b : s.arena.barriers)
        if (distance(b, p.center) < 3.5) return true;
      return false;
    });
    if (s.arena.patches.empty()) continue;
    std::optional<ForagerModel> model;
    try {
      model.emplace(s);
    } catch (const InvalidInput&) {
      continue;  // no free start point: not an arena to test
    }
    ForagerState state = model->make_state(rng.next_u64());
    // Reachability from the very start point (not the whole arena, where barriers would not
    // matter).
    Scenario from_start = s;
    from_start.arena.start_region = {state.position.x, state.position.y, state.position.x,
                                     state.position.y};
    const Reachability reach = patch_reachability(from_start);
    for (bool r : reach.reachable) unreachable += r ? 0 : 1;
    run_trial(*model, testing::condition("random"), state, 3000);
    for (std::size_t p = 0; p < state.patches.size(); ++p) {
      if (!state.patches[p].eaten && state.patches[p].size == s.arena.patches[p].size) continue;
      ++eaten;
      EXPECT_TRUE(reach.reachable[p]) << "arena " << k << " patch " << p;
    }
  }
  EXPECT_GT(eaten, 20) << "too few patches eaten for the test to mean anything";
  EXPECT_GT(unreachable, 5) << "too few patches sealed off for the test to mean anything";
}

}  // namespace
}  // namespace unstuck
