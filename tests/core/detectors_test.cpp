// Stasis detector, cycle detector and gate against hand-computed values of
// ../shared/spec/detectors.md, plus synthetic streams: a fixed point, a limit cycle, a random
// walk.
#include "unstuck/detectors.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "invalid_message.hpp"
#include "unstuck/error.hpp"
#include "unstuck/random.hpp"

namespace unstuck {
namespace {

using unstuck::testing::invalid_message;

// ---- Stasis: hand-computed trace (dyadic numbers, so every value is exact) ----------------

TEST(StasisDetector, HandComputedTrace) {
  // dt 0.5, k1 0.2 (decrement 0.1), k2 0.4 (increment 0.2), tau_s 0.5, two sensors.
  StasisDetector d({0.2, 0.4, 0.5}, 2, 0.5);
  struct Row {
    double a, b, reward, rate, sigma;
  };
  const Row rows[] = {
      {0.0, 0.0, 0.0, 0.0, 0.0},       // k=0: nothing happens
      {0.125, 0.125, 0.0, 0.25, 0.2},  // rate 0.25/(2·0.5) = 0.25 < 0.5: grows by k2·dt
      {0.125, 0.125, 0.0, 0.0, 0.4},   // unchanged: grows
      {0.625, 0.625, 0.0, 1.0, 0.3},   // rate 1.0 >= 0.5: fades by k1·dt
      {0.625, 1.125, 0.0, 0.5, 0.2},   // rate == tau_s exactly: "not below", so it fades
      {0.625, 1.125, 1.0, 0.0, 0.0},   // reward: reset to 0 although input is unchanging
      {0.625, 1.125, 0.0, 0.0, 0.2},   // grows again
      {5.0, -3.0, -2.0, 8.5, 0.0},     // any nonzero reward (here negative) resets
      {5.0, -3.0, 0.0, 0.0, 0.2},     {5.0, -3.0, 0.0, 0.0, 0.4},
  };
  for (std::size_t k = 0; k < std::size(rows); ++k) {
    const Row& r = rows[k];
    const double sigma = d.observe(std::vector<double>{r.a, r.b}, r.reward);
    EXPECT_NEAR(sigma, r.sigma, 1e-15) << "k " << k;
    EXPECT_EQ(d.level(), sigma);
    EXPECT_NEAR(d.last_rate(), r.rate, 1e-15) << "k " << k;
  }
}

TEST(StasisDetector, FirstSampleRewardIsIgnored) {
  StasisDetector d({0.2, 0.4, 0.5}, 1, 0.5);
  EXPECT_EQ(d.observe(std::vector<double>{1.0}, 1.0), 0.0);
  EXPECT_NEAR(d.observe(std::vector<double>{1.0}, 0.0), 0.2, 1e-15);
}

TEST(StasisDetector, ClampsToUnitInterval) {
  StasisDetector d({0.2, 0.4, 0.5}, 1, 0.5);
  d.observe(std::vector<double>{0.0}, 0.0);
  for (int k = 1; k <= 20; ++k) {
    const double sigma = d.observe(std::vector<double>{0.0}, 0.0);
    EXPECT_NEAR(sigma, std::min(1.0, 0.2 * k), 1e-12) << "k " << k;
    EXPECT_LE(sigma, 1.0);
  }
  EXPECT_EQ(d.level(), 1.0);
  // Changing input: fades by 0.1 per step, down to exactly 0, never below.
  for (int k = 1; k <= 20; ++k) {
    const double sigma = d.observe(std::vector<double>{k % 2 ? 1.0 : 0.0}, 0.0);
    EXPECT_NEAR(sigma, std::max(0.0, 1.0 - 0.1 * k), 1e-12) << "k " << k;
    EXPECT_GE(sigma, 0.0);
  }
  EXPECT_EQ(d.level(), 0.0);
}

TEST(StasisDetector, RateIsMeanAbsoluteChangePerSecond) {
  // Signs cancel in a plain sum but not in the sum of absolute values.
  StasisDetector d({0.0, 0.0, 0.0}, 4, 0.25);
  d.observe(std::vector<double>{0, 0, 0, 0}, 0.0);
  d.observe(std::vector<double>{1, -1, 0.5, -0.5}, 0.0);
  EXPECT_NEAR(d.last_rate(), 3.0 / (4 * 0.25), 1e-15);
}

// ---- Cycle: hand-computed traces ------------------------------------------------------------

TEST(CycleDetector, FirstSampleSetsThresholds) {
  CycleDetector d({0.5, 0.01, 1.0, 1.0}, 3, 0.1);
  EXPECT_EQ(d.observe(std::vector<double>{0.3, -0.7, 2.5}), 0.0);
  EXPECT_EQ(d.threshold(0), 0.3);
  EXPECT_EQ(d.threshold(1), -0.7);
  EXPECT_EQ(d.threshold(2), 2.5);
  EXPECT_EQ(d.last_hits(), 0);
}

TEST(CycleDetector, ThresholdAdaptsAfterEachSample) {
  // alpha_tau·dt = 0.5: tau <- tau + 0.5 (s - tau).
  CycleDetector d({0.5, 0.0, 1.0, 1.0}, 1, 1.0);
  const double s[] = {0.0, 1.0, 0.0, 1.0, 0.0};
  const double tau[] = {0.0, 0.5, 0.25, 0.625, 0.3125};
  for (int k = 0; k < 5; ++k) {
    d.observe(std::vector<double>{s[k]});
    EXPECT_EQ(d.threshold(0), tau[k]) << "k " << k;
  }
}

TEST(CycleDetector, HandComputedTraceWithFixedThreshold) {
  // alpha_tau = 0 keeps tau at s_0 = 0.5; dt 1, k3 0.125 (decay 0.125/step), k4 0.5 (a hit adds
  // 0.5 - 0.125 = 0.375 net), w 1.5.
  CycleDetector d({0.0, 0.125, 0.5, 1.5}, 1, 1.0);
  struct Row {
    double s;
    int hits;
    double c;
  };
  const Row rows[] = {
      {0.5, 0, 0.0},    // k=0: tau = 0.5
      {0.0, 0, 0.0},    // 1
      {1.0, 0, 0.0},    // 2: event 1 (no earlier events)
      {0.0, 0, 0.0},    // 3
      {1.0, 0, 0.0},    // 4: event 2 (one interval: needs two previous events)
      {0.0, 0, 0.0},    // 5
      {1.0, 1, 0.375},  // 6: event 3: intervals 2 and 2 -> similar
      {0.0, 0, 0.25},   // 7: decays
      {0.0, 0, 0.125},  // 8
      {0.0, 0, 0.0},    // 9
      {0.0, 0, 0.0},    // 10: clamped at 0
      {1.0, 0, 0.0},    // 11: interval 5 after 2: |5 - 2| = 3 >= 1.5
      {0.0, 0, 0.0},    // 12
      {1.0, 0, 0.0},    // 13: interval 2 after 5: 2 - 5 = -3 < 1.5 but |-3| >= 1.5
      {0.0, 0, 0.0},    // 14
      {1.0, 1, 0.375},  // 15: interval 2 after 2
      {1.0, 0, 0.25},   // 16: still above: no event without a crossing
      {0.5, 0, 0.125},  // 17: falls to the threshold: not an upward crossing
      {0.0, 0, 0.0},    // 18
      {0.5, 0, 0.0},    // 19: s >= tau counts as a crossing: event, interval 4 after 2
      {0.0, 0, 0.0},    // 20
      {0.5, 0, 0.0},    // 21: event, interval 2 after 4: |2 - 4| = 2 >= 1.5
      {0.0, 0, 0.0},    // 22
      {0.5, 1, 0.375},  // 23: interval 2 after 2
      {0.0, 0, 0.25},   // 24
      {0.0, 0, 0.125},  // 25
      {0.5, 1, 0.5},    // 26: interval 3 after 2: |1| < 1.5 -> similar
      {0.0, 0, 0.375},  // 27
      {0.0, 0, 0.25},   // 28
      {0.0, 0, 0.125},  // 29
      {0.0, 0, 0.0},    // 30
      {0.5, 0, 0.0},    // 31: interval 5 after 3: |2| >= 1.5
  };
  for (std::size_t k = 0; k < std::size(rows); ++k) {
    const double c = d.observe(std::vector<double>{rows[k].s});
    EXPECT_EQ(d.last_hits(), rows[k].hits) << "k " << k;
    EXPECT_EQ(c, rows[k].c) << "k " << k;
    EXPECT_EQ(d.level(), c);
    EXPECT_EQ(d.threshold(0), 0.5);
  }
}

TEST(CycleDetector, IntervalDifferenceEqualToWindowIsNotSimilar) {
  // Events at 2, 4, 7: intervals 2 and 3 differ by exactly w = 1: not < w.
  CycleDetector d({0.0, 0.0, 0.5, 1.0}, 1, 1.0);
  const double s[] = {0.5, 0, 1, 0, 1, 0, 0, 1};
  for (double v : s) d.observe(std::vector<double>{v});
  EXPECT_EQ(d.last_hits(), 0);
  EXPECT_EQ(d.level(), 0.0);
}

TEST(CycleDetector, HitsFromSeveralSensorsAddUpAndClampAtOne) {
  // Two sensors with the same square wave: each periodic event counts once per sensor.
  CycleDetector d({0.0, 0.125, 0.5, 1.5}, 2, 1.0);
  const double s[] = {0.5, 0, 1, 0, 1, 0, 1, 0, 1};
  const double expected_c[] = {0, 0, 0, 0, 0, 0, 0.875, 0.75, 1.0};  // 0.75 + 0.875 -> 1
  const int expected_hits[] = {0, 0, 0, 0, 0, 0, 2, 0, 2};
  for (std::size_t k = 0; k < std::size(s); ++k) {
    const double c = d.observe(std::vector<double>{s[k], s[k]});
    EXPECT_EQ(d.last_hits(), expected_hits[k]) << "k " << k;
    EXPECT_EQ(c, expected_c[k]) << "k " << k;
  }
  EXPECT_LE(d.level(), 1.0);
}

TEST(CycleDetector, ThresholdIsUpdatedAfterTheCrossingTest) {
  // With alpha_tau·dt = 1 the threshold becomes the last sample, so "previous < tau" never
  // holds and the spec's detector sees no event in any signal. Updating the threshold before
  // the test would instead see an event on every rise.
  CycleDetector d({1.0, 0.0, 1.0, 100.0}, 1, 1.0);
  for (int k = 0; k < 200; ++k) {
    // Dyadic values, so that tau + 1·(s − tau) is exactly s in floating point.
    d.observe(std::vector<double>{0.25 * (k % 5) - 0.5 * (k % 3)});
    ASSERT_EQ(d.last_hits(), 0) << "k " << k;
  }
  EXPECT_EQ(d.level(), 0.0);
}

TEST(CycleDetector, EventTestUsesThresholdOfBeforeTheSample) {
  // Adaptive threshold (alpha_tau·dt = 0.5) tracking a square wave between -1 and -0.4: each
  // rise crosses the threshold as it stood before the sample, which then moves toward it.
  CycleDetector d({0.5, 0.0, 1.0, 10.0}, 1, 1.0);
  const double s[] = {0.0, -1.0, -0.4, -1.0, -0.4, -1.0, -0.4};
  // tau: 0, -0.5, -0.45, -0.725, -0.5625, -0.78125, -0.590625
  // events at k = 2 (prev -1 < -0.5 <= -0.4), 4 (-1 < -0.725 <= -0.4), 6 (-1 < -0.78125):
  // the third event (k=6) has intervals 2 and 2: one hit.
  const int hits[] = {0, 0, 0, 0, 0, 0, 1};
  const double tau[] = {0, -0.5, -0.45, -0.725, -0.5625, -0.78125, -0.590625};
  for (std::size_t k = 0; k < std::size(s); ++k) {
    d.observe(std::vector<double>{s[k]});
    EXPECT_EQ(d.last_hits(), hits[k]) << "k " << k;
    EXPECT_NEAR(d.threshold(0), tau[k], 1e-15) << "k " << k;
  }
  EXPECT_EQ(d.level(), 1.0);  // k4 · dt = 1 per hit
}

// ---- Gate -------------------------------------------------------------------------------------

TEST(Gate, HandComputedValues) {
  const GateParams g{4.0, 0.5, 2.0};
  EXPECT_EQ(gate_weight(g, 0.0, 0.0), 0.0);
  EXPECT_EQ(gate_weight(g, 0.4, 0.25), 4.0 * 0.0625);   // sigma < tau_sigma: base = c
  EXPECT_EQ(gate_weight(g, 0.49, 0.0), 0.0);            // stasis alone below tau_sigma
  EXPECT_EQ(gate_weight(g, 0.5, 0.25), 4.0 * 0.0625);   // at tau_sigma: adds 0
  EXPECT_EQ(gate_weight(g, 0.75, 0.0), 4.0 * 0.25);     // (0.75-0.5)/0.5 = 0.5, squared
  EXPECT_EQ(gate_weight(g, 0.75, 0.25), 4.0 * 0.5625);  // base 0.75
  EXPECT_EQ(gate_weight(g, 1.0, 0.0), 4.0);             // full stasis: w_max
  EXPECT_EQ(gate_weight(g, 1.0, 0.5), 4.0);             // base 1.5 capped at 1
  EXPECT_EQ(gate_weight(g, 0.0, 1.0), 4.0);             // full cyclic level: w_max
  EXPECT_EQ(gate_weight(g, 0.9, 0.9), 4.0);             // capped
}

TEST(Gate, ExponentLambda) {
  EXPECT_EQ(gate_weight({4.0, 0.5, 1.0}, 0.75, 0.0), 2.0);
  EXPECT_EQ(gate_weight({4.0, 0.5, 0.5}, 0.0, 0.25), 2.0);
  EXPECT_NEAR(gate_weight({2.0, 0.5, 3.0}, 0.0, 0.5), 0.25, 1e-15);
  EXPECT_NEAR(gate_weight({1.0, 0.0, 1.7}, 0.3, 0.0), std::pow(0.3, 1.7), 1e-15);
  // tau_sigma = 0: any stasis counts.
  EXPECT_EQ(gate_weight({1.0, 0.0, 1.0}, 0.5, 0.0), 0.5);
}

TEST(Gate, MonotoneInBothLevelsAndBounded) {
  const GateParams g{3.0, 0.3, 1.5};
  for (int i = 0; i <= 20; ++i) {
    for (int j = 0; j <= 20; ++j) {
      const double sigma = i / 20.0, c = j / 20.0;
      const double w = gate_weight(g, sigma, c);
      EXPECT_GE(w, 0.0);
      EXPECT_LE(w, g.w_max);
      if (i > 0) {
        EXPECT_GE(w, gate_weight(g, (i - 1) / 20.0, c));
      }
      if (j > 0) {
        EXPECT_GE(w, gate_weight(g, sigma, (j - 1) / 20.0));
      }
    }
  }
}

// ---- Synthetic streams with the default (forager) parameters ---------------------------------

TEST(Detectors, FixedPointRaisesStasisToOne) {
  const StasisParams sp;
  const CycleParams cp;
  const double dt = DetectorParams{}.dt;
  ASSERT_GT(sp.k2, 0.0);
  StasisDetector stasis(sp, 3, dt);
  CycleDetector cycle(cp, 3, dt);
  const std::vector<double> s{0.2, 0.7, 0.0};
  const long long to_full = static_cast<long long>(std::ceil(1.0 / (sp.k2 * dt))) + 1;
  for (long long k = 0; k < 2 * to_full; ++k) {
    stasis.observe(s, 0.0);
    cycle.observe(s);
  }
  EXPECT_EQ(stasis.level(), 1.0);
  EXPECT_EQ(cycle.level(), 0.0);  // no events in a constant signal
  // The gate then opens fully on stasis alone.
  const GateParams g;
  EXPECT_EQ(gate_weight(g, stasis.level(), 0.0), g.w_max);
}

TEST(Detectors, LimitCycleRaisesCyclicLevel) {
  const StasisParams sp;
  const CycleParams cp;
  const double dt = DetectorParams{}.dt;
  // A sinusoid whose period P is long against dt (so events are resolved) and short against
  // the threshold's time constant 1/alpha_tau; the gain per period k4·dt must beat the loss k3·P.
  const double P = 40 * dt;
  ASSERT_LT(P * cp.alpha_tau, 0.5) << "default alpha_tau too fast for this test's period";
  ASSERT_LT(cp.k3 * P, cp.k4 * dt) << "default k3/k4 cannot build up on a period of " << P;
  ASSERT_LT(dt, cp.window);
  StasisDetector stasis(sp, 3, dt);
  CycleDetector cycle(cp, 3, dt);
  double max_sigma = 0.0;
  const int steps = 200 * 40;
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    const double w = 2 * std::numbers::pi / P;
    const std::vector<double> s{0.5 + 0.4 * std::sin(w * t), 0.5 + 0.4 * std::sin(w * t + 1.0),
                                0.3 + 0.2 * std::sin(w * t + 2.0)};
    stasis.observe(s, 0.0);
    cycle.observe(s);
    max_sigma = std::max(max_sigma, stasis.level());
  }
  EXPECT_GT(cycle.level(), 0.9);
  EXPECT_LT(max_sigma, 0.1);  // a moving signal is no stasis
}

TEST(Detectors, SmoothRandomWalkRaisesNeither) {
  // A random walk of the sensors' rate of change (positions integrate a damped random velocity),
  // as the forager's slow sensory integrators produce. Its rate of change is kept well above
  // tau_s; its threshold crossings come at irregular intervals.
  const StasisParams sp;
  const CycleParams cp;
  const GateParams gp;
  const double dt = DetectorParams{}.dt;
  const double a = 20.0 * std::max(sp.tau_s, 1e-3);
  double max_sigma = 0.0, max_c = 0.0, sum_c = 0.0;
  long long n = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Rng rng(seed);
    StasisDetector stasis(sp, 3, dt);
    CycleDetector cycle(cp, 3, dt);
    std::vector<double> s(3, 0.5), v(3, 0.0);
    for (int k = 0; k < 20000; ++k) {
      for (int i = 0; i < 3; ++i) {
        v[i] = 0.9 * v[i] + rng.uniform(-a, a);
        s[i] += v[i] * dt;
      }
      stasis.observe(s, 0.0);
      cycle.observe(s);
      if (k > 100) max_sigma = std::max(max_sigma, stasis.level());
      max_c = std::max(max_c, cycle.level());
      sum_c += cycle.level();
      ++n;
    }
  }
  EXPECT_LT(max_sigma, gp.tau_sigma);
  EXPECT_LT(max_c, 0.5);
  EXPECT_LT(sum_c / static_cast<double>(n), 0.05);
}

// ---- Validation ------------------------------------------------------------------------------

TEST(Detectors, ValidationNamesTheParameter) {
  auto stasis_error = [](double dt, StasisParams p) {
    return invalid_message([&] { StasisDetector d(p, 1, dt); });
  };
  auto cycle_error = [](double dt, CycleParams p) {
    return invalid_message([&] { CycleDetector d(p, 1, dt); });
  };
  auto gate_error = [](GateParams p) { return invalid_message([&] { p.validate(); }); };
  auto starts_with = [](const std::string& m, const std::string& name) {
    return m.rfind(name + ":", 0) == 0;
  };
  EXPECT_TRUE(starts_with(stasis_error(0.0, {0.1, 0.1, 0.1}), "dt"));
  EXPECT_TRUE(starts_with(stasis_error(-0.1, {0.1, 0.1, 0.1}), "dt"));
  EXPECT_TRUE(starts_with(stasis_error(0.1, {-1.0, 0.1, 0.1}), "k1"));
  EXPECT_TRUE(starts_with(stasis_error(0.1, {0.1, -1.0, 0.1}), "k2"));
  EXPECT_TRUE(starts_with(stasis_error(0.1, {0.1, 0.1, -1.0}), "tau_s"));
  EXPECT_TRUE(starts_with(stasis_error(0.1, {std::nan(""), 0.1, 0.1}), "k1"));
  EXPECT_TRUE(stasis_error(0.1, {0.0, 0.0, 0.0}).empty());  // zeros are valid

  EXPECT_TRUE(starts_with(cycle_error(0.0, {0.1, 0.1, 0.1, 1.0}), "dt"));
  EXPECT_TRUE(starts_with(cycle_error(0.1, {-0.1, 0.1, 0.1, 1.0}), "alpha_tau"));
  EXPECT_TRUE(starts_with(cycle_error(0.1, {10.5, 0.1, 0.1, 1.0}), "alpha_tau"));  // ·dt > 1
  EXPECT_TRUE(cycle_error(0.1, {10.0, 0.1, 0.1, 1.0}).empty());                    // ·dt = 1
  EXPECT_TRUE(starts_with(cycle_error(0.1, {0.1, -0.1, 0.1, 1.0}), "k3"));
  EXPECT_TRUE(starts_with(cycle_error(0.1, {0.1, 0.1, -0.1, 1.0}), "k4"));
  EXPECT_TRUE(starts_with(cycle_error(0.1, {0.1, 0.1, 0.1, 0.0}), "window"));
  EXPECT_TRUE(starts_with(cycle_error(0.1, {0.1, 0.1, 0.1, INFINITY}), "window"));

  EXPECT_TRUE(starts_with(gate_error({-1.0, 0.5, 2.0}), "w_max"));
  EXPECT_TRUE(starts_with(gate_error({1.0, 1.0, 2.0}), "tau_sigma"));
  EXPECT_TRUE(starts_with(gate_error({1.0, -0.1, 2.0}), "tau_sigma"));
  EXPECT_TRUE(starts_with(gate_error({1.0, 0.5, 0.0}), "lambda"));
  EXPECT_TRUE(gate_error({0.0, 0.0, 0.1}).empty());

  EXPECT_NE(invalid_message([] { StasisDetector d(StasisParams{}, 0, 0.1); }).find("sensors"),
            std::string::npos);
  EXPECT_NE(invalid_message([] { CycleDetector d(CycleParams{}, 0, 0.1); }).find("sensors"),
            std::string::npos);
}

TEST(Detectors, RefuseBadSamples) {
  StasisDetector stasis(StasisParams{}, 2, 0.1);
  CycleDetector cycle(CycleParams{}, 2, 0.1);
  EXPECT_NE(invalid_message([&] { stasis.observe(std::vector<double>{1.0}, 0.0); }).find("2"),
            std::string::npos);
  EXPECT_FALSE(invalid_message([&] { cycle.observe(std::vector<double>{1, 2, 3}); }).empty());
  const std::string m = invalid_message([&] {
    stasis.observe(std::vector<double>{1.0, std::nan("")}, 0.0);
  });
  EXPECT_NE(m.find("sensor 1"), std::string::npos) << m;
  EXPECT_NE(invalid_message([&] {
              stasis.observe(std::vector<double>{1, 1}, INFINITY);
            }).find("reward"),
            std::string::npos);
  EXPECT_FALSE(invalid_message([&] { cycle.observe(std::vector<double>{INFINITY, 0}); }).empty());
}

TEST(Detectors, RepeatedObservationEqualsObservingOneByOne) {
  // From states partway through a varying stream, k more copies of one sample: observe_repeatedly
  // gives the bits k observe() calls give (levels, rates, thresholds, clock). 400,000 copies of
  // a sample with a 0 take a threshold into the subnormal numbers, where it stalls (checked
  // below) and observe_repeatedly skips the updates that change nothing.
  for (const std::array<double, 3> held :
       {std::array<double, 3>{0.25, 0.75, 0.125}, std::array<double, 3>{0.25, 0.0, 0.125}})
    for (const long long times : {1LL, 2LL, 7LL, 5000LL, 400000LL}) {
      const StasisParams sp;
      const CycleParams cp;
      const double dt = 0.1;
      StasisDetector s1(sp, 3, dt), s2(sp, 3, dt);
      CycleDetector c1(cp, 3, dt), c2(cp, 3, dt);
      for (int k = 0; k < 300; ++k) {
        const std::array<double, 3> x = {std::sin(0.3 * k), 0.5 + 0.4 * std::cos(0.11 * k),
                                         0.01 * k};
        const double reward = k % 97 == 0 ? 1.0 : 0.0;
        s1.observe(x, reward);
        s2.observe(x, reward);
        c1.observe(x);
        c2.observe(x);
      }
      for (long long k = 0; k < times; ++k) {
        s1.observe(held, 0.0);
        c1.observe(held);
      }
      EXPECT_EQ(s2.observe_repeatedly(held, 0.0, times), s1.level());
      EXPECT_EQ(c2.observe_repeatedly(held, times), c1.level());
      EXPECT_EQ(s2.level(), s1.level()) << times;
      EXPECT_EQ(s2.last_rate(), s1.last_rate()) << times;
      EXPECT_EQ(c2.level(), c1.level()) << times;
      EXPECT_EQ(c2.samples(), c1.samples()) << times;
      EXPECT_EQ(c2.last_hits(), c1.last_hits()) << times;
      for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(c2.threshold(i), c1.threshold(i)) << times;
      if (held[1] == 0.0 && times == 400000) {
        EXPECT_GT(c1.threshold(1), 0.0);                                 // stalled short of 0 ...
        EXPECT_LT(c1.threshold(1), std::numeric_limits<double>::min());  // ... below the normals
      }
    }
}

TEST(Detectors, RepeatedObservationRefusesBadSamplesLikeOne) {
  StasisDetector stasis(StasisParams{}, 3, 0.1);
  CycleDetector cycle(CycleParams{}, 3, 0.1);
  const std::array<double, 3> nan_sample{0.0, NAN, 0.0}, zeros{0.0, 0.0, 0.0},
      inf_sample{INFINITY, 0.0, 0.0};
  EXPECT_THROW(stasis.observe_repeatedly(nan_sample, 0.0, 10), InvalidInput);
  EXPECT_THROW(stasis.observe_repeatedly(zeros, INFINITY, 10), InvalidInput);
  EXPECT_THROW(cycle.observe_repeatedly(inf_sample, 10), InvalidInput);
}

// A detector restored from another's state continues as the original, bit for bit; a state of
// another shape, or a level out of range, is refused naming the field.
TEST(Detectors, ARestoredStateContinuesBitForBit) {
  RecurrenceParams rp;
  rp.slots = 8;
  rp.stride = 3;
  rp.lag = 1.0;
  StasisParams sp;
  CycleParams cp;
  StasisDetector s(sp, 2, 0.1), s2(sp, 2, 0.1);
  CycleDetector c(cp, 2, 0.1), c2(cp, 2, 0.1);
  RecurrenceDetector r(rp, 2, 0.1), r2(rp, 2, 0.1);
  // A loop of 12 samples, a multiple of the stride: the ring holds the sample one lap back
  // (1.2 s old: past the lag, within the 2.4 s memory), so the recurrence level rises too.
  auto sample = [&](int k) {
    const double t = 2.0 * std::numbers::pi * (k % 12) / 12.0;
    return std::array<double, 2>{std::sin(t), std::cos(t)};
  };
  int k = 0;
  for (; k < 400; ++k) {
    const auto x = sample(k);
    s.observe(x, 0.0);
    c.observe(x);
    r.observe(x);
  }
  s2.restore(s.state());
  c2.restore(c.state());
  r2.restore(r.state());
  for (; k < 800; ++k) {
    const auto x = sample(k);
    ASSERT_EQ(s.observe(x, k % 97 == 0 ? 1.0 : 0.0), s2.observe(x, k % 97 == 0 ? 1.0 : 0.0)) << k;
    ASSERT_EQ(c.observe(x), c2.observe(x)) << k;
    ASSERT_EQ(r.observe(x), r2.observe(x)) << k;
  }
  EXPECT_GT(c.level(), 0.0);  // the cycle was seen, so the comparison is not vacuous
  EXPECT_GT(r.level(), 0.0);

  StasisState bad = s.state();
  bad.previous.push_back(0.0);
  EXPECT_NE(invalid_message([&] { s2.restore(bad); }).find("stasis.previous: expected 2 values"),
            std::string::npos);
  CycleState low = c.state();
  low.c = -0.5;
  EXPECT_NE(invalid_message([&] { c2.restore(low); }).find("cycle.c"), std::string::npos);
  RecurrenceState ring = r.state();
  ring.ring.pop_back();
  EXPECT_NE(invalid_message([&] { r2.restore(ring); }).find("recurrence.ring"), std::string::npos);
  RecurrenceState pos = r.state();
  pos.pos = rp.slots;
  EXPECT_NE(invalid_message([&] { r2.restore(pos); }).find("recurrence.pos"), std::string::npos);
}

}  // namespace
}  // namespace unstuck
