// The escape strategies from the field (docs/strategies.md, src/core/lanes/strategies.inl):
// each one's behaviour with known answers, stepped through ForagerModel::step (the width-1
// instance of the step; forager_batch_test checks the lanes against it).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "condition_names.hpp"
#include "time_steps.hpp"
#include "unstuck/forager.hpp"
#include "unstuck/trial.hpp"

namespace unstuck {
namespace {

// A scenario whose body never moves by its own motors (k_v = 0): it stays where it starts,
// away from food, so no reward ever comes and every move is a strategy's.
Scenario held_still() {
  Scenario s = paper_scenario();
  s.body.k_v = 0.0;
  return s;
}

// A free start in the open middle of the paper arena, with room to move 6 u to the right.
ForagerState open_start(const ForagerModel& model, double heading, std::uint64_t seed) {
  for (double x = 40.0; x < 60.0; x += 1.0) {
    for (double y = 40.0; y < 60.0; y += 1.0) {
      if (model.is_free({x, y}, 1.0) && model.is_free({x + 6.0, y}, 1.0) &&
          model.is_free({x - 4.0, y}, 1.0))
        return model.make_state({x, y}, heading, seed);
    }
  }
  ADD_FAILURE() << "no open start";
  return model.make_state({50, 50}, heading, seed);
}

std::uint64_t bits(double x) {
  return std::bit_cast<std::uint64_t>(x);
}

// What the progress-recovery strategy did at one step: 0 nothing, else the rung's action (1
// clear, 2 spin, 3 wait, 4 back up).
struct Phase {
  int kind = 0;
  long long steps = 0;
};

// The rung a step started (its action), from the counts of rungs started; 0 if none.
int started(const ForagerState& before, const ForagerState& after) {
  const auto& a = before.strategy;
  const auto& b = after.strategy;
  if (b.fired_clear != a.fired_clear) return 1;
  if (b.fired_spin != a.fired_spin) return 2;
  if (b.fired_wait != a.fired_wait) return 3;
  if (b.fired_backup != a.fired_backup) return 4;
  return 0;
}

TEST(ProgressRecovery, AHeldBodyRunsTheRoundRobinAfterTheAllowanceUntilItsRetriesRunOut) {
  const ForagerModel model(held_still());
  const StrategyParams::ProgressRecovery& p = model.scenario().strategies.progress_recovery;
  ASSERT_EQ(p.time, 10.0);  // 100 steps of 0.1 s
  ASSERT_EQ(p.retries, 6);
  ASSERT_FALSE(p.reset_on_progress);
  const Condition c = testing::condition("progress+recovery");
  ForagerState s = open_start(model, 0.3, 1);
  std::vector<Phase> phases;
  int kind = 0;
  for (int k = 0; k < 1000; ++k) {
    const ForagerState before = s;
    model.step(c, s);
    if (const int r = started(before, s)) kind = r;
    // Acting this step: an action under way after it, or one that ended with it (which asks
    // for a new baseline).
    const bool acting = s.strategy.action != 0 || s.strategy.base_step == -1;
    const int now = acting ? kind : 0;
    if (phases.empty() || phases.back().kind != now) phases.push_back({now, 0});
    ++phases.back().steps;
    const double dx = s.position.x - before.position.x, dy = s.position.y - before.position.y;
    if (now == 2) {  // spin: in place, 1.57 rad in 16 steps at 1 rad/s
      EXPECT_EQ(bits(s.turn), bits(1.57 / 16.0)) << k;
      EXPECT_EQ(dx, 0.0);
      EXPECT_EQ(dy, 0.0);
    } else if (now == 4) {  // back up: 0.05 u a step (0.05 m/s), against the heading
      EXPECT_EQ(s.turn, 0.0) << k;
      EXPECT_NEAR(std::hypot(dx, dy), 0.05, 1e-12) << k;
      EXPECT_LT(dx * s.heading_dir.x + dy * s.heading_dir.y, 0.0) << k;
    } else {  // clear, wait, or the motors alone, which cannot move the body
      if (now == 1 || now == 3) {  // standing still
        EXPECT_EQ(s.turn, 0.0) << k;
      }
      EXPECT_EQ(dx, 0.0) << k;
      EXPECT_EQ(dy, 0.0) << k;
    }
  }
  // The allowance (100 steps) without progress, then a rung; the next rung after the next
  // allowance (backing up 3 u is no progress against a 5 u radius); round robin over clear
  // (a step), spin, wait and back up (3 u at 0.5 u/s: 60 steps); after 6 rungs that succeeded,
  // no more: the retries ran out and no reward came.
  const std::vector<std::pair<int, long long>> expected = {
      {0, 100}, {1, 1},  {0, 100}, {2, 16}, {0, 100}, {3, 50}, {0, 100},
      {4, 60},  {0, 100}, {1, 1},  {0, 100}, {2, 16}, {0, 256}};
  ASSERT_EQ(phases.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(phases[i].kind, expected[i].first) << "phase " << i;
    EXPECT_EQ(phases[i].steps, expected[i].second) << "phase " << i;
  }
  EXPECT_EQ(s.strategy.fired_clear, 2);
  EXPECT_EQ(s.strategy.fired_spin, 2);
  EXPECT_EQ(s.strategy.fired_wait, 1);
  EXPECT_EQ(s.strategy.fired_backup, 1);
  EXPECT_EQ(s.strategy.rung_failures, 0);
  EXPECT_EQ(s.strategy.gave_up, 1);
  EXPECT_EQ(s.strategy.retries, 6);
  EXPECT_EQ(s.strategy.base_step, -2);  // waiting for a reward
  // The trial's result carries the counts.
  const TrialResult r = run_trial(model, c, s, s.step);
  EXPECT_EQ(r.rungs, (std::array<long long, 4>{2, 2, 1, 1}));
  EXPECT_EQ(r.gave_up, 1);
}

// After 250 held steps: the clear (step 100) and the spin (steps 201-216) are over, a wait is
// next. Then a move of 6 u (> 5 u) from the baseline: progress, at the next step.
ForagerState moved_after_a_spin(const ForagerModel& model, Condition c, long long& moved_at) {
  ForagerState s = open_start(model, 0.0, 2);
  for (int k = 0; k < 250; ++k) model.step(c, s);
  EXPECT_EQ(s.strategy.action, 0);
  EXPECT_EQ(s.strategy.rung, 2);
  s.position.x += 6.0;
  moved_at = s.step;
  model.step(c, s);
  return s;
}

// The step the next rung starts and its action.
std::pair<long long, long long> next_rung(const ForagerModel& model, Condition c,
                                          ForagerState& s) {
  for (int k = 0; k < 300; ++k) {
    const ForagerState before = s;
    model.step(c, s);
    if (const int r = started(before, s)) return {s.step - 1, r};
  }
  return {-1, 0};
}

TEST(ProgressRecovery, ProgressResetsTheBaselineNotTheRoundRobin) {
  const ForagerModel model(held_still());
  const Condition c = testing::condition("progress+recovery");
  long long moved_at = 0;
  ForagerState s = moved_after_a_spin(model, c, moved_at);
  EXPECT_EQ(s.strategy.rung, 2) << "Nav2's RoundRobin is not reset by progress";
  EXPECT_EQ(s.strategy.base_step, moved_at);
  EXPECT_EQ(bits(s.strategy.base_x), bits(s.position.x));
  const auto [first, action] = next_rung(model, c, s);
  EXPECT_EQ(first, moved_at + 100);  // the allowance counted from the progress
  EXPECT_EQ(action, 3);              // and the round robin goes on: a wait
}

TEST(ProgressRecovery, WithResetOnProgressMoveBasesLadderStartsAgain) {
  Scenario sc = held_still();
  sc.strategies.progress_recovery.reset_on_progress = true;
  const ForagerModel model(sc);
  const Condition c = testing::condition("progress+recovery");
  long long moved_at = 0;
  ForagerState s = moved_after_a_spin(model, c, moved_at);
  EXPECT_EQ(s.strategy.rung, 0);
  const auto [first, action] = next_rung(model, c, s);
  EXPECT_EQ(first, moved_at + 100);
  EXPECT_EQ(action, 1);  // the ladder from its first rung
}

TEST(ProgressRecovery, ABackUpIntoAWallFailsAndTheNextRungRunsAtOnce) {
  Scenario sc = held_still();
  sc.body.k_theta = 0.0;  // nor turned by its motors: it keeps its back to the wall
  const ForagerModel model(sc);
  const Condition c = testing::condition("progress+recovery");
  // Facing away from the left wall, 0.2 u from touching it: a back-up is blocked at once.
  double x = -1, y = -1;
  for (double v = 10.0; v < 90.0 && y < 0; v += 1.0) {
    for (double u = 0.0; u < 20.0; u += 0.05) {
      if (model.is_free({u, v}, 0.0)) {
        if (model.is_free({u + 6.0, v}, 0.0)) {
          x = u + 0.2;
          y = v;
        }
        break;
      }
    }
  }
  ASSERT_GE(y, 0.0) << "no place with its back to a wall";
  ForagerState s = model.make_state({x, y}, 0.0, 4);
  s.strategy.rung = 3;  // the back-up is next
  long long backup_steps = 0, start = -1;
  for (int k = 0; k < 200; ++k) {
    model.step(c, s);
    if (s.strategy.action == 4) {
      ++backup_steps;
      if (start < 0) start = s.step - 1;
    }
  }
  EXPECT_EQ(start, 100);
  EXPECT_EQ(s.strategy.fired_backup, 1);
  EXPECT_EQ(s.strategy.rung_failures, 1);
  EXPECT_LT(backup_steps, 10) << "stopped long before its 60 steps";
  EXPECT_EQ(s.strategy.fired_clear, 1) << "the round robin's next rung, at once";
  EXPECT_EQ(s.strategy.retries, 1) << "the failed rung is no retry; the clear is";
}

TEST(ProgressRandomTurn, AfterTheAllowanceATurnInPlaceThenAStraightDrive) {
  const ForagerModel model(held_still());
  const StrategyParams::ProgressRandomTurn& p = model.scenario().strategies.progress_random_turn;
  ASSERT_EQ(p.time, 10.0);
  const Condition c = testing::condition("progress+random-turn");
  ForagerState s = open_start(model, 0.3, 5);
  for (int k = 0; k < 100; ++k) {
    model.step(c, s);
    EXPECT_EQ(s.strategy.action, 0) << k;
  }
  model.step(c, s);  // step 100: the allowance is over, the turn starts
  ASSERT_EQ(s.strategy.fired_spin, 1);
  const long long n = s.strategy.action == 1 ? s.strategy.action_left + 1 : 1;
  const double angle = s.strategy.turn_step * static_cast<double>(n);
  EXPECT_GE(angle, -std::numbers::pi);
  EXPECT_LT(angle, std::numbers::pi);
  EXPECT_EQ(n, std::max<long long>(1, std::llround(std::abs(angle) / 0.1)));  // 1 rad/s
  double turned = s.turn;
  for (long long k = 1; k < n; ++k) {
    const ForagerState before = s;
    model.step(c, s);
    EXPECT_EQ(s.position.x, before.position.x);  // in place
    turned += s.turn;
  }
  EXPECT_NEAR(turned, angle, 1e-12);
  ASSERT_EQ(s.strategy.action, 2);
  // The drive: 5 s at 4.8 u/s, straight ahead (0.48 u a step, or less against a barrier).
  for (int k = 0; k < 50; ++k) {
    const ForagerState before = s;
    model.step(c, s);
    EXPECT_EQ(s.turn, 0.0) << k;
    const double dx = s.position.x - before.position.x, dy = s.position.y - before.position.y;
    EXPECT_LE(std::hypot(dx, dy), 0.48 + 1e-12) << k;
    EXPECT_GE(dx * before.heading_dir.x + dy * before.heading_dir.y, 0.0) << k;
  }
  EXPECT_EQ(s.strategy.action, 0);
  EXPECT_EQ(s.strategy.base_step, -1);  // a new baseline next
}

TEST(ProgressRandomTurn, TheTurnsAreUniform) {
  // An allowance and a drive of one step each: a recovery every few steps. 2,000 turns into 10
  // bins of [−π, π): χ² with 9 degrees of freedom below 27.88 (p = 0.001).
  Scenario sc = held_still();
  sc.strategies.progress_random_turn.time = sc.dt;
  sc.strategies.progress_random_turn.drive_time = sc.dt;
  const ForagerModel model(sc);
  const Condition c = testing::condition("progress+random-turn");
  ForagerState s = open_start(model, 0.0, 6);
  std::vector<int> bins(10, 0);
  int draws = 0;
  while (draws < 2000) {
    const long long before = s.strategy.fired_spin;
    model.step(c, s);
    if (s.strategy.fired_spin == before) continue;
    const long long n = s.strategy.action == 1 ? s.strategy.action_left + 1 : 1;
    const double angle = s.strategy.turn_step * static_cast<double>(n);
    const int bin = static_cast<int>((angle + std::numbers::pi) / (2 * std::numbers::pi) * 10);
    ASSERT_GE(bin, 0);
    ASSERT_LT(bin, 10);
    ++bins[static_cast<std::size_t>(bin)];
    ++draws;
  }
  double chi2 = 0;
  for (int b : bins) chi2 += (b - 200.0) * (b - 200.0) / 200.0;
  EXPECT_LT(chi2, 27.88);
}

TEST(ProgressRecovery, ABodyThatKeepsMovingIsNeverRecovered) {
  // The chemotaxis circuit alone moves the body; in the open it covers 5 u well within 10 s, so
  // the checker, which watches the pose only, never fires while it moves.
  const ForagerModel model(paper_scenario());
  const Condition c = testing::condition("progress+recovery");
  ForagerState s = open_start(model, 0.0, 3);
  for (int k = 0; k < 60; ++k) {
    model.step(c, s);
    EXPECT_EQ(s.strategy.action, 0) << k;
  }
}

// The gate after each of `steps` steps.
std::vector<double> gates(const ForagerModel& model, Condition c, ForagerState& s, int steps) {
  std::vector<double> out;
  for (int k = 0; k < steps; ++k) {
    model.step(c, s);
    out.push_back(s.gate);
  }
  return out;
}

TEST(RewardTimeout, NoRewardForTheTimeOpensTheGateAtItsWeightForTheDuration) {
  const ForagerModel model(held_still());
  const StrategyParams::RewardTimeout& p = model.scenario().strategies.reward_timeout;
  ASSERT_EQ(p.time, 20.0);
  ASSERT_EQ(p.duration, 10.0);
  const Condition c = testing::condition("reward-timeout");
  ForagerState s = open_start(model, 0.0, 4);
  const std::vector<double> g = gates(model, c, s, 1000);
  // Open after 200 steps without reward, for 100 steps; the clock restarts as it closes.
  for (int k = 0; k < 1000; ++k) {
    const bool open = (k >= 199 && k < 299) || (k >= 499 && k < 599) || (k >= 799 && k < 899);
    EXPECT_EQ(g[static_cast<std::size_t>(k)], open ? p.weight : 0.0) << "after step " << k;
  }
  EXPECT_EQ(p.weight, model.scenario().detectors.gate.w_max);
}

TEST(RewardTimeout, ARewardClosesTheGateAndRestartsTheClock) {
  const ForagerModel model(held_still());
  const Condition c = testing::condition("reward-timeout");
  ForagerState s = open_start(model, 0.0, 5);
  std::vector<double> g = gates(model, c, s, 250);
  ASSERT_EQ(g.back(), 8.0);  // open since step 199
  // Onto a patch's rim: the body tastes food at its next step.
  const PatchState& patch = s.patches[0];
  s.position = {patch.center.x + patch.radius + model.scenario().body.radius - 0.5,
                patch.center.y};
  model.step(c, s);
  ASSERT_EQ(s.taste, 1.0);
  EXPECT_EQ(s.gate, 0.0);
  // Back in the open, no reward: the gate opens 200 steps after the reward's step.
  const long long reward_step = s.step - 1;
  s.position = open_start(model, 0.0, 5).position;
  for (int k = 0; k < 400; ++k) {
    model.step(c, s);
    ASSERT_EQ(s.taste, 0.0);
    const long long at = s.step - 1;
    const bool open = at >= reward_step + 200 && at < reward_step + 300;
    EXPECT_EQ(s.gate, open ? 8.0 : 0.0) << "after step " << at;
  }
}

// The flights of a Lévy walk of a held body (no reward ever), in steps, `n` of them.
std::vector<long long> flights(const Scenario& scenario, std::size_t n, long long* first) {
  const ForagerModel model(scenario);
  const Condition c = testing::condition("levy");
  ForagerState s = open_start(model, 0.0, 6);
  std::vector<long long> out;
  *first = -1;
  while (out.size() < n) {
    const long long planned = s.strategy.next_turn;
    model.step(c, s);
    const long long k = s.step - 1;
    if (s.strategy.next_turn != planned) {  // a reorientation at step k
      EXPECT_TRUE(planned < 0 || planned == k);
      if (*first < 0) *first = k;
      out.push_back(s.strategy.next_turn - k);
    }
  }
  return out;
}

// Pearson's χ² of flight times (steps) against the truncated power law P(l) ∝ l^−mu on
// [lmin, lmax] that the walk draws from, l turned into steps as trunc(l / (v dt) + 0.5): a count
// n has P(n <= m) = F((m + 0.5) v dt). Over bins of counts [edges[i], edges[i + 1]).
double chi_square(const std::vector<long long>& n, double mu, double lmin, double lmax,
                  double step_length) {
  const auto cdf = [&](double l) {
    if (l <= lmin) return 0.0;
    if (l >= lmax) return 1.0;
    const double a = std::pow(lmin, 1 - mu), b = std::pow(lmax, 1 - mu);
    return (a - std::pow(l, 1 - mu)) / (a - b);
  };
  const std::vector<long long> edges = {1, 6, 8, 11, 15, 21, 31, 51, 81, 121, 1000000};
  double chi2 = 0;
  for (std::size_t i = 0; i + 1 < edges.size(); ++i) {
    const double p = cdf((static_cast<double>(edges[i + 1] - 1) + 0.5) * step_length) -
                     cdf((static_cast<double>(edges[i] - 1) + 0.5) * step_length);
    double seen = 0;
    for (long long v : n) seen += v >= edges[i] && v < edges[i + 1] ? 1 : 0;
    const double expected = p * static_cast<double>(n.size());
    EXPECT_GT(expected, 5.0) << "bin " << i;
    chi2 += (seen - expected) * (seen - expected) / expected;
  }
  return chi2;
}

TEST(Levy, FlightTimesFollowThePowerLawCutOffAtTheArenaSize) {
  // 20,000 flights; 10 bins, 9 degrees of freedom: χ² > 27.88 has probability 0.001 under the
  // law. The walk starts 10 s (100 steps) into the quiet. mu = 2.5 (a --set away) is told from 2.
  constexpr double kCritical = 27.88;
  Scenario s = held_still();
  const StrategyParams::Levy& p = s.strategies.levy;
  const double step_length = p.speed * s.dt, lmax = std::max(s.arena.width, s.arena.height);
  long long first = 0;
  const std::vector<long long> two = flights(s, 20000, &first);
  EXPECT_EQ(first, 100);
  for (long long v : two) {
    EXPECT_GE(v, static_cast<long long>(p.min_length / step_length + 0.5));
    EXPECT_LE(v, static_cast<long long>(lmax / step_length + 0.5));
  }
  EXPECT_LT(chi_square(two, 2.0, p.min_length, lmax, step_length), kCritical);
  s.strategies.levy.mu = 2.5;
  const std::vector<long long> steeper = flights(s, 20000, &first);
  EXPECT_LT(chi_square(steeper, 2.5, p.min_length, lmax, step_length), kCritical);
  EXPECT_GT(chi_square(steeper, 2.0, p.min_length, lmax, step_length), 10 * kCritical);
  EXPECT_GT(chi_square(two, 2.5, p.min_length, lmax, step_length), 10 * kCritical);
}

TEST(Levy, AReorientationIsAUniformTurnAndARewardStopsTheWalk) {
  const ForagerModel model(held_still());
  const ForagerModel reactive_model(held_still());
  const Condition c = testing::condition("levy");
  ForagerState s = open_start(model, 0.0, 7);
  // The turn of a reorientation step, less the motors' (the same state stepped as reactive).
  std::vector<double> turns;
  for (int k = 0; k < 200000 && turns.size() < 4000; ++k) {
    ForagerState twin = s;
    const long long planned = s.strategy.next_turn;
    model.step(c, s);
    if (s.strategy.next_turn != planned) {
      reactive_model.step(testing::condition("reactive"), twin);
      turns.push_back(s.turn - twin.turn);
    }
  }
  ASSERT_EQ(turns.size(), 4000u);
  double mean = 0, mean_abs = 0;
  for (double t : turns) {
    EXPECT_GE(t, -std::numbers::pi - 1e-9);
    EXPECT_LT(t, std::numbers::pi + 1e-9);
    mean += t / 4000;
    mean_abs += std::abs(t) / 4000;
  }
  // Uniform on [−π, π): mean 0, mean |t| π/2, sd of the means π/√(3·4000) and about 0.9/√4000.
  EXPECT_NEAR(mean, 0.0, 4 * std::numbers::pi / std::sqrt(3.0 * 4000));
  EXPECT_NEAR(mean_abs, std::numbers::pi / 2, 4 * 0.91 / std::sqrt(4000.0));
  // A reward (the body on a patch's rim) stops the walk.
  const PatchState& patch = s.patches[0];
  s.position = {patch.center.x + patch.radius + model.scenario().body.radius - 0.5,
                patch.center.y};
  model.step(c, s);
  ASSERT_EQ(s.taste, 1.0);
  EXPECT_EQ(s.strategy.next_turn, -1);
  EXPECT_EQ(s.strategy.quiet_since, s.step);
}

TEST(AvoidPast, TheSteeringCurrentTurnsTheBodyDownTheCountGradient) {
  const ForagerModel model(paper_scenario());
  const StrategyParams::AvoidPast& p = model.scenario().strategies.avoid_past;
  const ForagerModel::VisitGrid& grid = model.visit_grid();
  ASSERT_EQ(grid.columns, 20);
  ASSERT_EQ(grid.rows, 20);
  const ForagerModel::Wiring& w = model.wiring();
  const Condition avoid = testing::condition("avoid-past");
  const Condition reactive = testing::condition("reactive");
  // Counts rising to the right (+x) by 1 s per column: ∇count = (1/cell, 0) everywhere.
  for (const double heading : {std::numbers::pi / 2, -std::numbers::pi / 2, 0.0}) {
    ForagerState s = open_start(model, heading, 8);
    for (std::int64_t y = 0; y < grid.rows; ++y)
      for (std::int64_t x = 0; x < grid.columns; ++x)
        s.strategy.visits[static_cast<std::size_t>(y * grid.columns + x)] =
            static_cast<double>(x);
    ForagerState twin = s;
    const Vec2 at = s.position;
    model.step(avoid, s);
    model.step(reactive, twin);
    // Heading down the screen (+y), the right-hand side is −x, down the gradient: a right
    // turn, current into LM, out of RM; heading up, a left turn; heading along it, none.
    const double expected = heading > 1 ? p.gain / p.cell : heading < -1 ? -p.gain / p.cell : 0;
    EXPECT_NEAR(s.network.net[w.lm] - twin.network.net[w.lm], expected, 1e-12) << heading;
    EXPECT_NEAR(s.network.net[w.rm] - twin.network.net[w.rm], -expected, 1e-12) << heading;
    // The body's own cell counted the step.
    const std::size_t own = static_cast<std::size_t>(
        static_cast<std::int64_t>(std::floor(at.y / p.cell)) * grid.columns +
        static_cast<std::int64_t>(std::floor(at.x / p.cell)));
    EXPECT_EQ(s.strategy.visits[own],
              static_cast<double>(own % static_cast<std::size_t>(grid.columns)) +
                  model.scenario().dt);
  }
}

TEST(AvoidPast, AHeldBodyTurnsToFaceAwayFromItsOwnCell) {
  // Held at (x, y) inside its cell, the body's own count grows: the gradient of the counts
  // between the four cell centres around it points to its own cell's centre, and the steering
  // current (bounded by max_current) turns it to face the other way, down the gradient.
  const ForagerModel model(held_still());
  const StrategyParams::AvoidPast& p = model.scenario().strategies.avoid_past;
  const ForagerModel::Wiring& w = model.wiring();
  const Condition avoid = testing::condition("avoid-past");
  // 1.5 u up and left of its cell's centre, in the middle of the four centres around it: away
  // from the own cell is −3π/4 (the gradient there is (1, 1) · count · 0.7 / cell).
  const Vec2 open = open_start(model, 0.0, 9).position;
  const double cx = (std::floor(open.x / p.cell) + 0.5) * p.cell;
  const double cy = (std::floor(open.y / p.cell) + 0.5) * p.cell;
  ASSERT_TRUE(model.is_free({cx - 1.5, cy - 1.5}, 1.0));
  ForagerState s = model.make_state({cx - 1.5, cy - 1.5}, std::numbers::pi / 2, 9);
  for (int k = 0; k < 3000; ++k) {
    ForagerState twin = s;
    model.step(avoid, s);
    model.step(testing::condition("reactive"), twin);
    EXPECT_LE(std::abs(s.network.net[w.lm] - twin.network.net[w.lm]), p.max_current + 1e-12);
  }
  double total = 0;
  for (double v : s.strategy.visits) total += v;
  EXPECT_NEAR(total, 300.0, 1e-9);  // every step counted, in the one cell
  const double away = -3 * std::numbers::pi / 4;
  double off = s.heading - away;
  off = std::remainder(off, 2 * std::numbers::pi);
  EXPECT_LT(std::abs(off), 0.35) << "heading " << s.heading << ", away " << away;
}

// steps_of is std::max(1, std::llround(seconds / dt)) without the library call: the same
// value on the halves (which llround rounds away from zero), their neighbours one ulp either
// side, whole numbers, quotients below 1, random ones over twenty decades and the scenario's
// own constants; 2^60 steps ("never") from 2^60 up and for an infinite quotient.
TEST(StepsOf, IsLlroundsNearestStepAtLeastOne) {
  const auto expected = [](double seconds, double dt) {
    return std::max<std::int64_t>(1, std::llround(seconds / dt));
  };
  std::vector<double> xs;
  for (double k = 0.0; k < 5000.0; k += 1.0) {
    for (const double x : {k, k + 0.5}) {
      xs.push_back(x);
      xs.push_back(std::nextafter(x, 0.0));
      xs.push_back(std::nextafter(x, 1e300));
    }
  }
  for (const double x : {0x1p52 - 0.5, 0x1p52, 0x1p52 + 1.0, 0x1p53 + 2.0, 0x1p59 + 0x1p8,
                         std::nextafter(0x1p60, 0.0), 4.9e-324, 1e-300})
    xs.push_back(x);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> decade(-6.0, 14.0);
  for (int i = 0; i < 200000; ++i) xs.push_back(std::pow(10.0, decade(rng)));
  for (const double x : xs) ASSERT_EQ(steps_of(x, 1.0), expected(x, 1.0)) << x;
  const Scenario s = paper_scenario();
  const StrategyParams& st = s.strategies;
  for (const double seconds :
       {st.progress_recovery.time, st.progress_recovery.spin_angle / st.progress_recovery.spin_rate,
        st.progress_recovery.wait_time,
        st.progress_recovery.backup_length / st.progress_recovery.backup_speed,
        st.reward_timeout.time, st.reward_timeout.duration, st.progress_random_turn.time,
        st.progress_random_turn.drive_time, st.levy.time})
    EXPECT_EQ(steps_of(seconds, s.dt), expected(seconds, s.dt)) << seconds;
  constexpr std::int64_t never = std::int64_t{1} << 60;
  EXPECT_EQ(steps_of(0x1p60, 1.0), never);
  EXPECT_EQ(steps_of(1e300, 1e-300), never);
  EXPECT_EQ(steps_of(std::numeric_limits<double>::infinity(), 1.0), never);
}

}  // namespace
}  // namespace unstuck
