// The stasis detector, the cycle detector and the gate on the random-injection synapses,
// exactly as ../shared/spec/detectors.md pins their discrete-time arithmetic. They work on any
// agent's sensor stream: a vector of n sensor values and a reward per step.
//
// Defaults are the constants the forager uses (see docs/calibration.md for why).
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <type_traits>
#include <vector>

namespace unstuck {

/// Stasis detector constants.
struct StasisParams {
  double dt = 0.1;       ///< step duration Δt [s], > 0
  double k1 = 0.08;      ///< decay rate of σ while input changes [1/s], >= 0
  double k2 = 0.04;      ///< growth rate of σ while input is unchanging [1/s], >= 0
  double tau_s = 0.003;  ///< sensor-change threshold τ_s [sensor units/s], >= 0
  /// Throws InvalidInput naming the first invalid constant.
  void validate() const;
  friend bool operator==(const StasisParams&, const StasisParams&) = default;
};

/// Cycle detector constants.
struct CycleParams {
  double dt = 0.1;          ///< step duration Δt [s], > 0
  double alpha_tau = 0.02;  ///< adaptation rate α_τ of the event thresholds [1/s]; α_τ·Δt in [0, 1]
  double k3 = 0.001;        ///< decay rate of c [1/s], >= 0
  double k4 = 1.0;          ///< increase of c per similar interval [1/s per event], >= 0
  double window = 1.0;  ///< w: largest difference of successive intervals that counts [s], > 0
  void validate() const;
  friend bool operator==(const CycleParams&, const CycleParams&) = default;
};

/// Gate constants: gate = w_max · min(1, base)^λ, base = c (+ (σ−τ_σ)/(1−τ_σ) once σ >= τ_σ).
struct GateParams {
  double w_max = 8.0;      ///< largest synapse weight, >= 0
  double tau_sigma = 0.4;  ///< stasis level at which stasis starts opening the gate, [0, 1)
  double lambda = 2.0;     ///< exponent λ of the power law, > 0
  void validate() const;
  friend bool operator==(const GateParams&, const GateParams&) = default;
};

/// Stasis level σ in [0, 1]: grows while the sensors are unchanging and no reward comes.
class StasisDetector {
 public:
  /// n_sensors >= 1. Validates params.
  StasisDetector(const StasisParams& params, std::size_t n_sensors);

  /// Feeds sample k (n_sensors finite values) and its reward; returns σ after the update.
  double observe(std::span<const double> sensors, double reward);
  /// The same for three sensors (the forager's LSI, RSI, TS), inline in the caller's step; a
  /// detector of another size, or a sample that is not finite, goes to the span version (which
  /// throws).
  double observe(const std::array<double, 3>& sensors, double reward);
  /// observe(sensors, reward) `times` (>= 1) times with the same sample, e.g. from an agent held
  /// still: the same bits as those calls, with their checks made once.
  double observe_repeatedly(const std::array<double, 3>& sensors, double reward, long long times);

  double level() const { return sigma_; }
  /// Normalised rate of sensor change of the last sample [units/s] (0 at k = 0).
  double last_rate() const { return rate_; }
  std::size_t sensors() const { return previous_.size(); }
  const StasisParams& params() const { return params_; }

 private:
  // The update after the checks, on `count` sensors (a compile-time 3 or a size_t).
  template <class Count>
  double update(const double* in, double reward, Count count);

  template <int Width>
  friend class ForagerBatch;  // loads and stores a detector's state into a SIMD lane
  StasisParams params_;
  std::vector<double> previous_;
  double sigma_ = 0.0;
  double rate_ = 0.0;
  bool started_ = false;
};

/// Cyclic level c in [0, 1]: grows when sensor events (upward crossings of an adaptive
/// threshold) recur at near-constant intervals.
class CycleDetector {
 public:
  CycleDetector(const CycleParams& params, std::size_t n_sensors);

  /// Feeds sample k; returns c after the update.
  double observe(std::span<const double> sensors);
  /// The same for three sensors, inline (as StasisDetector's).
  double observe(const std::array<double, 3>& sensors);
  /// observe(sensors) `times` (>= 1) times with the same sample (as StasisDetector's).
  double observe_repeatedly(const std::array<double, 3>& sensors, long long times);

  double level() const { return c_; }
  /// Adaptive threshold τ_i of sensor i.
  double threshold(std::size_t i) const { return tau_[i]; }
  /// Number of similar-interval events of the last sample.
  int last_hits() const { return hits_; }
  /// Samples observed so far (the detector's clock: sample k is at time k·dt).
  long long samples() const { return k_ + 1; }
  std::size_t sensors() const { return previous_.size(); }
  const CycleParams& params() const { return params_; }

 private:
  template <class Count>
  double update(const double* in, Count count);

  template <int Width>
  friend class ForagerBatch;
  CycleParams params_;
  std::vector<double> previous_;
  std::vector<double> tau_;
  std::vector<double> e0_;  // time of the event before the last [s]; NaN = none yet
  std::vector<double> e1_;  // time of the last event [s]; NaN = none yet
  double c_ = 0.0;
  long long k_ = -1;
  int hits_ = 0;
};

/// Weight of the gated synapses for stasis level sigma and cyclic level c (both in [0, 1]).
inline double gate_weight(const GateParams& params, double sigma, double c) {
  double base = c;
  if (sigma >= params.tau_sigma) base += (sigma - params.tau_sigma) / (1.0 - params.tau_sigma);
  base = std::min(1.0, base);
  if (base <= 0.0) return 0.0;
  // Exact products for the common exponents; pow() otherwise.
  if (params.lambda == 1.0) return params.w_max * base;
  if (params.lambda == 2.0) return params.w_max * (base * base);
  return params.w_max * std::pow(base, params.lambda);
}

/// All detector constants together, as the forager and `unstuck detect` use them.
struct DetectorParams {
  StasisParams stasis;
  CycleParams cycle;
  GateParams gate;
  friend bool operator==(const DetectorParams&, const DetectorParams&) = default;
};

namespace detail {
/// Whether a and b have the same bits (so −0.0 and 0.0 differ, and a NaN matches only its own
/// bits): the test for "this update changed nothing" that the fixed-point shortcuts rely on.
inline bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}
/// The same for n doubles.
inline bool same_bits(const double* a, const double* b, std::size_t n) {
  return std::memcmp(a, b, n * sizeof(double)) == 0;
}
}  // namespace detail

// The updates are inline so that the forager's step, which calls the three-sensor overloads
// every step, runs them without a call, a span or a second finiteness check; the span versions
// (detectors.cpp) check their sample and run the same code.

template <class Count>
inline double StasisDetector::update(const double* in, double reward, Count count) {
  double* prev = previous_.data();
  if (!started_) {
    started_ = true;
    std::copy(in, in + count, prev);
    return sigma_;
  }
  double change = 0.0;
  for (std::size_t i = 0; i < count; ++i) change += std::abs(in[i] - prev[i]);
  rate_ = change / (static_cast<double>(count) * params_.dt);
  if (reward != 0.0) {
    sigma_ = 0.0;
  } else if (rate_ < params_.tau_s) {
    sigma_ = std::min(1.0, sigma_ + params_.k2 * params_.dt);
  } else {
    sigma_ = std::max(0.0, sigma_ - params_.k1 * params_.dt);
  }
  std::copy(in, in + count, prev);
  return sigma_;
}

inline double StasisDetector::observe(const std::array<double, 3>& sensors, double reward) {
  // A finite sum means three finite values (an infinity or NaN would make it infinite or NaN).
  if (previous_.size() != 3 || !std::isfinite(sensors[0] + sensors[1] + sensors[2]) ||
      !std::isfinite(reward))
    return observe(std::span<const double>(sensors), reward);
  return update(sensors.data(), reward, std::integral_constant<std::size_t, 3>{});
}

template <class Count>
inline double CycleDetector::update(const double* in, Count count) {
  ++k_;
  hits_ = 0;
  if (k_ == 0) {
    std::copy(in, in + count, tau_.data());
    std::copy(in, in + count, previous_.data());
    return c_;
  }
  const double t = static_cast<double>(k_) * params_.dt;
  const double adapt = params_.alpha_tau * params_.dt;
  double* prev = previous_.data();
  double* tau = tau_.data();
  double* e0 = e0_.data();
  double* e1 = e1_.data();
  int hits = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const double s = in[i];
    if (prev[i] < tau[i] && s >= tau[i]) {
      // NaN compares false, so undefined events never count.
      if (std::abs((t - e1[i]) - (e1[i] - e0[i])) < params_.window) ++hits;
      e0[i] = e1[i];
      e1[i] = t;
    }
    tau[i] += adapt * (s - tau[i]);
    prev[i] = s;
  }
  hits_ = hits;
  c_ = std::clamp(c_ + params_.dt * (-params_.k3 + params_.k4 * hits_), 0.0, 1.0);
  return c_;
}

inline double CycleDetector::observe(const std::array<double, 3>& sensors) {
  if (previous_.size() != 3 || !std::isfinite(sensors[0] + sensors[1] + sensors[2]))
    return observe(std::span<const double>(sensors));
  return update(sensors.data(), std::integral_constant<std::size_t, 3>{});
}

inline double StasisDetector::observe_repeatedly(const std::array<double, 3>& sensors,
                                                 double reward, long long times) {
  if (previous_.size() != 3 || !std::isfinite(sensors[0] + sensors[1] + sensors[2]) ||
      !std::isfinite(reward))
    return observe(std::span<const double>(sensors), reward);  // throws
  for (long long k = 0; k < times; ++k) {
    const bool repeat = started_ && detail::same_bits(previous_.data(), sensors.data(), 3);
    const double sigma = sigma_, rate = rate_;
    update(sensors.data(), reward, std::integral_constant<std::size_t, 3>{});
    // A sample seen again gives σ a function of σ alone: once an update changes no bit, no
    // later one does, so the rest are skipped (the same bits as running them).
    if (repeat && detail::same_bits(sigma, sigma_) && detail::same_bits(rate, rate_)) break;
  }
  return sigma_;
}

inline double CycleDetector::observe_repeatedly(const std::array<double, 3>& sensors,
                                                long long times) {
  if (previous_.size() != 3 || !std::isfinite(sensors[0] + sensors[1] + sensors[2]))
    return observe(std::span<const double>(sensors));  // throws
  for (long long k = 0; k < times; ++k) {
    const bool repeat = k_ >= 0 && detail::same_bits(previous_.data(), sensors.data(), 3);
    const std::array<double, 3> tau = {tau_[0], tau_[1], tau_[2]};
    const double c = c_;
    update(sensors.data(), std::integral_constant<std::size_t, 3>{});
    // A sample seen again cannot cross a threshold (no event, no hit), so the update is τ's and
    // c's, each a function of itself alone: once it changes no bit, no later one does but the
    // clock. Skipping the rest matters beyond speed: a threshold decaying towards a zero input
    // stalls among the subnormal numbers, where every further update is slow arithmetic.
    if (repeat && detail::same_bits(tau.data(), tau_.data(), 3) && detail::same_bits(c, c_)) {
      k_ += times - 1 - k;
      break;
    }
  }
  return c_;
}

}  // namespace unstuck
