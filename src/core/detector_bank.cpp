// DetectorBank: the detectors' lane templates (lanes/detectors.inl, through lanes/bank.inl)
// compiled for AVX-512 (8 lanes), AVX2 (4 lanes) and as portable vector code (8 lanes, no
// particular instruction set), the CPU choosing at construction. Every code does the
// detectors' operations in their order with no FMA contraction, so every width gives each
// agent the bits of its own StasisDetector, CycleDetector and gate_weight().
#include "unstuck/detector_bank.hpp"

#pragma GCC diagnostic ignored "-Wpsabi"  // vectors pass by value only inside this file

#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <type_traits>
#include <vector>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "lanes/types.hpp"
#include "unstuck/error.hpp"
#include "unstuck/portable_math.hpp"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define UNSTUCK_BANK_NATIVE 1  // as UNSTUCK_NATIVE_LANES (lanes/prelude.hpp)
#endif

namespace unstuck {

namespace bank_portable {
#define UNSTUCK_LANES_ISA 0
#include "lanes/ops.inl"
#include "lanes/detectors.inl"
#include "lanes/bank.inl"
void observe(const DetectorParams& p, std::size_t n, std::size_t m, const double* sensors,
             const double* reward, double* reals, std::int64_t* ks, double* scratch,
             double* stasis, double* cyclic, double* gate) {
  bank_observe<8>(p, n, m, sensors, reward, reals, ks, scratch, stasis, cyclic, gate);
}
#undef UNSTUCK_LANES_ISA
}  // namespace bank_portable

#if defined(UNSTUCK_BANK_NATIVE)
#pragma GCC push_options
#pragma GCC target("avx2")
namespace bank_avx2 {
#define UNSTUCK_LANES_ISA 2
#include "lanes/ops.inl"
#include "lanes/detectors.inl"
#include "lanes/bank.inl"
void observe(const DetectorParams& p, std::size_t n, std::size_t m, const double* sensors,
             const double* reward, double* reals, std::int64_t* ks, double* scratch,
             double* stasis, double* cyclic, double* gate) {
  bank_observe<4>(p, n, m, sensors, reward, reals, ks, scratch, stasis, cyclic, gate);
}
#undef UNSTUCK_LANES_ISA
}  // namespace bank_avx2
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq,avx512vl")
namespace bank_avx512 {
#define UNSTUCK_LANES_ISA 3
#include "lanes/ops.inl"
#include "lanes/detectors.inl"
#include "lanes/bank.inl"
void observe(const DetectorParams& p, std::size_t n, std::size_t m, const double* sensors,
             const double* reward, double* reals, std::int64_t* ks, double* scratch,
             double* stasis, double* cyclic, double* gate) {
  bank_observe<8>(p, n, m, sensors, reward, reals, ks, scratch, stasis, cyclic, gate);
}
#undef UNSTUCK_LANES_ISA
}  // namespace bank_avx512
#pragma GCC pop_options
#endif

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kLargest = std::numeric_limits<double>::max();

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__)
#define UNSTUCK_BANK_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define UNSTUCK_BANK_CLONES
#endif

// True if any of the n values is not finite (a read-only pass, before any state changes).
UNSTUCK_BANK_CLONES bool any_not_finite(std::size_t n, const double* __restrict x) {
  std::uint64_t bad = 0;
  for (std::size_t j = 0; j < n; ++j) bad |= -static_cast<std::uint64_t>(!(std::abs(x[j]) <= kLargest));
  return bad != 0;
}

// The code and width for `code` on this CPU.
struct Choice {
  int lanes;
  DetectorBank::Kernel kernel;
};
Choice choose(DetectorBank::Code code) {
#if defined(UNSTUCK_BANK_NATIVE)
  if (code == DetectorBank::Code::native) {
    static const bool avx512 = __builtin_cpu_supports("avx512f") != 0 &&
                               __builtin_cpu_supports("avx512dq") != 0 &&
                               __builtin_cpu_supports("avx512vl") != 0;
    static const bool avx2 = __builtin_cpu_supports("avx2") != 0;
    if (avx512) return {8, &bank_avx512::observe};
    if (avx2) return {4, &bank_avx2::observe};
  }
#else
  (void)code;
#endif
  return {8, &bank_portable::observe};
}

}  // namespace

DetectorBank::DetectorBank(const DetectorParams& params, std::size_t n_agents,
                           std::size_t n_sensors, Code code)
    : params_(params), n_agents_(n_agents), n_sensors_(n_sensors) {
  params.stasis.validate(params.dt);
  params.cycle.validate(params.dt);
  params.gate.validate();
  require(n_agents >= 1, "agents", "at least 1 agent", static_cast<double>(n_agents));
  require(n_sensors >= 1, "sensors", "at least 1 sensor", static_cast<double>(n_sensors));
  const Choice c = choose(code);
  lanes_ = c.lanes;
  kernel_ = c.kernel;
  constexpr std::size_t limit = std::numeric_limits<std::size_t>::max() / sizeof(double) / 16;
  require(n_sensors <= limit / 8 / kSensorFields, "sensors", "fewer sensors",
          static_cast<double>(n_sensors));
  const std::size_t lanes = static_cast<std::size_t>(lanes_);
  real_block_ = (kPerSensor + kSensorFields * n_sensors) * lanes;
  const std::size_t blocks = (n_agents + lanes - 1) / lanes;
  require(blocks <= limit / real_block_, "agents", "fewer agents", static_cast<double>(n_agents));
  reals_.assign((blocks * real_block_ + 7) / 8, RealLine{});
  ks_.assign((blocks * lanes + 7) / 8, IntLine{});
  scratch_.assign((2 * n_sensors * lanes + 7) / 8, RealLine{});
  // Every lane starts fresh, the padding of the last block too.
  for (std::size_t a = 0; a < blocks * lanes; ++a) {
    for (std::size_t i = 0; i < n_sensors_; ++i) {
      reals()[real_index(a, kPerSensor + 2 * n_sensors_ + i)] = kNaN;  // e0
      reals()[real_index(a, kPerSensor + 3 * n_sensors_ + i)] = kNaN;  // e1
    }
    ks()[a] = -1;
  }
}

void DetectorBank::reset(const bool* mask) {
  double* r = reals();
  for (std::size_t a = 0; a < n_agents_; ++a) {
    if (mask && !mask[a]) continue;
    r[real_index(a, kSigma)] = 0.0;
    r[real_index(a, kC)] = 0.0;
    for (std::size_t i = 0; i < n_sensors_; ++i) {
      r[real_index(a, kPerSensor + i)] = 0.0;                    // previous
      r[real_index(a, kPerSensor + n_sensors_ + i)] = 0.0;       // τ
      r[real_index(a, kPerSensor + 2 * n_sensors_ + i)] = kNaN;  // e0
      r[real_index(a, kPerSensor + 3 * n_sensors_ + i)] = kNaN;  // e1
    }
    ks()[a] = -1;
  }
}

void DetectorBank::bad_value(const double* sensors, const double* reward) const {
  for (std::size_t a = 0; a < n_agents_; ++a) {
    for (std::size_t i = 0; i < n_sensors_; ++i) {
      const double x = sensors[a * n_sensors_ + i];
      if (!std::isfinite(x))
        require(false, "sensors[" + std::to_string(a) + ", " + std::to_string(i) + "]",
                "a finite value", x);
    }
    if (!std::isfinite(reward[a]))
      require(false, "reward[" + std::to_string(a) + "]", "a finite value", reward[a]);
  }
  throw InvalidInput("sensors: invalid");  // not reached
}

void DetectorBank::observe(const double* sensors, const double* reward, double* stasis,
                           double* cyclic, double* gate) {
  const std::size_t n = n_agents_, m = n_sensors_;
  // The sample is checked before any state changes.
  if (any_not_finite(n * m, sensors) || any_not_finite(n, reward)) bad_value(sensors, reward);
  kernel_(params_, n, m, sensors, reward, reals(), ks(), reinterpret_cast<double*>(scratch_.data()),
          stasis, cyclic, gate);
}

}  // namespace unstuck
