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
#include <iterator>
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
  /// As StasisParams::validate: the constants, then the lag against the ring's memory at dt.
  void validate(double dt) const;
  /// The constants alone, without the lag's bound, which depends on dt: a scenario whose
  /// conditions never run the recurrence detector is not refused for it (ForagerModel).
  void validate_constants() const;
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

/// The lane types of one sensor stream with a run-time number of sensors: the detectors'
/// states below for StasisDetector, CycleDetector and RecurrenceDetector. (The forager keeps
/// the same states for its three watched sensors in fixed arrays, one lane per trial, and
/// DetectorBank in blocks of SIMD lanes.) Masks are integers with all bits set (−1) for true.
struct StreamLanes {
  using Real = double;
  using Int = std::int64_t;
  using Sensors = std::vector<double>;         ///< one value per sensor
  using RealArray = std::vector<double>;       ///< a run-time number of Real
  using IntArray = std::vector<std::int64_t>;  ///< a run-time number of Int
};

// Each detector's state, declared once: the fields of BasicStasisState<T> and its siblings, as
// X(type, name, initialiser, ...), type a member type of the lane types T (Real, Int, Sensors:
// one per sensor, RealArray, IntArray), the initialiser `{}`, then the list's own arguments
// (as forager.hpp's lists). The structs below are made from these lists, and so is every list of
// their fields (BasicForagerState::for_each_field, through which the forager's batches load
// and store lanes, its fixed-point key and the tests' comparisons go).

/// The stasis detector: the previous sample, σ, the last normalised rate of change, and all
/// ones once a sample has been seen.
#define UNSTUCK_STASIS_FIELDS(X, ...) \
  X(Sensors, previous, {}, __VA_ARGS__)           \
  X(Real, sigma, {}, __VA_ARGS__)                 \
  X(Real, rate, {}, __VA_ARGS__)                  \
  X(Int, started, {}, __VA_ARGS__)
/// The cycle detector: the previous sample, the adaptive thresholds τ, the times of each
/// sensor's last two events (NaN: none yet), c, the index of the last sample (−1 before any)
/// and the last sample's similar-interval events.
#define UNSTUCK_CYCLE_FIELDS(X, ...) \
  X(Sensors, previous, {}, __VA_ARGS__)          \
  X(Sensors, tau, {}, __VA_ARGS__)               \
  X(Sensors, e0, {}, __VA_ARGS__)                \
  X(Sensors, e1, {}, __VA_ARGS__)                \
  X(Real, c, {}, __VA_ARGS__)                    \
  X(Int, k, {}, __VA_ARGS__)                     \
  X(Int, hits, {}, __VA_ARGS__)
/// The recurrence detector (docs/spec/recurrence.md): the last check's sample, the ring of
/// RecurrenceParams::slots samples (sensor-major: sensor i of slot j at i·slots + j) with each
/// slot's flags (all ones once old enough; all ones once the stream has been away from it), r,
/// the samples since the last check, the checks so far, the next check's slot (checks mod
/// slots) and whether the last check found a return (all ones).
#define UNSTUCK_RECURRENCE_FIELDS(X, ...) \
  X(Sensors, last, {}, __VA_ARGS__)                   \
  X(RealArray, ring, {}, __VA_ARGS__)                 \
  X(IntArray, ring_ready, {}, __VA_ARGS__)            \
  X(IntArray, ring_away, {}, __VA_ARGS__)             \
  X(Real, r, {}, __VA_ARGS__)                         \
  X(Int, phase, {}, __VA_ARGS__)                      \
  X(Int, checks, {}, __VA_ARGS__)                     \
  X(Int, pos, {}, __VA_ARGS__)                        \
  X(Int, last_return, {}, __VA_ARGS__)

#define UNSTUCK_DECLARE_FIELD(type, name, init, ...) typename T::type name init;

/// The stasis detector's state over the lane types T (UNSTUCK_STASIS_FIELDS).
template <class T>
struct BasicStasisState {
  UNSTUCK_STASIS_FIELDS(UNSTUCK_DECLARE_FIELD)
  typename T::Real level() const { return sigma; }
  typename T::Real last_rate() const { return rate; }
  std::size_t sensors() const { return std::size(previous); }
};

/// The cycle detector's state over the lane types T (UNSTUCK_CYCLE_FIELDS).
template <class T>
struct BasicCycleState {
  UNSTUCK_CYCLE_FIELDS(UNSTUCK_DECLARE_FIELD)
  typename T::Real level() const { return c; }
  typename T::Real threshold(std::size_t i) const { return tau[i]; }
  typename T::Int last_hits() const { return hits; }
  typename T::Int samples() const { return k + 1; }
  std::size_t sensors() const { return std::size(previous); }
};

/// The recurrence detector's state over the lane types T (UNSTUCK_RECURRENCE_FIELDS).
template <class T>
struct BasicRecurrenceState {
  UNSTUCK_RECURRENCE_FIELDS(UNSTUCK_DECLARE_FIELD)
  typename T::Real level() const { return r; }
  std::size_t sensors() const { return std::size(last); }
};

#undef UNSTUCK_DECLARE_FIELD

/// The detectors' states of one stream.
using StasisState = BasicStasisState<StreamLanes>;
using CycleState = BasicCycleState<StreamLanes>;
using RecurrenceState = BasicRecurrenceState<StreamLanes>;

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

  double level() const { return state_.sigma; }
  /// Normalised rate of sensor change of the last sample [units/s] (0 at k = 0).
  double last_rate() const { return state_.rate; }
  std::size_t sensors() const { return state_.previous.size(); }
  const StasisParams& params() const { return params_; }
  double dt() const { return dt_; }
  /// The whole state (the spec's variables).
  const StasisState& state() const { return state_; }
  /// Continues from `state`, as state() gave it (of this detector or one with the same
  /// constants and sensors, e.g. a pickled one): the next observe() gives the bits the
  /// original's would. Throws InvalidInput naming the field of another size, a number that is
  /// not finite where the detector keeps one, or a level outside [0, 1].
  void restore(const StasisState& state);

 private:
  StasisParams params_;
  double dt_;
  StasisState state_;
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

  double level() const { return state_.c; }
  /// Adaptive threshold τ_i of sensor i.
  double threshold(std::size_t i) const { return state_.tau[i]; }
  /// Number of similar-interval events of the last sample.
  int last_hits() const { return static_cast<int>(state_.hits); }
  /// Samples observed so far (the detector's clock: sample k is at time k·dt).
  long long samples() const { return state_.k + 1; }
  std::size_t sensors() const { return state_.previous.size(); }
  const CycleParams& params() const { return params_; }
  double dt() const { return dt_; }
  /// The whole state (the spec's variables).
  const CycleState& state() const { return state_; }
  /// Continues from `state`, as state() gave it (of this detector or one with the same
  /// constants and sensors, e.g. a pickled one): the next observe() gives the bits the
  /// original's would. Throws InvalidInput naming the field of another size, a number that is
  /// not finite where the detector keeps one, or a level outside [0, 1].
  void restore(const CycleState& state);

 private:
  CycleParams params_;
  double dt_;
  CycleState state_;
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

  double level() const { return state_.r; }
  /// Whether the last check found a return (false before the first check).
  bool last_return() const { return state_.last_return != 0; }
  /// Checks so far: one at every stride-th sample.
  long long checks() const { return state_.checks; }
  std::size_t sensors() const { return state_.last.size(); }
  const RecurrenceParams& params() const { return params_; }
  double dt() const { return dt_; }
  /// The whole state (the spec's variables).
  const RecurrenceState& state() const { return state_; }
  /// Continues from `state`, as state() gave it (of this detector or one with the same
  /// constants and sensors, e.g. a pickled one): the next observe() gives the bits the
  /// original's would. Throws InvalidInput naming the field of another size, a number that is
  /// not finite where the detector keeps one, or a level outside [0, 1].
  void restore(const RecurrenceState& state);

 private:
  RecurrenceParams params_;
  double dt_;
  RecurrenceState state_;
  std::vector<double> work_;  // working space of observe(): one value per sensor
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
