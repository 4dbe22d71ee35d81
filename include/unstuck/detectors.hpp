// The stasis detector, the cycle detector and the gate on the random-injection synapses,
// exactly as ../shared/spec/detectors.md pins their discrete-time arithmetic, and the recurrence
// cycle detector of docs/spec/recurrence.md. They work on any agent's sensor stream: a vector of
// n sensor values and a reward per step.
//
// Defaults are the constants the forager uses (docs/model.md, "Detectors and gate", says why).
// The step duration Δt is the stream's, not a detector's: one DetectorParams::dt for all of
// them, given to each detector with its sensor count.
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
  double k1 = 0.08;      ///< decay rate of σ while input changes [1/s], >= 0
  double k2 = 0.04;      ///< growth rate of σ while input is unchanging [1/s], >= 0
  double tau_s = 0.003;  ///< sensor-change threshold τ_s [sensor units/s], >= 0
  /// Throws InvalidInput naming the first invalid constant at step duration dt ("dt" first).
  void validate(double dt) const;
  friend bool operator==(const StasisParams&, const StasisParams&) = default;
};

/// Cycle detector constants.
struct CycleParams {
  double alpha_tau = 0.02;  ///< adaptation rate α_τ of the event thresholds [1/s]; α_τ·Δt in [0, 1]
  double k3 = 0.001;        ///< decay rate of c [1/s], >= 0
  double k4 = 1.0;          ///< increase of c per similar interval [1/s per event], >= 0
  double window = 1.0;  ///< w: largest difference of successive intervals that counts [s], > 0
  /// As StasisParams::validate.
  void validate(double dt) const;
  friend bool operator==(const CycleParams&, const CycleParams&) = default;
};

/// Recurrence detector constants (docs/spec/recurrence.md). Every `stride` samples a check
/// compares the stream's path since the last check with the `slots` samples the ring keeps, one
/// from each of the checks before: the ring remembers slots·stride·dt seconds.
struct RecurrenceParams {
  long long slots = 64;   ///< M: samples in the ring, in [1, 4096]
  long long stride = 20;  ///< S: samples from one check to the next, in [1, 10^6]
  double lag = 20.0;  ///< L: youngest age of a ring sample a return may be to [s], in [0, M·S·Δt)
  double tolerance = 0.0005;  ///< ε: largest RMS distance over the sensors that is a return, > 0
  double excursion = 0.01;    ///< η: RMS distance the stream must first go from a sample, >= ε
  double growth = 0.01;       ///< rise of r per second of checks that find a return [1/s], >= 0
  double decay = 0.01;        ///< fall of r per second of checks that find none [1/s], >= 0
  /// As StasisParams::validate.
  void validate(double dt) const;
  friend bool operator==(const RecurrenceParams&, const RecurrenceParams&) = default;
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
  /// A stream of n_sensors (>= 1) values per sample, one sample every dt seconds. Validates
  /// params and dt.
  StasisDetector(const StasisParams& params, std::size_t n_sensors, double dt);

  /// Feeds sample k (n_sensors finite values) and its reward; returns σ after the update.
  /// Throws InvalidInput naming the sensor for a sample of another size or a non-finite value.
  double observe(std::span<const double> sensors, double reward);
  /// observe(sensors, reward) `times` (>= 1) times with the same sample, e.g. from an agent held
  /// still: the same bits as those calls, with their checks made once.
  double observe_repeatedly(std::span<const double> sensors, double reward, long long times);

  double level() const { return sigma_; }
  /// Normalised rate of sensor change of the last sample [units/s] (0 at k = 0).
  double last_rate() const { return rate_; }
  std::size_t sensors() const { return previous_.size(); }
  const StasisParams& params() const { return params_; }
  double dt() const { return dt_; }

 private:
  StasisParams params_;
  double dt_;
  std::vector<double> previous_;
  double sigma_ = 0.0;
  double rate_ = 0.0;
  std::int64_t started_ = 0;  // all ones once a sample has been seen
};

/// Cyclic level c in [0, 1]: grows when sensor events (upward crossings of an adaptive
/// threshold) recur at near-constant intervals.
class CycleDetector {
 public:
  /// As StasisDetector's.
  CycleDetector(const CycleParams& params, std::size_t n_sensors, double dt);

  /// Feeds sample k; returns c after the update. Throws as StasisDetector::observe does.
  double observe(std::span<const double> sensors);
  /// observe(sensors) `times` (>= 1) times with the same sample (as StasisDetector's).
  double observe_repeatedly(std::span<const double> sensors, long long times);

  double level() const { return c_; }
  /// Adaptive threshold τ_i of sensor i.
  double threshold(std::size_t i) const { return tau_[i]; }
  /// Number of similar-interval events of the last sample.
  int last_hits() const { return static_cast<int>(hits_); }
  /// Samples observed so far (the detector's clock: sample k is at time k·dt).
  long long samples() const { return k_ + 1; }
  std::size_t sensors() const { return previous_.size(); }
  const CycleParams& params() const { return params_; }
  double dt() const { return dt_; }

 private:
  CycleParams params_;
  double dt_;
  std::vector<double> previous_;
  std::vector<double> tau_;
  std::vector<double> e0_;  // time of the event before the last [s]; NaN = none yet
  std::vector<double> e1_;  // time of the last event [s]; NaN = none yet
  double c_ = 0.0;
  std::int64_t k_ = -1;
  std::int64_t hits_ = 0;
};

/// Recurrence level r in [0, 1]: grows while the sensors keep returning close to states they
/// left some time ago, decays while they do not (docs/spec/recurrence.md). Unlike the cycle
/// detector it needs no regular timing, so loops whose lap time varies are caught; a constant
/// stream never leaves its state and so never returns to it (r stays 0: stasis is the stasis
/// detector's). Memory and cost are bounded by the constants: a ring of `slots` samples, and
/// once every `stride` samples a check against each of them.
class RecurrenceDetector {
 public:
  /// As StasisDetector's.
  RecurrenceDetector(const RecurrenceParams& params, std::size_t n_sensors, double dt);

  /// Feeds sample k; returns r after the update. Throws as StasisDetector::observe does.
  double observe(std::span<const double> sensors);

  double level() const { return r_; }
  /// Whether the last check found a return (false before the first check).
  bool last_return() const { return last_return_ != 0; }
  /// Checks so far: one at every stride-th sample.
  long long checks() const { return checks_; }
  std::size_t sensors() const { return last_.size(); }
  const RecurrenceParams& params() const { return params_; }
  double dt() const { return dt_; }

 private:
  RecurrenceParams params_;
  double dt_;
  std::vector<double> last_;              // the last check's sample
  std::vector<double> work_;              // working space of observe()
  std::vector<double> ring_;              // sensor-major: sensor i of slot j at i·slots + j
  std::vector<std::int64_t> ring_ready_;  // all ones once a slot's sample is old enough
  std::vector<std::int64_t> ring_away_;   // all ones once the stream has gone beyond η from it
  double r_ = 0.0;
  std::int64_t phase_ = 0;   // samples since the last check
  std::int64_t checks_ = 0;  // checks so far
  std::int64_t pos_ = 0;     // the slot of the next check's sample: checks_ mod slots
  std::int64_t last_return_ = 0;
};

/// Weight of the gated synapses for stasis level sigma and cyclic level c (both in [0, 1]).
double gate_weight(const GateParams& params, double sigma, double c);

/// All detector constants together, as the forager and `unstuck detect` use them.
struct DetectorParams {
  double dt = 0.1;  ///< step duration Δt [s] of the sensor stream, > 0 (the forager: Scenario::dt)
  StasisParams stasis;
  CycleParams cycle;
  GateParams gate;
  RecurrenceParams recurrence;  ///< the recurrence detector's, for the conditions that use it
  friend bool operator==(const DetectorParams&, const DetectorParams&) = default;
};

}  // namespace unstuck
