// Explicit, seedable random streams. There is no global generator: every trial owns one Rng,
// seeded from (experiment seed, condition, trial index) by derive_seed(); its start pose may
// come from a stream of its own, seeded from (experiment seed, trial index) by
// derive_start_seed(), so that every condition's trial k starts alike.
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

/// Seed of one trial's stream from the experiment seed, the condition's stream slot
/// (ConditionDef::stream) and the trial index. Independent of thread count and execution order
/// by construction.
constexpr std::uint64_t derive_seed(std::uint64_t experiment_seed, std::uint64_t condition,
                                    std::uint64_t trial) {
  return mix64(mix64(mix64(experiment_seed) ^ (condition + 1)) ^ (trial + 0x632BE59BD9B4E019ull));
}

/// Seed of the stream that draws trial `trial`'s start pose when every condition shares it
/// (ExperimentConfig::starts): (experiment seed, trial index), no condition. The constant
/// ("START") keeps it apart from derive_seed's condition slots 1, 2, ....
constexpr std::uint64_t derive_start_seed(std::uint64_t experiment_seed, std::uint64_t trial) {
  return mix64(mix64(mix64(experiment_seed) ^ 0x5354415254ull) ^ (trial + 0x632BE59BD9B4E019ull));
}

/// x rotated left by k bits (0 < k < 64); W as for xoshiro256ss_next.
template <class W>
[[gnu::always_inline]] inline W rotl64(W x, int k) {
  return (x << k) | (x >> (64 - k));
}

/// One step of xoshiro256** (Blackman & Vigna) on the state words s, returning its output.
/// W is std::uint64_t, or a vector of them (ForagerBatch steps one stream per lane with it).
/// Both are always inlined: the batch's native code must not pass its vectors to a function
/// compiled for another instruction set (in an unoptimised build, a call that is not inlined
/// would get them with the wrong calling convention).
template <class W>
[[gnu::always_inline]] inline W xoshiro256ss_next(W (&s)[4]) {
  const W result = rotl64(s[1] * 5, 7) * 9;
  const W t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = rotl64(s[3], 45);
  return result;
}

/// xoshiro256**: small state, fast, good statistical quality.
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

  std::uint64_t next_u64() { return xoshiro256ss_next(s_); }

  /// Uniform in [0, 1), 53 random bits.
  double uniform01() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }

  /// The generator's four state words, which the step advances with xoshiro256ss_next (one
  /// stream per SIMD lane in a batch, lane by lane the same bits).
  std::uint64_t (&words())[4] { return s_; }
  const std::uint64_t (&words() const)[4] { return s_; }

  friend bool operator==(const Rng&, const Rng&) = default;

 private:
  std::uint64_t s_[4]{};
};

}  // namespace unstuck
