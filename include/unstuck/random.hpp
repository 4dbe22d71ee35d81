// Explicit, seedable random streams. There is no global generator: every trial owns one Rng,
// seeded from (experiment seed, condition, trial index) by derive_seed().
#pragma once

#include <cstdint>

namespace unstuck {

/// SplitMix64 finaliser: a bijective 64-bit mix, used to spread seeds.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// Seed of one trial's stream from the experiment seed, the condition index and the trial
/// index. Independent of thread count and execution order by construction.
constexpr std::uint64_t derive_seed(std::uint64_t experiment_seed, std::uint64_t condition,
                                    std::uint64_t trial) {
  return mix64(mix64(mix64(experiment_seed) ^ (condition + 1)) ^ (trial + 0x632BE59BD9B4E019ull));
}

/// xoshiro256** (Blackman & Vigna): small state, fast, good statistical quality.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) { reseed(seed); }

  void reseed(std::uint64_t seed) {
    std::uint64_t z = seed;
    for (auto& word : s_) {
      z += 0x9E3779B97F4A7C15ull;
      word = mix64(z);
    }
  }

  std::uint64_t next_u64() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1), 53 random bits.
  double uniform01() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }

  friend bool operator==(const Rng&, const Rng&) = default;

 private:
  friend class ForagerBatch;  // steps several streams at once, lane by lane the same bits
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4]{};
};

}  // namespace unstuck
