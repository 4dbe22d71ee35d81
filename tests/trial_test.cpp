// Trials: the failure classifier on synthetic paths, and run_trial on small built-in scenarios
// (found all, step limit, stuck at a barrier, looping, numerical fault).
#include "unstuck/trial.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "test_scenarios.hpp"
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
  const TrialResult r = run_trial(model, Condition::reactive, st, 20000,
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
  const TrialResult r = run_trial(model, Condition::reactive, st, 10);
  EXPECT_FALSE(r.found_all);
  EXPECT_EQ(r.steps, 10);
  EXPECT_EQ(r.patches_eaten, 0);
  EXPECT_NE(r.failure, Failure::none);
  EXPECT_NE(r.failure, Failure::numerical);
}

TEST(RunTrial, AgentPressedAgainstBarrierFailsByStasis) {
  const ForagerModel model(walled_scenario(1.0, false));
  ForagerState st = model.make_state({50, 30}, std::numbers::pi / 2, 5);
  const TrialResult r = run_trial(model, Condition::reactive, st, 3000);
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
  const TrialResult r = run_trial(model, Condition::reactive, st, 3000);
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
  const TrialResult r = run_trial(model, Condition::reactive, st, 1000);
  EXPECT_EQ(r.failure, Failure::numerical);
  EXPECT_FALSE(r.found_all);
  EXPECT_GE(r.fault_step, 1);
  EXPECT_LE(r.fault_step, 3);
  EXPECT_EQ(r.steps, r.fault_step);  // stops at the fault
}

TEST(RunTrial, SeededOverloadRecordsSeedAndMatchesExplicitStart) {
  const ForagerModel model(open_scenario());
  for (const Condition c : kAllConditions) {
    const TrialResult r = run_trial(model, c, 1234, 800);
    EXPECT_EQ(r.seed, 1234u);
    ForagerState st = model.make_state(1234);
    TrialResult manual = run_trial(model, c, st, 800);
    manual.seed = 1234;
    EXPECT_EQ(r, manual) << condition_name(c);
  }
}

}  // namespace
}  // namespace unstuck
