// fit_detectors (docs/spec/fitting.md) on synthetic streams whose answer is known: normal running
// (i.i.d. noise, random walks, smooth drifts, the forager's productive sensors) stays within the
// false-alarm budget on recordings the fit never saw; a stream that stops changing is flagged
// within the stated detection time; jittered loops and looped replays of normal data are
// flagged; and the same streams in other units and at other step durations give the same flags.
#include "unstuck/fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "unstuck/conditions.hpp"
#include "unstuck/error.hpp"
#include "unstuck/evaluation.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/forager.hpp"

namespace unstuck {
namespace {

constexpr std::size_t kSensors = 4;
constexpr double kBudget = 0.01;

// A small portable generator (splitmix64; Box-Muller normals), so the streams are the same on
// every standard library.
struct Rng {
  std::uint64_t s;
  double uniform() {
    s += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = s;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }
  double normal() {
    const double a = uniform(), b = uniform();
    return std::sqrt(-2.0 * std::log(a + 1e-300)) * std::cos(6.283185307179586 * b);
  }
};

enum class Kind { iid, walk, smooth };
std::string name_of(Kind k) {
  return k == Kind::iid ? "iid" : k == Kind::walk ? "walk" : "smooth";
}

// steps × kSensors of normal running, one sample every dt (the streams' statistics per step do
// not depend on dt, so a stream at another dt is the same sequence of samples).
std::vector<double> normal_stream(Kind kind, std::size_t steps, std::uint64_t seed) {
  Rng rng{seed};
  std::vector<double> v(steps * kSensors);
  for (std::size_t i = 0; i < kSensors; ++i) {
    double x = 0.0, a = 0.0, b = 0.0;
    const double alpha = 1.0 / 200.0;  // smooth: two low-pass stages of 200 steps
    for (std::size_t k = 0; k < steps; ++k) {
      double value = 0.0;
      switch (kind) {
        case Kind::iid:
          value = rng.normal();
          break;
        case Kind::walk:
          x += 0.01 * rng.normal();
          value = x;
          break;
        case Kind::smooth:
          a += alpha * (rng.normal() * std::sqrt(2.0 / alpha) - a);
          b += alpha * (a - b);
          value = b + 0.001 * rng.normal();
          break;
      }
      v[k * kSensors + i] = value;
    }
  }
  return v;
}

FitResult fit_one(const std::vector<double>& v, double dt, double detection_time,
                  const std::vector<double>& reward = {}) {
  FitOptions o;
  o.false_alarm_rate = kBudget;
  o.detection_time = detection_time;
  const Recording r{v, reward};
  return fit_detectors({&r, 1}, kSensors, dt, o);
}

// The first step at or after `from` at which any detector flags (level above 0.5), counted from
// `from`; -1 if none does.
long long first_flag(const DetectorParams& p, const std::vector<double>& v, std::size_t from,
                     double level = 0.5) {
  StasisDetector a(p.stasis, kSensors, p.dt);
  CycleDetector b(p.cycle, kSensors, p.dt);
  RecurrenceDetector c(p.recurrence, kSensors, p.dt);
  const std::size_t steps = v.size() / kSensors;
  for (std::size_t k = 0; k < steps; ++k) {
    const std::span<const double> s{v.data() + k * kSensors, kSensors};
    const bool flagged =
        (a.observe(s, 0.0) > level) | (b.observe(s) > level) | (c.observe(s) > level);
    if (k >= from && flagged) return static_cast<long long>(k - from);
  }
  return -1;
}

// The first `from` steps of v, then the sample at from − 1 held for `hold` steps.
std::vector<double> then_constant(const std::vector<double>& v, std::size_t from,
                                  std::size_t hold) {
  std::vector<double> out(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(from * kSensors));
  for (std::size_t k = 0; k < hold; ++k)
    for (std::size_t i = 0; i < kSensors; ++i) out.push_back(v[(from - 1) * kSensors + i]);
  return out;
}

constexpr std::size_t kSteps = 200'000;
constexpr double kDt = 0.1;
constexpr double kDetection = 60.0;  // s: 600 steps

class FitKnownAnswers : public ::testing::TestWithParam<Kind> {};

TEST_P(FitKnownAnswers, NormalRunningStaysWithinTheBudgetOnUnseenRecordings) {
  const std::vector<double> v = normal_stream(GetParam(), kSteps, 1);
  const FitResult f = fit_one(v, kDt, kDetection);
  EXPECT_TRUE(f.report.reached) << f.report.message;
  EXPECT_LE(f.report.held_out.any.rate, kBudget);
  EXPECT_GT(f.report.held_out.any.steps, 0);
  EXPECT_LE(f.report.held_out.any.low, f.report.held_out.any.rate);
  EXPECT_GE(f.report.held_out.any.high, f.report.held_out.any.rate);
  // A fresh recording of the same kind of running, from another seed.
  const std::vector<double> fresh = normal_stream(GetParam(), kSteps, 2);
  const Recording r{fresh, {}};
  const FlagRates rates = flag_rates(f.params, {&r, 1}, kSensors, 0.5, kDetection);
  EXPECT_LE(rates.any.rate, kBudget) << name_of(GetParam());
  // The unfitted defaults (the forager's) on the same stream, for contrast: an alarm
  // that never stops on noise and walks.
  if (GetParam() != Kind::smooth) {
    DetectorParams defaults;
    defaults.dt = kDt;
    const FlagRates d = flag_rates(defaults, {&r, 1}, kSensors, 0.5, kDetection);
    EXPECT_GT(d.any.rate, 0.5) << name_of(GetParam());
  }
}

TEST_P(FitKnownAnswers, AStreamThatStopsIsFlaggedWithinTheDetectionTime) {
  const std::vector<double> v = normal_stream(GetParam(), kSteps, 1);
  const FitResult f = fit_one(v, kDt, kDetection);
  for (const std::size_t from : {5'000u, 77'777u, 150'001u}) {
    const long long latency = first_flag(f.params, then_constant(v, from, 2'000), from);
    ASSERT_GE(latency, 0) << from;
    EXPECT_LE(static_cast<double>(latency) * kDt, kDetection) << from;
  }
}

// A loop around the last normal sample: each sensor a sine a quarter lap apart, the lap drawn
// from [0.6, 1.4] × lap0 at every lap, the amplitude from [0.99, 1.01] × 50 ε, and noise of 0.1 ε
// on every sample (ε the fitted recurrence tolerance: the loop's scale against the stream's
// noise at the check scale, which is what the fit learned).
std::vector<double> then_loop(const std::vector<double>& v, std::size_t from, double lap0,
                              double eps, double dt, std::uint64_t seed) {
  Rng rng{seed};
  std::vector<double> out(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(from * kSensors));
  double phase = 0.0, lap = lap0 * (0.6 + 0.8 * rng.uniform()),
         amplitude = 50.0 * eps * (0.99 + 0.02 * rng.uniform());
  for (std::size_t k = 0; k < 20'000; ++k) {
    phase += dt / lap;
    if (phase >= 1.0) {
      phase -= 1.0;
      lap = lap0 * (0.6 + 0.8 * rng.uniform());
      amplitude = 50.0 * eps * (0.99 + 0.02 * rng.uniform());
    }
    for (std::size_t i = 0; i < kSensors; ++i)
      out.push_back(v[(from - 1) * kSensors + i] +
                    amplitude * std::sin(6.283185307179586 * (phase + 0.25 * i)) +
                    0.1 * eps * rng.normal());
  }
  return out;
}

TEST_P(FitKnownAnswers, AJitteredNoisyLoopIsFlagged) {
  const std::vector<double> v = normal_stream(GetParam(), kSteps, 1);
  const FitResult f = fit_one(v, kDt, kDetection);
  for (const double lap : {10.0, 20.0}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const std::vector<double> s =
          then_loop(v, 50'000, lap, f.params.recurrence.tolerance, kDt, seed);
      const long long latency = first_flag(f.params, s, 50'000);
      ASSERT_GE(latency, 0) << "lap " << lap << " seed " << seed;
      EXPECT_LE(static_cast<double>(latency) * kDt, 3.0 * kDetection) << lap << " " << seed;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Streams, FitKnownAnswers,
                         ::testing::Values(Kind::iid, Kind::walk, Kind::smooth),
                         [](const auto& info) { return name_of(info.param); });

// A segment of earlier normal data replayed in a loop. On a walk or a smooth drift the replay
// retraces a path the chords between checks follow; an i.i.d. stream has no path between its
// samples (docs/spec/fitting.md, "When it fails"), so it is not among these.
TEST(FitReplay, ALoopedReplayOfNormalDataIsFlagged) {
  for (const Kind kind : {Kind::walk, Kind::smooth}) {
    const std::vector<double> v = normal_stream(kind, kSteps, 1);
    const FitResult f = fit_one(v, kDt, kDetection);
    for (const std::size_t lap : {100u, 200u}) {
      const std::size_t from = 60'000;
      std::vector<double> s(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(from * kSensors));
      for (std::size_t k = 0; k < 20'000; ++k)
        for (std::size_t i = 0; i < kSensors; ++i)
          s.push_back(v[(from - lap + k % lap) * kSensors + i]);
      const long long latency = first_flag(f.params, s, from);
      ASSERT_GE(latency, 0) << name_of(kind) << " lap " << lap;
      EXPECT_LE(static_cast<double>(latency) * kDt, 3.0 * kDetection) << name_of(kind) << lap;
    }
  }
}

// The same samples in units 1,000 times larger, and at step durations from 0.001 to 1 s with
// the detection time the same number of steps: the flags on unseen data stay within the
// interval of the original fit's, and a stop is flagged after about as many steps.
TEST(FitStretch, OtherUnitsAndStepDurationsGiveTheSameFlags) {
  for (const Kind kind : {Kind::iid, Kind::walk, Kind::smooth}) {
    const std::vector<double> v = normal_stream(kind, kSteps, 1);
    const std::vector<double> fresh = normal_stream(kind, kSteps, 2);
    const FitResult base = fit_one(v, kDt, kDetection);
    const Recording rf{fresh, {}};
    const FlagRates base_rates = flag_rates(base.params, {&rf, 1}, kSensors, 0.5, kDetection);
    const long long base_latency =
        first_flag(base.params, then_constant(fresh, 9'000, 2'000), 9'000);
    for (const auto& [scale, dt] :
         {std::pair{1.0, 0.001}, std::pair{1000.0, 0.1}, std::pair{1000.0, 1.0}}) {
      std::vector<double> a = v, b = fresh;
      for (double& x : a) x *= scale;
      for (double& x : b) x *= scale;
      const FitResult f = fit_one(a, dt, kDetection / kDt * dt);
      const Recording rb{b, {}};
      const FlagRates rates = flag_rates(f.params, {&rb, 1}, kSensors, 0.5, kDetection / kDt * dt);
      const std::string where =
          name_of(kind) + " x" + std::to_string(scale) + " dt " + std::to_string(dt);
      EXPECT_TRUE(f.report.reached) << where << ": " << f.report.message;
      EXPECT_GE(rates.any.rate, base_rates.any.low) << where;
      EXPECT_LE(rates.any.rate, base_rates.any.high) << where;
      const long long latency = first_flag(f.params, then_constant(b, 9'000, 2'000), 9'000);
      EXPECT_NEAR(static_cast<double>(latency), static_cast<double>(base_latency), 2.0) << where;
    }
  }
}

// The forager's own sensors (LSI, RSI, TS firing rates, taste the reward) in the steps the path
// labels productive, from the full agent's trials on the paper arena.
TEST(FitForager, ProductiveForagerSensorsStayWithinTheBudget) {
  const ForagerModel model(paper_scenario());
  const Condition condition = *parse_condition("stasis+cyclic");
  std::vector<std::vector<double>> sensors, rewards;
  for (int trial = 0; trial < 64; ++trial) {
    ForagerState s = model.make_state(trial_seed(1, condition, trial));
    std::vector<double> x, y, turn, lsi, rsi, ts, taste;
    std::vector<char> fed;
    for (long long k = 0; k < 30'000 && s.patches_left > 0 && s.fault_step < 0; ++k) {
      model.step(condition, s);
      x.push_back(s.position.x);
      y.push_back(s.position.y);
      turn.push_back(s.turn);
      fed.push_back(s.taste > 0.0);
      const ForagerModel::Wiring& w = model.wiring();
      lsi.push_back(s.network.rate[w.lsi]);
      rsi.push_back(s.network.rate[w.rsi]);
      ts.push_back(s.network.rate[w.ts]);
      taste.push_back(s.taste);
    }
    const std::vector<StepLabel> labels = label_path(x, y, turn, fed, LabelParams{});
    // Each maximal productive run of at least 2,000 steps is a recording.
    for (std::size_t k = 0; k < labels.size();) {
      std::size_t e = k;
      while (e < labels.size() && labels[e] == StepLabel::productive) ++e;
      if (e - k >= 2'000) {
        std::vector<double> v, r;
        for (std::size_t j = k; j < e; ++j) {
          v.insert(v.end(), {lsi[j], rsi[j], ts[j]});
          r.push_back(taste[j]);
        }
        sensors.push_back(std::move(v));
        rewards.push_back(std::move(r));
      }
      k = e == k ? k + 1 : e;
    }
  }
  ASSERT_GE(sensors.size(), 10u);
  std::vector<Recording> recordings;
  for (std::size_t j = 0; j < sensors.size(); ++j) recordings.push_back({sensors[j], rewards[j]});
  FitOptions o;
  o.detection_time = 60.0;
  const FitResult f = fit_detectors(recordings, 3, model.scenario().dt, o);
  EXPECT_LE(f.report.held_out.any.rate, kBudget)
      << f.report.message << " stasis " << f.report.held_out.stasis.rate << " cycle "
      << f.report.held_out.cycle.rate << " recurrence " << f.report.held_out.recurrence.rate
      << " recordings " << recordings.size();
  EXPECT_LE(f.report.training.any.rate, kBudget);
  // The forager's own constants stay the paper's: fitting returns new ones, it changes nothing.
  EXPECT_EQ(model.scenario().detectors, DetectorParams{});
}

TEST(FitReport, NormalRunningThatStandsStillLongerThanTheDetectionTimeCannotReachTheBudget) {
  // A walk that stops for 200 s in every 1,000 s: the stasis detector must flag those stops
  // (they are longer than the detection time), so no τ_s reaches a 1 % budget.
  std::vector<double> v = normal_stream(Kind::walk, kSteps, 1);
  for (std::size_t k = 0; k < kSteps; ++k)
    if (k % 10'000 >= 8'000)
      for (std::size_t i = 0; i < kSensors; ++i)
        v[k * kSensors + i] = v[(k - k % 10'000 + 7'999) * kSensors + i];
  const FitResult f = fit_one(v, kDt, kDetection);
  EXPECT_FALSE(f.report.reached);
  EXPECT_NE(f.report.message.find("stasis detector flags"), std::string::npos) << f.report.message;
  EXPECT_GT(f.report.training.stasis.rate, kBudget);
}

TEST(FitReport, HeldOutFiguresAreTheDetectorsOwn) {
  const std::vector<double> v = normal_stream(Kind::walk, 50'000, 3);
  const FitResult f = fit_one(v, kDt, kDetection);
  const Recording held{std::span<const double>(v).subspan(35'000 * kSensors), {}};
  const FlagRates r = flag_rates(f.params, {&held, 1}, kSensors, 0.5, kDetection);
  EXPECT_EQ(r.any.flagged, f.report.held_out.any.flagged);
  EXPECT_EQ(r.any.steps, 15'000);
  EXPECT_EQ(f.report.held_out.any.steps, 15'000);
  EXPECT_EQ(f.params.gate.tau_sigma, 0.5);
  EXPECT_DOUBLE_EQ(f.params.stasis.k2 * 0.9 * kDetection, 0.5);
}

TEST(FitInput, BadInputIsRefusedNamingWhatWasWrong) {
  const std::vector<double> v = normal_stream(Kind::walk, 1'000, 3);
  auto message = [&](auto&& call) {
    try {
      call();
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { fit_one(v, kDt, 0.0); }).find("detection_time"), std::string::npos);
  FitOptions o;
  o.detection_time = 10.0;
  o.false_alarm_rate = 1.5;
  const Recording r{v, {}};
  EXPECT_NE(message([&] {
              fit_detectors({&r, 1}, kSensors, kDt, o);
            }).find("false_alarm_rate"),
            std::string::npos);
  o.false_alarm_rate = 0.01;
  EXPECT_NE(message([&] {
              fit_detectors({&r, 1}, 3, kDt, o);
            }).find("recording 0: expected a multiple of 3"),
            std::string::npos);
  std::vector<double> bad = v;
  bad[17 * kSensors + 2] = std::nan("");
  const Recording rb{bad, {}};
  EXPECT_NE(message([&] {
              fit_detectors({&rb, 1}, kSensors, kDt, o);
            }).find("recording 0, step 17, sensor 2: expected a finite value"),
            std::string::npos);
  const std::vector<double> reward(5, 0.0);
  const Recording rr{v, reward};
  EXPECT_NE(message([&] {
              fit_detectors({&rr, 1}, kSensors, kDt, o);
            }).find("expected no reward or one per step (1000), got 5"),
            std::string::npos);
  EXPECT_NE(message([&] { fit_detectors({}, kSensors, kDt, o); }).find("recordings"),
            std::string::npos);
}

}  // namespace
}  // namespace unstuck
