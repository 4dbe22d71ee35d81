// The recurrence cycle detector against hand-computed values of docs/spec/recurrence.md, the
// spec's targets on synthetic streams (loops whose lap time varies by ±40 %, a multi-lap
// figure, drifts that never return, a constant stream), its refusals, and its lane-width
// instances (W = 4 and 8, portable vectors) against the width-1 one, bit for bit.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "invalid_message.hpp"
#include "lanes/prelude.hpp"
#include "unstuck/detectors.hpp"
#include "unstuck/error.hpp"
#include "unstuck/random.hpp"

// The templates with the portable lane operations, as src/core/step_portable.cpp has them
// (ops.inl first: the order matters).
#define UNSTUCK_LANES_ISA 0
#include "lanes/isa_begin.inl"
namespace unstuck::recurrence_lanes {
// clang-format off
#include "lanes/ops.inl"
#include "lanes/detectors.inl"
// clang-format on
}  // namespace unstuck::recurrence_lanes
#include "lanes/isa_end.inl"

namespace unstuck {
namespace {

using unstuck::testing::invalid_message;
constexpr double kPi = std::numbers::pi;
constexpr double kDt = DetectorParams{}.dt;  // the defaults' step
constexpr double kSmallDt = 1.0;             // small_params()' step

// Constants for hand-computed traces, at step kSmallDt.
RecurrenceParams small_params() {
  RecurrenceParams p;
  p.slots = 4;
  p.stride = 1;
  p.lag = 2.0;        // a = ⌈2 / (1·1)⌉ = 2 checks
  p.tolerance = 0.5;  // one sensor: a return is a squared distance <= 0.25
  p.excursion = 1.0;  // away beyond a squared distance of 1
  p.growth = 0.25;    // +0.25 per check with a return
  p.decay = 0.125;    // −0.125 per check without
  return p;
}

double observe1(RecurrenceDetector& d, double s) {
  return d.observe(std::vector<double>{s});
}

// ---- Hand-computed traces (dyadic values: every intermediate is exact) -----------------------

TEST(RecurrenceDetector, HandComputedTrace) {
  // The spec's arithmetic worked by hand, one sensor, a check at every sample (stride 1).
  RecurrenceDetector d(small_params(), 1, kSmallDt);
  struct Row {
    double s;
    bool found;
    double r;
  };
  const Row rows[] = {
      // k0: the first check finds the ring empty; 0 goes into slot 0 (check 0).
      {0.0, false, 0.0},
      // k1: chord 0→2; slot 0 (0, check 0) is 1 check old < a = 2. Slot 1 := 2.
      {2.0, false, 0.0},
      // k2: chord 2→4; slot 0 is 2 checks old but at squared distance 4 (> 1): it becomes
      // away, no return yet. Slot 2 := 4.
      {4.0, false, 0.0},
      // k3: chord 4→2 passes through 2 (slot 1, 2 old) at distance 0, but the stream never
      // left 2 by more than η: no return. Slot 0's distance is 4: still away. Slot 3 := 2.
      {2.0, false, 0.0},
      // k4: chord 2→0 ends at 0 = slot 0 (4 old, away): a return; slot 0 is no longer away
      // (and is then overwritten with 0, check 4). Slot 2 (4) gets away. r = 0.25.
      {0.0, true, 0.25},
      // k5: chord 0→4 passes through slot 1's 2 (t = 1/2, not away) and ends at slot 2's 4
      // (away, 3 old): a return. Slot 1 := 4 (check 5). r = 0.5.
      {4.0, true, 0.5},
      // k6: no motion (chord of length 0: t = 0). Slot 0 (0) and slot 3 (2) get away; slot 2
      // (4, not away since its return) is at distance 0: no return. Slot 2 := 4. r = 0.375.
      {4.0, false, 0.375},
      // k7: chord 4→0 returns to slot 0 (0, away, 3 old) and, at t = 1/2, to slot 3 (2, away,
      // 4 old). Slot 3 := 0. r = 0.625.
      {0.0, true, 0.625},
  };
  for (std::size_t k = 0; k < std::size(rows); ++k) {
    const double r = observe1(d, rows[k].s);
    EXPECT_EQ(d.last_return(), rows[k].found) << "k " << k;
    EXPECT_EQ(r, rows[k].r) << "k " << k;
    EXPECT_EQ(d.level(), r);
    EXPECT_EQ(d.checks(), static_cast<long long>(k) + 1);
  }
}

// The path between two checks is their chord, and a ring sample becomes "away" only once a
// whole chord is farther than η from it: the chord that starts at a sample passes through it.

TEST(RecurrenceDetector, ReturnAtExactlyTheToleranceCountsAwayAtExactlyTheExcursionDoesNot) {
  RecurrenceParams p = small_params();
  p.lag = 0.0;  // a = 0: every filled slot is old enough
  {
    // 0; 1.5; 2 (chord 1.5→2 is 1.5 > η from 0: away); 0.5: chord 2→0.5 ends exactly ε from 0.
    RecurrenceDetector d(p, 1, kSmallDt);
    for (double s : {0.0, 1.5, 2.0}) observe1(d, s);
    EXPECT_FALSE(d.last_return());
    observe1(d, 0.5);
    EXPECT_TRUE(d.last_return());
    EXPECT_EQ(d.level(), 0.25);
  }
  {
    // 0; 1; 1 (chord 1→1 is exactly η from 0: not away); 0: no return to 0.
    RecurrenceDetector d(p, 1, kSmallDt);
    for (double s : {0.0, 1.0, 1.0, 0.0}) observe1(d, s);
    EXPECT_FALSE(d.last_return());
    EXPECT_EQ(d.level(), 0.0);
  }
  {
    // The same pausing at 1.5 instead (beyond η): the return counts.
    RecurrenceDetector d(p, 1, kSmallDt);
    for (double s : {0.0, 1.0, 1.5, 1.5, 0.0}) observe1(d, s);
    EXPECT_TRUE(d.last_return());
  }
}

TEST(RecurrenceDetector, DistanceIsTheRootMeanSquareOverTheSensors) {
  // Two sensors: a return is Σ rest² <= 2·ε² = 0.5. The ring sample (0, 0) gets away at the
  // chord (2, 2)→(2.5, 2.5); the chord (2.5, 2.5)→(0.5, 0.5) then ends at rest (−0.5, −0.5),
  // Σ rest² = 0.5: a return. Ending at (0.5, 0.625) instead (Σ rest² = 0.640625) is not.
  RecurrenceParams p = small_params();
  p.lag = 0.0;
  for (const auto& [end, found] : {std::pair{0.5, true}, std::pair{0.625, false}}) {
    RecurrenceDetector d(p, 2, kSmallDt);
    d.observe(std::vector<double>{0.0, 0.0});
    d.observe(std::vector<double>{2.0, 2.0});
    d.observe(std::vector<double>{2.5, 2.5});
    d.observe(std::vector<double>{0.5, end});
    EXPECT_EQ(d.last_return(), found) << end;
  }
}

TEST(RecurrenceDetector, ReturnToTheMiddleOfTheChordCounts) {
  // 1; 3; 3 (1 is away); then the chord 3 → −1 passes 1 at t = 1/2, though neither end is near.
  RecurrenceParams p = small_params();
  p.lag = 0.0;
  RecurrenceDetector d(p, 1, kSmallDt);
  for (double s : {1.0, 3.0, 3.0, -1.0}) observe1(d, s);
  EXPECT_TRUE(d.last_return());
}

TEST(RecurrenceDetector, LagExcludesYoungSamples) {
  // 0; 2; 2 (0 is away); 0: the return to 0 is 3 checks old. It counts for a = ⌈3.0⌉ = 3, not
  // for a = ⌈3.5⌉ = 4.
  for (const auto& [lag, found] : {std::pair{3.5, false}, std::pair{3.0, true}}) {
    RecurrenceParams p = small_params();
    p.lag = lag;
    RecurrenceDetector d(p, 1, kSmallDt);
    for (double s : {0.0, 2.0, 2.0, 0.0}) observe1(d, s);
    EXPECT_EQ(d.last_return(), found) << lag;
  }
}

TEST(RecurrenceDetector, RingForgetsTheOldestSample) {
  // Two slots: 0 (check 0) gets away at check 2 and is overwritten there by 4, so the return to
  // 0 at check 3 finds only 2 and 4 in the ring. With three slots, 0 is still there.
  RecurrenceParams p = small_params();
  p.slots = 2;
  p.lag = 0.0;
  RecurrenceDetector d(p, 1, kSmallDt);
  for (double s : {0.0, 2.0, 4.0, 0.0}) observe1(d, s);
  EXPECT_FALSE(d.last_return());
  p.slots = 3;
  RecurrenceDetector e(p, 1, kSmallDt);
  for (double s : {0.0, 2.0, 4.0, 0.0}) observe1(e, s);
  EXPECT_TRUE(e.last_return());
}

TEST(RecurrenceDetector, LevelClampsToTheUnitInterval) {
  // A triangle wave 0, 2, 4, 2, ... (a = 2, growth 0.5 per check): every other check returns
  // from check 4 on, +0.5 and −0.125 in turn, up to exactly 1 and no further. Then held at 2:
  // −0.125 per check down to exactly 0.
  RecurrenceParams p = small_params();
  p.growth = 0.5;
  RecurrenceDetector d(p, 1, kSmallDt);
  std::vector<double> r;
  for (int k = 0; k < 16; ++k) r.push_back(observe1(d, std::array{0.0, 2.0, 4.0, 2.0}[k % 4]));
  const std::vector<double> expected = {0, 0,     0, 0,     0.5, 0.375, 0.875, 0.75,
                                        1, 0.875, 1, 0.875, 1,   0.875, 1,     0.875};
  EXPECT_EQ(r, expected);
  for (int k = 1; k <= 10; ++k) EXPECT_EQ(observe1(d, 2.0), std::max(0.0, 0.875 - 0.125 * k));
  EXPECT_EQ(d.level(), 0.0);
}

TEST(RecurrenceDetector, OnlyEveryStrideThSampleIsChecked) {
  // Stride 3: samples 2, 5, 8, ... are the checks; the others change nothing. The same as
  // stride 1 fed those samples alone, with dt three times as long (the same check time).
  RecurrenceParams p3;  // the defaults but the stride
  p3.stride = 3;
  p3.slots = 40;
  p3.lag = 3.0;
  p3.tolerance = 0.01;
  p3.excursion = 0.05;
  RecurrenceParams p1 = p3;
  p1.stride = 1;
  RecurrenceDetector d3(p3, 2, kDt), d1(p1, 2, 3 * kDt);
  for (int k = 0; k < 3000; ++k) {
    const double t = 0.1 * k;
    const std::vector<double> s = {0.4 + 0.1 * std::cos(2 * kPi * t / 7.0),
                                   0.3 + 0.1 * std::sin(2 * kPi * t / 7.0)};
    const double before = d3.level();
    const double r3 = d3.observe(s);
    if (k % 3 != 2) {
      ASSERT_EQ(r3, before) << "k " << k;
      continue;
    }
    ASSERT_EQ(r3, d1.observe(s)) << "k " << k;
    ASSERT_EQ(d3.last_return(), d1.last_return()) << "k " << k;
    ASSERT_EQ(d3.checks(), d1.checks());
  }
  EXPECT_GT(d3.level(), 0.5);  // the loop (7 s laps) was seen
}

// ---- Synthetic streams: the spec's targets, with the default (forager) constants --------------

// A stream of LSI-, RSI- and TS-like values that loops around a closed curve of radius `radius`
// about (0.45, 0.42), each lap taking a time drawn uniformly in [0.6, 1.4]·lap (±40 %).
std::vector<std::array<double, 3>> varying_loop(double lap, double radius, int laps,
                                                std::uint64_t seed, std::vector<long long>* ends) {
  Rng rng(seed);
  std::vector<std::array<double, 3>> out;
  const double dt = kDt;
  for (int l = 0; l < laps; ++l) {
    const auto steps = static_cast<long long>(std::lround(lap * rng.uniform(0.6, 1.4) / dt));
    for (long long k = 0; k < steps; ++k) {
      const double phi = 2 * kPi * static_cast<double>(k) / static_cast<double>(steps);
      out.push_back({0.45 + radius * std::cos(phi) + 0.25 * radius * std::cos(2 * phi + 0.3),
                     0.42 + radius * std::sin(phi), 0.0});
    }
    if (ends != nullptr) ends->push_back(static_cast<long long>(out.size()));
  }
  return out;
}

TEST(RecurrenceDetector, LoopWithLapTimeVaryingFortyPercentPassesHalfWithinThirtyLaps) {
  // Laps of 20 s to 90 s on average, small and large loops, ten draws of the lap times each.
  struct Case {
    double lap, radius;
  };
  for (const Case c :
       {Case{20, 0.01}, Case{40, 0.02}, Case{60, 0.04}, Case{80, 0.04}, Case{60, 0.1}}) {
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      std::vector<long long> ends;
      const auto stream = varying_loop(c.lap, c.radius, 30, seed, &ends);
      RecurrenceDetector d({}, 3, kDt);
      CycleDetector interval({}, 3, kDt);
      long long passed = -1;
      double c_max = 0.0;
      for (std::size_t k = 0; k < stream.size(); ++k) {
        if (d.observe(stream[k]) > 0.5 && passed < 0) passed = static_cast<long long>(k);
        c_max = std::max(c_max, interval.observe(stream[k]));
      }
      // The paper's interval test on the same stream: laps of 40 s and more rarely follow one
      // another within w = 1 s, and it stays below one half.
      if (c.lap >= 40) {
        EXPECT_LT(c_max, 0.5) << "lap " << c.lap << " seed " << seed;
      }
      ASSERT_GE(passed, 0) << "lap " << c.lap << " radius " << c.radius << " seed " << seed;
      // The lap in which it passed 0.5 (1-based), within the 30 laps.
      int lap = 1;
      while (ends[lap - 1] <= passed) ++lap;
      EXPECT_LE(lap, 30) << "lap " << c.lap << " radius " << c.radius << " seed " << seed;
    }
  }
}

// The forager's precessing orbit: a figure of three loops of 12.6, 15.0 and 35.3 s that start
// and end at one point, over and over: the sensors return lap after lap, but the intervals
// between threshold crossings repeat only every three.
std::vector<std::array<double, 3>> three_loop_figure(int figures) {
  struct Petal {
    double seconds, radius, angle;
  };
  const Petal petals[] = {{12.6, 0.005, 0.0}, {15.0, 0.008, 2.1}, {35.3, 0.04, 4.2}};
  std::vector<std::array<double, 3>> out;
  for (int f = 0; f < figures; ++f) {
    for (const Petal& p : petals) {
      const auto steps = static_cast<long long>(std::lround(p.seconds / 0.1));
      const double cx = 0.45 + p.radius * std::cos(p.angle);
      const double cy = 0.42 + p.radius * std::sin(p.angle);
      for (long long k = 0; k < steps; ++k) {
        const double phi =
            p.angle + kPi + 2 * kPi * static_cast<double>(k) / static_cast<double>(steps);
        out.push_back({cx + p.radius * std::cos(phi), cy + p.radius * std::sin(phi), 0.0});
      }
    }
  }
  return out;
}

TEST(RecurrenceDetector, MultiLapFigureIsCaught) {
  const auto stream = three_loop_figure(20);  // 20 figures of 62.9 s
  RecurrenceDetector recurrence({}, 3, kDt);
  long long passed = -1;
  for (std::size_t k = 0; k < stream.size(); ++k) {
    if (recurrence.observe(stream[k]) > 0.5 && passed < 0) passed = static_cast<long long>(k);
  }
  ASSERT_GE(passed, 0);
  EXPECT_LT(static_cast<double>(passed) * 0.1, 5 * 62.9);  // within five figures
  EXPECT_GT(recurrence.level(), 0.9);
}

TEST(RecurrenceDetector, DriftThatNeverReturnsStaysBelowOneFifth) {
  // Drifts from very slow (0.0001 /s: 0.013 over the ring's memory, almost still) to fast,
  // with wiggles on top that do not undo the drift.
  for (double v : {0.0001, 0.001, 0.01}) {
    RecurrenceDetector d({}, 3, kDt);
    double r_max = 0.0;
    for (int k = 0; k < 50'000; ++k) {
      const double t = 0.1 * k;
      const std::array<double, 3> s = {0.2 + v * t, 0.3 + 0.5 * v * t + 0.01 * std::sin(0.7 * t),
                                       0.02 * std::sin(0.13 * t)};
      r_max = std::max(r_max, d.observe(s));
    }
    EXPECT_LT(r_max, 0.2) << "drift " << v;
    EXPECT_EQ(r_max, 0.0) << "drift " << v;  // in fact no check ever finds a return
  }
}

TEST(RecurrenceDetector, ConstantStreamIsStasisNotALoop) {
  // A constant stream never leaves its state, so it never returns to it: r stays exactly 0 (the
  // stasis detector is the one that reads it, σ → 1). So does a stream that only trembles by
  // less than the excursion.
  RecurrenceDetector constant({}, 3, kDt), trembling({}, 3, kDt);
  StasisDetector stasis({}, 3, kDt);
  Rng rng(5);
  for (int k = 0; k < 100'000; ++k) {
    const std::array<double, 3> s = {0.3, 0.5, 0.0};
    EXPECT_EQ(constant.observe(s), 0.0);
    stasis.observe(s, 0.0);
    const std::array<double, 3> t = {0.3 + rng.uniform(-0.004, 0.004),
                                     0.5 + rng.uniform(-0.004, 0.004), 0.0};
    EXPECT_EQ(trembling.observe(t), 0.0);
    ASSERT_FALSE(constant.last_return());
  }
  EXPECT_EQ(constant.checks(), 100'000 / RecurrenceParams{}.stride);
  EXPECT_EQ(stasis.level(), 1.0);
}

// ---- Refusals ---------------------------------------------------------------------------------

TEST(RecurrenceDetector, ValidationNamesTheConstant) {
  auto message = [](auto change) {
    RecurrenceParams p;
    change(p);
    return invalid_message([&] { RecurrenceDetector d(p, 3, kDt); });
  };
  auto starts = [](const std::string& m, const std::string& key) {
    return m.rfind(key + ": expected", 0) == 0;
  };
  EXPECT_TRUE(starts(invalid_message([] { RecurrenceDetector d({}, 3, 0.0); }), "dt"));
  EXPECT_TRUE(starts(message([](auto& p) { p.slots = 0; }), "slots"));
  EXPECT_TRUE(starts(message([](auto& p) { p.slots = 4097; }), "slots"));
  EXPECT_TRUE(starts(message([](auto& p) { p.stride = 0; }), "stride"));
  EXPECT_TRUE(starts(message([](auto& p) { p.stride = 1'000'001; }), "stride"));
  EXPECT_TRUE(starts(message([](auto& p) { p.lag = -1; }), "lag"));
  // The ring remembers 64 · 20 · 0.1 = 128 s: a lag of that or longer is refused, with it named.
  const std::string longer = message([](auto& p) { p.lag = 128.0; });
  EXPECT_TRUE(starts(longer, "lag")) << longer;
  EXPECT_NE(longer.find("128 s"), std::string::npos) << longer;
  EXPECT_EQ(message([](auto& p) { p.lag = 127.9; }), "");
  EXPECT_TRUE(starts(message([](auto& p) { p.tolerance = 0; }), "tolerance"));
  EXPECT_TRUE(starts(message([](auto& p) { p.tolerance = -0.1; }), "tolerance"));
  EXPECT_TRUE(starts(message([](auto& p) { p.tolerance = std::nan(""); }), "tolerance"));
  EXPECT_TRUE(starts(message([](auto& p) { p.excursion = 0.0001; }), "excursion"));
  EXPECT_EQ(message([](auto& p) { p.excursion = p.tolerance; }), "");
  EXPECT_TRUE(starts(message([](auto& p) { p.growth = -1; }), "growth"));
  EXPECT_TRUE(
      starts(message([](auto& p) { p.decay = std::numeric_limits<double>::infinity(); }), "decay"));
  EXPECT_TRUE(starts(invalid_message([] { RecurrenceDetector d({}, 0, kDt); }), "sensors"));
}

TEST(RecurrenceDetector, RefusesNonFiniteSamplesAndChangesNothing) {
  RecurrenceDetector d({}, 3, kDt), reference({}, 3, kDt);
  const auto stream = varying_loop(30, 0.02, 6, 3, nullptr);
  for (std::size_t k = 0; k < stream.size(); ++k) {
    if (k % 97 == 5) {
      const double bad[] = {std::nan(""), std::numeric_limits<double>::infinity(),
                            -std::numeric_limits<double>::infinity()};
      std::array<double, 3> s = stream[k];
      s[k % 3] = bad[k % 3];
      const std::string m = invalid_message([&] { d.observe(s); });
      EXPECT_EQ(m.rfind("sensor " + std::to_string(k % 3) + ": expected a finite value", 0), 0u)
          << m;
      EXPECT_NE(invalid_message([&] { d.observe(std::vector<double>{0.1, 0.2}); }), "");
    }
    ASSERT_EQ(d.observe(stream[k]), reference.observe(stream[k])) << "k " << k;
    ASSERT_EQ(d.checks(), reference.checks());
  }
  EXPECT_GT(d.level(), 0.0);
}

// ---- Lane widths: the W-lane instance gives each lane the width-1 bits ------------------------

// The template's whole state, for one lane (the struct RecurrenceDetector keeps) or W
// (ArrayLanes: vector types are never template arguments, see lanes/vectors.hpp), and its
// working space.
struct OneState : RecurrenceState {
  std::vector<double> work;
  OneState(const RecurrenceParams& p, std::size_t n) : work(n) {
    last.assign(n, 0.0);
    ring.assign(static_cast<std::size_t>(p.slots) * n, 0.0);
    ring_ready.assign(static_cast<std::size_t>(p.slots), 0);
    ring_away.assign(static_cast<std::size_t>(p.slots), 0);
  }
  template <class Count>
  void update(const RecurrenceParams& p, const double* in, Count count) {
    recurrence_lanes::recurrence_update<1>(p, kDt, *this, work.data(), in, -1, count);
  }
};

template <int W>
struct LanesState : BasicRecurrenceState<ArrayLanes<W>> {
  using O = recurrence_lanes::Ops<W>;
  RealLanes<W> work;
  LanesState(const RecurrenceParams& p, std::size_t n) : work(n) {
    this->last = RealLanes<W>(n);
    this->ring = RealLanes<W>(static_cast<std::size_t>(p.slots) * n);
    this->ring_ready = IntLanes<W>(static_cast<std::size_t>(p.slots));
    this->ring_away = IntLanes<W>(static_cast<std::size_t>(p.slots));
  }
  template <class Count>
  void update(const RecurrenceParams& p, const typename O::Real* in, typename O::Int on,
              Count count) {
    recurrence_lanes::recurrence_update<W>(p, kDt, *this, work.data(), in, on, count);
  }
};

std::uint64_t bits(double x) {
  return std::bit_cast<std::uint64_t>(x);
}

// Lane l's sample k: a different stream per lane (loops of several sizes and lap times, a
// drift, a constant, a loop of varying amplitude), `n` sensors. `slow` stretches time and
// shrinks the loops, for constants that resolve only slower loops.
double lane_sample(int l, long long k, std::size_t i, std::size_t n, double slow) {
  const double t = 0.1 * static_cast<double>(k) / slow;
  const double a = 1.0 / slow;
  const double phase = 0.7 * static_cast<double>(i);
  switch (l % 6) {
    case 0:
      return 0.4 + a * 0.05 * std::cos(2 * kPi * t / (9.0 + static_cast<double>(i)) + phase);
    case 1:
      return 0.4 + a * 0.1 * std::sin(2 * kPi * t / (5.0 + std::sin(0.01 * t)) + phase);
    case 2:
      return 0.1 + 0.001 * t * static_cast<double>(i + 1);
    case 3:
      return 0.25 * static_cast<double>(i);
    case 4:
      return 0.3 + a * 0.02 * std::sin(2 * kPi * t / (13.0 + 4.0 * std::sin(0.003 * t))) +
             a * 0.01 * std::cos(3.0 * t / static_cast<double>(n));
    default:
      return 0.5 + a * 0.08 * std::cos(2 * kPi * t / 6.0 + phase) * std::sin(0.05 * t);
  }
}

template <int W, class Count>
void expect_lanes_match_width_one(const RecurrenceParams& p, std::size_t n, Count count,
                                  long long steps, double slow = 1.0) {
  using O = recurrence_lanes::Ops<W>;
  LanesState<W> lanes(p, n);
  std::vector<OneState> ones;
  std::vector<RecurrenceDetector> classes;
  for (int l = 0; l < W; ++l) {
    ones.emplace_back(p, n);
    classes.emplace_back(p, n, kDt);
  }
  RealLanes<W> in(n);
  std::vector<double> one(n), r_max(W, 0.0);
  for (long long k = 0; k < steps; ++k) {
    typename O::Int on{};
    for (int l = 0; l < W; ++l) {
      // Lane 0 takes every sample; the others skip some, as lanes whose sample was not finite.
      on[l] = (l == 0 || (k * 7 + l * 3) % 11 != 0) ? -1 : 0;
      for (std::size_t i = 0; i < n; ++i) in[i][l] = lane_sample(l, k, i, n, slow);
    }
    lanes.update(p, in.data(), on, count);
    for (int l = 0; l < W; ++l) {
      if (on[l] == 0) continue;
      for (std::size_t i = 0; i < n; ++i) one[i] = in[i][l];
      ones[static_cast<std::size_t>(l)].update(p, one.data(), count);
      classes[static_cast<std::size_t>(l)].observe(one);
    }
    for (int l = 0; l < W; ++l) {
      const OneState& o = ones[static_cast<std::size_t>(l)];
      const RecurrenceDetector& c = classes[static_cast<std::size_t>(l)];
      ASSERT_EQ(bits(lanes.r[l]), bits(o.r)) << "lane " << l << " k " << k;
      ASSERT_EQ(bits(lanes.r[l]), bits(c.level())) << "lane " << l << " k " << k;
      ASSERT_EQ(lanes.last_return[l] != 0, c.last_return()) << "lane " << l << " k " << k;
      ASSERT_EQ(lanes.checks[l], c.checks()) << "lane " << l << " k " << k;
      r_max[static_cast<std::size_t>(l)] = std::max(r_max[static_cast<std::size_t>(l)], o.r);
      ASSERT_EQ(lanes.phase[l], o.phase);
      ASSERT_EQ(lanes.pos[l], o.pos);
      for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(bits(lanes.last[i][l]), bits(o.last[i]));
      if (k % 50 != 0) continue;  // the whole ring now and then
      for (std::size_t j = 0; j < o.ring.size(); ++j)
        ASSERT_EQ(bits(lanes.ring[j][l]), bits(o.ring[j])) << "lane " << l << " slot " << j;
      for (std::size_t j = 0; j < o.ring_ready.size(); ++j) {
        ASSERT_EQ(lanes.ring_ready[j][l], o.ring_ready[j]) << "lane " << l << " slot " << j;
        ASSERT_EQ(lanes.ring_away[j][l], o.ring_away[j]) << "lane " << l << " slot " << j;
      }
    }
  }
  // The streams exercise both outcomes: some lane's r passed one half, some lane's stayed 0.
  int high = 0, zero = 0;
  for (int l = 0; l < W; ++l) {
    high += r_max[static_cast<std::size_t>(l)] > 0.5;
    zero += r_max[static_cast<std::size_t>(l)] == 0.0;
  }
  EXPECT_GT(high, 0);
  EXPECT_GT(zero, 0);
}

RecurrenceParams quick_params() {
  // A short ring that wraps often, checks every third sample.
  RecurrenceParams p;
  p.slots = 16;
  p.stride = 3;
  p.lag = 2.0;
  p.tolerance = 0.004;
  p.excursion = 0.02;
  p.growth = 0.05;
  p.decay = 0.02;
  return p;
}

TEST(RecurrenceLanes, FourLanesGiveEachLaneTheWidthOneBits) {
  expect_lanes_match_width_one<4>(quick_params(), 3, std::integral_constant<std::size_t, 3>{},
                                  20'000);
  expect_lanes_match_width_one<4>(quick_params(), 2, std::size_t{2}, 20'000);
}

TEST(RecurrenceLanes, EightLanesGiveEachLaneTheWidthOneBits) {
  expect_lanes_match_width_one<8>(quick_params(), 3, std::integral_constant<std::size_t, 3>{},
                                  20'000);
  expect_lanes_match_width_one<8>(RecurrenceParams{}, 3, std::integral_constant<std::size_t, 3>{},
                                  40'000, 6.0);
  expect_lanes_match_width_one<8>(quick_params(), 5, std::size_t{5}, 10'000);
}

}  // namespace
}  // namespace unstuck
