#include "unstuck/detectors.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "unstuck/error.hpp"

namespace unstuck {

namespace {

// Throws the error for a sample that failed the check below (kept out of line and cold: the
// check runs every step of every trial, the message only once).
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

void StasisParams::validate() const {
  require(std::isfinite(dt) && dt > 0.0, "dt", "a finite value > 0", dt);
  require(std::isfinite(k1) && k1 >= 0.0, "k1", "a finite value >= 0", k1);
  require(std::isfinite(k2) && k2 >= 0.0, "k2", "a finite value >= 0", k2);
  require(std::isfinite(tau_s) && tau_s >= 0.0, "tau_s", "a finite value >= 0", tau_s);
}

void CycleParams::validate() const {
  require(std::isfinite(dt) && dt > 0.0, "dt", "a finite value > 0", dt);
  require(std::isfinite(alpha_tau) && alpha_tau >= 0.0 && alpha_tau * dt <= 1.0, "alpha_tau",
          "a value with 0 <= alpha_tau*dt <= 1", alpha_tau);
  require(std::isfinite(k3) && k3 >= 0.0, "k3", "a finite value >= 0", k3);
  require(std::isfinite(k4) && k4 >= 0.0, "k4", "a finite value >= 0", k4);
  require(std::isfinite(window) && window > 0.0, "window", "a finite value > 0", window);
}

void GateParams::validate() const {
  require(std::isfinite(w_max) && w_max >= 0.0, "w_max", "a finite value >= 0", w_max);
  require(std::isfinite(tau_sigma) && tau_sigma >= 0.0 && tau_sigma < 1.0, "tau_sigma",
          "a value in [0, 1)", tau_sigma);
  require(std::isfinite(lambda) && lambda > 0.0, "lambda", "a finite value > 0", lambda);
}

StasisDetector::StasisDetector(const StasisParams& params, std::size_t n_sensors)
    : params_(params), previous_(n_sensors, 0.0) {
  params.validate();
  require(n_sensors >= 1, "sensors", "at least 1 sensor", static_cast<double>(n_sensors));
}

double StasisDetector::observe(std::span<const double> sensors, double reward) {
  require_finite_samples(sensors, previous_.size());
  if (!std::isfinite(reward)) require(false, "reward", "a finite value", reward);
  double sigma = 0.0;
  with_count(previous_.size(), [&](auto count) { sigma = update(sensors.data(), reward, count); });
  return sigma;
}

CycleDetector::CycleDetector(const CycleParams& params, std::size_t n_sensors)
    : params_(params),
      previous_(n_sensors, 0.0),
      tau_(n_sensors, 0.0),
      e0_(n_sensors, std::numeric_limits<double>::quiet_NaN()),
      e1_(n_sensors, std::numeric_limits<double>::quiet_NaN()) {
  params.validate();
  require(n_sensors >= 1, "sensors", "at least 1 sensor", static_cast<double>(n_sensors));
}

double CycleDetector::observe(std::span<const double> sensors) {
  require_finite_samples(sensors, previous_.size());
  double c = 0.0;
  with_count(previous_.size(), [&](auto count) { c = update(sensors.data(), count); });
  return c;
}

}  // namespace unstuck
