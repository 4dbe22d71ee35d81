// Trials: the failure classifier on synthetic paths, and run_trial on small built-in scenarios
// (found all, step limit, stuck at a barrier, looping, numerical fault).
#include "unstuck/trial.hpp"

#include "fixed_point.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "condition_names.hpp"
#include "test_scenarios.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/random.hpp"

namespace unstuck {
namespace {

using testing::open_scenario;
using testing::walled_scenario;

constexpr ClassifyParams kParams{1000, 4.0, 50.0, 10.0};

// Feeds a circle of radius r around c, `turns` full turns in `steps` steps (sign = direction).
Failure classify_circle(double r, double turns, int steps) {
  FailureClassifier f(kParams);
  const double dphi = 2 * std::numbers::pi * turns / steps;
  const Vec2 c{50, 50};
  for (int k = 0; k < steps; ++k) {
    const double phi = dphi * k;
    f.observe(c + r * Vec2{std::cos(phi), std::sin(phi)}, dphi);
  }
  return f.classify();
}

TEST(FailureClassifier, StationaryIsStasis) {
  FailureClassifier f(kParams);
  for (int k = 0; k < 5000; ++k) f.observe({30, 40}, 0.0);
  EXPECT_EQ(f.classify(), Failure::stasis);
  EXPECT_EQ(f.samples(), 5000);
}

TEST(FailureClassifier, JitterWithinStuckExtentIsStasis) {
  FailureClassifier f(kParams);
  Rng rng(3);
  for (int k = 0; k < 5000; ++k) {
    f.observe({30 + rng.uniform(-1.9, 1.9), 40 + rng.uniform(-1.9, 1.9)}, rng.uniform(-1, 1));
  }
  EXPECT_EQ(f.classify(), Failure::stasis);
}

TEST(FailureClassifier, SpinningOnTheSpotIsStasisNotCycle) {
  FailureClassifier f(kParams);
  for (int k = 0; k < 5000; ++k) f.observe({30, 40}, 0.3);  // hundreds of turns, no travel
  EXPECT_EQ(f.classify(), Failure::stasis);
}

TEST(FailureClassifier, StuckExtentIsInclusive) {
  FailureClassifier f(kParams);
  f.observe({0, 0}, 0.0);
  f.observe({4, 4}, 0.0);
  EXPECT_EQ(f.classify(), Failure::stasis);
  f.observe({4.001, 0}, 0.0);
  EXPECT_EQ(f.classify(), Failure::other);
}

TEST(FailureClassifier, CircleOfConstantRadiusIsCycle) {
  EXPECT_EQ(classify_circle(10.0, 20.0, 5000), Failure::cycle);
  EXPECT_EQ(classify_circle(10.0, -20.0, 5000), Failure::cycle);  // either direction
  EXPECT_EQ(classify_circle(24.0, 10.5, 3000), Failure::cycle);   // near the extent limit
}

TEST(FailureClassifier, TooFewTurnsOrTooWideIsOther) {
  EXPECT_EQ(classify_circle(10.0, 5.0, 5000), Failure::other);   // fewer than loop_turns
  EXPECT_EQ(classify_circle(40.0, 20.0, 5000), Failure::other);  // box 80 wide > loop_extent
}

TEST(FailureClassifier, StraightPathIsOther) {
  FailureClassifier f(kParams);
  for (int k = 0; k < 1000; ++k) f.observe({0.5 * k, 10.0}, 0.0);
  EXPECT_EQ(f.classify(), Failure::other);
}

TEST(FailureClassifier, ZigzagInSmallBoxIsOther) {
  // Confined, but turning back and forth: the net turn is about zero, so no loop.
  FailureClassifier f(kParams);
  double heading = 0.0;
  Vec2 p{20, 20};
  for (int k = 0; k < 5000; ++k) {
    const double turn = (k / 10) % 2 ? -0.3 : 0.3;
    heading += turn;
    p = p + 1.0 * Vec2{std::cos(heading), std::sin(heading)};
    f.observe(p, turn);
  }
  EXPECT_EQ(f.classify(), Failure::other);
}

TEST(FailureClassifier, WideRandomWalkIsOther) {
  FailureClassifier f(kParams);
  Rng rng(17);
  double heading = 0.0;
  Vec2 p{0, 0};
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  for (int k = 0; k < 5000; ++k) {
    const double turn = rng.uniform(-0.2, 0.2);
    heading += turn;
    p = p + 1.0 * Vec2{std::cos(heading), std::sin(heading)};
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    f.observe(p, turn);
  }
  ASSERT_GT(std::max(x1 - x0, y1 - y0), kParams.loop_extent);  // the walk is indeed wide
  EXPECT_EQ(f.classify(), Failure::other);
}

// A lemniscate of Gerono, x = a sin t, y = a sin t cos t, around c: a figure of eight whose
// turns cancel every period, crossing its middle twice a period in two directions.
FailureClassifier figure_eight(double a, int periods, int steps_per_period,
                               const ClassifyParams& params = kParams) {
  FailureClassifier f(params);
  const Vec2 c{50, 50};
  double last_heading = 0.0;
  for (int k = 0; k < periods * steps_per_period; ++k) {
    const double t = 2 * std::numbers::pi * k / steps_per_period;
    const Vec2 p = c + Vec2{a * std::sin(t), a * std::sin(t) * std::cos(t)};
    const double heading = std::atan2(a * std::cos(2 * t), a * std::cos(t));
    const double turn =
        k == 0 ? 0.0 : std::remainder(heading - last_heading, 2 * std::numbers::pi);
    last_heading = heading;
    f.observe(p, turn);
  }
  return f;
}

TEST(FailureClassifier, FigureOfEightIsCycleThoughItsTurnsCancel) {
  const FailureClassifier f = figure_eight(20.0, 30, 400);
  // Once a period (not at the crossing's other pass); the last sample, a step before the 31st
  // period would begin, is already back near the first pose.
  EXPECT_EQ(f.returns(), 30);
  EXPECT_LT(f.turns(), 0.5);                 // its turns cancel
  EXPECT_NEAR(f.extent(), 40.0, 1e-3);       // the box is 2a wide (and a tall)
  EXPECT_EQ(f.classify(), Failure::cycle);
  // Its net turn is about zero: without the returns it would not be a cycle.
  ClassifyParams turns_only = kParams;
  turns_only.loop_returns = 1'000'000;
  EXPECT_EQ(figure_eight(20.0, 30, 400, turns_only).classify(), Failure::other);
  // A figure of eight wider than loop_extent is not confined.
  EXPECT_EQ(figure_eight(30.0, 30, 400).classify(), Failure::other);
}

TEST(FailureClassifier, TooFewReturnsIsOther) {
  const FailureClassifier f = figure_eight(20.0, 5, 400);
  EXPECT_EQ(f.returns(), 5);
  EXPECT_EQ(f.classify(), Failure::other);
}

TEST(FailureClassifier, ASlowPassCountsOnce) {
  // 12 turns of a circle of radius 10 in 120,000 steps: each pass lingers about 200 steps near
  // the first pose, and counts once.
  FailureClassifier f(kParams);
  const double dphi = 2 * std::numbers::pi * 12 / 120000;
  for (int k = 0; k < 120000; ++k) {
    const double phi = dphi * k;
    f.observe(Vec2{50, 50} + 10.0 * Vec2{std::cos(phi), std::sin(phi)}, dphi);
  }
  EXPECT_EQ(f.returns(), 12);  // the twelfth turn ends a step short of, but near, the first pose
}

TEST(FailureClassifier, ConfinedRandomWalkIsOther) {
  // A random walk reflected inside a 40 u box: confined, turning both ways, and back near its
  // first pose only by chance, so neither a loop nor a closed orbit.
  FailureClassifier f(kParams);
  Rng rng(29);
  double heading = 0.0;
  Vec2 p{30, 30};
  for (int k = 0; k < 20000; ++k) {
    double turn = rng.uniform(-0.2, 0.2);
    Vec2 next = p + 1.0 * Vec2{std::cos(heading + turn), std::sin(heading + turn)};
    if (next.x < 10 || next.x > 50 || next.y < 10 || next.y > 50) {
      turn += rng.uniform(0, 1) < 0.5 ? std::numbers::pi : -std::numbers::pi;  // back from the wall
      next = p + 1.0 * Vec2{std::cos(heading + turn), std::sin(heading + turn)};
    }
    heading += turn;
    p = next;
    f.observe(p, turn);
  }
  EXPECT_LT(f.returns(), kParams.loop_returns);
  EXPECT_EQ(f.classify(), Failure::other);
}

TEST(FailureClassifier, NonFiniteTurnIsNotAHang) {
  // The heading is kept wrapped as it goes; an infinite turn must not spin that loop for ever.
  for (const double turn : {std::numeric_limits<double>::infinity(),
                            -std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::quiet_NaN(), 1e300}) {
    FailureClassifier f(kParams);
    for (int k = 0; k < 100; ++k) f.observe({30.0 + k, 40.0}, turn);
    EXPECT_EQ(f.classify(), Failure::other) << turn;
    EXPECT_EQ(f.returns(), 0) << turn;
  }
}

TEST(FailureClassifier, NoSamplesIsOther) {
  EXPECT_EQ(FailureClassifier(kParams).classify(), Failure::other);
}

TEST(FailureClassifier, FailureNames) {
  EXPECT_EQ(failure_name(Failure::none), "");
  EXPECT_EQ(failure_name(Failure::stasis), "stasis");
  EXPECT_EQ(failure_name(Failure::cycle), "cycle");
  EXPECT_EQ(failure_name(Failure::other), "other");
  EXPECT_EQ(failure_name(Failure::numerical), "numerical");
}

// ---- run_trial -------------------------------------------------------------------------------

TEST(RunTrial, ChemotaxisFindsAReachablePatch) {
  const ForagerModel model(open_scenario());
  ForagerState st = model.make_state({50, 30}, std::numbers::pi / 2, 5);
  long long observed = 0;
  const TrialResult r =
      run_trial(model, testing::condition("reactive"), st, 20000,
                [&](const ForagerState&) { ++observed; });
  EXPECT_TRUE(r.found_all);
  EXPECT_EQ(r.failure, Failure::none);
  EXPECT_EQ(r.patches_eaten, 1);
  EXPECT_LT(r.steps, 20000);
  EXPECT_EQ(r.steps, st.step);
  EXPECT_EQ(observed, r.steps);  // the observer sees every step
  EXPECT_EQ(st.patches_left, 0);
}

TEST(RunTrial, StepLimitEndsTheTrial) {
  const ForagerModel model(open_scenario());
  ForagerState st = model.make_state({50, 30}, std::numbers::pi / 2, 5);
  const TrialResult r = run_trial(model, testing::condition("reactive"), st, 10);
  EXPECT_FALSE(r.found_all);
  EXPECT_EQ(r.steps, 10);
  EXPECT_EQ(r.patches_eaten, 0);
  EXPECT_NE(r.failure, Failure::none);
  EXPECT_NE(r.failure, Failure::numerical);
}

TEST(RunTrial, AgentPressedAgainstBarrierFailsByStasis) {
  const ForagerModel model(walled_scenario(1.0, false));
  ForagerState st = model.make_state({50, 30}, std::numbers::pi / 2, 5);
  const TrialResult r = run_trial(model, testing::condition("reactive"), st, 3000);
  EXPECT_FALSE(r.found_all);
  EXPECT_EQ(r.steps, 3000);
  EXPECT_EQ(r.failure, Failure::stasis);
}

TEST(RunTrial, AgentTurningInCirclesFailsByCycle) {
  Scenario s = open_scenario(0.5, false);
  for (NeuronDef& n : s.network.neurons) {
    if (n.name == "LM") n.bias = 0.6;  // constant right turn: radius k_v·0.5 / (k_theta·0.2)
    if (n.name == "RM") n.bias = 0.4;
  }
  s.classify.window_steps = 2000;  // 200 s at 0.4 rad/s: about 12.7 turns
  const ForagerModel model(s);
  ForagerState st = model.make_state({50, 35}, 0.0, 5);
  const TrialResult r = run_trial(model, testing::condition("reactive"), st, 3000);
  EXPECT_FALSE(r.found_all);
  EXPECT_EQ(r.failure, Failure::cycle);
}

TEST(RunTrial, TheDefaultArenasWidestLoopIsACycle) {
  // Stasis trial 3 of seed 34 loops for ever round the upper compartment, along B1 from x = 2
  // to x = 83 and up the west wall: 81 u wide, about 40 turns in the last 20,000 steps. The
  // default loop_extent must admit a loop that spans the compartment (it was 70 u, and this
  // trial was "other").
  const ForagerModel model(paper_scenario());
  ForagerState st = model.make_state(trial_seed(34, testing::condition("stasis"), 3));
  const TrialResult r = run_trial(model, testing::condition("stasis"), st, 1'000'000);
  EXPECT_FALSE(r.found_all);
  EXPECT_EQ(r.failure, Failure::cycle);
}

TEST(RunTrial, NonFiniteStateIsANumericalFailure) {
  Scenario s = open_scenario(0.5, false);
  // LI fires at once (huge bias) and drives RI through a huge weight on top of a huge bias:
  // RI's input overflows to infinity, then its potential becomes NaN.
  for (NeuronDef& n : s.network.neurons) {
    if (n.name == "LI" || n.name == "RI") n.bias = 1e308;
  }
  s.network.synapses.push_back({"LI", "RI", 1e308, false});
  const ForagerModel model(s);
  ForagerState st = model.make_state({50, 30}, 0.0, 5);
  const TrialResult r = run_trial(model, testing::condition("reactive"), st, 1000);
  EXPECT_EQ(r.failure, Failure::numerical);
  EXPECT_FALSE(r.found_all);
  EXPECT_GE(r.fault_step, 1);
  EXPECT_LE(r.fault_step, 3);
  EXPECT_EQ(r.steps, r.fault_step);  // stops at the fault
}

TEST(RunTrial, SeededOverloadRecordsSeedAndMatchesExplicitStart) {
  const ForagerModel model(open_scenario());
  for (const Condition c : all_conditions()) {
    const TrialResult r = run_trial(model, c, 1234, 800);
    EXPECT_EQ(r.seed, 1234u);
    ForagerState st = model.make_state(1234);
    TrialResult manual = run_trial(model, c, st, 800);
    manual.seed = 1234;
    EXPECT_EQ(r, manual) << c.name();
  }
}

// Counts the states it is shown; a SparseObserver when kEvery > 0 (then it only looks at steps
// that are multiples of kEvery).
template <long long Every>
struct CountingObserver {
  static constexpr long long kEvery = Every;
  long long* seen;
  long long* last;
  void operator()(const ForagerState& s) const {
    if (s.step % kEvery != 0) return;
    ++*seen;
    *last = s.step;
  }
};
struct EveryStepObserver {
  long long* seen;
  void operator()(const ForagerState&) const { ++*seen; }
};

TEST(RunTrial, FixedPointStretchesGiveTheStepByStepState) {
  // A reactive agent pressed against the barrier reaches its fixed point; run_trial then takes
  // the steps before the classifier's window in stretches. The state, detectors included, must
  // be the one ForagerModel::step gives step by step, and so must the result.
  // The window is short and the run not long enough for the cycle detector's thresholds to
  // settle to their last bit, so a step missed or repeated would show in them.
  Scenario walled = walled_scenario(1.0, false);
  walled.classify.window_steps = 1000;
  const ForagerModel model(walled);
  const Scenario& sc = model.scenario();
  const long long cap = 20000;
  ForagerState by_hand = model.make_state({50, 30}, std::numbers::pi / 2, 5);
  ForagerState stretched = by_hand, every_step = by_hand, sparse = by_hand;
  FailureClassifier classifier(sc.classify);
  while (by_hand.step < cap) {
    model.step(testing::condition("reactive"), by_hand);
    if (by_hand.step > cap - sc.classify.window_steps)
      classifier.observe(by_hand.position, by_hand.turn);
  }
  const TrialResult expected = trial_result(by_hand, 1, classifier);
  const TrialResult r1 = run_trial(model, testing::condition("reactive"), stretched, cap);
  long long seen_all = 0, seen_sparse = 0, last = -1;
  const TrialResult r2 = run_trial(model, testing::condition("reactive"), every_step, cap,
                                   EveryStepObserver{&seen_all});
  const TrialResult r3 = run_trial(model, testing::condition("reactive"), sparse, cap,
                                   CountingObserver<1000>{&seen_sparse, &last});
  EXPECT_EQ(r1, expected);
  EXPECT_EQ(r2, expected);
  EXPECT_EQ(r3, expected);
  EXPECT_EQ(r1.failure, Failure::stasis);
  // It did reach the fixed point, so the stretches were taken.
  ForagerState probe = stretched;
  FixedPointKey key;
  key.take(probe);
  model.step(testing::condition("reactive"), probe);
  EXPECT_TRUE(key.matches(probe));
  for (const ForagerState* s : {&stretched, &every_step, &sparse}) {
    EXPECT_EQ(s->step, by_hand.step);
    EXPECT_EQ(s->position, by_hand.position);
    EXPECT_EQ(s->network.v, by_hand.network.v);
    EXPECT_EQ(s->network.net, by_hand.network.net);
    EXPECT_EQ(s->stasis.level(), by_hand.stasis.level());
    EXPECT_EQ(s->stasis.last_rate(), by_hand.stasis.last_rate());
    EXPECT_EQ(s->cycle.level(), by_hand.cycle.level());
    EXPECT_EQ(s->cycle.samples(), by_hand.cycle.samples());
    for (std::size_t i = 0; i < 3; ++i)
      EXPECT_EQ(s->cycle.threshold(i), by_hand.cycle.threshold(i));
    EXPECT_EQ(s->gate, by_hand.gate);
    EXPECT_EQ(s->chem_left, by_hand.chem_left);
    EXPECT_EQ(s->turn, by_hand.turn);
  }
  // An observer of every step sees every step; a sparse one every step it asks for.
  EXPECT_EQ(seen_all, cap);
  EXPECT_EQ(seen_sparse, cap / 1000);
  EXPECT_EQ(last, cap);
}

}  // namespace
}  // namespace unstuck
