// The food rules beyond the paper's: food that grows back (food.regrow_rate) and decoys (scent
// without food). Properties over many steps and starts, on scenarios built in the test
// (test_scenarios.hpp): a decoy is never eaten nor tasted and does not count towards finding
// all food; a patch grows by its rate in each step no one eats from it, never in a step it is
// eaten, never past its first size; a consumed patch is back once it has regrown to
// food.consumed_below, and counts as found once.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "condition_names.hpp"
#include "invalid_message.hpp"
#include "test_scenarios.hpp"
#include "unstuck/error.hpp"
#include "unstuck/forager.hpp"
#include "unstuck/trial.hpp"

namespace unstuck {
namespace {

using testing::open_scenario;

// A body that cannot move: it stays where it is put.
Scenario still(Scenario s) {
  s.body.k_v = 0.0;
  s.body.k_theta = 0.0;
  return s;
}

std::string model_error(const Scenario& s) {
  try {
    ForagerModel m(s);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

// ---- Decoys ----------------------------------------------------------------------------------

TEST(Decoys, ADecoyIsSmeltButNeverTastedNorEaten) {
  Scenario s = still(open_scenario());
  s.arena.patches = {{{50, 80}, 1.0}, {{30, 30}, 2.0, true}};
  const ForagerModel model(s);
  ForagerState st = model.make_state(Vec2{30, 30}, 0.4, 3);  // on the decoy's centre
  EXPECT_EQ(st.patches_left, 1);                              // the decoy is not food
  for (int k = 0; k < 2000; ++k) {
    model.step(testing::condition("reactive"), st);
    ASSERT_EQ(st.taste, 0.0) << "step " << k;
    ASSERT_EQ(st.patches[1].size, 2.0);
    ASSERT_FALSE(st.patches[1].eaten);
    ASSERT_FALSE(st.patches[1].found);
  }
  // Its scent is that of a patch of its size: p / d^2 beside the real patch's.
  const Vec2 at{70, 30};
  EXPECT_DOUBLE_EQ(model.concentration(st.patches, at),
                   1.0 / (20.0 * 20.0 + 50.0 * 50.0) + 2.0 / (40.0 * 40.0));
}

TEST(Decoys, ABodyTouchingADecoyAndAPatchEatsThePatchEvenWhereTheDecoyIsNearer) {
  Scenario s = still(open_scenario());
  s.arena.patches = {{{40, 80}, 1.0, true}, {{47, 80}, 1.0}};
  const ForagerModel model(s);
  ForagerState st = model.make_state(Vec2{43.0, 80.0}, 0.0, 1);  // touches both, nearer the decoy
  model.step(testing::condition("reactive"), st);
  EXPECT_EQ(st.taste, 1.0);
  EXPECT_EQ(st.patches[0].size, 1.0);
  EXPECT_LT(st.patches[1].size, 1.0);
  // Touching the decoy alone: no taste.
  ForagerState only = model.make_state(Vec2{37.0, 80.0}, 0.0, 1);
  model.step(testing::condition("reactive"), only);
  EXPECT_EQ(only.taste, 0.0);
  EXPECT_EQ(only.patches[0].size, 1.0);
}

TEST(Decoys, TrialsEndWhenAllFoodIsFoundWithDecoysLeft) {
  Scenario s = still(open_scenario());
  s.arena.patches = {{{50, 80}, 1.0}, {{20, 20}, 3.0, true}, {{80, 20}, 3.0, true}};
  const ForagerModel model(s);
  ForagerState st = model.make_state(Vec2{50, 80}, 0.0, 5);
  const TrialResult r = run_trial(model, testing::condition("reactive"), st, 10000);
  EXPECT_TRUE(r.found_all);
  EXPECT_EQ(r.patches_eaten, 1);
  EXPECT_LT(r.steps, 10000);
  EXPECT_FALSE(st.patches[1].eaten);
  EXPECT_FALSE(st.patches[2].eaten);
}

TEST(Decoys, AScenarioOfDecoysAloneIsRefusedNamingThePatches) {
  Scenario s = open_scenario();
  s.arena.patches = {{{50, 80}, 1.0, true}};
  const std::string m = model_error(s);
  EXPECT_EQ(m.rfind("arena.patches:", 0), 0u) << m;
  EXPECT_NE(m.find("decoy"), std::string::npos) << m;
}

// ---- Regrowth --------------------------------------------------------------------------------

TEST(Regrowth, ANegativeOrNonFiniteRateIsRefusedNamingTheKey) {
  for (const double bad : {-0.01, static_cast<double>(NAN), static_cast<double>(INFINITY)}) {
    Scenario s = open_scenario();
    s.food.regrow_rate = bad;
    const std::string m = model_error(s);
    EXPECT_EQ(m.rfind("food.regrow_rate:", 0), 0u) << m;
  }
  Scenario s = open_scenario();
  s.food.regrow_rate = 0.0;
  EXPECT_EQ(model_error(s), "");
}

TEST(Regrowth, AnUneatenPatchGrowsAtItsRateUpToItsFirstSize) {
  for (const double rate : {0.001, 0.02, 0.37}) {
    SCOPED_TRACE("rate " + std::to_string(rate));
    Scenario s = still(open_scenario());
    s.food.regrow_rate = rate;
    s.arena.patches = {{{50, 80}, 1.5}};
    const ForagerModel model(s);
    ForagerState st = model.make_state(Vec2{20, 20}, 0.0, 1);  // far from the patch
    const PatchState full = st.patches[0];
    st.patches[0].size = 0.3;
    st.patches[0].radius = s.food.radius_per_sqrt_size * std::sqrt(0.3);
    double expected = 0.3;
    bool capped = false;
    for (int k = 0; k < 20000 && !capped; ++k) {
      model.step(testing::condition("reactive"), st);
      expected = std::min(expected + rate * s.dt, 1.5);
      ASSERT_EQ(st.patches[0].size, expected) << "step " << k;
      ASSERT_EQ(st.patches[0].radius, s.food.radius_per_sqrt_size * std::sqrt(expected));
      ASSERT_LE(st.patches[0].size, 1.5);
      capped = expected == 1.5;
    }
    ASSERT_TRUE(capped);
    // Full again: the very bits it started with, and it stays so.
    EXPECT_EQ(st.patches[0], full);
    for (int k = 0; k < 100; ++k) model.step(testing::condition("reactive"), st);
    EXPECT_EQ(st.patches[0], full);
  }
}

TEST(Regrowth, APatchNeverGrowsInAStepItIsEaten) {
  // A still body at the centre eats every step: the patch shrinks by exactly a bite per step,
  // as without regrowth, whatever the rate (here above the eat rate), and is consumed.
  Scenario s = still(open_scenario());
  s.food.regrow_rate = 0.2;
  const ForagerModel model(s);
  const Vec2 c = s.arena.patches[0].center;
  ForagerState st = model.make_state(c, 0.0, 1);
  const double bite = s.food.eat_rate * s.dt;
  double previous = st.patches[0].size;
  int k = 0;
  while (!st.patches[0].eaten && k < 1000) {
    model.step(testing::condition("reactive"), st);
    ++k;
    ASSERT_EQ(st.taste, 1.0);
    if (!st.patches[0].eaten) {
      ASSERT_EQ(st.patches[0].size, previous - bite) << "step " << k;
    }
    previous = st.patches[0].size;
  }
  EXPECT_TRUE(st.patches[0].eaten);
  EXPECT_TRUE(st.patches[0].found);
  EXPECT_EQ(st.patches_left, 0);
}

TEST(Regrowth, AConsumedPatchIsBackOnceRegrownToTheFloorAndCountsOnce) {
  Scenario s = still(open_scenario());
  s.food.regrow_rate = 0.01;
  s.arena.patches = {{{50, 80}, 1.0}, {{20, 80}, 1.0}};
  const ForagerModel model(s);
  const Vec2 c = s.arena.patches[0].center;
  ForagerState st = model.make_state(c, 0.0, 1);
  int k = 0;
  while (!st.patches[0].eaten && k < 1000) {
    model.step(testing::condition("reactive"), st);
    ++k;
  }
  ASSERT_TRUE(st.patches[0].eaten);
  EXPECT_EQ(st.patches_left, 1);
  // Gone: it regrows from nothing, unsensed and untasted, until it reaches consumed_below.
  double expected = 0.0;
  int gone_steps = 0;
  while (st.patches[0].eaten) {
    model.step(testing::condition("reactive"), st);
    expected += s.food.regrow_rate * s.dt;
    ++gone_steps;
    ASSERT_LT(gone_steps, 100000);
    ASSERT_EQ(st.patches[0].size, expected);
    if (st.patches[0].eaten) {
      ASSERT_LT(expected, s.food.consumed_below);
      ASSERT_EQ(st.patches[0].radius, 0.0);
      ASSERT_EQ(st.taste, 0.0);
      ASSERT_EQ(model.concentration(st.patches, Vec2{50, 40}),
                1.0 / (30.0 * 30.0 + 40.0 * 40.0));  // the other patch's scent alone
    }
  }
  EXPECT_GE(expected, s.food.consumed_below);
  EXPECT_EQ(st.patches[0].radius, s.food.radius_per_sqrt_size * std::sqrt(expected));
  EXPECT_EQ(gone_steps, static_cast<int>(std::ceil(s.food.consumed_below / (0.01 * 0.1) - 1e-9)));
  // Back under the still body: eaten again at once, and consumed again, without counting twice.
  for (int j = 0; j < 50000 && st.patches_left == 1; ++j) {
    model.step(testing::condition("reactive"), st);
    ASSERT_TRUE(st.patches[0].found);
  }
  EXPECT_EQ(st.patches_left, 1);
  EXPECT_FALSE(st.patches[1].found);
}

TEST(Regrowth, WithoutARateAConsumedPatchStaysGone) {
  Scenario s = still(open_scenario());
  const ForagerModel model(s);
  ForagerState st = model.make_state(s.arena.patches[0].center, 0.0, 1);
  for (int k = 0; k < 400; ++k) model.step(testing::condition("reactive"), st);
  ASSERT_TRUE(st.patches[0].eaten);
  const PatchState gone = st.patches[0];
  for (int k = 0; k < 5000; ++k) model.step(testing::condition("reactive"), st);
  EXPECT_EQ(st.patches[0], gone);
  EXPECT_EQ(gone.size, 0.0);
}

TEST(Regrowth, MovingAgentsNeverSeeAPatchPastItsFirstSizeAndFindEachPatchOnce) {
  // Chemotaxis with gated noise from many starts, fast regrowth: every step, every patch lies
  // in [0, its first size], is gone exactly when its radius is 0, and the patches left are the
  // patches not yet found.
  Scenario s = open_scenario();
  s.food.regrow_rate = 0.1;
  s.arena.patches = {{{50, 80}, 1.0}, {{20, 70}, 0.5}, {{80, 60}, 2.0}};
  const ForagerModel model(s);
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    ForagerState st = model.make_state(seed);
    for (int k = 0; k < 6000; ++k) {
      model.step(testing::condition("stasis+cyclic"), st);
      int unfound = 0;
      for (std::size_t p = 0; p < st.patches.size(); ++p) {
        const PatchState& q = st.patches[p];
        ASSERT_GE(q.size, 0.0);
        ASSERT_LE(q.size, s.arena.patches[p].size);
        ASSERT_EQ(q.eaten, q.radius == 0.0) << "seed " << seed << " step " << k;
        if (q.eaten) {
          ASSERT_TRUE(q.found);
        }
        unfound += !q.found;
      }
      ASSERT_EQ(st.patches_left, unfound) << "seed " << seed << " step " << k;
    }
  }
}

}  // namespace
}  // namespace unstuck
