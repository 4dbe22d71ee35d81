#include "unstuck/detectors.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstring>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>

#include "unstuck/error.hpp"

namespace unstuck {
namespace detectors_scalar {
// The width-1 instances of the detectors' templates, compiled for the baseline instruction set.
#define UNSTUCK_LANES_ISA 0
#include "lanes/isa_begin.inl"
#define UNSTUCK_LANES_DETECTORS_ONLY
template <int W>
struct LaneVectors;
#include "lanes/ops.inl"
#include "lanes/detectors.inl"
#undef UNSTUCK_LANES_DETECTORS_ONLY
#include "lanes/isa_end.inl"
}  // namespace detectors_scalar

namespace {

using detectors_scalar::cycle_repeat;
using detectors_scalar::cycle_update;
using detectors_scalar::recurrence_update;
using detectors_scalar::stasis_update;

// Throws the error for a sample that failed the check below (kept out of line and cold).
[[noreturn, gnu::noinline, gnu::cold]] void bad_sample(std::span<const double> sensors,
                                                       std::size_t n) {
  if (sensors.size() != n) {
    throw InvalidInput("sensor sample: expected " + std::to_string(n) + " values, got " +
                       std::to_string(sensors.size()));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(sensors[i]))
      require(false, "sensor " + std::to_string(i), "a finite value", sensors[i]);
  }
  throw InvalidInput("sensor sample: invalid");  // not reached
}

// The shortest text that reads back as the same double.
std::string shortest_text(double value) {
  char number[64];
  const auto end = std::to_chars(number, number + sizeof number, value).ptr;
  return std::string(number, end);
}

inline void require_finite_samples(std::span<const double> sensors, std::size_t n) {
  bool ok = sensors.size() == n;
  for (std::size_t i = 0; ok && i < n; ++i) ok = std::isfinite(sensors[i]);
  if (!ok) bad_sample(sensors, n);
}

// Calls body(count) with count = 3 as a compile-time constant when n is 3 (the forager's LSI,
// RSI, TS), so that its loops unroll; with n otherwise. The same operations either way.
template <class Body>
inline void with_count(std::size_t n, Body&& body) {
  if (n == 3)
    body(std::integral_constant<std::size_t, 3>{});
  else
    body(n);
}

}  // namespace

void StasisParams::validate(double dt) const {
  require(std::isfinite(dt) && dt > 0.0, "dt", "a finite value > 0", dt);
  require(std::isfinite(k1) && k1 >= 0.0, "k1", "a finite value >= 0", k1);
  require(std::isfinite(k2) && k2 >= 0.0, "k2", "a finite value >= 0", k2);
  require(std::isfinite(tau_s) && tau_s >= 0.0, "tau_s", "a finite value >= 0", tau_s);
}

void CycleParams::validate(double dt) const {
  require(std::isfinite(dt) && dt > 0.0, "dt", "a finite value > 0", dt);
  require(std::isfinite(alpha_tau) && alpha_tau >= 0.0 && alpha_tau * dt <= 1.0, "alpha_tau",
          "a value with 0 <= alpha_tau*dt <= 1", alpha_tau);
  require(std::isfinite(k3) && k3 >= 0.0, "k3", "a finite value >= 0", k3);
  require(std::isfinite(k4) && k4 >= 0.0, "k4", "a finite value >= 0", k4);
  require(std::isfinite(window) && window > 0.0, "window", "a finite value > 0", window);
}

void RecurrenceParams::validate_constants() const {
  require(slots >= 1 && slots <= 4096, "slots", "an integer in [1, 4096]",
          static_cast<double>(slots));
  require(stride >= 1 && stride <= 1'000'000, "stride", "an integer in [1, 1000000]",
          static_cast<double>(stride));
  require(std::isfinite(lag) && lag >= 0.0, "lag", "a finite value >= 0", lag);
  require(std::isfinite(tolerance) && tolerance > 0.0, "tolerance", "a finite value > 0",
          tolerance);
  require(std::isfinite(excursion) && excursion >= tolerance, "excursion",
          "a finite value >= tolerance (" + shortest_text(tolerance) + ")", excursion);
  require(std::isfinite(growth) && growth >= 0.0, "growth", "a finite value >= 0", growth);
  require(std::isfinite(decay) && decay >= 0.0, "decay", "a finite value >= 0", decay);
}

void RecurrenceParams::validate(double dt) const {
  require(std::isfinite(dt) && dt > 0.0, "dt", "a finite value > 0", dt);
  validate_constants();
  // The oldest ring sample at a check is slots checks old: a lag of that or more leaves nothing
  // to return to.
  const double memory = static_cast<double>(slots) * (static_cast<double>(stride) * dt);
  require(lag < memory, "lag",
          "a value >= 0 and below the ring's memory slots*stride*dt = " +
              shortest_text(memory) + " s at dt = " + shortest_text(dt) + " s",
          lag);
}

void GateParams::validate() const {
  require(std::isfinite(w_max) && w_max >= 0.0, "w_max", "a finite value >= 0", w_max);
  require(std::isfinite(tau_sigma) && tau_sigma >= 0.0 && tau_sigma < 1.0, "tau_sigma",
          "a value in [0, 1)", tau_sigma);
  require(std::isfinite(lambda) && lambda > 0.0, "lambda", "a finite value > 0", lambda);
}

double gate_weight(const GateParams& params, double sigma, double c) {
  return detectors_scalar::gate_lanes<1>(params, sigma, c);
}

namespace {

// A state to restore: the fresh state's shape (every array as long), finite numbers where the
// detector keeps them finite (an event time may be NaN: none yet) and a level in [0, 1]. The
// fields come from the detectors' field lists, so a field added there is checked here.
void check_field(const std::string& key, const std::vector<double>& fresh,
                 const std::vector<double>& given, bool nan_allowed) {
  require(given.size() == fresh.size(), key, std::to_string(fresh.size()) + " values",
          static_cast<double>(given.size()));
  for (std::size_t i = 0; i < given.size(); ++i)
    if (!(std::isfinite(given[i]) || (nan_allowed && std::isnan(given[i]))))
      require(false, key + "[" + std::to_string(i) + "]",
              nan_allowed ? "a finite value or NaN" : "a finite value", given[i]);
}
void check_field(const std::string& key, const std::vector<std::int64_t>& fresh,
                 const std::vector<std::int64_t>& given, bool) {
  require(given.size() == fresh.size(), key, std::to_string(fresh.size()) + " values",
          static_cast<double>(given.size()));
}
void check_field(const std::string& key, double, double given, bool) {
  require(std::isfinite(given), key, "a finite value", given);
}
void check_field(const std::string&, std::int64_t, std::int64_t, bool) {}

#define UNSTUCK_CHECK_FIELD(type, name, init, what, fresh, given) \
  check_field(std::string(what) + "." #name, fresh.name, given.name,     \
              std::string_view(#name) == "e0" || std::string_view(#name) == "e1");

void check_level(const std::string& key, double level) {
  require(level >= 0.0 && level <= 1.0, key, "a level in [0, 1]", level);
}

}  // namespace

StasisDetector::StasisDetector(const StasisParams& params, std::size_t n_sensors, double dt)
    : params_(params), dt_(dt) {
  params.validate(dt);
  require(n_sensors >= 1, "sensors", "at least 1 sensor", static_cast<double>(n_sensors));
  state_.previous.assign(n_sensors, 0.0);
}

void StasisDetector::restore(const StasisState& state) {
  const StasisState& fresh = state_;
  UNSTUCK_STASIS_FIELDS(UNSTUCK_CHECK_FIELD, "stasis", fresh, state)
  check_level("stasis.sigma", state.sigma);
  state_ = state;
}

double StasisDetector::observe(std::span<const double> sensors, double reward) {
  require_finite_samples(sensors, state_.previous.size());
  if (!std::isfinite(reward)) require(false, "reward", "a finite value", reward);
  with_count(state_.previous.size(), [&](auto count) {
    stasis_update<1>(params_, dt_, state_, sensors.data(), reward, -1, count);
  });
  return state_.sigma;
}

double StasisDetector::observe_repeatedly(std::span<const double> sensors, double reward,
                                          long long times) {
  observe(sensors, reward);  // checks the sample
  for (long long k = 1; k < times; ++k) {
    const double sigma = state_.sigma, rate = state_.rate;
    with_count(state_.previous.size(), [&](auto count) {
      stasis_update<1>(params_, dt_, state_, sensors.data(), reward, -1, count);
    });
    // A sample seen again gives σ a function of σ alone: once an update changes no bit, no
    // later one does, so the rest are skipped (the same bits as running them).
    if (std::bit_cast<std::uint64_t>(sigma) == std::bit_cast<std::uint64_t>(state_.sigma) &&
        std::bit_cast<std::uint64_t>(rate) == std::bit_cast<std::uint64_t>(state_.rate))
      break;
  }
  return state_.sigma;
}

CycleDetector::CycleDetector(const CycleParams& params, std::size_t n_sensors, double dt)
    : params_(params), dt_(dt) {
  params.validate(dt);
  require(n_sensors >= 1, "sensors", "at least 1 sensor", static_cast<double>(n_sensors));
  const double none = std::numeric_limits<double>::quiet_NaN();  // no event yet
  state_.previous.assign(n_sensors, 0.0);
  state_.tau.assign(n_sensors, 0.0);
  state_.e0.assign(n_sensors, none);
  state_.e1.assign(n_sensors, none);
  state_.k = -1;
}

void CycleDetector::restore(const CycleState& state) {
  const CycleState& fresh = state_;
  UNSTUCK_CYCLE_FIELDS(UNSTUCK_CHECK_FIELD, "cycle", fresh, state)
  check_level("cycle.c", state.c);
  require(state.k >= -1, "cycle.k", "an index >= -1", static_cast<double>(state.k));
  state_ = state;
}

double CycleDetector::observe(std::span<const double> sensors) {
  require_finite_samples(sensors, state_.previous.size());
  with_count(state_.previous.size(), [&](auto count) {
    cycle_update<1>(params_, dt_, state_, sensors.data(), -1, count);
  });
  return state_.c;
}

double CycleDetector::observe_repeatedly(std::span<const double> sensors, long long times) {
  observe(sensors);  // checks the sample, which is then the previous one
  if (times > 1) cycle_repeat(params_, dt_, state_, state_.previous.size(), times - 1);
  return state_.c;
}

RecurrenceDetector::RecurrenceDetector(const RecurrenceParams& params, std::size_t n_sensors,
                                       double dt)
    : params_(params), dt_(dt) {
  params.validate(dt);
  require(n_sensors >= 1, "sensors", "at least 1 sensor", static_cast<double>(n_sensors));
  const auto slots = static_cast<std::size_t>(params.slots);
  state_.last.assign(n_sensors, 0.0);
  state_.ring.assign(slots * n_sensors, 0.0);
  state_.ring_ready.assign(slots, 0);
  state_.ring_away.assign(slots, 0);
  work_.assign(n_sensors, 0.0);
}

void RecurrenceDetector::restore(const RecurrenceState& state) {
  const RecurrenceState& fresh = state_;
  UNSTUCK_RECURRENCE_FIELDS(UNSTUCK_CHECK_FIELD, "recurrence", fresh, state)
  check_level("recurrence.r", state.r);
  require(state.pos >= 0 && state.pos < params_.slots, "recurrence.pos",
          "a slot in [0, slots)", static_cast<double>(state.pos));
  require(state.phase >= 0 && state.phase < params_.stride, "recurrence.phase",
          "a count in [0, stride)", static_cast<double>(state.phase));
  state_ = state;
}

double RecurrenceDetector::observe(std::span<const double> sensors) {
  require_finite_samples(sensors, state_.last.size());
  with_count(state_.last.size(), [&](auto count) {
    recurrence_update<1>(params_, dt_, state_, work_.data(), sensors.data(), -1, count);
  });
  return state_.r;
}

}  // namespace unstuck
