// DetectorBank against one StasisDetector, CycleDetector and gate_weight() per agent on the same
// streams: every agent's levels and gate must have the same bits, step by step, through resets
// of some agents, for the forager's 3 sensors and for other counts.
#include "unstuck/detector_bank.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "invalid_message.hpp"
#include "unstuck/detectors.hpp"
#include "unstuck/error.hpp"
#include "unstuck/random.hpp"

namespace unstuck {
namespace {

using unstuck::testing::invalid_message;

std::uint64_t bits(double x) {
  return std::bit_cast<std::uint64_t>(x);
}

// A sensor stream per agent that passes through every case of the detectors: held still
// (stasis grows to 1), a periodic signal (events at equal intervals: cyclic hits), a slow drift
// near the change threshold, noise, and now and then a reward (positive or negative).
class Streams {
 public:
  Streams(std::size_t agents, std::size_t sensors, const DetectorParams& p, std::uint64_t seed)
      : agents_(agents), sensors_(sensors), params_(p), rng_(seed), value_(agents * sensors, 0.0) {
    for (double& v : value_) v = rng_.uniform(-1.0, 1.0);
  }

  // Fills sample (agents x sensors, row-major) and reward for step k.
  void next(long long k, std::vector<double>& sample, std::vector<double>& reward) {
    sample.resize(agents_ * sensors_);
    reward.resize(agents_);
    for (std::size_t a = 0; a < agents_; ++a) {
      const long long regime = (k / 60 + static_cast<long long>(a)) % 4;
      const double period = 12.0 + static_cast<double>(a % 5);  // steps
      for (std::size_t i = 0; i < sensors_; ++i) {
        double& v = value_[a * sensors_ + i];
        switch (regime) {
          case 0:  // held still
            break;
          case 1:  // periodic
            v = std::sin(2.0 * std::numbers::pi * static_cast<double>(k) / period +
                         static_cast<double>(i));
            break;
          case 2:  // drift at about the change threshold
            v += rng_.uniform(0.0, 2.0) * params_.stasis.tau_s * params_.dt;
            break;
          default:  // noise
            v = rng_.uniform(-1.0, 1.0);
        }
        sample[a * sensors_ + i] = v;
      }
      const double u = rng_.uniform01();
      reward[a] = u < 0.01 ? 1.0 : u < 0.015 ? -0.5 : 0.0;
    }
  }

 private:
  std::size_t agents_, sensors_;
  DetectorParams params_;
  Rng rng_;
  std::vector<double> value_;
};

// One agent's reference detectors.
struct Single {
  Single(const DetectorParams& p, std::size_t sensors)
      : stasis(p.stasis, sensors, p.dt), cycle(p.cycle, sensors, p.dt) {}
  StasisDetector stasis;
  CycleDetector cycle;
};

struct Coverage {
  int saturated = 0, hits = 0, gated = 0, reset_by_reward = 0;
};

// Runs `steps` samples through a bank and through one Single per agent; before step k, agents
// whose index satisfies reset_at(k, a) are reset in both. Compares the bits of every output.
template <class ResetAt>
void compare(const DetectorParams& p, std::size_t agents, std::size_t sensors, long long steps,
             ResetAt reset_at, Coverage& cover,
             DetectorBank::Code code = DetectorBank::Code::native) {
  DetectorBank bank(p, agents, sensors, code);
  std::vector<std::unique_ptr<Single>> single;
  for (std::size_t a = 0; a < agents; ++a) single.push_back(std::make_unique<Single>(p, sensors));
  Streams streams(agents, sensors, p, 7 + sensors);
  std::vector<double> sample, reward, stasis(agents), cyclic(agents), gate(agents);
  std::unique_ptr<bool[]> mask(new bool[agents]);
  for (long long k = 0; k < steps; ++k) {
    bool any = false;
    for (std::size_t a = 0; a < agents; ++a) {
      mask[a] = reset_at(k, a);
      if (mask[a]) single[a] = std::make_unique<Single>(p, sensors);
      any |= mask[a];
    }
    if (any) bank.reset(mask.get());
    streams.next(k, sample, reward);
    bank.observe(sample.data(), reward.data(), stasis.data(), cyclic.data(), gate.data());
    for (std::size_t a = 0; a < agents; ++a) {
      const std::span<const double> row(sample.data() + a * sensors, sensors);
      const double sigma = single[a]->stasis.observe(row, reward[a]);
      const double c = single[a]->cycle.observe(row);
      const double w = gate_weight(p.gate, sigma, c);
      ASSERT_EQ(bits(stasis[a]), bits(sigma)) << "step " << k << " agent " << a;
      ASSERT_EQ(bits(cyclic[a]), bits(c)) << "step " << k << " agent " << a;
      ASSERT_EQ(bits(gate[a]), bits(w)) << "step " << k << " agent " << a;
      ASSERT_EQ(bank.samples(a), single[a]->cycle.samples());
      cover.saturated += sigma == 1.0;
      cover.hits += single[a]->cycle.last_hits() > 0;
      cover.gated += w > 0.0;
      cover.reset_by_reward += reward[a] != 0.0 && single[a]->cycle.samples() > 1;
    }
  }
}

DetectorParams variant(double dt, double lambda) {
  DetectorParams p;
  p.dt = dt;
  p.stasis.k2 = 0.5;  // saturates within a held segment
  p.gate.lambda = lambda;
  return p;
}

bool never(long long, std::size_t) {
  return false;
}

TEST(DetectorBank, EveryAgentMatchesItsOwnDetectorsBitForBit) {
  // 37 agents: whole blocks of lanes and a part-filled last one; the native code (AVX-512 or
  // AVX2 where the CPU has them) and the portable one.
  for (const auto code : {DetectorBank::Code::native, DetectorBank::Code::portable}) {
    for (const std::size_t sensors : {1u, 2u, 3u, 5u}) {
      for (const double lambda : {2.0, 1.0, 1.5}) {
        SCOPED_TRACE("sensors " + std::to_string(sensors) + " lambda " + std::to_string(lambda) +
                     (code == DetectorBank::Code::native ? " native" : " portable"));
        Coverage cover;
        compare(variant(0.1, lambda), 37, sensors, 1500, never, cover, code);
        // The streams reach every case, so the comparison is not vacuous.
        EXPECT_GT(cover.saturated, 0);
        EXPECT_GT(cover.hits, 0);
        EXPECT_GT(cover.gated, 0);
        EXPECT_GT(cover.reset_by_reward, 0);
      }
    }
  }
}

TEST(DetectorBank, DefaultConstantsAndAnotherStep) {
  Coverage cover;
  compare(DetectorParams{}, 9, 3, 3000, never, cover);
  compare(variant(0.05, 2.0), 9, 3, 3000, never, cover);
  EXPECT_GT(cover.hits, 0);
}

TEST(DetectorBank, ResetOfSomeAgentsStartsThemAfresh) {
  // Agents reset at different times, some twice, some never; and everyone once.
  Coverage cover;
  compare(
      variant(0.1, 2.0), 23, 3, 1200,
      [](long long k, std::size_t a) {
        return (k == 100 && a % 3 == 0) || (k == 400 && a % 2 == 1) || (k == 401 && a == 4) ||
               k == 900;
      },
      cover);
  EXPECT_GT(cover.hits, 0);
}

TEST(DetectorBank, ResetWithoutMaskResetsEveryAgent) {
  const DetectorParams p = variant(0.1, 2.0);
  DetectorBank bank(p, 4, 2);
  std::vector<double> s = {0, 0, 0, 0, 0, 0, 0, 0}, r(4, 0.0), out1(4), out2(4), out3(4);
  for (int k = 0; k < 5; ++k)
    bank.observe(s.data(), r.data(), out1.data(), out2.data(), out3.data());
  EXPECT_GT(out1[0], 0.0);
  bank.reset();
  for (std::size_t a = 0; a < 4; ++a) {
    EXPECT_EQ(bank.samples(a), 0);
    EXPECT_EQ(bank.stasis_level(a), 0.0);
    EXPECT_EQ(bank.cyclic_level(a), 0.0);
  }
  bank.observe(s.data(), r.data(), out1.data(), out2.data(), out3.data());
  for (std::size_t a = 0; a < 4; ++a) EXPECT_EQ(out1[a], 0.0);
}

TEST(DetectorBank, ValueThatIsNotFiniteIsNamedAndChangesNothing) {
  const DetectorParams p = variant(0.1, 2.0);
  const std::size_t agents = 6, sensors = 3;
  DetectorBank bank(p, agents, sensors);
  std::vector<Single> single(agents, Single(p, sensors));
  Streams streams(agents, sensors, p, 3);
  std::vector<double> sample, reward, o1(agents), o2(agents), o3(agents);
  for (long long k = 0; k < 300; ++k) {
    streams.next(k, sample, reward);
    if (k % 50 == 49) {
      // A bad sample is refused; the bank's state stays as it was.
      std::vector<double> bad = sample, bad_reward = reward;
      bad[4 * sensors + 2] = std::numeric_limits<double>::quiet_NaN();
      EXPECT_EQ(invalid_message([&] {
                  bank.observe(bad.data(), reward.data(), o1.data(), o2.data(), o3.data());
                }),
                "sensors[4, 2]: expected a finite value, got nan");
      bad_reward[5] = -std::numeric_limits<double>::infinity();
      EXPECT_EQ(invalid_message([&] {
                  bank.observe(sample.data(), bad_reward.data(), o1.data(), o2.data(), o3.data());
                }),
                "reward[5]: expected a finite value, got -inf");
    }
    bank.observe(sample.data(), reward.data(), o1.data(), o2.data(), o3.data());
    for (std::size_t a = 0; a < agents; ++a) {
      const std::span<const double> row(sample.data() + a * sensors, sensors);
      const double sigma = single[a].stasis.observe(row, reward[a]);
      const double c = single[a].cycle.observe(row);
      ASSERT_EQ(bits(o1[a]), bits(sigma)) << k;
      ASSERT_EQ(bits(o2[a]), bits(c)) << k;
      ASSERT_EQ(bits(o3[a]), bits(gate_weight(p.gate, sigma, c))) << k;
    }
  }
}

TEST(DetectorBank, RefusesInvalidConstantsAndSizes) {
  DetectorParams p;
  p.stasis.k1 = -1.0;
  EXPECT_EQ(invalid_message([&] { DetectorBank(p, 4, 3); }),
            "k1: expected a finite value >= 0, got -1");
  p = DetectorParams{};
  p.cycle.window = 0.0;
  EXPECT_EQ(invalid_message([&] { DetectorBank(p, 4, 3); }),
            "window: expected a finite value > 0, got 0");
  p = DetectorParams{};
  p.gate.lambda = 0.0;
  EXPECT_EQ(invalid_message([&] { DetectorBank(p, 4, 3); }),
            "lambda: expected a finite value > 0, got 0");
  EXPECT_EQ(invalid_message([] { DetectorBank(DetectorParams{}, 0, 3); }),
            "agents: expected at least 1 agent, got 0");
  EXPECT_EQ(invalid_message([] { DetectorBank(DetectorParams{}, 3, 0); }),
            "sensors: expected at least 1 sensor, got 0");
}

// An agent's state read out of one bank and restored into a fresh one (another code, so another
// lane width where the CPU has AVX2 or AVX-512): the second bank continues as the first, bit for
// bit; the states read out are those of the agent's own one-stream detectors.
TEST(DetectorBank, AStateReadOutAndRestoredContinuesBitForBit) {
  const DetectorParams p = variant(0.1, 1.5);
  const std::size_t agents = 13, sensors = 3;
  DetectorBank bank(p, agents, sensors, DetectorBank::Code::native);
  std::vector<std::unique_ptr<Single>> single;
  for (std::size_t a = 0; a < agents; ++a) single.push_back(std::make_unique<Single>(p, sensors));
  Streams streams(agents, sensors, p, 11);
  std::vector<double> sample, reward, stasis(agents), cyclic(agents), gate(agents);
  long long k = 0;
  for (; k < 700; ++k) {
    streams.next(k, sample, reward);
    bank.observe(sample.data(), reward.data(), stasis.data(), cyclic.data(), gate.data());
    for (std::size_t a = 0; a < agents; ++a) {
      const std::span<const double> row(sample.data() + a * sensors, sensors);
      single[a]->stasis.observe(row, reward[a]);
      single[a]->cycle.observe(row);
    }
  }
  DetectorBank copy(p, agents, sensors, DetectorBank::Code::portable);
  for (std::size_t a = 0; a < agents; ++a) {
    const StasisState s = bank.stasis_state(a);
    const CycleState c = bank.cycle_state(a);
    EXPECT_EQ(bits(s.sigma), bits(single[a]->stasis.state().sigma));
    EXPECT_EQ(c.k, single[a]->cycle.state().k);
    ASSERT_EQ(c.e1.size(), sensors);
    for (std::size_t i = 0; i < sensors; ++i)
      EXPECT_EQ(bits(c.e1[i]), bits(single[a]->cycle.state().e1[i])) << a << " " << i;
    copy.restore(a, s, c);
  }
  std::vector<double> s2(agents), c2(agents), g2(agents);
  int moving = 0;
  for (; k < 1400; ++k) {
    streams.next(k, sample, reward);
    bank.observe(sample.data(), reward.data(), stasis.data(), cyclic.data(), gate.data());
    copy.observe(sample.data(), reward.data(), s2.data(), c2.data(), g2.data());
    for (std::size_t a = 0; a < agents; ++a) {
      ASSERT_EQ(bits(stasis[a]), bits(s2[a])) << "step " << k << " agent " << a;
      ASSERT_EQ(bits(cyclic[a]), bits(c2[a])) << "step " << k << " agent " << a;
      ASSERT_EQ(bits(gate[a]), bits(g2[a])) << "step " << k << " agent " << a;
      moving += stasis[a] > 0.0 && stasis[a] < 1.0;
    }
  }
  EXPECT_GT(moving, 0);  // the levels were moving, so the comparison is not vacuous
}

TEST(DetectorBank, ARestoreOfAWrongShapeOrLevelIsNamedAndChangesNothing) {
  const DetectorParams p;
  DetectorBank bank(p, 5, 3);
  StasisState s = bank.stasis_state(2);
  CycleState c = bank.cycle_state(2);
  StasisState short_one = s;
  short_one.previous.pop_back();
  EXPECT_NE(invalid_message([&] { bank.restore(2, short_one, c); }).find("stasis.previous"),
            std::string::npos);
  StasisState high = s;
  high.sigma = 1.5;
  EXPECT_NE(invalid_message([&] { bank.restore(2, high, c); }).find("stasis.sigma"),
            std::string::npos);
  CycleState nan_tau = c;
  nan_tau.tau[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(invalid_message([&] { bank.restore(2, s, nan_tau); }).find("cycle.tau[1]"),
            std::string::npos);
  EXPECT_NE(invalid_message([&] { bank.restore(5, s, c); }).find("agent"), std::string::npos);
  EXPECT_EQ(bank.samples(2), 0);
  // Event times may be NaN (none yet): a fresh state restores.
  bank.restore(2, s, c);
  EXPECT_EQ(bank.samples(2), 0);
}

}  // namespace
}  // namespace unstuck

namespace unstuck {
namespace {

// kernel_name() says which code observe() runs, as the CPU's features decide it, and the width
// goes with it.
TEST(DetectorBank, KernelNamesTheCodeThatRuns) {
  const DetectorParams p;
  const DetectorBank portable(p, 5, 3, DetectorBank::Code::portable);
  EXPECT_STREQ(portable.kernel_name(), "baseline");
  EXPECT_EQ(portable.lanes(), 8);
  const DetectorBank native(p, 5, 3);
  const std::string name = native.kernel_name();
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
  const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                      __builtin_cpu_supports("avx512vl");
  const bool avx2 = __builtin_cpu_supports("avx2");
  EXPECT_EQ(name, avx512 ? "avx512" : avx2 ? "avx2" : "baseline");
#else
  EXPECT_EQ(name, "baseline");
#endif
  EXPECT_EQ(native.lanes(), name == "avx2" ? 4 : 8);
  EXPECT_STREQ(DetectorBank(native).kernel_name(), native.kernel_name());  // copies keep it
}

}  // namespace
}  // namespace unstuck
